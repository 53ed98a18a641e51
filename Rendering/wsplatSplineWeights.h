// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSplineWeights.h
 * @brief Internal (not installed): the B-spline weights of a point on a grid, shared by the grid
 * filters and their transposes (wsplatGridFilters.cxx, wsplatGridFiltersAdjoint.cxx), so that the
 * two use the very same weights. No VTK types.
 */
#ifndef wsplatSplineWeights_h
#define wsplatSplineWeights_h

#include "wsplatSplat.h"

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
} // namespace detail
} // namespace wsplat
#endif
