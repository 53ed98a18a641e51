// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatBlendScreens.h
 * @brief The screens VTK's Additive and AverageIntensity blend modes draw, from line integrals of
 * the emission, and rays that stop at opaque geometry (no VTK types).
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
 * Opaque geometry: VTK's mappers stop each ray at the depth buffer. With the depth of each pixel
 * as an eye depth z (EyeDepth: along the view direction from the camera, or from the screen's
 * centre for a parallel view), the X-ray up to z is interpolated linearly between cumulative
 * X-rays C_k of the volume in front of planes z = d_k normal to the view (DepthLimitedImage; the
 * planes are clip planes of the splats), and the chords stop at z.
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
  const std::vector<glm::dvec4>& planes, const ParallelFor& pf = ParallelFor(), const float* farDepth = nullptr);

/// The eye depth of a world point: (x - o) . Frame.Direction, o the camera (perspective) or the
/// screen's centre (parallel). The rays of RayChords stop at farDepth[pixel] (nullptr: nowhere).
inline double EyeDepth(const Screen& screen, const glm::dvec3& x)
{
  return glm::dot(x - (screen.Perspective ? screen.Camera : screen.Center), screen.Frame.Direction);
}

/// The eye depths of the 8 corners of a lattice's point box: their least and largest.
void BoxDepthRange(const Screen& screen, const VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  double& nearest, double& farthest);

/**
 * Per pixel, the X-ray up to its eye depth z[i]: linear in z between the cumulative X-rays
 * cumulative[k] (the volume in front of the plane at depths[k]), cumulative.front()[i] at or before
 * depths.front() and cumulative.back()[i] at or beyond depths.back() (the caller's zero image at
 * the volume's nearest depth, and the whole X-ray at its farthest). depths increasing, one image
 * per depth, all of n pixels.
 */
std::vector<float> DepthLimitedImage(const float* z, std::size_t n, const std::vector<double>& depths,
  const std::vector<const float*>& cumulative);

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
