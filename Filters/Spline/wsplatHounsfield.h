// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatHounsfield.h
 * @brief Hounsfield units as linear attenuation, the values an X-ray integrates (no VTK types).
 *
 * A CT stores HU = 1000 (mu - mu_water) / mu_water (air -1000, water 0), so its raw line integrals
 * mix the negative air around the body into every ray. The attenuation is
 *
 *   mu = mu_water (1 + HU / 1000), clamped at 0 (air and below, and padding values under -1000),
 *
 * mu_water per world unit of the volume's spacing (0.0193 / mm: water at about 70 keV, the CLI's
 * `--mu-water` default). Used by `wsplat render --hu`, vtkSplineWaveletPyramid::HounsfieldInputOn()
 * and through it the mapper and the projector, so that all render the same values.
 *
 * Thread safety: pure functions.
 */
#ifndef wsplatHounsfield_h
#define wsplatHounsfield_h

#include "wsplatParallel.h"

#include <algorithm>
#include <cstddef>

namespace wsplat
{
/// The attenuation of water per millimetre at about 70 keV (the default mu_water).
constexpr double DefaultMuWater = 0.0193;

/// mu = max(0, muWater (1 + hu / 1000)).
inline double Attenuation(double hu, double muWater)
{
  return std::max(0.0, muWater * (1.0 + hu / 1000.0));
}

/// mu[i] = Attenuation(hu[i], muWater) for i < n, blocks of samples through `pf`.
template <class S>
void HounsfieldToAttenuation(const S* hu, float* mu, std::size_t n, double muWater, const ParallelFor& pf = ParallelFor())
{
  const std::size_t block = 1 << 16, blocks = (n + block - 1) / block;
  RunParallel(pf, blocks, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t i = b0 * block; i < std::min(n, b1 * block); ++i)
      mu[i] = static_cast<float>(Attenuation(static_cast<double>(hu[i]), muWater));
  });
}

/// Whether a volume whose smallest value is `minimum` looks like a CT in Hounsfield units (air at
/// -1000, padding down to -3024 on some scanners), whose raw line integrals are rarely wanted.
inline bool LooksLikeHounsfield(double minimum)
{
  return minimum >= -3100 && minimum <= -900;
}
} // namespace wsplat
#endif
