// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatGridFilters.h"

#include "wsplatBSpline.h"
#include "wsplatSplat.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace wsplat
{
void DualToSpline(Grid2D& g, int degree, const ParallelFor& pf)
{
  if (degree == 0)
  {
    return; // b^1 is the identity
  }
  const std::vector<double> poles = bspline::Poles(2 * degree + 1);
  const std::array<std::size_t, 3> dims{ { static_cast<std::size_t>(g.Nu),
    static_cast<std::size_t>(g.Nv), 1 } };
  bspline::DirectTransform3DPoles(g.Values.data(), dims, poles, pf);
}

int DualToSplineMargin(int degree, double tol)
{
  if (degree == 0)
  {
    return 0;
  }
  const double z = std::fabs(bspline::Poles(2 * degree + 1)[0]);
  return static_cast<int>(std::ceil(std::log(tol) / std::log(z)));
}

Grid2D UpsampleByTwo(const Grid2D& g, int degree, const ParallelFor& pf)
{
  const std::vector<double> u = bspline::TwoScaleFilter(degree);
  const int R = static_cast<int>(u.size() / 2);
  Grid2D out;
  out.Nu = 2 * g.Nu - 1;
  out.Nv = 2 * g.Nv - 1;
  out.OriginU = g.OriginU;
  out.OriginV = g.OriginV;
  out.Step = 0.5 * g.Step;
  // Along u: tmp (out.Nu x g.Nv); zero extension (the grid has a margin of zeros).
  std::vector<double> tmp(static_cast<std::size_t>(out.Nu) * g.Nv, 0.0);
  RunParallel(pf, static_cast<std::size_t>(g.Nv), [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j)
    {
      for (int k = 0; k < out.Nu; ++k)
      {
        double s = 0;
        for (int l = (k - R + 1) / 2 - 1; 2 * l <= k + R; ++l)
        {
          const int t = k - 2 * l;
          if (l >= 0 && l < g.Nu && t >= -R && t <= R)
          {
            s += u[t + R] * g.Values[j * g.Nu + l];
          }
        }
        tmp[j * out.Nu + k] = s;
      }
    }
  });
  out.Values.assign(static_cast<std::size_t>(out.Nu) * out.Nv, 0.0);
  RunParallel(pf, static_cast<std::size_t>(out.Nv), [&](std::size_t b, std::size_t e) {
    for (std::size_t kk = b; kk < e; ++kk)
    {
      const int k = static_cast<int>(kk);
      double* dst = out.Values.data() + kk * out.Nu;
      for (int l = (k - R + 1) / 2 - 1; 2 * l <= k + R; ++l)
      {
        const int t = k - 2 * l;
        if (l < 0 || l >= g.Nv || t < -R || t > R)
        {
          continue;
        }
        const double w = u[t + R];
        const double* src = tmp.data() + static_cast<std::size_t>(l) * out.Nu;
        for (int i = 0; i < out.Nu; ++i)
        {
          dst[i] += w * src[i];
        }
      }
    }
  });
  return out;
}

void SplineToScreen(const Grid2D& g, int n, double u0, double v0, double pixel, int width, int height,
  float* out, const ParallelFor& pf)
{
  const int taps = n + 1;
  // Per-pixel first node and weights along each axis.
  auto weights = [&](int count, double p0, double origin, int nodes, std::vector<int>& first,
                   std::vector<double>& w) {
    first.resize(count);
    w.assign(static_cast<std::size_t>(count) * taps, 0.0);
    for (int i = 0; i < count; ++i)
    {
      const double x = (p0 + i * pixel - origin) / g.Step; // continuous node coordinate
      // Nodes with |x - l| < (n+1)/2; for n = 0 the node nearest x (ties upwards).
      const int l0 = n == 0 ? static_cast<int>(std::floor(x + 0.5))
                            : static_cast<int>(std::floor(x - 0.5 * (n + 1))) + 1;
      first[i] = l0;
      for (int t = 0; t < taps; ++t)
      {
        const int l = l0 + t;
        w[static_cast<std::size_t>(i) * taps + t] =
          (l >= 0 && l < nodes) ? (n == 0 ? 1.0 : FastBSpline(n, x - l)) : 0.0;
      }
    }
  };
  std::vector<int> fu, fv;
  std::vector<double> wu, wv;
  weights(width, u0, g.OriginU, g.Nu, fu, wu);
  weights(height, v0, g.OriginV, g.Nv, fv, wv);
  // Along u for the grid rows that some pixel row needs.
  std::vector<double> tmp(static_cast<std::size_t>(g.Nv) * width, 0.0);
  RunParallel(pf, static_cast<std::size_t>(g.Nv), [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j)
    {
      const double* row = g.Values.data() + j * g.Nu;
      double* dst = tmp.data() + j * width;
      for (int i = 0; i < width; ++i)
      {
        double s = 0;
        for (int t = 0; t < taps; ++t)
        {
          const int l = fu[i] + t;
          if (l >= 0 && l < g.Nu)
          {
            s += wu[static_cast<std::size_t>(i) * taps + t] * row[l];
          }
        }
        dst[i] = s;
      }
    }
  });
  RunParallel(pf, static_cast<std::size_t>(height), [&](std::size_t b, std::size_t e) {
    std::vector<double> acc(width);
    for (std::size_t jj = b; jj < e; ++jj)
    {
      std::fill(acc.begin(), acc.end(), 0.0);
      for (int t = 0; t < taps; ++t)
      {
        const int m = fv[jj] + t;
        if (m < 0 || m >= g.Nv)
        {
          continue;
        }
        const double w = wv[jj * taps + t];
        const double* src = tmp.data() + static_cast<std::size_t>(m) * width;
        for (int i = 0; i < width; ++i)
        {
          acc[i] += w * src[i];
        }
      }
      for (int i = 0; i < width; ++i)
      {
        out[jj * width + i] = static_cast<float>(acc[i]);
      }
    }
  });
}
} // namespace wsplat
