# Tests of Rendering/: the splat, budget and engine kernels and the phantoms (GoogleTest, also in
# the sanitizer build), the projectors, and the mapper's scenes (regression images under Xvfb).
wsplat_kernel_tests(TestViewGeometry TestSplat TestApproximationError TestKernelTable TestLineKernels
  TestSliceGrid TestRenderer TestPerspective TestPerspectiveSlices TestStress TestSlabs TestBricks TestSkip
  TestBudget TestAdjoint TestDeviceGeometry TestSpectra TestOffPlaneSpectrum TestBlendScreens TestSliceCorrelate)

# The kernels' stages include only earlier stages, and no VTK header (docs/architecture.md).
add_test(NAME Structure.layers COMMAND /usr/bin/python3 "${CMAKE_SOURCE_DIR}/Testing/structure/check_layers.py" "${CMAKE_SOURCE_DIR}")
set_tests_properties(Structure.layers PROPERTIES LABELS structure PASS_REGULAR_EXPRESSION "1 passed")

if(WSPLAT_KERNEL_TESTS_ONLY)
  return()
endif()

# The projectors (the X-ray and its adjoint as images, no render window).
wsplat_module_test(TestProjector filters glm::glm VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel)

add_executable(TestWaveletSplatMapper TestWaveletSplatMapper.cxx TestWaveletSplatMapperInput.cxx)
target_link_libraries(TestWaveletSplatMapper PRIVATE WaveletSplat::WaveletSplat glm::glm
  VTK::CommonCore VTK::CommonDataModel VTK::CommonTransforms VTK::FiltersSources VTK::RenderingCore
  VTK::RenderingVolume VTK::RenderingOpenGL2 VTK::RenderingVolumeOpenGL2 VTK::TestingRendering
  VTK::InteractionStyle VTK::IOImage VTK::IOXML VTK::ImagingCore)
target_include_directories(TestWaveletSplatMapper PRIVATE "${WSPLAT_TEST_SUPPORT_DIR}")
vtk_module_autoinit(TARGETS TestWaveletSplatMapper MODULES VTK::RenderingOpenGL2
  VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
foreach(_scene still interactive transformed perspective)
  add_test(NAME Mapper.${_scene}
    COMMAND TestWaveletSplatMapper ${_scene}
      -V "${CMAKE_SOURCE_DIR}/Testing/Data/Baseline/TestWaveletSplatMapper_${_scene}.png"
      -T "${CMAKE_BINARY_DIR}/Testing/Temporary")
  set_tests_properties(Mapper.${_scene} PROPERTIES LABELS rendering TIMEOUT 300)
endforeach()
foreach(_scene preclassify actor camera_inside window_center clipped blocks budget pyramid_input camera_shapes hounsfield)
  add_test(NAME Mapper.${_scene} COMMAND TestWaveletSplatMapper ${_scene})
  set_tests_properties(Mapper.${_scene} PROPERTIES LABELS rendering TIMEOUT 300)
endforeach()
