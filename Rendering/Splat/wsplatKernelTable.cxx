// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatKernelTable.h"

#include "wsplatBSpline.h"
#include "wsplatMath.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

namespace wsplat
{
void KernelTable::Build(const BoxSplineSplat& splat, double step, int gridDegree, int oversampling,
  Kind kind, const ParallelFor& pf)
{
  const auto t0 = std::chrono::steady_clock::now();
  if (!(step > 0.0) || !std::isfinite(step))
  {
    throw std::invalid_argument("kernel table step must be positive and finite");
  }
  if (kind == Kind::LeastSquares && gridDegree != 0 && gridDegree != 1 && gridDegree != 3 &&
    gridDegree != 5)
  {
    throw std::invalid_argument("grid degree must be 0, 1, 3 or 5");
  }
  if (oversampling < 1 || oversampling > 1024)
  {
    throw std::invalid_argument("kernel table oversampling must be in [1, 1024]");
  }
  this->Splat = &splat;
  this->H = step;
  this->Q = oversampling;
  this->GridDeg = gridDegree;
  this->TableKind = kind;
  const double delta = step / oversampling;
  const double gridHalf = kind == Kind::LeastSquares ? 0.5 * (gridDegree + 1) * step : 0.0;
  const double eu = splat.HalfExtentU() + gridHalf, ev = splat.HalfExtentV() + gridHalf;
  this->Cu = static_cast<int>(std::ceil(eu / delta)) + 1;
  this->Cv = static_cast<int>(std::ceil(ev / delta)) + 1;
  this->Nu = 2 * this->Cu + 1;
  this->Nv = 2 * this->Cv + 1;
  if (static_cast<double>(this->Nu) * this->Nv > 6.4e7)
  {
    throw std::invalid_argument("kernel table too large: lower the oversampling or raise the step");
  }
  this->Lattice.assign(static_cast<std::size_t>(this->Nu) * this->Nv, 0.0);

  // chi on the lattice (exact samples).
  const int cu = static_cast<int>(std::ceil(splat.HalfExtentU() / delta)) + 1;
  const int cv = static_cast<int>(std::ceil(splat.HalfExtentV() / delta)) + 1;
  const int nu = 2 * cu + 1, nv = 2 * cv + 1;
  std::vector<double> chi(static_cast<std::size_t>(nu) * nv, 0.0);
  RunParallel(pf, static_cast<std::size_t>(nv), [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j)
    {
      const double v = (static_cast<int>(j) - cv) * delta;
      for (int i = 0; i < nu; ++i)
      {
        chi[j * nu + i] = splat.Evaluate((i - cu) * delta, v);
      }
    }
  });

  if (kind == Kind::Sampled)
  {
    for (int j = 0; j < nv; ++j)
    {
      for (int i = 0; i < nu; ++i)
      {
        this->Lattice[static_cast<std::size_t>(j - cv + this->Cv) * this->Nu + (i - cu + this->Cu)] =
          chi[static_cast<std::size_t>(j) * nu + i];
      }
    }
  }
  else
  {
    // Separable midpoint rule with exact cell integrals of the grid B-spline:
    // w(k) = int_{(k-1/2) delta}^{(k+1/2) delta} beta(y/H) dy / H.
    const int K = static_cast<int>(std::ceil(gridHalf / delta)) + 1;
    std::vector<double> w(2 * K + 1);
    for (int k = -K; k <= K; ++k)
    {
      w[k + K] = bspline::Integral(gridDegree, (k + 0.5) / oversampling) -
        bspline::Integral(gridDegree, (k - 0.5) / oversampling);
    }
    // Along u: tmp[j][i'] = sum_m chi[j][m] w(m - i').
    std::vector<double> tmp(static_cast<std::size_t>(this->Nu) * nv, 0.0);
    for (int j = 0; j < nv; ++j)
    {
      for (int i = 0; i < this->Nu; ++i)
      {
        const int ic = i - this->Cu + cu; // lattice index i in chi's frame
        double s = 0;
        for (int k = -K; k <= K; ++k)
        {
          const int m = ic + k;
          if (m >= 0 && m < nu)
          {
            s += chi[static_cast<std::size_t>(j) * nu + m] * w[k + K];
          }
        }
        tmp[static_cast<std::size_t>(j) * this->Nu + i] = s;
      }
    }
    for (int jj = 0; jj < this->Nv; ++jj)
    {
      const int jc = jj - this->Cv + cv;
      for (int k = -K; k <= K; ++k)
      {
        const int m = jc + k;
        if (m < 0 || m >= nv)
        {
          continue;
        }
        const double wk = w[k + K];
        const double* src = tmp.data() + static_cast<std::size_t>(m) * this->Nu;
        double* dst = this->Lattice.data() + static_cast<std::size_t>(jj) * this->Nu;
        for (int i = 0; i < this->Nu; ++i)
        {
          dst[i] += wk * src[i];
        }
      }
    }
  }

  // Phase-major stencils.
  this->Ru = static_cast<int>(std::ceil(eu / step));
  this->Rv = static_cast<int>(std::ceil(ev / step));
  this->Wu = 2 * this->Ru + 1;
  this->Wv = 2 * this->Rv + 1;
  const std::size_t stencil = static_cast<std::size_t>(this->Wu) * this->Wv;
  this->Phases.assign(stencil * (this->Q + 1) * (this->Q + 1), 0.0f);
  RunParallel(pf, static_cast<std::size_t>(this->Q + 1), [&](std::size_t b, std::size_t e) {
    for (std::size_t pv = b; pv < e; ++pv)
    {
      for (int pu = 0; pu <= this->Q; ++pu)
      {
        float* s = this->Phases.data() + (pv * (this->Q + 1) + pu) * stencil;
        for (int bb = 0; bb < this->Wv; ++bb)
        {
          for (int a = 0; a < this->Wu; ++a)
          {
            s[bb * this->Wu + a] = static_cast<float>(
              this->Sample((a - this->Ru) * this->Q - pu, (bb - this->Rv) * this->Q - static_cast<int>(pv)));
          }
        }
      }
    }
  });
  this->Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double KernelTable::Sample(int iu, int iv) const
{
  iu += this->Cu;
  iv += this->Cv;
  if (iu < 0 || iv < 0 || iu >= this->Nu || iv >= this->Nv)
  {
    return 0.0;
  }
  return this->Lattice[static_cast<std::size_t>(iv) * this->Nu + iu];
}

double KernelTable::Lookup(double du, double dv) const
{
  const double x = du / this->H * this->Q, y = dv / this->H * this->Q;
  const double fx = std::floor(x), fy = std::floor(y);
  const double tx = x - fx, ty = y - fy;
  const int ix = static_cast<int>(fx), iy = static_cast<int>(fy);
  return (1 - ty) * ((1 - tx) * this->Sample(ix, iy) + tx * this->Sample(ix + 1, iy)) +
    ty * ((1 - tx) * this->Sample(ix, iy + 1) + tx * this->Sample(ix + 1, iy + 1));
}

double KernelTable::Direct(double du, double dv) const
{
  if (!this->Splat)
  {
    return 0.0;
  }
  if (this->TableKind == Kind::Sampled)
  {
    return this->Splat->Evaluate(du, dv);
  }
  // Product Gauss on sub-cells of the grid B-spline's knot cells.
  const GaussRule& rule = GaussRuleOf(6);
  const int n = this->GridDeg;
  const double half = 0.5 * (n + 1);
  const int sub = 8;
  double sum = 0;
  for (int cy = 0; cy < (n + 1) * sub; ++cy)
  {
    const double y0 = -half + static_cast<double>(cy) / sub, y1 = y0 + 1.0 / sub;
    for (int cx = 0; cx < (n + 1) * sub; ++cx)
    {
      const double x0 = -half + static_cast<double>(cx) / sub, x1 = x0 + 1.0 / sub;
      for (int a = 0; a < 6; ++a)
      {
        const double ty = 0.5 * (y0 + y1) + 0.5 * (y1 - y0) * rule.X[a];
        for (int b = 0; b < 6; ++b)
        {
          const double tx = 0.5 * (x0 + x1) + 0.5 * (x1 - x0) * rule.X[b];
          sum += rule.W[a] * rule.W[b] * bspline::Value(n, tx) * bspline::Value(n, ty) *
            this->Splat->Evaluate(du + tx * this->H, dv + ty * this->H);
        }
      }
    }
  }
  return sum * 0.25 / (sub * sub);
}

double KernelTable::Mass() const
{
  double s = 0;
  for (double v : this->Lattice)
  {
    s += v;
  }
  return s / (static_cast<double>(this->Q) * this->Q);
}
} // namespace wsplat
