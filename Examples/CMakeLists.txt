add_executable(wsplat wsplat.cxx wsplatCommandLine.cxx wsplatCommon.cxx wsplatCommands.cxx wsplatView.cxx
  wsplatRender.cxx wsplatRenderSparse.cxx wsplatRenderDistributed.cxx wsplatIO.cxx wsplatBench.cxx
  wsplatBenchRotate.cxx)
target_compile_definitions(wsplat PRIVATE WSPLAT_VERSION="${PROJECT_VERSION}"
  WSPLAT_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(wsplat PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_SOURCE_DIR}/Filters")
target_link_libraries(wsplat PRIVATE WaveletSplat::WaveletSplat glm::glm
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonMath
  VTK::IOImage VTK::IOXML VTK::IOLegacy VTK::ImagingCore VTK::RenderingCore VTK::RenderingVolume
  VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle VTK::RenderingFreeType
  VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2 VTK::CommonColor VTK::CommonTransforms
  VTK::ImagingCore VTK::jsoncpp VTK::vtksys)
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

# The mapper swap in an existing pipeline (README), with a regression-image test.
add_executable(SwapMapper SwapMapper.cxx)
target_compile_definitions(SwapMapper PRIVATE WSPLAT_DATA_DIR="${CMAKE_SOURCE_DIR}/Testing/Data")
target_link_libraries(SwapMapper PRIVATE WaveletSplat::WaveletSplat VTK::CommonCore VTK::CommonDataModel
  VTK::IOImage VTK::IOXML VTK::RenderingCore VTK::RenderingVolume VTK::RenderingVolumeOpenGL2
  VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::TestingRendering)
vtk_module_autoinit(TARGETS SwapMapper MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::InteractionStyle)

# The mapper in a parallel pipeline (every MPI process a piece, images summed), run by Testing/mpi.
if(WSPLAT_HAVE_MPI)
  add_executable(ParallelPipeline ParallelPipeline.cxx)
  target_include_directories(ParallelPipeline PRIVATE "${CMAKE_SOURCE_DIR}/Rendering")
  target_link_libraries(ParallelPipeline PRIVATE WaveletSplat::WaveletSplat glm::glm VTK::CommonCore
    VTK::CommonDataModel VTK::CommonExecutionModel VTK::ParallelCore VTK::ParallelMPI VTK::IOImage VTK::IOXML
    VTK::RenderingCore VTK::RenderingVolume VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
  vtk_module_autoinit(TARGETS ParallelPipeline MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
endif()
