# Tests of Filters/: the B-splines and the L2 pyramid (kernels, GoogleTest), and the
# vtkSplineWaveletPyramid filter.
wsplat_kernel_tests(TestBSpline TestPyramid)
if(WSPLAT_KERNEL_TESTS_ONLY)
  return()
endif()

# The filter (vtkImageData in, the pyramid out).
wsplat_module_test(TestSplineWaveletPyramid filters VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
  VTK::IOXML)
