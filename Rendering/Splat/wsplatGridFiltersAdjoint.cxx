// SPDX-License-Identifier: BSD-3-Clause
// The transposes of the grid filters (wsplatGridFilters.h), for the X-ray's adjoint.
#include "wsplatGridFilters.h"

#include "wsplatSplineWeights.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace wsplat
{
using detail::SplineWeights;

namespace
{
/// f(std::integral_constant<int, n>()) for a grid degree n of 0, 1, 3 or 5; `who` names the caller
/// in the error for any other n.
template <class F>
void WithGridDegree(int n, const char* who, F&& f)
{
  switch (n)
  {
    case 0:
      return f(std::integral_constant<int, 0>());
    case 1:
      return f(std::integral_constant<int, 1>());
    case 3:
      return f(std::integral_constant<int, 3>());
    case 5:
      return f(std::integral_constant<int, 5>());
    default:
      throw std::invalid_argument(std::string(who) + ": grid degree 0, 1, 3 or 5");
  }
}

/// Scale the end nodes of every line of a grid (both axes; lines of one node have no ends).
void ScaleEnds(Grid2D& g, double f)
{
  if (g.Nu >= 2)
  {
    for (int j = 0; j < g.Nv; ++j)
    {
      g.At(0, j) *= f;
      g.At(g.Nu - 1, j) *= f;
    }
  }
  if (g.Nv >= 2)
  {
    for (int i = 0; i < g.Nu; ++i)
    {
      g.At(i, 0) *= f;
      g.At(i, g.Nv - 1) *= f;
    }
  }
}

/// F^T = W F W^-1 for a separable mirror-boundary all-pole filter F (see DirectTransformLineTransposed).
template <class F>
void MirrorTransposed(Grid2D& g, F forward)
{
  ScaleEnds(g, 2.0);
  forward(g);
  ScaleEnds(g, 0.5);
}

/// grid += value x the weights of SplineAt<N> at (x, y) (nodes beyond the grid dropped).
template <int N>
void SplineScatter(Grid2D& g, double x, double y, double value)
{
  double wu[N + 1], wv[N + 1];
  const int lu = SplineWeights<N>(x, wu), lv = SplineWeights<N>(y, wv);
  for (int b = 0; b <= N; ++b)
  {
    const int m = lv + b;
    if (m < 0 || m >= g.Nv)
      continue;
    double* row = g.Values.data() + static_cast<std::size_t>(m) * g.Nu;
    const double r = wv[b] * value;
    for (int a = 0; a <= N; ++a)
    {
      const int l = lu + a;
      if (l >= 0 && l < g.Nu)
        row[l] += wu[a] * r;
    }
  }
}

template <int N>
void AffineAdjoint(const double* image, const double z00[2], const double dzdi[2], const double dzdj[2], int width,
  int height, Grid2D& g)
{
  const double reach = 0.5 * (N + 1);
  for (int j = 0; j < height; ++j)
  {
    const double zu = z00[0] + j * dzdj[0], zv = z00[1] + j * dzdj[1];
    const double* src = image + static_cast<std::size_t>(j) * width;
    for (int i = 0; i < width; ++i)
    {
      const double x = zu + i * dzdi[0], y = zv + i * dzdi[1];
      if (src[i] == 0.0 || !(x > -reach) || !(x < g.Nu - 1 + reach) || !(y > -reach) || !(y < g.Nv - 1 + reach))
        continue;
      SplineScatter<N>(g, x, y, src[i]);
    }
  }
}

template <int N>
void ProjectiveAdjoint(const double* image, const double num[2][3], const double den[3], const double ray[3][3],
  int width, int height, Grid2D& g)
{
  const double reach = 0.5 * (N + 1);
  for (int jj = 0; jj < height; ++jj)
  {
    const double j = static_cast<double>(jj);
    const double* src = image + static_cast<std::size_t>(jj) * width;
    const double r00 = ray[0][0] + j * ray[0][2], r10 = ray[1][0] + j * ray[1][2], r20 = ray[2][0] + j * ray[2][2];
    for (int i = 0; i < width; ++i)
    {
      // As ProjectiveCoordinates and ProjectiveRow: z = N / D, weight |R| / D, no ray for D <= 0.
      const double d = den[0] + j * den[2] + i * den[1];
      if (src[i] == 0.0 || !(d > 0))
        continue;
      const double inv = 1.0 / d;
      const double x = (num[0][0] + j * num[0][2] + i * num[0][1]) * inv;
      const double y = (num[1][0] + j * num[1][2] + i * num[1][1]) * inv;
      const double r0 = r00 + i * ray[0][1], r1 = r10 + i * ray[1][1], r2 = r20 + i * ray[2][1];
      const double w = std::sqrt(r0 * r0 + r1 * r1 + r2 * r2) * inv;
      if (!(w > 0) || !(x > -reach) || !(x < g.Nu - 1 + reach) || !(y > -reach) || !(y < g.Nv - 1 + reach))
        continue;
      SplineScatter<N>(g, x, y, w * src[i]);
    }
  }
}
} // namespace

void DualToSplineAdjoint(Grid2D& g, int degree, const ParallelFor& pf)
{
  MirrorTransposed(g, [&](Grid2D& x) { DualToSpline(x, degree, pf); });
}

void DualToSplineAdjoint(Grid2D& g, const std::vector<int>& degrees, const ParallelFor& pf)
{
  MirrorTransposed(g, [&](Grid2D& x) { DualToSpline(x, degrees, pf); });
}

void ApplyPolesAdjoint(Grid2D& g, const std::vector<double>& poles, const ParallelFor& pf)
{
  MirrorTransposed(g, [&](Grid2D& x) { ApplyPoles(x, poles, pf); });
}

void SplineToScreenAdjoint(const double* image, int n, double u0, double v0, double pixelU, double pixelV, int width, int height,
  Grid2D& g)
{
  const detail::ScreenWeights weights = detail::ScreenWeightsOf(g, n, u0, v0, pixelU, pixelV, width, height);
  const int taps = weights.Taps;
  const std::vector<int>&fu = weights.FirstU, &fv = weights.FirstV;
  const std::vector<double>&wu = weights.WeightU, &wv = weights.WeightV;
  // The forward in reverse: along v (pixel rows -> grid rows), then along u.
  std::vector<double> tmp(static_cast<std::size_t>(g.Nv) * width, 0.0);
  for (int j = 0; j < height; ++j)
  {
    const double* src = image + static_cast<std::size_t>(j) * width;
    for (int t = 0; t < taps; ++t)
    {
      const int m = fv[j] + t;
      if (m < 0 || m >= g.Nv)
        continue;
      const double w = wv[static_cast<std::size_t>(j) * taps + t];
      double* dst = tmp.data() + static_cast<std::size_t>(m) * width;
      for (int i = 0; i < width; ++i)
        dst[i] += w * src[i];
    }
  }
  for (int m = 0; m < g.Nv; ++m)
  {
    const double* src = tmp.data() + static_cast<std::size_t>(m) * width;
    double* row = g.Values.data() + static_cast<std::size_t>(m) * g.Nu;
    for (int i = 0; i < width; ++i)
    {
      for (int t = 0; t < taps; ++t)
      {
        const int l = fu[i] + t;
        if (l >= 0 && l < g.Nu)
          row[l] += wu[static_cast<std::size_t>(i) * taps + t] * src[i];
      }
    }
  }
}

void SplineToScreenAffineAdjoint(const double* image, int n, const double z00[2], const double dzdi[2],
  const double dzdj[2], int width, int height, Grid2D& g)
{
  WithGridDegree(n, "SplineToScreenAffineAdjoint",
    [&](auto degree) { AffineAdjoint<decltype(degree)::value>(image, z00, dzdi, dzdj, width, height, g); });
}

void SplineToScreenProjectiveAdjoint(const double* image, int n, const double num[2][3], const double den[3],
  const double ray[3][3], int width, int height, Grid2D& g)
{
  WithGridDegree(n, "SplineToScreenProjectiveAdjoint",
    [&](auto degree) { ProjectiveAdjoint<decltype(degree)::value>(image, num, den, ray, width, height, g); });
}
} // namespace wsplat
