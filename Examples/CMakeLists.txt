# The examples: the mapper swap (README) and the parallel pipeline. Built as part
# of the WaveletSplat tree, or as a project of its own against an installed WaveletSplat:
#   cmake -S Examples -B build-examples -DCMAKE_PREFIX_PATH=<install prefix>
# (Testing/install/test_install.sh does that after `cmake --install`).
if(NOT TARGET WaveletSplat::WaveletSplat)
  cmake_minimum_required(VERSION 3.16)
  project(WaveletSplatExamples LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  find_package(WaveletSplat REQUIRED)
  find_package(glm REQUIRED)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel IOImage IOXML
    RenderingCore RenderingVolume RenderingOpenGL2 RenderingVolumeOpenGL2 InteractionStyle TestingRendering)
  set(WSPLAT_HAVE_MPI ${WaveletSplat_HAS_MPI}) # MPI where the installed WaveletSplat has it
  set(_wsplat_top "${CMAKE_CURRENT_SOURCE_DIR}/..")
else()
  set(_wsplat_top "${CMAKE_SOURCE_DIR}")
endif()

# The mapper swap in an existing pipeline (README), with a regression-image test.
add_executable(SwapMapper SwapMapper.cxx)
target_compile_definitions(SwapMapper PRIVATE WSPLAT_DATA_DIR="${_wsplat_top}/Testing/Data")
target_link_libraries(SwapMapper PRIVATE WaveletSplat::WaveletSplat VTK::CommonCore VTK::CommonDataModel
  VTK::IOImage VTK::IOXML VTK::RenderingCore VTK::RenderingVolume VTK::RenderingVolumeOpenGL2
  VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::TestingRendering)
vtk_module_autoinit(TARGETS SwapMapper MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2
  VTK::InteractionStyle)

# The mapper in a parallel pipeline (every MPI process a piece, images summed), run by Testing/mpi.
if(WSPLAT_HAVE_MPI)
  add_executable(ParallelPipeline ParallelPipeline.cxx)
  target_link_libraries(ParallelPipeline PRIVATE WaveletSplat::WaveletSplat glm::glm
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::ParallelCore VTK::ParallelMPI VTK::IOImage
    VTK::IOXML VTK::RenderingCore VTK::RenderingVolume VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
  vtk_module_autoinit(TARGETS ParallelPipeline MODULES VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2)
endif()
