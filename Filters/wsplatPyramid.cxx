// SPDX-License-Identifier: BSD-3-Clause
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
  static const double gx[6][6] = { { 0 }, { -0.57735026918962576451, 0.57735026918962576451 },
    { -0.77459666924148337704, 0, 0.77459666924148337704 },
    { -0.86113631159405257522, -0.33998104358485626480, 0.33998104358485626480, 0.86113631159405257522 },
    { -0.90617984593866399280, -0.53846931010568309104, 0, 0.53846931010568309104, 0.90617984593866399280 },
    { -0.93246951420315202781, -0.66120938646626451366, -0.23861918608319690863, 0.23861918608319690863,
      0.66120938646626451366, 0.93246951420315202781 } };
  static const double gw[6][6] = { { 2 }, { 1, 1 },
    { 0.55555555555555555556, 0.88888888888888888889, 0.55555555555555555556 },
    { 0.34785484513745385737, 0.65214515486254614263, 0.65214515486254614263, 0.34785484513745385737 },
    { 0.23692688505618908751, 0.47862867049936646804, 0.56888888888888888889, 0.47862867049936646804,
      0.23692688505618908751 },
    { 0.17132449237917034504, 0.36076157304813860757, 0.46791393457269104739, 0.46791393457269104739,
      0.36076157304813860757, 0.17132449237917034504 } };
  const int g = std::min(5, n); // n + 1 nodes (n <= 5)
  double sum = 0.0;
  for (int b = 0; b + 1 < nb; ++b)
  {
    const double c = 0.5 * (br[b] + br[b + 1]), h = 0.5 * (br[b + 1] - br[b]);
    if (!(h > 0.0))
      continue;
    double piece = 0.0;
    for (int k = 0; k <= g; ++k)
    {
      const double x = c + h * gx[g][k];
      piece += gw[g][k] * bspline::Value(n, (x - c1) / s1) * bspline::Value(n, (x - c2) / s2);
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

void AxisStep::Reduce(const double* c, double* out) const
{
  const std::size_t L = this->CoarseLattice.Count;
  const long long kFirst = this->FineLattice.First;
  const long long kEnd = kFirst + static_cast<long long>(this->FineLattice.Count);
  for (std::size_t i = 0; i < L; ++i)
  {
    const double* row = this->Rows.data() + i * this->RowWidth;
    double s = 0.0;
    const long long k0 = this->RowFirst[i];
    const int t0 = static_cast<int>(std::max(0LL, kFirst - k0));
    const int t1 = static_cast<int>(std::min<long long>(this->RowWidth, kEnd - k0));
    for (int t = t0; t < t1; ++t)
    {
      s += row[t] * c[k0 + t - kFirst];
    }
    out[i] = s;
  }
  // r_red = T^T r, solve L L^T x = r_red on the free coefficients, c = T x.
  const int w = this->Degree + 1;
  const std::size_t F = this->FreeCount;
  std::vector<double> x(F, 0.0);
  for (std::size_t i = 0; i < L; ++i)
  {
    const auto& wi = this->TieWeightList[i];
    for (std::size_t u = 0; u < wi.size(); ++u)
      x[this->TieFirstIndex[i] + u] += wi[u] * out[i];
  }
  for (std::size_t i = 0; i < F; ++i)
  {
    double s = x[i];
    for (int t = 1; t < w && static_cast<long long>(i) - t >= 0; ++t)
    {
      s -= this->Band[i * w + t] * x[i - t];
    }
    x[i] = s / this->Band[i * w];
  }
  for (std::size_t i = F; i-- > 0;)
  {
    double s = x[i];
    for (int t = 1; t < w && i + t < F; ++t)
    {
      s -= this->Band[(i + t) * w + t] * x[i + t];
    }
    x[i] = s / this->Band[i * w];
  }
  for (std::size_t i = 0; i < L; ++i)
  {
    const auto& wi = this->TieWeightList[i];
    double v = 0.0;
    for (std::size_t u = 0; u < wi.size(); ++u)
      v += wi[u] * x[this->TieFirstIndex[i] + u];
    out[i] = v;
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

void ExpandLine(const AxisLattice& coarse, const double* d, const AxisLattice& fine, double* e, const Filters& f)
{
  const long long R = static_cast<long long>(f.TwoScale.size() / 2);
  const long long l0 = coarse.First, l1 = l0 + static_cast<long long>(coarse.Count) - 1;
  for (std::size_t i = 0; i < fine.Count; ++i)
  {
    const long long k = fine.First + static_cast<long long>(i);
    double s = 0.0;
    for (long long l = std::max(l0, FloorDiv2(k - R + 1)); l <= std::min(l1, FloorDiv2(k + R)); ++l)
    {
      const long long t = k - 2 * l;
      if (t >= -R && t <= R)
      {
        s += f.TwoScale[static_cast<std::size_t>(t + R)] * d[l - l0];
      }
    }
    e[i] = s;
  }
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
}

void AxisGram::Apply(const double* c, double* out) const
{
  const int w = 2 * this->Degree + 1;
  for (std::size_t i = 0; i < this->Count; ++i)
  {
    double s = 0.0;
    for (int t = 0; t < w; ++t)
    {
      const long long j = static_cast<long long>(i) + t - this->Degree;
      if (j >= 0 && j < static_cast<long long>(this->Count))
        s += this->Band[i * w + t] * c[j];
    }
    out[i] = s;
  }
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

namespace
{
/// Apply a line operator along `axis`: in has dims `din`, out gets dims din with din[axis] = nOut.
template <class T, class Op>
std::vector<T> AlongAxis(const std::vector<T>& in, const Dims& din, int axis, std::size_t nOut, Op op,
  const ParallelFor& pf)
{
  Dims dout = din;
  dout[axis] = nOut;
  std::vector<T> out(dout[0] * dout[1] * dout[2]);
  const std::size_t sin[3] = { 1, din[0], din[0] * din[1] };
  const std::size_t sout[3] = { 1, dout[0], dout[0] * dout[1] };
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  const std::size_t lines = din[a1] * din[a2];
  const std::size_t chunk = 64, chunks = (lines + chunk - 1) / chunk;
  const std::size_t nIn = din[axis];
  RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
    std::vector<double> a(nIn), b(nOut);
    for (std::size_t line = c0 * chunk; line < std::min(lines, c1 * chunk); ++line)
    {
      const std::size_t i1 = line % din[a1], i2 = line / din[a1];
      const T* p = in.data() + i1 * sin[a1] + i2 * sin[a2];
      T* q = out.data() + i1 * sout[a1] + i2 * sout[a2];
      for (std::size_t k = 0; k < nIn; ++k)
      {
        a[k] = static_cast<double>(p[k * sin[axis]]);
      }
      op(a.data(), b.data());
      for (std::size_t k = 0; k < nOut; ++k)
      {
        q[k * sout[axis]] = static_cast<T>(b[k]);
      }
    }
  });
  return out;
}
} // namespace

namespace
{
/// c on lattice `from` copied into the larger lattice `to` (zero elsewhere).
template <class T>
std::vector<T> Embed(const std::vector<T>& c, const std::array<AxisLattice, 3>& from, const std::array<AxisLattice, 3>& to)
{
  std::vector<T> out(to[0].Count * to[1].Count * to[2].Count, T(0));
  const long long o0 = from[0].First - to[0].First, o1 = from[1].First - to[1].First, o2 = from[2].First - to[2].First;
  if (o0 < 0 || o1 < 0 || o2 < 0)
  {
    throw std::invalid_argument("Embed: the target lattice must contain the source");
  }
  for (std::size_t z = 0; z < from[2].Count; ++z)
    for (std::size_t y = 0; y < from[1].Count; ++y)
      for (std::size_t x = 0; x < from[0].Count; ++x)
        out[(x + o0) + to[0].Count * ((y + o1) + to[1].Count * (z + o2))] =
          c[x + from[0].Count * (y + from[1].Count * z)];
  return out;
}
} // namespace

template <class T>
void Reduce3D(const Level<T>& fine, const std::array<bool, 3>& reduce, const Domain& domain, int degree,
  Level<T>& coarse, const ParallelFor& pf)
{
  const Filters f(degree);
  std::vector<T> cur = fine.Approximation;
  Dims d = fine.Size;
  coarse.First = fine.First;
  coarse.Log2Step = fine.Log2Step;
  coarse.Fraction = fine.Fraction;
  for (int axis = 0; axis < 3; ++axis)
  {
    if (!reduce[axis])
    {
      continue;
    }
    const AxisStep step(f, fine.Axis(axis), domain.Lo[axis], domain.Hi[axis]);
    const std::size_t L = step.Coarse().Count;
    cur = AlongAxis(cur, d, axis, L, [&](const double* a, double* b) { step.Reduce(a, b); }, pf);
    d[axis] = L;
    coarse.First[axis] = step.Coarse().First;
    coarse.Log2Step[axis] = step.Coarse().Log2Step;
    coarse.Fraction[axis] = step.CoarseFraction();
  }
  coarse.Size = d;
  coarse.Approximation = std::move(cur);
}

template <class T>
std::vector<T> Expand3D(const Level<T>& coarse, const std::array<AxisLattice, 3>& target, int degree,
  const ParallelFor& pf)
{
  const Filters f(degree);
  std::vector<T> cur = coarse.Approximation;
  Dims d = coarse.Size;
  for (int axis = 0; axis < 3; ++axis)
  {
    const AxisLattice from = coarse.Axis(axis), to = target[axis];
    if (from.Log2Step == to.Log2Step)
    {
      if (from.First != to.First || from.Count != to.Count)
      {
        throw std::invalid_argument("Expand3D: an axis of the same step must have the same lattice");
      }
      continue;
    }
    if (to.Log2Step + 1 != from.Log2Step)
    {
      throw std::invalid_argument("Expand3D: the target lattice must be one step finer");
    }
    cur = AlongAxis(cur, d, axis, to.Count, [&](const double* a, double* b) { ExpandLine(from, a, to, b, f); }, pf);
    d[axis] = to.Count;
  }
  return cur;
}

int MaximumLevels(const Dims& size)
{
  int levels = 0;
  Dims d = size;
  while (d[0] >= 3 || d[1] >= 3 || d[2] >= 3)
  {
    for (auto& n : d)
    {
      n = ReducedLength(n);
    }
    ++levels;
  }
  return levels;
}

template <class T, class S>
std::vector<Level<T>> Build(const S* samples, const Dims& size, const BuildOptions& options)
{
  const Filters f(options.Degree);
  const std::size_t count = size[0] * size[1] * size[2];
  if (count == 0)
  {
    throw std::invalid_argument("pyramid input is empty");
  }
  const int maxLevels = MaximumLevels(size);
  const int levels = options.Levels < 0 ? maxLevels : std::min(options.Levels, maxLevels);
  auto progress = [&](double p) {
    if (options.Progress && !options.Progress(p))
    {
      throw Aborted();
    }
  };
  const Domain domain = Domain::Of(size, options.Degree);
  std::vector<Level<T>> out(levels + 1);
  out[0].Size = size;
  out[0].Approximation.resize(count);
  for (int a = 0; a < 3; ++a)
  {
    out[0].Fraction[a].assign(size[a], 1.0);
  }
  for (std::size_t i = 0; i < count; ++i)
  {
    out[0].Approximation[i] = static_cast<T>(samples[i]);
  }
  bspline::DirectTransform3D(out[0].Approximation.data(), size, options.Degree, options.Parallel);
  progress(0.5 / (levels + 1));
  Dims nominal = size;
  for (int j = 0; j < levels; ++j)
  {
    Level<T>& fine = out[j];
    Level<T>& coarse = out[j + 1];
    std::array<bool, 3> reduce;
    for (int a = 0; a < 3; ++a)
    {
      reduce[a] = nominal[a] >= 3;
      nominal[a] = ReducedLength(nominal[a]);
    }
    Reduce3D(fine, reduce, domain, options.Degree, coarse, options.Parallel);
    // The residual lives on every fine basis function that meets the domain (on level 0 also the
    // ones next to the samples, where c_0 = 0), so that EXPAND is exact there.
    std::array<AxisLattice, 3> detail = fine.Lattice();
    for (int a = 0; a < 3; ++a)
    {
      if (reduce[a])
      {
        detail[a] = LatticeOnDomain(options.Degree, fine.Log2Step[a], domain.Lo[a], domain.Hi[a]);
      }
      fine.DetailFirst[a] = detail[a].First;
      fine.DetailSize[a] = detail[a].Count;
    }
    if (options.ComputeDetails)
    {
      fine.Detail = Embed(fine.Approximation, fine.Lattice(), detail);
      const std::vector<T> e = Expand3D(coarse, detail, options.Degree, options.Parallel);
      for (std::size_t i = 0; i < e.size(); ++i)
      {
        fine.Detail[i] -= e[i];
      }
    }
    progress((j + 1.5) / (levels + 1));
  }
  progress(1.0);
  return out;
}

template <class T>
double SplineEnergy(const std::vector<T>& c, const std::array<AxisLattice, 3>& lattice, const Domain& domain,
  int degree, const ParallelFor& pf)
{
  // c^T (G_x (x) G_y (x) G_z) c with the Gram matrices of the lattice restricted to D.
  std::vector<double> cur(c.begin(), c.end());
  const Dims size{ { lattice[0].Count, lattice[1].Count, lattice[2].Count } };
  if (cur.size() != size[0] * size[1] * size[2])
  {
    throw std::invalid_argument("SplineEnergy: coefficient count does not match the lattice");
  }
  const std::size_t stride[3] = { 1, size[0], size[0] * size[1] };
  for (int axis = 0; axis < 3; ++axis)
  {
    const AxisGram gram(degree, lattice[axis], domain.Lo[axis], domain.Hi[axis]);
    const std::size_t n = size[axis];
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    const std::size_t lines = size[a1] * size[a2], st = stride[axis];
    const std::size_t chunk = 64, chunks = (lines + chunk - 1) / chunk;
    RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
      std::vector<double> in(n), out(n);
      for (std::size_t line = c0 * chunk; line < std::min(lines, c1 * chunk); ++line)
      {
        double* p = cur.data() + (line % size[a1]) * stride[a1] + (line / size[a1]) * stride[a2];
        for (std::size_t k = 0; k < n; ++k)
          in[k] = p[k * st];
        gram.Apply(in.data(), out.data());
        for (std::size_t k = 0; k < n; ++k)
          p[k * st] = out[k];
      }
    });
  }
  double e = 0;
  for (std::size_t i = 0; i < cur.size(); ++i)
  {
    e += cur[i] * static_cast<double>(c[i]);
  }
  return e;
}

template <class T>
std::vector<T> Reconstruct(const Level<T>& fine, const Level<T>& coarse, int degree)
{
  std::vector<T> e = Expand3D(coarse, fine.DetailLattice(), degree);
  for (std::size_t i = 0; i < e.size() && i < fine.Detail.size(); ++i)
  {
    e[i] += fine.Detail[i];
  }
  return e;
}

#define WSPLAT_INSTANTIATE_T(T)                                                                    \
  template void Reduce3D<T>(                                                                       \
    const Level<T>&, const std::array<bool, 3>&, const Domain&, int, Level<T>&, const ParallelFor&); \
  template std::vector<T> Expand3D<T>(const Level<T>&, const std::array<AxisLattice, 3>&, int, const ParallelFor&); \
  template std::vector<T> Reconstruct<T>(const Level<T>&, const Level<T>&, int);                  \
  template double SplineEnergy<T>(                                                                 \
    const std::vector<T>&, const std::array<AxisLattice, 3>&, const Domain&, int, const ParallelFor&);
WSPLAT_INSTANTIATE_T(float)
WSPLAT_INSTANTIATE_T(double)

#define WSPLAT_INSTANTIATE_TS(T, S)                                                                \
  template std::vector<Level<T>> Build<T, S>(const S*, const Dims&, const BuildOptions&);
#define WSPLAT_INSTANTIATE_S(S)                                                                    \
  WSPLAT_INSTANTIATE_TS(float, S)                                                                  \
  WSPLAT_INSTANTIATE_TS(double, S)
WSPLAT_INSTANTIATE_S(float)
WSPLAT_INSTANTIATE_S(double)
WSPLAT_INSTANTIATE_S(signed char)
WSPLAT_INSTANTIATE_S(char)
WSPLAT_INSTANTIATE_S(unsigned char)
WSPLAT_INSTANTIATE_S(short)
WSPLAT_INSTANTIATE_S(unsigned short)
WSPLAT_INSTANTIATE_S(int)
WSPLAT_INSTANTIATE_S(unsigned int)
WSPLAT_INSTANTIATE_S(long)
WSPLAT_INSTANTIATE_S(unsigned long)
WSPLAT_INSTANTIATE_S(long long)
WSPLAT_INSTANTIATE_S(unsigned long long)

} // namespace pyramid
} // namespace wsplat
