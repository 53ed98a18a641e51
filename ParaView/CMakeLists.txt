# The ParaView plugin: the same module sources built against ParaView's own VTK (Debian 12's
# ParaView 5.11), as a project of its own (one CMake project cannot hold two VTKs):
#   cmake -S ParaView -B build/paraview && cmake --build build/paraview
# gives build/paraview/lib/paraview-5.11/plugins/WaveletSplat/WaveletSplat.so.
cmake_minimum_required(VERSION 3.16)
project(WaveletSplatParaView VERSION 0.1.0 LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
# Debian's ParaView config imports the Python modules of its VTK, whose files come with
# python3-paraview, which conflicts with python3-vtk9 (the VTK 9.1 Python the rest of the tests
# use), and pvpython with it. The plugin needs none of them: define the expected targets first, so the import
# file returns early instead of failing on the missing files.
file(GLOB _pv_vtk_python_targets "/usr/lib/x86_64-linux-gnu/cmake/paraview-*/vtk/VTKPython-targets.cmake"
  "/usr/lib/x86_64-linux-gnu/cmake/paraview-*/ParaViewPython-targets.cmake"
  "/usr/lib/x86_64-linux-gnu/cmake/paraview-*/ParaViewTools-targets.cmake")
foreach(_f IN LISTS _pv_vtk_python_targets)
  file(STRINGS "${_f}" _line REGEX "foreach\\(_cmake_expected_target IN ITEMS")
  string(REGEX REPLACE ".*IN ITEMS (.*)\\)" "\\1" _line "${_line}")
  string(REPLACE " " ";" _targets "${_line}")
  foreach(_t IN LISTS _targets)
    if(NOT TARGET "${_t}")
      add_library("${_t}" INTERFACE IMPORTED)
    endif()
  endforeach()
endforeach()
find_package(ParaView REQUIRED)
find_package(glm REQUIRED)
# Debian's paraview-dev ships no wrapping hierarchies of ParaView's VTK modules (the client-server
# wrapping of the plugin's classes reads them): use VTK 9.1's files of the same modules (the
# classes the plugin derives from and uses are the same), else an empty one.
get_property(_pv_targets DIRECTORY PROPERTY IMPORTED_TARGETS)
foreach(_t IN LISTS _pv_targets)
  get_property(_h TARGET "${_t}" PROPERTY "INTERFACE_vtk_module_hierarchy")
  if(_h AND NOT EXISTS "${_h}")
    get_filename_component(_name "${_h}" NAME)
    set(_vtk91 "/usr/lib/x86_64-linux-gnu/vtk/hierarchy/VTK/${_name}")
    set(_local "${CMAKE_BINARY_DIR}/_hierarchy/${_name}")
    if(EXISTS "${_vtk91}")
      configure_file("${_vtk91}" "${_local}" COPYONLY)
    else()
      # A ParaView module: its classes and superclasses from ParaView's headers (what the
      # wrapping needs of a superclass such as vtkImageVolumeRepresentation).
      if(NOT DEFINED _pv_hierarchy)
        set(_pv_hierarchy "")
        file(GLOB _pv_headers "${PARAVIEW_INCLUDE_DIR}/vtk*.h" "/usr/include/paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/vtk*.h")
        foreach(_hdr IN LISTS _pv_headers)
          file(STRINGS "${_hdr}" _decl REGEX "^class [A-Za-z0-9_]+_EXPORT vtk[A-Za-z0-9]+ *: *public vtk[A-Za-z0-9]+")
          foreach(_d IN LISTS _decl)
            string(REGEX REPLACE "^class [A-Za-z0-9_]+_EXPORT (vtk[A-Za-z0-9]+) *: *public (vtk[A-Za-z0-9]+).*" "\\1;\\2" _pair "${_d}")
            list(GET _pair 0 _cls)
            list(GET _pair 1 _super)
            get_filename_component(_hname "${_hdr}" NAME)
            string(APPEND _pv_hierarchy "${_cls} : ${_super} ; ${_hname} ; vtkRemotingViews\n")
          endforeach()
        endforeach()
      endif()
      file(WRITE "${_local}" "${_pv_hierarchy}")
    endif()
    set_property(TARGET "${_t}" PROPERTY "INTERFACE_vtk_module_hierarchy" "${_local}")
  endif()
endforeach()
include(GNUInstallDirs)
set(BUILD_SHARED_LIBS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(_wsplat_top "${CMAKE_CURRENT_SOURCE_DIR}/..")
# vtk_module_build add_subdirectory()s the folder of each vtk.module: copies of the repository's
# module files in generated folders that include the real CMake code.
foreach(_m IN ITEMS "WaveletSplat|vtk.module|CMake/module.cmake" "IOOpenVDB|IO/vtk.module|IO/CMakeLists.txt")
  string(REPLACE "|" ";" _m "${_m}")
  list(GET _m 0 _name)
  list(GET _m 1 _file)
  list(GET _m 2 _cmake)
  set(_dir "${CMAKE_BINARY_DIR}/_modules/${_name}")
  configure_file("${_wsplat_top}/${_file}" "${_dir}/vtk.module" COPYONLY)
  file(WRITE "${_dir}/CMakeLists.txt" "include(\"${_wsplat_top}/${_cmake}\")\n")
endforeach()
paraview_plugin_scan(
  PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS _wsplat_plugins
  ENABLE_BY_DEFAULT ON)
paraview_plugin_build(
  RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "paraview-${ParaView_VERSION_MAJOR}.${ParaView_VERSION_MINOR}/plugins"
  PLUGINS ${_wsplat_plugins})
