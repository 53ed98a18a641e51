find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: bench/ skipped")
  return()
endif()
add_executable(wsplat_benchmarks wsplat_benchmarks.cxx)
target_link_libraries(wsplat_benchmarks PRIVATE WaveletSplat::WaveletSplat glm::glm benchmark::benchmark
  VTK::CommonCore VTK::CommonDataModel VTK::ImagingCore VTK::IOImage)
target_compile_definitions(wsplat_benchmarks PRIVATE WSPLAT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/../Testing/Data")
