// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSplineWeights.h
 * @brief Internal (not installed): the B-spline weights of a point on a grid, shared by the grid
 * filters and their transposes (wsplatGridFilters.cxx, wsplatGridFiltersAdjoint.cxx), so that the
 * two use the very same weights. No VTK types.
 */
#ifndef wsplatSplineWeights_h
#define wsplatSplineWeights_h

#include "wsplatGridFilters.h"
#include "wsplatSplat.h"

#include <cmath>
#include <vector>

namespace wsplat
{
namespace detail
{
/// floor(z) for |z| < 2^31 without a libm call (the baseline x86-64 has no rounding instruction).
inline int FloorInt(double z)
{
  const int i = static_cast<int>(z);
  return i - (z < static_cast<double>(i) ? 1 : 0);
}

/// The N + 1 weights beta^N(z - l), l = first .. first + N, of the nodes around z; returns first.
template <int N>
inline int SplineWeights(double z, double* w)
{
  if (N == 0)
  {
    w[0] = 1.0;
    return FloorInt(z + 0.5);
  }
  if (N == 1)
  {
    const int f = FloorInt(z);
    const double t = z - f;
    w[0] = 1.0 - t;
    w[1] = t;
    return f;
  }
  if (N == 3)
  {
    const int f = FloorInt(z);
    const double t = z - f, t2 = t * t, t3 = t2 * t, u = 1.0 - t;
    w[0] = u * u * u * (1.0 / 6.0);
    w[1] = (4.0 - 6.0 * t2 + 3.0 * t3) * (1.0 / 6.0);
    w[2] = (1.0 + 3.0 * (t + t2 - t3)) * (1.0 / 6.0);
    w[3] = t3 * (1.0 / 6.0);
    return f - 1;
  }
  const int first = FloorInt(z - 0.5 * (N + 1)) + 1;
  for (int k = 0; k <= N; ++k)
  {
    w[k] = FastBSpline(N, z - (first + k));
  }
  return first;
}
/// Per pixel i < count at p0 + i pixel of an axis of `nodes` grid nodes (origin, step): its first
/// node and its n + 1 weights beta^n (nodes beyond the grid weigh 0; n = 0: the nearest node,
/// ties upwards). SplineToScreen and its transpose.
inline void ScreenAxisWeights(int count, double p0, double pixel, double origin, double step, int nodes, int n,
  std::vector<int>& first, std::vector<double>& w)
{
  const int taps = n + 1;
  first.resize(count);
  w.assign(static_cast<std::size_t>(count) * taps, 0.0);
  for (int i = 0; i < count; ++i)
  {
    const double x = (p0 + i * pixel - origin) / step; // continuous node coordinate
    // Nodes with |x - l| < (n+1)/2; for n = 0 the node nearest x (ties upwards).
    const int l0 = n == 0 ? static_cast<int>(std::floor(x + 0.5)) : static_cast<int>(std::floor(x - 0.5 * (n + 1))) + 1;
    first[i] = l0;
    for (int t = 0; t < taps; ++t)
    {
      const int l = l0 + t;
      w[static_cast<std::size_t>(i) * taps + t] = (l >= 0 && l < nodes) ? (n == 0 ? 1.0 : FastBSpline(n, x - l)) : 0.0;
    }
  }
}

/// Both axes' ScreenAxisWeights of a screen on grid g: SplineToScreen and its transpose.
struct ScreenWeights
{
  int Taps = 1;
  std::vector<int> FirstU, FirstV;
  std::vector<double> WeightU, WeightV;
};
inline ScreenWeights ScreenWeightsOf(
  const Grid2D& g, int n, double u0, double v0, double pixelU, double pixelV, int width, int height)
{
  ScreenWeights w;
  w.Taps = n + 1;
  ScreenAxisWeights(width, u0, pixelU, g.OriginU, g.Step, g.Nu, n, w.FirstU, w.WeightU);
  ScreenAxisWeights(height, v0, pixelV, g.OriginV, g.Step, g.Nv, n, w.FirstV, w.WeightV);
  return w;
}
} // namespace detail
} // namespace wsplat
#endif
