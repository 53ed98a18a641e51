# Tests of IO/: vtkOpenVDBReader and vtkOpenVDBSparseReader, and MakeTestVDB, which writes the
# sparse clouds of the CLI and MPI tests (Testing/).
list(APPEND CMAKE_MODULE_PATH "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB")
find_package(OpenVDB REQUIRED)
wsplat_module_test(TestOpenVDBReader io WaveletSplat::IOOpenVDB glm::glm OpenVDB::openvdb VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel)
# A sparse cloud for the CLI: --sparse (blocks and bricks) renders what the dense path renders.
add_executable(MakeTestVDB MakeTestVDB.cxx)
target_include_directories(MakeTestVDB PRIVATE "${CMAKE_SOURCE_DIR}/Rendering/Verification" "${CMAKE_SOURCE_DIR}/Filters/Spline"
  "${WSPLAT_TEST_SUPPORT_DIR}")
target_link_libraries(MakeTestVDB PRIVATE OpenVDB::openvdb glm::glm)
