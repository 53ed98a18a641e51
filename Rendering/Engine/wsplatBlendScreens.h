// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatBlendScreens.h
 * @brief The screens VTK's Additive and AverageIntensity blend modes draw, from line integrals of
 * the emission (no VTK types).
 *
 * With the samples classified into the emission e = a(s) t(s) (wsplatTransferFunction.h), a frame
 * of the X-ray holds I = integral e ds per pixel, and vtkGPUVolumeRayCastMapper's screens are
 *
 *   Additive:          gray = clamp(I / u, 0, 1)       (u = ScalarOpacityUnitDistance)
 *   AverageIntensity:  gray = clamp(I / chord, 0, 1)   (chord: the ray's length inside the box)
 *
 * opaque wherever the ray meets the volume's box, which the clipping planes cut (RayChords), and
 * transparent elsewhere. The box is that of the lattice's points, [0, N - 1] along each axis, as the
 * GPU ray caster's.
 *
 * Thread safety: pure functions; RayChords runs its rows through `pf`.
 */
#ifndef wsplatBlendScreens_h
#define wsplatBlendScreens_h

#include "wsplatParallel.h"
#include "wsplatScreen.h"

#include <glm/glm.hpp>

#include <array>
#include <vector>

namespace wsplat
{
/**
 * Per pixel of `screen` (row-major, Width x Height): the world length of its ray inside the point
 * box of a lattice of `size` points placed by `geom`, and inside every clip half-space (n, d)
 * (n . x + d >= 0 kept; RenderOptions::ClipPlanes). A parallel screen's ray is the whole line
 * through the pixel's point along the view direction; a perspective screen's starts at the camera.
 */
std::vector<float> RayChords(const Screen& screen, const VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  const std::vector<glm::dvec4>& planes, const ParallelFor& pf = ParallelFor());

/// The blend modes whose screens are line integrals of the emission.
enum class EmissionBlend
{
  Additive,
  Average
};

/**
 * The gray level of each pixel (n of them) in [0, 1], or -1 where the ray misses the box (chord
 * 0: the pixel shows what lies behind): Additive clamp(I / unitDistance, 0, 1), Average
 * clamp(I / chord, 0, 1).
 */
std::vector<float> EmissionGray(
  const float* integrals, const float* chords, std::size_t n, EmissionBlend mode, double unitDistance);
} // namespace wsplat
#endif
