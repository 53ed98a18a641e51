# Test and example support, never installed: the Gaussian-blob and ellipsoid phantoms with their
# closed-form X-rays (the CLI's built-in phantoms, the tests' references) and the numerical
# stress harness (`wsplat stress`, TestStress). Links the kernels (WSPLAT_KERNEL_TARGET): the
# module, or the VTK-free kernel library of the sanitizer build.
add_library(WaveletSplatTesting STATIC wsplatStress.cxx wsplatStress.h wsplatPhantom.h)
target_include_directories(WaveletSplatTesting PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(WaveletSplatTesting PUBLIC ${WSPLAT_KERNEL_TARGET} glm::glm)
set_target_properties(WaveletSplatTesting PROPERTIES POSITION_INDEPENDENT_CODE ON)
