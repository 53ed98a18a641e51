#!/usr/bin/env bash
# Usage (after scripts/setup.sh): Testing/faults/deliberate_faults.sh   -- not part of the test suite.
# Deliberate faults: each patch must make its rewritten test fail. Reverted after each run.
cd "$(dirname "$0")/../.."
X='xvfb-run -a -s "-screen 0 1280x1024x24 -noreset"'
run() { # name file sed-expr test-regex
  local name="$1" file="$2" expr="$3" test="$4"
  cp "$file" /tmp/fault.bak
  sed -i "$expr" "$file"
  if cmp -s "$file" /tmp/fault.bak; then echo "PATCH DID NOT APPLY: $name"; return; fi
  cmake --build build >/tmp/fault-build.log 2>&1 || { echo "BUILD FAILED: $name"; tail -5 /tmp/fault-build.log; }
  (cd build && eval $X ctest -R "'$test'" --output-on-failure) > "/tmp/fault-$name.log" 2>&1
  if grep -q '100% tests passed' "/tmp/fault-$name.log"; then echo "NOT CAUGHT: $name"; else echo "caught: $name"; grep -E 'FAILED|AssertionError|Spearman|assert' "/tmp/fault-$name.log" | head -4; fi
  cp /tmp/fault.bak "$file"
}
run auto_one_level_coarser Applications/wsplat/wsplatRenderDense.cxx 's/      level = choice.Level;/      level = std::min(choice.Level + 1, coarsest);/' 'CLI.contract'
run display_rows_flipped Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/const float\* v = r.Image.data() + j \* r.Width;/const float* v = r.Image.data() + (r.Height - 1 - j) * r.Width;/' 'CLI.view_snapshot'
run mpi_auto_one_level_coarser Applications/wsplat/wsplatRenderDistributed.cxx 's/^      J = c.Level;/      J = c.Level + 1;/' 'MPI.distributed'
run preclassify_wrong_scalar Rendering/vtkWaveletSplatVolumeMapperSamples.cxx 's/opacity->GetValue(v) \* (muWater/opacity->GetValue(0.5 * v) * (muWater/' 'Mapper.preclassify'
run xray_quad_behind_centre Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/origin, depth, const_cast<unsigned char\*>(texels)/origin, -1.0f, const_cast<unsigned char*>(texels)/' 'Mapper.actor'
run depth_limited_frame_at_centre Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/    const float depth = this->FrameDepthLimited ? 1e-6f/    const float depth = false ? 1e-6f/' 'Python.blend_modes'
run window_centre_sign Rendering/vtkWaveletSplatVolumeMapperCamera.cxx 's/  screen.Center += 0.5 \* wc\[0\]/  screen.Center -= 0.5 * wc[0]/' 'Mapper.window_center'
run perspective_no_centre_shift Rendering/Splat/wsplatPerspective.h 's/    const double shift = m \* iz; \/\/ D \/ z^2/    const double shift = 0.0;/' 'Perspective.LocalSplatMoments'
run perspective_no_mass_factor Rendering/Splat/wsplatPerspective.h 's/    mass = m \* m \* std::sqrt(w2) \* (1.0 + 0.5 \* hessian \* iz \* iz);/    mass = m * m * std::sqrt(w2);/' 'Perspective.LocalSplatMoments'
run perspective_no_heat_step Rendering/Engine/wsplatRenderer.cxx 's/      CorrectSecondMoments(grid, magnified, \*f.Splats, opt.Parallel);//' 'Perspective.ConeBeam'
# Issue 23: the perspective slice grid's terms.
run slices_no_ray_step Rendering/Engine/wsplatRendererPerspective.cxx 's/^  CorrectRayDirections(f.Grid.Values, g2.Values, \&g4.Values, lo, count, g, n, opt.Parallel, \&region);//' 'Perspective.ConeBeam'
run slices_first_order_ray_step Rendering/Engine/wsplatRendererPerspective.cxx 's/CorrectRayDirections(f.Grid.Values, g2.Values, \&g4.Values,/CorrectRayDirections(f.Grid.Values, g2.Values, nullptr,/' 'PerspectiveSlices.OneBasisFunction'
run slices_no_fourth_cumulant Rendering/Splat/wsplatPerspectiveSlices.cxx 's/      step += 0.125 \* variance \* variance \* quartic + k4 \/ 24.0 \* cumulant;/      step += 0.125 * variance * variance * quartic;/' 'PerspectiveSlices.OneBasisFunction'
run slices_no_gram_inverse Rendering/Engine/wsplatRendererPerspective.cxx 's/^  ApplyPoles(f.Grid, poles, opt.Parallel);//' 'Perspective.ConeBeam'
run slices_no_mu2_weight Rendering/Splat/wsplatPerspectiveSplat.cxx 's/{ img.Scale, img.Scale \* img.Weight2, img.Scale \* img.Weight2 \* img.Weight2 }/{ img.Scale, img.Scale, img.Scale }/' 'Perspective.ConeBeam'
run slices_no_ray_length Rendering/Splat/wsplatGridFilters.cxx 's/    w\[i\] = std::sqrt(r0 \* r0 + r1 \* r1 + r2 \* r2) \* inv;/    w[i] = inv > 0 ? 1.0 : 0.0;/' 'Perspective.ConeBeam'
run slices_no_preconditioner Rendering/Splat/wsplatPerspectiveSlices.cxx 's/  g.Q1 = 0.25 \* (1.0 - inverse);/  g.Q1 = 0.0;/' 'PerspectiveSlices.BlocksAndThreads'
run perspective_camera_ignored Rendering/vtkWaveletSplatVolumeMapperCamera.cxx 's/    screen.Perspective = self->GetExactPerspective() != 0;/    screen.Perspective = false;/' 'Mapper.perspective'
# Issue 39: the geometry of real devices.
run device_principal_point_sign Rendering/Engine/wsplatDeviceGeometry.cxx 's/    s.Center = iso + (0.5 \* (v.Width - 1) - v.PrincipalPoint.x)/    s.Center = iso + (v.PrincipalPoint.x - 0.5 * (v.Width - 1))/' 'DeviceGeometry.ClosedFormConeBeams'
run device_sdd_ignored Rendering/Engine/wsplatDeviceGeometry.cxx 's/      const double scale = v.SourceToDetector > 0 ? v.SourceToIsocenter \/ v.SourceToDetector : 1.0;/      const double scale = 1.0;/' 'DeviceGeometry.ClosedFormConeBeams'
run device_matrix_principal_point Rendering/Engine/wsplatDeviceGeometry.cxx 's/  s.Center = C + D \* d + (0.5 \* (width - 1) - cx)/  s.Center = C + D * d + (0.5 * width - cx)/' 'DeviceGeometry.ClosedFormConeBeams'
run device_skew_check_off Rendering/Engine/wsplatDeviceGeometry.cxx 's/  if (!(worstShift <= 1e-3))/  if (false)/' 'DeviceGeometry.RefusesBadGeometry'
run rtk_gantry_sign Rendering/Engine/wsplatDeviceGeometry.cxx 's/  const double g = -p.GantryAngle \* rad,/  const double g = p.GantryAngle * rad,/' 'DeviceGeometry.RtkMatrixEqualsRtksDocumentedExample'
run rtk_source_offset_dropped Rendering/Engine/wsplatDeviceGeometry.cxx 's/{ { 1, 0, p.SourceOffsetX - p.ProjectionOffsetX }/{ { 1, 0, -p.ProjectionOffsetX }/' 'DeviceGeometry.RtkMatrixPlacesSourceAndDetectorOrigin'
run aspect_ignored_slice_pixels Rendering/Engine/wsplatRenderer.cxx 's/dj = g.Inverse \* glm::dvec2(0.0, PixelHeight(screen));/dj = g.Inverse * glm::dvec2(0.0, screen.Pixel);/' 'DeviceGeometry.ParallelDetector'
run aspect_ignored_perspective_pixels Rendering/Engine/wsplatRendererPerspective.cxx 's/screen.Pixel \* screen.Frame.X, PixelHeight(screen) \* screen.Frame.Y };/screen.Pixel * screen.Frame.X, screen.Pixel * screen.Frame.Y };/' 'DeviceGeometry.ClosedFormConeBeams'
run aspect_ignored_table_grid Rendering/Engine/wsplatRenderer.cxx 's/screen.Pixel, PixelHeight(screen), screen.Width, screen.Height, res.Image.data(),/screen.Pixel, screen.Pixel, screen.Width, screen.Height, res.Image.data(),/' 'DeviceGeometry.ParallelDetector'
run rtk_detector_origin_off_by_half Applications/wsplat/wsplatRtkGeometry.cxx 's/  const double originU = -0.5 \* (q.Width - 1) \* du,/  const double originU = -0.5 * q.Width * du,/' 'CLI.drr_device'
run cli_pose_principal_point_dropped Applications/wsplat/wsplatRenderPoses.cxx 's/  override("principal_point", "--principal-point", { 2 });//' 'CLI.drr_device'
run python_principal_point_dropped Wrapping/Python/xray.py 's/    p.SetUsePrincipalPoint(principal_point is not None)/    p.SetUsePrincipalPoint(False)/' 'Python.xray_device'
run mapper_horizontal_view_angle_ignored Rendering/vtkWaveletSplatVolumeMapperCamera.cxx 's/      depth, cam->GetViewAngle(), cam->GetUseHorizontalViewAngle() ? screen.Width : screen.Height);/      depth, cam->GetViewAngle(), screen.Height);/' 'Mapper.camera_shapes'
# Issue 46: checks made able to fail.
run mpi_no_energy_cross_terms Rendering/wsplatVTKBridge.h 's/^      out = 0.5 \*$/      out = p->ComputeSliceEnergy(j, role, first, end) + 0.0 * (/; s/^          p->ComputeSliceEnergy(j, role, first - band, first) - p->ComputeSliceEnergy(j, role, end, end + band));/          p->ComputeSliceEnergy(j, role, first - band, first) - p->ComputeSliceEnergy(j, role, end, end + band)));/' 'MPI.distributed'
run python_gil_held Wrapping/Python/xray.py 's/^        _update(p)$/        p.Update()  # VTK'"'"'s own Update: the GIL held/' 'Python.numpy_xray'
run method1_least_squares_table Rendering/Engine/wsplatRenderer.cxx 's/f.Lsq ? KernelTable::Kind::LeastSquares : KernelTable::Kind::Sampled,/KernelTable::Kind::LeastSquares,/' 'Renderer.ImpulseGivesTheSplat'
run slice_error_doubled Rendering/Engine/wsplatRenderer.cxx 's/^    res.PredictedError = C.SliceError;/    res.PredictedError = 2 * C.SliceError;/' 'Renderer.ImpulseGivesTheSplat'
run eq10_coarse_quadrature Rendering/Budget/wsplatApproximationError.cxx 's/  const int panels = nv <= 1 ? 1600 : 160;/  const int panels = nv <= 1 ? 1600 : 12;/' 'CLI.figure2'
run eq11_kernel_biased Rendering/Budget/wsplatApproximationError.cxx 's/  return std::max(0.0, 1.0 - b \* b \/ a);/  return std::max(0.0, 1.0 - 0.999 * b * b \/ a);/' 'CLI.figure2'
run cli_angles_swapped Applications/wsplat/wsplatRenderRequest.cxx 's/FrameFromAngles(ToDouble(ang\[0\], "--angles"), ToDouble(ang\[1\], "--angles"))/FrameFromAngles(ToDouble(ang[1], "--angles"), ToDouble(ang[0], "--angles"))/' 'CLI.drr_hounsfield'
run cli_cone_view_angle_halved Applications/wsplat/wsplatRenderRequest.cxx 's/  q.ViewAngle = c.Double("--view-angle", 30);/  q.ViewAngle = c.Double("--view-angle", 29);/' 'CLI.drr_hounsfield'
run mapper_parallel_pixel_off Rendering/vtkWaveletSplatVolumeMapperCamera.cxx 's/    screen.Pixel = 2.0 \* cam->GetParallelScale() \/ screen.Height;/    screen.Pixel = 2.02 * cam->GetParallelScale() \/ screen.Height;/' 'Mapper.still'
run time_rule_tenth_budget Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/      if (this->PredictedSeconds(self, count) <= budget)/      if (this->PredictedSeconds(self, count) <= 0.1 * budget)/' 'Mapper.interactive'
run blocks_time_rule_finest Rendering/vtkWaveletSplatVolumeMapperInput.cxx 's/    int chosen = std::max(level, coarsestInteractive);/    int chosen = level;/' 'Mapper.blocks'
run stencil_mass_off_1e7 Rendering/Splat/wsplatSliceGrid.cxx 's/          RoundPreservingSum(g.data(), full, grid.MassFactor, f.data());/          RoundPreservingSum(g.data(), full, grid.MassFactor * (1 + 1e-7), f.data());/' 'Renderer.SliceGridConservesMassToDoubleRounding'
run expand_filter_off Filters/Spline/wsplatPyramidAxis.cxx 's/        const double u = f.TwoScale\[static_cast<std::size_t>(t + R)\];/        const double u = 1.0001 * f.TwoScale[static_cast<std::size_t>(t + R)];/' 'Pyramid.ExpandIsTheCoarseSplineOnTheFineLattice'
run eq10_2d_kernel_biased Rendering/Budget/wsplatApproximationError.cxx 's/      node.R = b \* b \/ bspline::SampledKernelFourier(2 \* ng + 1, step \* node.W);/      node.R = 0.999 * b * b \/ bspline::SampledKernelFourier(2 * ng + 1, step * node.W);/' 'ErrorModel.ObliqueSplatErrorIsTheShiftAverageOfTheSpaceDomainError'
run slice_mass_factor_off Rendering/Splat/wsplatSliceGrid.cxx 's/  g.MassFactor = std::fabs(glm::determinant(A)) \/ std::fabs(detB);/  g.MassFactor = 1.0001 * std::fabs(glm::determinant(A)) \/ std::fabs(detB);/' 'SliceGrid.GeometryIsTheProjectedLattice'
run predicted_error_under_half Filters/vtkSplineWaveletPyramid.cxx 's/  return std::sqrt(t \* t + g \* g);/  return 0.45 * std::sqrt(t * t + g * g);/' 'Projector.MatchesTheClosedFormParallelObliqueAndConeBeam'
run clip_axis_fraction_half_voxel Rendering/Splat/wsplatClip.cxx 's/  return c.Axis >= 0 ? 1.0 - bspline::Integral(this->Degree, -dist \/ std::fabs(c.Dk\[c.Axis\]))/  return c.Axis >= 0 ? 1.0 - bspline::Integral(this->Degree, -dist \/ std::fabs(c.Dk[c.Axis]) + 0.5)/' 'Mapper.clipped'
run slice_grid_error_gram_degree Rendering/Budget/wsplatApproximationError.cxx 's/  bspline::DirectTransformLine(ginv.data(), ginv.size(), bspline::Poles(G2));/  bspline::DirectTransformLine(ginv.data(), ginv.size(), bspline::Poles(N2));/' 'ErrorModel.SliceGridSplatErrorIsTheShiftAverageOfTheSpaceDomainError'
run cone_truncation_central_ray Rendering/Budget/wsplatErrorModelPerspective.cxx 's/  const double t = this->Truncation(j, screen, pf);/  const double t = this->Truncation(j, screen.Frame);/' 'Budget.ConeBeamAcrossAThinPlatePredictedFromItsRaysDirections'
run transposed_plane_line_kept Rendering/Splat/wsplatPerspectiveSplat.cxx 's/            planes\[a - u0 + r\]\[at\] = dropped ? 0.0f : src\[r\];/            planes[a - u0 + r][at] = src[r];/' 'PerspectiveSlices.SlicesAcrossTheXLinesEqualTheElementwiseRead'
cmake --build build >/dev/null 2>&1
git status --short
# Issue 38 (stop 49): the model the default predicted error; its fast spectra. Issue 43: HU, blend modes.
run model_not_default Applications/wsplat/wsplatRenderDense.cxx 's/^  else if (lsq)$/  else if (q.AutoLevel || q.ModelError)/' 'CLI.contract'
run mapper_prediction_estimate Rendering/vtkWaveletSplatVolumeMapper.cxx 's/^    I.Prediction.Pending = true;/    I.Prediction.Pending = false;/' 'Mapper.interactive'
run projector_prediction_estimate Rendering/vtkWaveletSplatProjector.cxx 's/this->LastPredictedError = modelled >= 0 ? modelled : /this->LastPredictedError = /' 'Python.numpy_xray'
run real_fft_split Rendering/Budget/wsplatErrorModelSpectrum.cxx 's/          h\[k + hx \* l0\] = 0.5 \* (zk + zm);/          h[k + hx * l0] = 0.5 * (zk - zm);/' 'Spectra'
run hounsfield_not_forwarded Rendering/vtkWaveletSplatVolumeMapper.cxx 's/    p->SetHounsfieldInput(hounsfield);/    p->SetHounsfieldInput(false);/' 'Mapper.hounsfield'
run pyramid_hounsfield_ignored Filters/vtkSplineWaveletPyramid.cxx 's/    scalars = attenuation;/    (void)0;/' 'SplineWaveletPyramid.Hounsfield'
run blend_mode_unwarned Rendering/vtkWaveletSplatVolumeMapperCamera.cxx 's/^  this->WarnAboutBlendMode(self);//' 'Mapper.camera_shapes'
run mpi_fixed_level_estimate Applications/wsplat/wsplatRenderDistributed.cxx 's/^    out.ModelError = e >= 0 ? e : -1.0;/    out.ModelError = -1.0;/' 'MPI.distributed'
# Issue 43 (stop 51): the Additive and Average screens, the selected array.
run chord_one_sample_longer Rendering/Engine/wsplatBlendScreens.cxx 's/static_cast<double>(size\[a\]) - 1.0;/static_cast<double>(size[a]);/' 'BlendScreens'
run additive_unit_ignored Rendering/Engine/wsplatBlendScreens.cxx 's/integrals\[i\] \/ u :/integrals[i] :/' 'Python.blend_modes'
run emission_not_normalised Filters/Spline/wsplatTransferFunction.h 's/return r1 > r0 ? (s - r0) \/ (r1 - r0) : 0.0;/return r1 > r0 ? s \/ r1 : 0.0;/' 'BlendScreens'
run selected_array_ignored Rendering/vtkWaveletSplatVolumeMapperSamples.cxx 's/self->GetScalarMode(), self->GetArrayAccessMode()/VTK_SCALAR_MODE_DEFAULT, self->GetArrayAccessMode()/' 'Python.blend_modes'
run emission_colour_not_gray Rendering/vtkWaveletSplatVolumeMapperSamples.cxx 's/    px\[0\] = px\[1\] = px\[2\] = g;/    px[0] = px[1] = g; px[2] = 0;/' 'Python.blend_modes'
run display_stretched_texture Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/    if (PixelExactTexture(r.Width, r.Height, this->RGBA, viewport, origin, memSize, this->Texels))/    if (false)/' 'Python.blend_modes'
run depth_buffer_ignored Rendering/vtkWaveletSplatVolumeMapper.cxx 's/  I.FrameDepthLimited = !all.Active() \&\& !empty \&\& I.GeometryDepth(ren, screen, depthBuffer);/  I.FrameDepthLimited = false;/' 'Python.blend_modes'
run depth_chord_not_cut Rendering/Engine/wsplatBlendScreens.cxx 's/          t1 = std::min(t1, (farDepth\[pixel\] - EyeDepth(screen, p)) \/ rate);/          (void)0;/' 'BlendScreens'
run depth_plane_sign Rendering/vtkWaveletSplatVolumeMapperSamples.cxx 's/    slab.ClipPlanes.emplace_back(-t, glm::dot(t, o) + depths\[k\]);/    slab.ClipPlanes.emplace_back(t, -glm::dot(t, o) - depths[k]);/' 'Python.blend_modes'
run clip_slab_product Rendering/Splat/wsplatClip.cxx 's/      if (this->Planes\[j\].Partner < 0 \&\& glm::length(sum) <= 1e-12 \* glm::length(this->Planes\[i\].Dk))/      if (false)/' 'BlendScreens'
run clip_box_outside_min Rendering/Splat/wsplatClip.cxx 's/      dist += std::max(c.Dk\[a\] \* lo\[a\], c.Dk\[a\] \* hi\[a\]);/      dist += std::min(c.Dk[a] * lo[a], c.Dk[a] * hi[a]);/' 'BlendScreens'
run emission_nan_unrefused Rendering/vtkWaveletSplatVolumeMapperSamples.cxx 's/  if (!std::isfinite(range\[0\]) || !std::isfinite(range\[1\]) || range\[0\] > range\[1\])/  if (false)/' 'Python.blend_modes'
# Issue 38: the correlation and the gather at every instruction-set level.
run simd_chain_dropped Rendering/Splat/wsplatSliceCorrelate.cxx 's/      for (int k = 1; k < C; ++k)/      for (int k = 2; k < C; ++k)/' 'SliceCorrelate'
run simd_gather_count Rendering/Splat/wsplatSliceCorrelate.cxx 's/    cnt -= keep; \/\/ true is -1/    cnt += keep;/' 'SliceCorrelate'
run separable_rows_shifted Rendering/Splat/wsplatSliceCorrelate.cxx 's/    CorrelateColumnsMoments(rowsBuffer.data() + (y - j0) \* stride,/    CorrelateColumnsMoments(rowsBuffer.data() + (y - j0 - 1) * stride,/' 'SliceCorrelate'
run separable_mass_unkept Rendering/Splat/wsplatSliceCorrelate.cxx 's/      const double f = approxSum != 0.0 ? sum \/ approxSum : 1.0;/      const double f = 1.0 + 1e-5;/' 'SliceCorrelate'
