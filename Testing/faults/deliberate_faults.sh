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
run preclassify_wrong_scalar Rendering/vtkWaveletSplatVolumeMapper.cxx 's/opacity->GetValue(v) \* v/opacity->GetValue(0.5 * v) * v/' 'Mapper.preclassify'
run xray_quad_behind_centre Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/origin, depth, this->RGBA/origin, -1.0f, this->RGBA/' 'Mapper.actor'
run xray_without_depth_test Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/const float depth = static_cast<float>(std::min(1.0, std::max(1e-6, ren->GetDisplayPoint()\[2\])));/const float depth = 1e-6f;/' 'Mapper.actor'
run window_centre_sign Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/  screen.Center += 0.5 \* wc\[0\]/  screen.Center -= 0.5 * wc[0]/' 'Mapper.window_center'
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
run perspective_camera_ignored Rendering/vtkWaveletSplatVolumeMapperInternals.cxx 's/    screen.Perspective = self->GetExactPerspective() != 0;/    screen.Perspective = false;/' 'Mapper.perspective'
cmake --build build >/dev/null 2>&1
git status --short
