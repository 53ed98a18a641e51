// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatTransferFunction.h
 * @brief The emission VTK's GPU ray caster sums in its Additive and AverageIntensity blend modes,
 * as samples a spline can carry (no VTK types).
 *
 * vtkGPUVolumeRayCastMapper (VTK 9.1, measured on this machine with uniform boxes: Testing/Python/
 * test_blend_modes.py) normalises each sample s to t = (s - r0) / (r1 - r0) over the range
 * [r0, r1] of the scalar array, looks the scalar opacity a(s) up in a table over that range, and
 * accumulates the emission
 *
 *   e(s) = a(s) t(s),
 *
 * gray and opaque over the volume's box (the colour function plays no part):
 *   Additive:          clamp((1 / u) integral e ds, 0, 1), u = ScalarOpacityUnitDistance;
 *   AverageIntensity:  clamp(integral e ds / chord, 0, 1), the chord of the ray through the box.
 * Both are line integrals of e, which the splats render exactly when e is classified at the samples
 * (pre-classification). The GPU classifies after trilinear interpolation, so the two differ where
 * the opacity turns within a voxel: measured on the MNI template's sharp edges (lattice-aligned
 * rays, against the exact integral of e over the trilinear samples), 0.26 gray levels of 255 for a
 * ramp and 7.8 for a narrow window. Averaging e over each cell (m^3 points) or keeping the cell
 * means by histopolation did not close the window's gap (6.8-8.5): the window's shells are thinner
 * than the points resolve; pre-integration along the rays would.
 *
 * The opacity is read from a table of the function over [r0, r1], linear between its entries and
 * clamped outside, as the GPU reads its texture (OpacityTable).
 *
 * Thread safety: pure functions over caller-owned arrays.
 */
#ifndef wsplatTransferFunction_h
#define wsplatTransferFunction_h

#include "wsplatParallel.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace wsplat
{
/// A transfer function tabulated over [Lo, Hi]: Values[k] at Lo + k (Hi - Lo) / (n - 1), linear
/// between entries, the end values outside.
struct OpacityTable
{
  double Lo = 0.0, Hi = 1.0;
  std::vector<float> Values;

  double operator()(double s) const
  {
    const std::size_t n = this->Values.size();
    if (n == 0)
      return 0.0;
    if (n == 1 || !(this->Hi > this->Lo))
      return this->Values[0];
    const double x = std::min(static_cast<double>(n - 1), std::max(0.0, (s - this->Lo) / (this->Hi - this->Lo) * (n - 1)));
    const std::size_t k = std::min(n - 2, static_cast<std::size_t>(x));
    const double f = x - static_cast<double>(k);
    return (1.0 - f) * this->Values[k] + f * this->Values[k + 1];
  }
};

/// The normalised sample t = (s - r0) / (r1 - r0) (0 for an empty range, as a constant volume).
inline double NormalisedSample(double s, double r0, double r1)
{
  return r1 > r0 ? (s - r0) / (r1 - r0) : 0.0;
}

/**
 * e[i] = a(s_i) t(s_i) for the samples s_i = samples[i * stride + offset], i < n (the emission of
 * VTK's Additive and AverageIntensity modes at the samples; a tuple's component through stride
 * and offset), blocks of samples through `pf`.
 */
template <class S>
void BlendEmission(const S* samples, std::size_t n, int stride, int offset, const OpacityTable& opacity, double r0,
  double r1, float* e, const ParallelFor& pf = ParallelFor())
{
  const std::size_t block = 1 << 16, blocks = (n + block - 1) / block;
  RunParallel(pf, blocks, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0 * block; i < std::min(n, b1 * block); ++i)
    {
      const double s = static_cast<double>(samples[i * static_cast<std::size_t>(stride) + offset]);
      e[i] = static_cast<float>(opacity(s) * NormalisedSample(s, r0, r1));
    }
  });
}

} // namespace wsplat
#endif
