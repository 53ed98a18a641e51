// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSliceGrid.h"

#include "wsplatLineKernels.h"
#include "wsplatMath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace wsplat
{
bool SnapStep(double target, RationalStep& step)
{
  if (!(target >= (1.0 / 16) / 1.1) || !(target <= 4.0 * 1.1))
  {
    return false;
  }
  double best = std::numeric_limits<double>::infinity();
  for (int m = 1; m <= 16; ++m)
  {
    for (int p = 1; p <= 4 && p * m <= 16; ++p)
    {
      if (std::gcd(p, m) != 1)
      {
        continue;
      }
      const double d = std::fabs(std::log(static_cast<double>(p) / m / target));
      const bool finer = static_cast<double>(p) / m < step.Value();
      if (d < best - 1e-12 || (std::fabs(d - best) <= 1e-12 && finer))
      {
        best = d;
        step.P = p;
        step.M = m;
      }
    }
  }
  return true;
}

bool MakeSliceGrid(const glm::dmat3& A, const glm::dvec3& origin, const ScreenFrame& frame,
  const std::array<double, 3>& targets, SliceGrid& g)
{
  glm::dvec2 p[3];
  for (int i = 0; i < 3; ++i)
  {
    p[i] = glm::dvec2(glm::dot(A[i], frame.X), glm::dot(A[i], frame.Y));
  }
  // The principal axis: the slices whose other two axes project to the widest parallelogram.
  static const int choices[3][3] = { { 2, 0, 1 }, { 1, 0, 2 }, { 0, 1, 2 } };
  double best = 0.0;
  int pick = -1;
  for (int c = 0; c < 3; ++c)
  {
    const int U = choices[c][1], V = choices[c][2];
    const double det = std::fabs(p[U].x * p[V].y - p[U].y * p[V].x);
    if (det > best * (1.0 + 1e-12))
    {
      best = det;
      pick = c;
    }
  }
  if (pick < 0 || !(best > 0.0) || !std::isfinite(best))
  {
    return false;
  }
  g.SliceAxis = choices[pick][0];
  g.Axes = { { choices[pick][1], choices[pick][2] } };
  for (int a = 0; a < 2; ++a)
  {
    if (!SnapStep(targets[g.Axes[a]], g.Steps[a]))
    {
      return false;
    }
  }
  g.Basis = glm::dmat2(g.Steps[0].Value() * p[g.Axes[0]], g.Steps[1].Value() * p[g.Axes[1]]);
  const double detB = glm::determinant(g.Basis);
  if (!(std::fabs(detB) > 0.0) || !std::isfinite(detB))
  {
    return false;
  }
  g.Inverse = glm::inverse(g.Basis);
  g.Shear = g.Inverse * p[g.SliceAxis];
  g.Origin = g.Inverse * glm::dvec2(glm::dot(origin, frame.X), glm::dot(origin, frame.Y));
  g.MassFactor = std::fabs(glm::determinant(A)) / std::fabs(detB);
  return std::isfinite(g.MassFactor) && std::isfinite(g.Origin.x) && std::isfinite(g.Origin.y);
}

void RoundPreservingSum(const double* values, std::size_t n, double target, float* out)
{
  double sum = 0.0;
  // One entry per binary exponent (the first met): corrections go from the largest exponent down,
  // each leaving at most half an ulp of the next smaller one, without sorting.
  int representative[300];
  std::fill(representative, representative + 300, -1);
  for (std::size_t i = 0; i < n; ++i)
  {
    out[i] = static_cast<float>(values[i]);
    sum += out[i];
    if (out[i] != 0.0f)
    {
      const int e = std::ilogb(out[i]) + 150; // float exponents: [-149, 127]
      if (e >= 0 && e < 300 && representative[e] < 0)
      {
        representative[e] = static_cast<int>(i);
      }
    }
  }
  double residual = target - sum;
  for (int e = 299; e >= 0 && residual != 0.0; --e)
  {
    const int i = representative[e];
    if (i < 0)
    {
      continue;
    }
    const float f = static_cast<float>(static_cast<double>(out[i]) + residual);
    residual -= static_cast<double>(f) - static_cast<double>(out[i]);
    out[i] = f;
  }
  if (std::fabs(residual) > 1e-14 * std::fabs(target))
  {
    // Few exponents (small stencils): every entry, largest first.
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i)
      order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::fabs(out[a]) > std::fabs(out[b]); });
    for (std::size_t j = 0; j < n && residual != 0.0; ++j)
    {
      const std::size_t i = order[j];
      const float f = static_cast<float>(static_cast<double>(out[i]) + residual);
      residual -= static_cast<double>(f) - static_cast<double>(out[i]);
      out[i] = f;
    }
  }
}

void SliceStencils::Build(const SliceGrid& grid, int n, int ng, long long firstSlice, long long lastSlice,
  const ParallelFor& pf)
{
  if (lastSlice < firstSlice)
  {
    throw std::invalid_argument("slice stencils: empty slice range");
  }
  this->Grid = grid;
  this->FirstSlice = firstSlice;
  this->LastSlice = lastSlice;
  const UniformPiecewisePolynomial* K[2] = { &CachedScaledCorrelation(n, ng, grid.Steps[0].P, grid.Steps[0].M),
    &CachedScaledCorrelation(n, ng, grid.Steps[1].P, grid.Steps[1].M) };
  for (int a = 0; a < 2; ++a)
  {
    // xi vanishes for |x_a| >= R_a; for a phase in [0, 1) the offsets d - phase in (-R_a, R_a).
    const double R = -K[a]->GetBegin() + 0.5 * (n + 1) * std::fabs(grid.Shear[a]);
    this->D0[a] = static_cast<int>(std::floor(-R)) + 1;
    this->W[a] = static_cast<int>(std::ceil(R + 1.0)) - this->D0[a];
    const int M = grid.Steps[a].M;
    this->B0[a].assign(M, 0);
    this->BN[a].assign(M, 0);
    this->BMax[a] = 0;
    for (int delta = 0; delta < M; ++delta)
    {
      const long long lo = -FloorDiv(-(this->D0[a] - delta), M); // ceil
      const long long hi = FloorDiv(this->D0[a] + this->W[a] - 1 - delta, M);
      this->B0[a][delta] = static_cast<int>(lo);
      this->BN[a][delta] = static_cast<int>(std::max(0LL, hi - lo + 1));
      this->BMax[a] = std::max(this->BMax[a], this->BN[a][delta]);
    }
  }
  const int M0 = grid.Steps[0].M, M1 = grid.Steps[1].M;
  this->SubOffset.assign(static_cast<std::size_t>(M0) * M1, 0);
  std::size_t offset = 0;
  for (int d1 = 0; d1 < M1; ++d1)
  {
    for (int d0 = 0; d0 < M0; ++d0)
    {
      this->SubOffset[static_cast<std::size_t>(d1) * M0 + d0] = offset;
      offset += static_cast<std::size_t>(this->BN[0][d0]) * this->BN[1][d1];
    }
  }
  this->PerKey = offset; // W0 W1
  const int P0 = grid.Steps[0].P, P1 = grid.Steps[1].P;
  const std::size_t keys = static_cast<std::size_t>(lastSlice - firstSlice + 1) * P0 * P1;
  this->Bases.assign(keys, { { 0, 0 } });
  this->Phases.assign(keys, glm::dvec2(0.0));
  this->Values.assign(keys * this->PerKey, 0.0f);
  const std::size_t full = static_cast<std::size_t>(this->W[0]) * this->W[1];
  const std::size_t slices = static_cast<std::size_t>(lastSlice - firstSlice + 1);
  // Per slice, xi on the lattice j / P - phase0 (phase0: the phase of class 0) once: every class's
  // stencil is a sub-lattice of it, g_sigma(d) = G(P (d + I_sigma - I_0) - sigma M).
  RunParallel(pf, slices, [&](std::size_t s0, std::size_t s1) {
    std::vector<double> G, g(full);
    std::vector<float> f(full);
    for (std::size_t slice = s0; slice < s1; ++slice)
    {
      const long long kS = firstSlice + static_cast<long long>(slice);
      const glm::dvec2 z0 = grid.Origin + static_cast<double>(kS) * grid.Shear;
      const glm::dvec2 i0(std::floor(z0.x), std::floor(z0.y));
      const glm::dvec2 phase0 = z0 - i0;
      std::array<std::vector<long long>, 2> base; // I_sigma per axis and class
      long long jFirst[2], jLast[2];
      for (int a = 0; a < 2; ++a)
      {
        const int P = grid.Steps[a].P, M = grid.Steps[a].M;
        base[a].resize(P);
        jFirst[a] = std::numeric_limits<long long>::max();
        jLast[a] = std::numeric_limits<long long>::min();
        for (int sigma = 0; sigma < P; ++sigma)
        {
          base[a][sigma] = static_cast<long long>(std::floor(z0[a] + static_cast<double>(sigma) * M / P));
          const long long shift = P * (base[a][sigma] - static_cast<long long>(i0[a])) - static_cast<long long>(sigma) * M;
          jFirst[a] = std::min(jFirst[a], P * this->D0[a] + shift);
          jLast[a] = std::max(jLast[a], P * (this->D0[a] + this->W[a] - 1) + shift);
        }
      }
      const int n0 = static_cast<int>(jLast[0] - jFirst[0] + 1), n1 = static_cast<int>(jLast[1] - jFirst[1] + 1);
      G.assign(static_cast<std::size_t>(n0) * n1, 0.0);
      AccumulateLineIntegral(n, *K[0], *K[1], grid.Shear.x, grid.Shear.y, phase0.x, phase0.y, static_cast<int>(jFirst[0]),
        n0, static_cast<int>(jFirst[1]), n1, grid.MassFactor, G.data(), P0, P1);
      for (int sigma1 = 0; sigma1 < P1; ++sigma1)
      {
        for (int sigma0 = 0; sigma0 < P0; ++sigma0)
        {
          const std::size_t key = this->Key(kS, sigma0, sigma1);
          const long long b0 = base[0][sigma0], b1 = base[1][sigma1];
          this->Bases[key] = { { b0, b1 } };
          this->Phases[key] = glm::dvec2(z0.x + static_cast<double>(sigma0) * M0 / P0 - b0,
            z0.y + static_cast<double>(sigma1) * M1 / P1 - b1);
          const long long o0 = P0 * (b0 - static_cast<long long>(i0.x)) - static_cast<long long>(sigma0) * M0 - jFirst[0];
          const long long o1 = P1 * (b1 - static_cast<long long>(i0.y)) - static_cast<long long>(sigma1) * M1 - jFirst[1];
          for (int e1 = 0; e1 < this->W[1]; ++e1)
            for (int e0 = 0; e0 < this->W[0]; ++e0)
              g[static_cast<std::size_t>(e1) * this->W[0] + e0] =
                G[static_cast<std::size_t>(P1 * (this->D0[1] + e1) + o1) * n0 + static_cast<std::size_t>(P0 * (this->D0[0] + e0) + o0)];
          RoundPreservingSum(g.data(), full, grid.MassFactor, f.data());
          // Polyphase layout: d = M beta + delta.
          float* dst = this->Values.data() + key * this->PerKey;
          for (int d1 = 0; d1 < M1; ++d1)
          {
            for (int d0 = 0; d0 < M0; ++d0)
            {
              float* sub = dst + this->SubOffset[static_cast<std::size_t>(d1) * M0 + d0];
              for (int q1 = 0; q1 < this->BN[1][d1]; ++q1)
              {
                const int e1 = M1 * (this->B0[1][d1] + q1) + d1 - this->D0[1];
                for (int q0 = 0; q0 < this->BN[0][d0]; ++q0)
                {
                  const int e0 = M0 * (this->B0[0][d0] + q0) + d0 - this->D0[0];
                  sub[q1 * this->BN[0][d0] + q0] = f[static_cast<std::size_t>(e1) * this->W[0] + e0];
                }
              }
            }
          }
        }
      }
    }
  });
}

float SliceStencils::At(std::size_t key, int d0, int d1) const
{
  if (d0 < this->D0[0] || d0 >= this->D0[0] + this->W[0] || d1 < this->D0[1] || d1 >= this->D0[1] + this->W[1])
  {
    return 0.0f;
  }
  const int M0 = this->Grid.Steps[0].M, M1 = this->Grid.Steps[1].M;
  const int r0 = static_cast<int>(FloorMod(d0, M0)), r1 = static_cast<int>(FloorMod(d1, M1));
  const int b0 = static_cast<int>(FloorDiv(d0 - r0, M0)) - this->B0[0][r0];
  const int b1 = static_cast<int>(FloorDiv(d1 - r1, M1)) - this->B0[1][r1];
  return this->SubStencil(key, r0, r1)[b1 * this->BN[0][r0] + b0];
}
} // namespace wsplat
