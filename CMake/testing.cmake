# The tests' shared CMake: GoogleTest, the test helpers (Testing/Support) and two functions.
include(GoogleTest)
find_package(Threads REQUIRED)
set(WSPLAT_TEST_SUPPORT_DIR "${CMAKE_CURRENT_LIST_DIR}/../Testing/Support")

# wsplat_kernel_tests(TestA TestB ...): GoogleTest programs of the VTK-free kernels, one per
# TestX.cxx in the calling folder, linked to WSPLAT_KERNEL_TARGET (the module, or the kernels' own
# objects in the sanitizer build).
function(wsplat_kernel_tests)
  foreach(_t IN LISTS ARGN)
    add_executable(${_t} ${_t}.cxx)
    target_include_directories(${_t} PRIVATE "${WSPLAT_TEST_SUPPORT_DIR}")
    target_link_libraries(${_t} PRIVATE ${WSPLAT_KERNEL_TARGET} GTest::gtest GTest::gtest_main glm::glm Threads::Threads)
    gtest_discover_tests(${_t} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS kernels)
  endforeach()
endfunction()

# wsplat_module_test(TestX LABEL LIBRARIES...): a GoogleTest program TestX.cxx of the VTK classes,
# linked to the module, GoogleTest and LIBRARIES, its tests labelled LABEL.
function(wsplat_module_test name label)
  add_executable(${name} ${name}.cxx)
  target_include_directories(${name} PRIVATE "${WSPLAT_TEST_SUPPORT_DIR}")
  target_link_libraries(${name} PRIVATE WaveletSplat::WaveletSplat GTest::gtest GTest::gtest_main ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()

# A test whose optional part is off or missing stays in the list, reported as skipped with the reason.
function(wsplat_skipped_test name reason)
  add_test(NAME ${name} COMMAND bash -c "echo 'skipped: ${reason}'; exit 77")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77 LABELS skipped)
endfunction()
