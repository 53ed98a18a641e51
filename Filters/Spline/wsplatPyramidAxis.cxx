// SPDX-License-Identifier: BSD-3-Clause
// The pyramid's 1D operators on the object's domain: two-scale filters, the restricted Gram and
// REDUCE of one axis, lattices and domain shares (the 3D pyramid is in wsplatPyramid.cxx).
#include "wsplatMath.h"
#include "wsplatPyramid.h"

#include "wsplatBSpline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace pyramid
{
std::size_t PaddedLength(std::size_t n)
{
  return (n < 3 || (n & 1)) ? n : n + 1;
}

std::size_t ReducedLength(std::size_t n)
{
  return n < 3 ? n : (PaddedLength(n) + 1) / 2;
}

std::size_t MirrorIndex(long long i, std::size_t n)
{
  if (n < 2)
  {
    return 0;
  }
  const long long period = 2 * static_cast<long long>(n) - 2;
  long long m = i % period;
  if (m < 0)
  {
    m += period;
  }
  return static_cast<std::size_t>(m < static_cast<long long>(n) ? m : period - m);
}

Filters::Filters(int degree)
  : Degree(degree)
{
  if (degree != 1 && degree != 3 && degree != 5)
  {
    throw std::invalid_argument(
      "pyramid degree must be 1, 3 or 5 (got " + std::to_string(degree) + ")");
  }
  this->TwoScale = bspline::TwoScaleFilter(degree);
  const std::vector<double> gram = bspline::SampledKernel(2 * degree + 1);
  this->Gram = gram;
  // Reduce = u * b^{2n+1} (full convolution of two centred filters).
  this->Reduce.assign(this->TwoScale.size() + gram.size() - 1, 0.0);
  for (std::size_t i = 0; i < this->TwoScale.size(); ++i)
  {
    for (std::size_t k = 0; k < gram.size(); ++k)
    {
      this->Reduce[i + k] += this->TwoScale[i] * gram[k];
    }
  }
}

double ProductIntegral(int n, double c1, double s1, double c2, double s2, double lo, double hi)
{
  const double r = 0.5 * (n + 1);
  lo = std::max(lo, std::max(c1 - r * s1, c2 - r * s2));
  hi = std::min(hi, std::min(c1 + r * s1, c2 + r * s2));
  if (!(lo < hi))
  {
    return 0.0;
  }
  // A polynomial of degree 2n between the knots of both factors: n + 1 Gauss points are exact.
  double br[2 * 13 + 2];
  int nb = 0;
  br[nb++] = lo;
  for (int i = 0; i <= n + 1; ++i)
  {
    const double k1 = c1 + s1 * (i - r), k2 = c2 + s2 * (i - r);
    if (k1 > lo && k1 < hi)
      br[nb++] = k1;
    if (k2 > lo && k2 < hi)
      br[nb++] = k2;
  }
  br[nb++] = hi;
  std::sort(br + 1, br + nb - 1);
  const int g = std::min(5, n); // n + 1 nodes (n <= 5)
  const GaussRule& rule = GaussRuleOf(g + 1);
  double sum = 0.0;
  for (int b = 0; b + 1 < nb; ++b)
  {
    const double c = 0.5 * (br[b] + br[b + 1]), h = 0.5 * (br[b + 1] - br[b]);
    if (!(h > 0.0))
      continue;
    double piece = 0.0;
    for (int k = 0; k <= g; ++k)
    {
      const double x = c + h * rule.X[k];
      piece += rule.W[k] * bspline::Value(n, (x - c1) / s1) * bspline::Value(n, (x - c2) / s2);
    }
    sum += h * piece;
  }
  return sum;
}

namespace
{
// Coarse basis functions with less than this share of their energy inside the domain are tied
// to their inner neighbours (below it the restricted Gram matrix makes boundary coefficients of
// random data 10-1e5 times larger than the data, cancelling on the domain; at 0.05 they stay
// below 1.3 times).
constexpr double TieBelow = 0.05;
constexpr int TieDegree = 0;

long long FloorDiv2(long long a)
{
  return a >= 0 ? a / 2 : -((-a + 1) / 2);
}

/// Share of beta^n(x / s - l) (level units x) inside [lo, hi].
double Share(int n, double s, long long l, double lo, double hi)
{
  return std::max(0.0, bspline::Integral(n, hi / s - static_cast<double>(l)) - bspline::Integral(n, lo / s - static_cast<double>(l)));
}
} // namespace

AxisStep::AxisStep(const Filters& f, const AxisLattice& fine, double lo, double hi)
  : Degree(f.Degree)
  , FineLattice(fine)
  , TwoScale(f.TwoScale)
{
  const int n = f.Degree;
  const double r = 0.5 * (n + 1);
  const double step = std::ldexp(1.0, fine.Log2Step);
  const double a = lo / step, b = hi / step; // the domain in fine-level units
  this->CoarseLattice = LatticeOnDomain(n, fine.Log2Step + 1, lo, hi);
  const long long l0 = this->CoarseLattice.First;
  const std::size_t L = this->CoarseLattice.Count;
  this->Fraction.resize(L);
  for (std::size_t i = 0; i < L; ++i)
  {
    this->Fraction[i] = std::min(1.0, Share(n, 2.0, l0 + static_cast<long long>(i), a, b));
  }
  const long long kFirst = fine.First, kLast = fine.First + static_cast<long long>(fine.Count) - 1;
  auto inside = [&](double centre, double radius) { return centre - radius >= a && centre + radius <= b; };
  // Rows of A_D: fine k with |k - 2l| <= (3n+1)/2.
  const int R = (3 * n + 1) / 2;
  this->RowWidth = 2 * R + 1;
  this->RowFirst.resize(L);
  this->Rows.assign(L * this->RowWidth, 0.0);
  for (std::size_t i = 0; i < L; ++i)
  {
    const long long l = l0 + static_cast<long long>(i);
    this->RowFirst[i] = 2 * l - R;
    for (int t = 0; t < this->RowWidth; ++t)
    {
      const long long k = 2 * l - R + t;
      if (k < kFirst || k > kLast)
        continue;
      this->Rows[i * this->RowWidth + t] = inside(static_cast<double>(k), r) && inside(2.0 * l, 2 * r)
        ? f.Reduce[static_cast<std::size_t>(t)] // h(2l - k), symmetric
        : ProductIntegral(n, static_cast<double>(k), 1.0, 2.0 * l, 2.0, a, b);
    }
  }
  // Basis functions with a small share of their energy in D (the outermost ones, which only graze
  // a face) would make G_D nearly singular. Each is tied to the free ones next to it, as extended
  // B-splines are (Hollig, Reif, Wipper, SIAM J. Numer. Anal. 39(2), 2001): its coefficient is the
  // polynomial extrapolation of degree TieDegree of the first free coefficients, so the tied space
  // still holds the constants (mass is kept exactly). Measured on smooth lines that do not vanish
  // at the faces (N = 40, cubic): degree 0 gives a level-1 L2(D) error of 2.7 % with boundary
  // coefficients at most 1.3x the data; degree 1: 3.3 % and 8x; degree 3: 3.5 % and 170x; no ties:
  // 1.2 % and 1e5x, which the splats, not clipped at D, would show outside the object.
  auto energyShare = [&](long long l) {
    return ProductIntegral(n, 2.0 * l, 2.0, 2.0 * l, 2.0, a, b) / (2.0 * f.Gram[static_cast<std::size_t>(n)]);
  };
  std::size_t tl = 0, tr = 0;
  while (tl + tr + 2 < L && energyShare(l0 + static_cast<long long>(tl)) < TieBelow)
    ++tl;
  while (tl + tr + 2 < L && energyShare(l0 + static_cast<long long>(L - 1 - tr)) < TieBelow)
    ++tr;
  const std::size_t F = L - tl - tr;
  this->FreeCount = F;
  // T: coefficient i = sum_k TieWeights[i][k] free[TieFirst[i] + k].
  this->TieFirstIndex.assign(L, 0);
  this->TieWeightList.assign(L, std::vector<double>());
  const int q = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(TieDegree), F - 1));
  for (std::size_t i = 0; i < L; ++i)
  {
    if (i >= tl && i < tl + F)
    {
      this->TieFirstIndex[i] = i - tl;
      this->TieWeightList[i] = { 1.0 };
      continue;
    }
    const std::size_t first = i < tl ? 0 : F - 1 - static_cast<std::size_t>(q);
    const double t = static_cast<double>(static_cast<long long>(i) - static_cast<long long>(tl) - static_cast<long long>(first));
    this->TieFirstIndex[i] = first;
    this->TieWeightList[i].resize(static_cast<std::size_t>(q) + 1);
    for (int k = 0; k <= q; ++k)
    {
      double e = 1.0; // Lagrange basis polynomial k of the nodes 0..q at t
      for (int m = 0; m <= q; ++m)
        if (m != k)
          e *= (t - m) / (k - m);
      this->TieWeightList[i][static_cast<std::size_t>(k)] = e;
    }
  }
  // G_D(l, m) for |l - m| <= n, folded onto the free coefficients: G_red = T^T G_D T, banded
  // with the same width; [p][t] = G_red(p, p - t).
  const int w = n + 1;
  std::vector<double> G(F * w, 0.0);
  for (std::size_t i = 0; i < L; ++i)
  {
    const long long l = l0 + static_cast<long long>(i);
    for (int t = -n; t <= n; ++t)
    {
      const long long jj = static_cast<long long>(i) + t;
      if (jj < 0 || jj >= static_cast<long long>(L))
        continue;
      const long long m = l + t;
      const double g = inside(2.0 * l, 2 * r) && inside(2.0 * m, 2 * r)
        ? 2.0 * f.Gram[static_cast<std::size_t>(n + t)]
        : ProductIntegral(n, 2.0 * l, 2.0, 2.0 * m, 2.0, a, b);
      const auto& wi = this->TieWeightList[i];
      const auto& wj = this->TieWeightList[static_cast<std::size_t>(jj)];
      for (std::size_t u = 0; u < wi.size(); ++u)
      {
        const std::size_t p = this->TieFirstIndex[i] + u;
        for (std::size_t v = 0; v < wj.size(); ++v)
        {
          const std::size_t pq = this->TieFirstIndex[static_cast<std::size_t>(jj)] + v;
          if (pq <= p && p - pq < static_cast<std::size_t>(w))
          {
            G[p * w + (p - pq)] += wi[u] * wj[v] * g; // lower triangle
          }
        }
      }
    }
  }
  this->Band.assign(F * w, 0.0);
  for (std::size_t i = 0; i < F; ++i)
  {
    for (int t = w - 1; t >= 0; --t)
    {
      if (static_cast<long long>(i) - t < 0)
        continue;
      const std::size_t j = i - static_cast<std::size_t>(t); // column
      double s = G[i * w + t];
      for (int q = t + 1; q < w; ++q)
      {
        // L(i, i - q) L(j, i - q) with i - q >= j - (w - 1)
        const long long c = static_cast<long long>(i) - q;
        if (c < 0 || static_cast<long long>(j) - c >= w)
          continue;
        s -= this->Band[i * w + q] * this->Band[j * w + static_cast<std::size_t>(static_cast<long long>(j) - c)];
      }
      if (t == 0)
      {
        if (!(s > 0.0))
        {
          throw std::runtime_error("AxisStep: the restricted Gram matrix is not positive definite");
        }
        this->Band[i * w] = std::sqrt(s);
      }
      else
      {
        this->Band[i * w + t] = s / this->Band[j * w];
      }
    }
  }
}

template <std::size_t W>
void AxisStep::SolveTied(const double* in, double* out) const
{
  // out = T S^-1 T^T in on the coarse lattice (S = L L^T the Gram matrix of the free
  // coefficients, T their ties at the faces); in and out may be the same.
  const std::size_t L = this->CoarseLattice.Count, F = this->FreeCount;
  const int bw = this->Degree + 1;
  std::vector<double> x(F * W, 0.0);
  for (std::size_t i = 0; i < L; ++i)
  {
    const auto& wi = this->TieWeightList[i];
    for (std::size_t u = 0; u < wi.size(); ++u)
    {
      double* xp = x.data() + (this->TieFirstIndex[i] + u) * W;
      for (std::size_t w = 0; w < W; ++w)
        xp[w] += wi[u] * in[i * W + w];
    }
  }
  for (std::size_t i = 0; i < F; ++i)
  {
    double s[W];
    for (std::size_t w = 0; w < W; ++w)
      s[w] = x[i * W + w];
    for (int t = 1; t < bw && static_cast<long long>(i) - t >= 0; ++t)
    {
      const double b = this->Band[i * bw + t];
      for (std::size_t w = 0; w < W; ++w)
        s[w] -= b * x[(i - t) * W + w];
    }
    const double d = this->Band[i * bw];
    for (std::size_t w = 0; w < W; ++w)
      x[i * W + w] = s[w] / d;
  }
  for (std::size_t i = F; i-- > 0;)
  {
    double s[W];
    for (std::size_t w = 0; w < W; ++w)
      s[w] = x[i * W + w];
    for (int t = 1; t < bw && i + t < F; ++t)
    {
      const double b = this->Band[(i + t) * bw + t];
      for (std::size_t w = 0; w < W; ++w)
        s[w] -= b * x[(i + t) * W + w];
    }
    const double d = this->Band[i * bw];
    for (std::size_t w = 0; w < W; ++w)
      x[i * W + w] = s[w] / d;
  }
  for (std::size_t i = 0; i < L; ++i)
  {
    const auto& wi = this->TieWeightList[i];
    double v[W] = {};
    for (std::size_t u = 0; u < wi.size(); ++u)
    {
      const double* xp = x.data() + (this->TieFirstIndex[i] + u) * W;
      for (std::size_t w = 0; w < W; ++w)
        v[w] += wi[u] * xp[w];
    }
    for (std::size_t w = 0; w < W; ++w)
      out[i * W + w] = v[w];
  }
}

void AxisStep::Reduce(const double* c, double* out) const
{
  this->ReduceInterleaved<1>(c, out);
}

void AxisStep::ReduceLanes(const double* c, double* out) const
{
  this->ReduceInterleaved<Lanes>(c, out);
}

template <std::size_t W>
void AxisStep::ReduceInterleaved(const double* c, double* out) const
{
  // r = A_D c (the rows, exact at the faces), then r_red = T^T r, L L^T x = r_red on the free
  // coefficients and c = T x; W lines at once, element w of each step at [.. * W + w].
  const std::size_t L = this->CoarseLattice.Count;
  const long long kFirst = this->FineLattice.First;
  const long long kEnd = kFirst + static_cast<long long>(this->FineLattice.Count);
  for (std::size_t i = 0; i < L; ++i)
  {
    const double* row = this->Rows.data() + i * this->RowWidth;
    double s[W] = {};
    const long long k0 = this->RowFirst[i];
    const int t0 = static_cast<int>(std::max(0LL, kFirst - k0));
    const int t1 = static_cast<int>(std::min<long long>(this->RowWidth, kEnd - k0));
    for (int t = t0; t < t1; ++t)
    {
      const double r = row[t];
      const double* ct = c + static_cast<std::size_t>(k0 + t - kFirst) * W;
      for (std::size_t w = 0; w < W; ++w)
        s[w] += r * ct[w];
    }
    for (std::size_t w = 0; w < W; ++w)
      out[i * W + w] = s[w];
  }
  this->SolveTied<W>(out, out);
}

void AxisStep::ReduceTransposed(const double* coarse, double* fine) const
{
  this->ReduceTransposedInterleaved<1>(coarse, fine);
}

void AxisStep::ReduceTransposedLanes(const double* coarse, double* fine) const
{
  this->ReduceTransposedInterleaved<Lanes>(coarse, fine);
}

template <std::size_t W>
void AxisStep::ReduceTransposedInterleaved(const double* coarse, double* fine) const
{
  // Reduce is c = T S^-1 T^T A_D f with S = L L^T: its transpose f = A_D^T T S^-1 T^T c.
  const std::size_t L = this->CoarseLattice.Count;
  std::vector<double> v(L * W);
  this->SolveTied<W>(coarse, v.data());
  const long long kFirst = this->FineLattice.First;
  const long long kEnd = kFirst + static_cast<long long>(this->FineLattice.Count);
  std::fill(fine, fine + this->FineLattice.Count * W, 0.0);
  for (std::size_t i = 0; i < L; ++i)
  {
    const double* row = this->Rows.data() + i * this->RowWidth;
    const long long k0 = this->RowFirst[i];
    const int t0 = static_cast<int>(std::max(0LL, kFirst - k0));
    const int t1 = static_cast<int>(std::min<long long>(this->RowWidth, kEnd - k0));
    for (int t = t0; t < t1; ++t)
    {
      const double r = row[t];
      double* fp = fine + static_cast<std::size_t>(k0 + t - kFirst) * W;
      for (std::size_t w = 0; w < W; ++w)
        fp[w] += r * v[i * W + w];
    }
  }
}

AxisLattice LatticeOnDomain(int n, int log2Step, double lo, double hi)
{
  // Basis functions beta(x / s - l) (centre s l, radius s r) that meet the open interval (lo, hi).
  const double s = std::ldexp(1.0, log2Step), r = 0.5 * (n + 1);
  long long l0 = static_cast<long long>(std::floor(lo / s - r)) + 1;
  long long l1 = static_cast<long long>(std::ceil(hi / s + r)) - 1;
  while (l0 <= l1 && !(Share(n, s, l0, lo, hi) > 0.0))
    ++l0;
  while (l1 >= l0 && !(Share(n, s, l1, lo, hi) > 0.0))
    --l1;
  if (l1 < l0)
  {
    throw std::invalid_argument("LatticeOnDomain: the domain meets no basis function");
  }
  AxisLattice a;
  a.First = l0;
  a.Count = static_cast<std::size_t>(l1 - l0 + 1);
  a.Log2Step = log2Step;
  return a;
}

namespace
{
template <std::size_t W>
void ExpandInterleaved(const AxisLattice& coarse, const double* d, const AxisLattice& fine, double* e, const Filters& f)
{
  const long long R = static_cast<long long>(f.TwoScale.size() / 2);
  const long long l0 = coarse.First, l1 = l0 + static_cast<long long>(coarse.Count) - 1;
  for (std::size_t i = 0; i < fine.Count; ++i)
  {
    const long long k = fine.First + static_cast<long long>(i);
    double s[W] = {};
    for (long long l = std::max(l0, FloorDiv2(k - R + 1)); l <= std::min(l1, FloorDiv2(k + R)); ++l)
    {
      const long long t = k - 2 * l;
      if (t >= -R && t <= R)
      {
        const double u = f.TwoScale[static_cast<std::size_t>(t + R)];
        const double* dl = d + static_cast<std::size_t>(l - l0) * W;
        for (std::size_t w = 0; w < W; ++w)
          s[w] += u * dl[w];
      }
    }
    for (std::size_t w = 0; w < W; ++w)
      e[i * W + w] = s[w];
  }
}
} // namespace

void ExpandLine(const AxisLattice& coarse, const double* d, const AxisLattice& fine, double* e, const Filters& f)
{
  ExpandInterleaved<1>(coarse, d, fine, e, f);
}

void ExpandLanes(const AxisLattice& coarse, const double* d, const AxisLattice& fine, double* e, const Filters& f)
{
  ExpandInterleaved<AxisStep::Lanes>(coarse, d, fine, e, f);
}

AxisGram::AxisGram(int degree, const AxisLattice& lattice, double lo, double hi)
  : Degree(degree)
  , Count(lattice.Count)
{
  const int n = degree;
  const double r = 0.5 * (n + 1), step = std::ldexp(1.0, lattice.Log2Step);
  const double a = lo / step, b = hi / step;
  const std::vector<double> gram = bspline::SampledKernel(2 * n + 1);
  const int w = 2 * n + 1;
  this->Band.assign(this->Count * w, 0.0);
  for (std::size_t i = 0; i < this->Count; ++i)
  {
    const long long k = lattice.First + static_cast<long long>(i);
    for (int t = 0; t < w; ++t)
    {
      const long long m = k + t - n, j = static_cast<long long>(i) + t - n;
      if (j < 0 || j >= static_cast<long long>(this->Count))
        continue;
      const bool in = k - r >= a && k + r <= b && m - r >= a && m + r <= b;
      this->Band[i * w + t] = in ? gram[static_cast<std::size_t>(t)] : ProductIntegral(n, static_cast<double>(k), 1.0, static_cast<double>(m), 1.0, a, b);
    }
  }
  this->BandByTap.resize(this->Band.size());
  for (std::size_t i = 0; i < this->Count; ++i)
    for (int t = 0; t < w; ++t)
      this->BandByTap[static_cast<std::size_t>(t) * this->Count + i] = this->Band[i * w + t];
}

void AxisGram::Apply(const double* c, double* out) const
{
  const int w = 2 * this->Degree + 1, n = this->Degree;
  const std::size_t N = this->Count;
  auto edgeRow = [&](std::size_t i) {
    double s = 0.0;
    for (int t = 0; t < w; ++t)
    {
      const long long j = static_cast<long long>(i) + t - n;
      if (j >= 0 && j < static_cast<long long>(N))
        s += this->Band[i * w + t] * c[j];
    }
    out[i] = s;
  };
  const std::size_t n0 = std::min(N, static_cast<std::size_t>(n)), n1 = N > n0 + n ? N - n : n0;
  for (std::size_t i = 0; i < n0; ++i)
    edgeRow(i);
  // Rows with every neighbour on the lattice: the same sum in the same order, across rows.
  if (n1 > n0)
  {
    std::fill(out + n0, out + n1, 0.0);
    for (int t = 0; t < w; ++t)
    {
      const double* b = this->BandByTap.data() + static_cast<std::size_t>(t) * N;
      const double* ct = c + (t - n);
      for (std::size_t i = n0; i < n1; ++i)
        out[i] += b[i] * ct[i];
    }
  }
  for (std::size_t i = n1; i < N; ++i)
    edgeRow(i);
}

Domain Domain::Of(const Dims& size, int degree)
{
  Domain d;
  for (int a = 0; a < 3; ++a)
  {
    d.Lo[a] = -0.5 * (degree + 1);
    d.Hi[a] = static_cast<double>(size[a]) - 1.0 + 0.5 * (degree + 1);
  }
  return d;
}
} // namespace pyramid
} // namespace wsplat
