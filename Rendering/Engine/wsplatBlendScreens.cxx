// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBlendScreens.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wsplat
{
std::vector<float> RayChords(const Screen& screen, const VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  const std::vector<glm::dvec4>& planes, const ParallelFor& pf, const float* farDepth)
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
        // The depth buffer: the eye depth grows along the ray by d . Direction per unit of t.
        const std::size_t pixel = j * screen.Width + i;
        const double rate = glm::dot(d, screen.Frame.Direction);
        if (farDepth && std::isfinite(farDepth[pixel]) && rate > 0)
          t1 = std::min(t1, (farDepth[pixel] - EyeDepth(screen, p)) / rate);
        chords[pixel] = t1 > t0 ? static_cast<float>(t1 - t0) : 0.0f;
      }
    }
  });
  return chords;
}

void BoxDepthRange(const Screen& screen, const VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  double& nearest, double& farthest)
{
  const glm::dmat3 A = LatticeMatrix(geom, { { 0, 0, 0 } });
  nearest = std::numeric_limits<double>::infinity();
  farthest = -nearest;
  for (int c = 0; c < 8; ++c)
  {
    const glm::dvec3 k((c & 1) ? size[0] - 1.0 : 0.0, (c & 2) ? size[1] - 1.0 : 0.0, (c & 4) ? size[2] - 1.0 : 0.0);
    const double z = EyeDepth(screen, geom.Origin + A * k);
    nearest = std::min(nearest, z);
    farthest = std::max(farthest, z);
  }
}

std::vector<float> DepthLimitedImage(const float* z, std::size_t n, const std::vector<double>& depths,
  const std::vector<const float*>& cumulative)
{
  std::vector<float> out(n, 0.0f);
  const std::size_t m = depths.size();
  if (m == 0 || cumulative.size() != m)
    return out;
  for (std::size_t i = 0; i < n; ++i)
  {
    const double zi = z[i];
    if (!(zi > depths.front()))
    {
      out[i] = cumulative.front()[i];
      continue;
    }
    if (!(zi < depths.back()))
    {
      out[i] = cumulative.back()[i];
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(std::upper_bound(depths.begin(), depths.end(), zi) - depths.begin()) - 1;
    const double f = (zi - depths[k]) / (depths[k + 1] - depths[k]);
    out[i] = static_cast<float>((1.0 - f) * cumulative[k][i] + f * cumulative[k + 1][i]);
  }
  return out;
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
