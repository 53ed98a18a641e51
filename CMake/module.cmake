# The WaveletSplat VTK module. Included from the generated module folder of a
# standalone build (see the root CMakeLists.txt), or from the root
# CMakeLists.txt when this repository sits in a VTK source tree as a remote module.
include("${CMAKE_CURRENT_LIST_DIR}/sources.cmake")
set(_wsplat_vtk_sources)
set(_wsplat_vtk_headers)
foreach(_cls IN LISTS WSPLAT_VTK_CLASSES)
  list(APPEND _wsplat_vtk_sources "${_wsplat_root}/${_cls}.cxx")
  list(APPEND _wsplat_vtk_headers "${_wsplat_root}/${_cls}.h")
endforeach()
vtk_module_add_module(WaveletSplat::WaveletSplat
  SOURCES ${WSPLAT_KERNEL_SOURCES} ${_wsplat_vtk_sources} ${WSPLAT_VTK_PRIVATE_SOURCES}
  HEADERS ${_wsplat_vtk_headers}
  NOWRAP_HEADERS ${WSPLAT_KERNEL_HEADERS} ${WSPLAT_BRIDGE_HEADERS}
  PRIVATE_HEADERS ${WSPLAT_VTK_PRIVATE_HEADERS}
  )
foreach(_dir IN LISTS WSPLAT_KERNEL_INCLUDE_DIRS)
  vtk_module_include(WaveletSplat::WaveletSplat PUBLIC "$<BUILD_INTERFACE:${_dir}>")
endforeach()
vtk_module_find_package(PACKAGE glm)
# The kernels' headers use glm types, so their users need glm too.
vtk_module_link(WaveletSplat::WaveletSplat PUBLIC glm::glm)
