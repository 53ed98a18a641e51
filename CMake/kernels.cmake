# The VTK-free kernels: plain C++17 and glm, no VTK types. They build as the object library
# WaveletSplatKernels, whose compile lines carry no VTK include path (the boundary is enforced by
# the compiler); the VTK module compiles their objects into libWaveletSplat, and the sanitizer
# build (WSPLAT_KERNEL_TESTS_ONLY) links them into a static library of their own.
#
# The folders follow the stages of a frame:
#   Filters/Spline/          B-splines, the direct transform, the L2 pyramid (REDUCE, EXPAND)
#   Rendering/Splat/         view geometry, the box-spline splat, grids (slice grid, kernel table),
#                            the slice, table and perspective splats, grid filters, level views
#   Rendering/Budget/        the approximation error (eqs. (10)-(11)), the error model of a pyramid,
#                            the choice of level and grid step, skip bounds
#   Rendering/Engine/        the frame: SplatRenderer, its adjoint, slabs (MPI), sparse bricks
#   Rendering/Verification/  phantoms with closed-form X-rays, the numerical stress harness
# A stage includes only its own headers and those of the stages above it in this list.
if(TARGET WaveletSplatKernels)
  return()
endif()
set(_wsplat_root "${CMAKE_CURRENT_LIST_DIR}/..")
set(_wsplat_stages Filters/Spline Rendering/Splat Rendering/Budget Rendering/Engine Rendering/Verification)
# Sources and installed headers of each stage (private headers, such as wsplatErrorModelSpectra.h,
# wsplatRendererFrame.h and wsplatSplineWeights.h, are not installed).
set(_wsplat_sources_Filters/Spline wsplatBSpline wsplatPyramid wsplatPyramidAxis)
set(_wsplat_headers_Filters/Spline wsplatMath wsplatParallel wsplatBSpline wsplatPyramid wsplatHounsfield wsplatTransferFunction)
set(_wsplat_sources_Rendering/Splat wsplatViewGeometry wsplatSplat wsplatLineKernels wsplatKernelTable
  wsplatGridFilters wsplatGridFiltersAdjoint wsplatSliceGrid wsplatSliceCorrelate wsplatSliceSplat
  wsplatSliceSplatAdjoint wsplatTableSplat wsplatClip wsplatPerspective wsplatPerspectiveAdjoint
  wsplatPerspectiveSlices wsplatPerspectiveSplat wsplatLevelView)
set(_wsplat_headers_Rendering/Splat wsplatViewGeometry wsplatScreen wsplatSplat wsplatLineKernels
  wsplatKernelTable wsplatGridFilters wsplatSliceGrid wsplatSliceCorrelate wsplatSliceSplat wsplatTableSplat
  wsplatClip wsplatPerspective wsplatPerspectiveSlices wsplatLevelView)
set(_wsplat_sources_Rendering/Budget wsplatApproximationError wsplatErrorModel wsplatErrorModelPerspective
  wsplatErrorModelSpectrum wsplatChooseFrame wsplatSkip)
set(_wsplat_headers_Rendering/Budget wsplatApproximationError wsplatErrorModel wsplatSkip)
set(_wsplat_sources_Rendering/Engine wsplatRenderer wsplatRendererAdjoint wsplatRendererPerspective
  wsplatRendererSkip wsplatSlabs wsplatBricks wsplatBrickPyramid wsplatDeviceGeometry wsplatBlendScreens)
set(_wsplat_headers_Rendering/Engine wsplatRenderer wsplatSlabs wsplatBricks wsplatDeviceGeometry wsplatBlendScreens)
set(_wsplat_sources_Rendering/Verification wsplatStress)
set(_wsplat_headers_Rendering/Verification wsplatPhantom wsplatStress)
set(WSPLAT_KERNEL_SOURCES)
set(WSPLAT_KERNEL_HEADERS)
set(WSPLAT_KERNEL_INCLUDE_DIRS)
foreach(_dir IN LISTS _wsplat_stages)
  foreach(_name IN LISTS _wsplat_sources_${_dir})
    list(APPEND WSPLAT_KERNEL_SOURCES "${_wsplat_root}/${_dir}/${_name}.cxx")
  endforeach()
  foreach(_name IN LISTS _wsplat_headers_${_dir})
    list(APPEND WSPLAT_KERNEL_HEADERS "${_wsplat_root}/${_dir}/${_name}.h")
  endforeach()
  list(APPEND WSPLAT_KERNEL_INCLUDE_DIRS "${_wsplat_root}/${_dir}")
endforeach()

find_package(glm REQUIRED)
add_library(WaveletSplatKernels OBJECT ${WSPLAT_KERNEL_SOURCES})
target_include_directories(WaveletSplatKernels PUBLIC ${WSPLAT_KERNEL_INCLUDE_DIRS})
target_link_libraries(WaveletSplatKernels PUBLIC glm::glm)
target_compile_features(WaveletSplatKernels PUBLIC cxx_std_17)
set_target_properties(WaveletSplatKernels PROPERTIES POSITION_INDEPENDENT_CODE ON)
