// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBlendScreens.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wsplat
{
std::vector<float> RayChords(const Screen& screen, const VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  const std::vector<glm::dvec4>& planes, const ParallelFor& pf)
{
  const glm::dmat3 A = LatticeMatrix(geom, { { 0, 0, 0 } });
  const glm::dmat3 Ainv = glm::inverse(A);
  std::vector<float> chords(static_cast<std::size_t>(screen.Width) * screen.Height, 0.0f);
  if (!(std::fabs(glm::determinant(A)) > 0))
  {
    return chords;
  }
  const double infinity = std::numeric_limits<double>::infinity();
  RunParallel(pf, static_cast<std::size_t>(screen.Height), [&](std::size_t j0, std::size_t j1) {
    for (std::size_t j = j0; j < j1; ++j)
    {
      for (int i = 0; i < screen.Width; ++i)
      {
        const glm::dvec3 focal = PixelPoint(screen, i, static_cast<double>(j));
        const glm::dvec3 d = RayDirection(screen, focal);
        const glm::dvec3 p = screen.Perspective ? screen.Camera : focal;
        double t0 = screen.Perspective ? 0.0 : -infinity, t1 = infinity;
        // The box in lattice coordinates: k(t) = A^-1 (p + t d - origin) within [0, N - 1].
        const glm::dvec3 k0 = Ainv * (p - geom.Origin), kd = Ainv * d;
        for (int a = 0; a < 3 && t0 < t1; ++a)
        {
          const double hi = static_cast<double>(size[a]) - 1.0;
          if (kd[a] == 0.0)
          {
            if (k0[a] < 0.0 || k0[a] > hi)
              t1 = t0;
            continue;
          }
          double ta = -k0[a] / kd[a], tb = (hi - k0[a]) / kd[a];
          if (ta > tb)
            std::swap(ta, tb);
          t0 = std::max(t0, ta);
          t1 = std::min(t1, tb);
        }
        // Each half-space n . (p + t d) + w >= 0.
        for (const glm::dvec4& pl : planes)
        {
          if (!(t0 < t1))
            break;
          const glm::dvec3 n(pl);
          const double at = glm::dot(n, p) + pl.w, slope = glm::dot(n, d);
          if (slope == 0.0)
          {
            if (at < 0.0)
              t1 = t0;
          }
          else if (slope > 0.0)
            t0 = std::max(t0, -at / slope);
          else
            t1 = std::min(t1, -at / slope);
        }
        chords[j * screen.Width + i] = t1 > t0 ? static_cast<float>(t1 - t0) : 0.0f;
      }
    }
  });
  return chords;
}

std::vector<float> EmissionGray(
  const float* integrals, const float* chords, std::size_t n, EmissionBlend mode, double unitDistance)
{
  std::vector<float> gray(n, -1.0f);
  const double u = unitDistance > 0 ? unitDistance : 1.0;
  for (std::size_t i = 0; i < n; ++i)
  {
    if (chords[i] > 0.0f)
    {
      const double v = mode == EmissionBlend::Additive ? integrals[i] / u : integrals[i] / static_cast<double>(chords[i]);
      gray[i] = static_cast<float>(std::min(1.0, std::max(0.0, v)));
    }
  }
  return gray;
}
} // namespace wsplat
