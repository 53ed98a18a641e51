find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "Google Benchmark not found: bench/ skipped")
  return()
endif()
add_executable(wsplat_benchmarks wsplat_benchmarks.cxx)
target_include_directories(wsplat_benchmarks PRIVATE "${CMAKE_SOURCE_DIR}/Filters")
target_link_libraries(wsplat_benchmarks PRIVATE WaveletSplat::WaveletSplat glm::glm benchmark::benchmark
  VTK::CommonCore VTK::CommonDataModel VTK::ImagingCore)
