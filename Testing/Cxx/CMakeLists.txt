# GoogleTest unit tests of the VTK-free kernels.
include(GoogleTest)
set(_wsplat_kernel_tests
  TestBSpline
  TestPyramid
  )
foreach(_t IN LISTS _wsplat_kernel_tests)
  add_executable(${_t} ${_t}.cxx)
  target_link_libraries(${_t} PRIVATE ${WSPLAT_KERNEL_TARGET} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${_t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kernels)
endforeach()
