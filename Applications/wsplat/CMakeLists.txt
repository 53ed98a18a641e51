# The wsplat application: the command-line front end of WaveletSplat (render, demo, pyramid, view,
# stress, bench, table1, figure2). It links only installed libraries (WaveletSplat, and
# WaveletSplat::IOOpenVDB when built) and VTK, and is installed to bin/. Built as part of the
# WaveletSplat tree, or as a project of its own against an installed WaveletSplat:
#   cmake -S Applications/wsplat -B build-wsplat -DCMAKE_PREFIX_PATH=<install prefix>
# (Testing/install/test_install.sh does that after `cmake --install`).
if(NOT TARGET WaveletSplat::WaveletSplat)
  cmake_minimum_required(VERSION 3.16)
  project(WaveletSplatApplication LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  find_package(WaveletSplat REQUIRED)
  find_package(glm REQUIRED)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel CommonMath
    CommonTransforms CommonColor IOImage IOXML IOXMLParser IOLegacy ImagingCore RenderingCore RenderingVolume
    RenderingOpenGL2 RenderingVolumeOpenGL2 InteractionStyle RenderingFreeType ChartsCore ViewsContext2D
    RenderingContextOpenGL2 jsoncpp)
  set(WSPLAT_HAVE_MPI ${WaveletSplat_HAS_MPI}) # MPI where the installed WaveletSplat has it
  set(_wsplat_version "${WaveletSplat_VERSION}")
else()
  set(_wsplat_version "${PROJECT_VERSION}")
endif()

add_executable(wsplat wsplat.cxx wsplatCommandLine.cxx wsplatCommon.cxx wsplatCommands.cxx wsplatDemo.cxx wsplatView.cxx
  wsplatRender.cxx wsplatRenderRequest.cxx wsplatRenderDense.cxx wsplatRenderPoses.cxx wsplatRenderSparse.cxx wsplatRenderDistributed.cxx
  wsplatIO.cxx wsplatIODicom.cxx wsplatFileCheck.cxx wsplatFileCheckText.cxx wsplatFileCheckBinary.cxx
  wsplatVtkLog.cxx wsplatBench.cxx wsplatBenchPeers.cxx wsplatBenchRotate.cxx wsplatRtkGeometry.cxx)
find_package(ZLIB REQUIRED)
target_compile_definitions(wsplat PRIVATE WSPLAT_VERSION="${_wsplat_version}")
target_include_directories(wsplat PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(wsplat PRIVATE WaveletSplat::WaveletSplat glm::glm
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonMath
  VTK::IOImage VTK::IOXML VTK::IOXMLParser VTK::IOLegacy VTK::ImagingCore VTK::RenderingCore VTK::RenderingVolume
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType
  VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2 VTK::CommonColor VTK::CommonTransforms
  VTK::jsoncpp VTK::vtksys ZLIB::ZLIB)
if(WSPLAT_HAVE_MPI)
  target_link_libraries(wsplat PRIVATE VTK::ParallelMPI VTK::ParallelCore)
  target_compile_definitions(wsplat PRIVATE WSPLAT_HAVE_MPI=1)
endif()
if(TARGET WaveletSplat::IOOpenVDB)
  target_link_libraries(wsplat PRIVATE WaveletSplat::IOOpenVDB)
  target_compile_definitions(wsplat PRIVATE WSPLAT_HAVE_OPENVDB=1)
endif()
vtk_module_autoinit(TARGETS wsplat MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::InteractionStyle VTK::RenderingFreeType VTK::RenderingContextOpenGL2)
# wsplat finds the benchmark's peer scripts (`wsplat bench`, RTK) in ../share/WaveletSplat/peers
# beside its own folder, in the build tree as in an installed one.
foreach(_wsplat_peer rtk_joseph.py spline_quadrature.py volume_bench.py)
  set(_wsplat_peers "${CMAKE_CURRENT_SOURCE_DIR}/../../bench/peers/${_wsplat_peer}")
  if(EXISTS "${_wsplat_peers}")
    configure_file("${_wsplat_peers}" "${CMAKE_BINARY_DIR}/share/WaveletSplat/peers/${_wsplat_peer}" COPYONLY)
    install(FILES "${_wsplat_peers}" DESTINATION "share/WaveletSplat/peers")
  endif()
endforeach()
# `wsplat demo` renders the MNI template from ../share/WaveletSplat/data beside its own folder.
set(_wsplat_demo_volume "${CMAKE_CURRENT_SOURCE_DIR}/../../Testing/Data/mni152_t1_1mm.nii.gz")
if(EXISTS "${_wsplat_demo_volume}")
  configure_file("${_wsplat_demo_volume}" "${CMAKE_BINARY_DIR}/share/WaveletSplat/data/mni152_t1_1mm.nii.gz" COPYONLY)
  install(FILES "${_wsplat_demo_volume}" DESTINATION "share/WaveletSplat/data")
endif()
install(TARGETS wsplat RUNTIME DESTINATION bin)
