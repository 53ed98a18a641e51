// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatLineKernels.h"

#include "wsplatBSpline.h"
#include "wsplatMath.h"
#include "wsplatSplat.h"

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <tuple>
#include <stdexcept>

namespace wsplat
{
namespace
{
constexpr int MaxGaussNodes = 64;

GaussLegendreRule BuildRule(int n)
{
  // Newton's iteration on the Legendre polynomial P_n from the asymptotic guess of each root.
  GaussLegendreRule r;
  r.X.resize(n);
  r.W.resize(n);
  for (int i = 0; i < (n + 1) / 2; ++i)
  {
    double x = std::cos(Pi * (i + 0.75) / (n + 0.5));
    double dp = 1.0;
    for (int it = 0; it < 100; ++it)
    {
      double p0 = 1.0, p1 = x;
      for (int k = 2; k <= n; ++k)
      {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1)
      {
        p0 = 1.0;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-16)
      {
        break;
      }
    }
    // Recompute the derivative at the converged root for the weight.
    double p0 = 1.0, p1 = x;
    for (int k = 2; k <= n; ++k)
    {
      const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
      p0 = p1;
      p1 = p2;
    }
    dp = n == 1 ? 1.0 : n * (x * p1 - p0) / (x * x - 1.0);
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    r.X[i] = -x;
    r.X[n - 1 - i] = x;
    r.W[i] = r.W[n - 1 - i] = w;
  }
  if (n % 2 == 1)
  {
    r.X[n / 2] = 0.0; // the middle root, exactly
  }
  return r;
}

/// floor(x) for |x| < 2^31 without a libm call.
inline int FloorInt(double x)
{
  const int i = static_cast<int>(x);
  return i - (x < static_cast<double>(i) ? 1 : 0);
}

double BSplineValue(int n, double x)
{
  return n <= 3 ? FastBSpline(n, x) : bspline::Value(n, x);
}
} // namespace

const GaussLegendreRule& GaussLegendre(int n)
{
  if (n < 1 || n > MaxGaussNodes)
  {
    throw std::invalid_argument("Gauss-Legendre rules have 1 to 64 nodes");
  }
  // Each rule is built on its first use (once, thread-safe), then read-only.
  static GaussLegendreRule rules[MaxGaussNodes + 1];
  static std::once_flag built[MaxGaussNodes + 1];
  std::call_once(built[n], [n] { rules[n] = BuildRule(n); });
  return rules[n];
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(WSPLAT_NO_TARGET_CLONES)
#define WSPLAT_LINE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define WSPLAT_LINE_CLONES
#endif

WSPLAT_LINE_CLONES
void UniformPiecewisePolynomial::EvaluateSteps(double x0, int count, int lattice, double* out) const
{
  const int D = static_cast<int>(this->Density) / lattice; // pieces per step
  const double y0 = (x0 - this->Begin) * this->Density;
  int i0 = static_cast<int>(y0);
  i0 -= y0 < static_cast<double>(i0) ? 1 : 0; // floor
  const double fy = static_cast<double>(i0);
  const double s = 2.0 * (y0 - fy) - 1.0;
  // Points whose piece lies inside the support (the others are 0).
  int k0 = 0, k1 = count;
  while (k0 < k1 && (i0 + k0 * D < 0 || (i0 + k0 * D == 0 && y0 + k0 * D <= 0.0)))
  {
    out[k0++] = 0.0;
  }
  while (k1 > k0 && i0 + (k1 - 1) * D >= this->Pieces)
  {
    out[--k1] = 0.0;
  }
  const int n = k1 - k0;
  if (n <= 0)
  {
    return;
  }
  const std::size_t P = this->Stride;
  const double* c = this->Coefficients.data() + i0 + k0 * D;
  if (D == 1)
  {
    // Consecutive pieces: contiguous coefficients (the zero slack after the last piece keeps the
    // reads of a partial block in bounds); the recurrence runs across 16 points in registers.
    constexpr int B = 16;
    for (int first = 0; first < n; first += B)
    {
      const double* cf = c + first;
      double b1[B], b2[B];
      for (int q = 0; q < B; ++q)
      {
        b1[q] = 0.0;
        b2[q] = 0.0;
      }
      for (int k = this->Degree; k >= 1; --k)
      {
        const double* ck = cf + k * P;
        for (int q = 0; q < B; ++q)
        {
          const double b = ck[q] + 2.0 * s * b1[q] - b2[q];
          b2[q] = b1[q];
          b1[q] = b;
        }
      }
      const int m = std::min(B, n - first);
      for (int q = 0; q < m; ++q)
      {
        out[k0 + first + q] = cf[q] + s * b1[q] - b2[q];
      }
    }
    return;
  }
  for (int j = 0; j < n; ++j)
  {
    const double* cj = c + j * D;
    double u1 = 0.0, u2 = 0.0;
    for (int k = this->Degree; k >= 1; --k)
    {
      const double b = cj[k * P] + 2.0 * s * u1 - u2;
      u2 = u1;
      u1 = b;
    }
    out[k0 + j] = cj[0] + s * u1 - u2;
  }
}

void UniformPiecewisePolynomial::Solve(int degree, const double* f, double* c)
{
  if (degree == 0)
  {
    c[0] = f[0];
    return;
  }
  // Discrete Chebyshev transform on the Lobatto points (exact for degree <= D).
  const int D = degree;
  for (int j = 0; j <= D; ++j)
  {
    double s = 0.0;
    for (int k = 0; k <= D; ++k)
    {
      const double w = (k == 0 || k == D) ? 0.5 : 1.0;
      s += w * f[k] * std::cos(Pi * j * k / D);
    }
    c[j] = (j == 0 || j == D ? 1.0 : 2.0) * s / D;
  }
}

UniformPiecewisePolynomial ScaledBSpline(int n, int p, int m)
{
  if (n < 0 || n > bspline::MaxDegree || p < 1 || m < 1)
  {
    throw std::invalid_argument("ScaledBSpline: degree in [0, 11], p and m >= 1");
  }
  const double h = static_cast<double>(p) / m;
  // Knots at (i - (n+1)/2) m / p: on the lattice Begin + k / p.
  const double begin = -0.5 * (n + 1) * m / p;
  return UniformPiecewisePolynomial::Fit(begin, p, (n + 1) * m, n,
    [&](double x) { return h * BSplineValue(n, h * x); });
}

double ScaledCorrelationDirect(int n, int g, double h, double e)
{
  // Integrand h beta^n(h u) beta^g(e - u): a polynomial of degree n + g between the knots of both.
  const double ra = 0.5 * (n + 1) / h, rb = 0.5 * (g + 1);
  const double lo = std::max(-ra, e - rb), hi = std::min(ra, e + rb);
  if (!(lo < hi))
  {
    return 0.0;
  }
  std::vector<double> br = { lo, hi };
  for (int i = 0; i <= n + 1; ++i)
  {
    const double u = (i - 0.5 * (n + 1)) / h;
    if (u > lo && u < hi)
      br.push_back(u);
  }
  for (int j = 0; j <= g + 1; ++j)
  {
    const double u = e - (j - 0.5 * (g + 1));
    if (u > lo && u < hi)
      br.push_back(u);
  }
  std::sort(br.begin(), br.end());
  const GaussLegendreRule& G = GaussLegendre(std::max(1, (n + g + 2) / 2));
  double sum = 0.0;
  for (std::size_t b = 0; b + 1 < br.size(); ++b)
  {
    const double c = 0.5 * (br[b] + br[b + 1]), r = 0.5 * (br[b + 1] - br[b]);
    if (!(r > 0.0))
      continue;
    double piece = 0.0;
    for (std::size_t k = 0; k < G.X.size(); ++k)
    {
      const double u = c + r * G.X[k];
      piece += G.W[k] * h * bspline::Value(n, h * u) * bspline::Value(g, e - u);
    }
    sum += r * piece;
  }
  return sum;
}

namespace
{
/// A piecewise polynomial on the lattice x = Begin + (i + t) Step, t in [0, 1), monomials in t.
struct MonomialPieces
{
  double Begin = 0, Step = 1;
  int Degree = 0;
  std::vector<std::vector<double>> Pieces; // Pieces[i][k]: coefficient of t^k

  double Evaluate(double x) const
  {
    const double y = (x - this->Begin) / this->Step;
    if (!(y >= 0.0) || !(y < static_cast<double>(this->Pieces.size())))
      return 0.0;
    const std::size_t i = static_cast<std::size_t>(y);
    const double t = y - static_cast<double>(i);
    const std::vector<double>& c = this->Pieces[i];
    double v = 0.0;
    for (std::size_t k = c.size(); k-- > 0;)
      v = v * t + c[k];
    return v;
  }

  /// Convolution with the centred unit box, (f * box)(x) = A(x + 1/2) - A(x - 1/2) with A the
  /// antiderivative; half = 1/2 must be `shift` pieces.
  MonomialPieces ConvolveBox(int shift) const
  {
    const std::size_t n = this->Pieces.size();
    // Antiderivative pieces A_i(t) = C_i + Step int_0^t f_i, degree + 1.
    std::vector<std::vector<double>> A(n, std::vector<double>(this->Degree + 2, 0.0));
    double C = 0.0;
    for (std::size_t i = 0; i < n; ++i)
    {
      A[i][0] = C;
      for (int k = 0; k <= this->Degree; ++k)
        A[i][k + 1] = this->Step * this->Pieces[i][k] / (k + 1);
      double end = 0.0;
      for (double c : A[i])
        end += c; // A_i(1)
      C = end;
    }
    const double total = C;
    // A outside the support: 0 on the left, the total on the right.
    auto antiderivative = [&](long long i, std::vector<double>& out) {
      std::fill(out.begin(), out.end(), 0.0);
      if (i >= static_cast<long long>(n))
        out[0] = total;
      else if (i >= 0)
        out = A[static_cast<std::size_t>(i)];
    };
    MonomialPieces r;
    r.Step = this->Step;
    r.Begin = this->Begin - shift * this->Step;
    r.Degree = this->Degree + 1;
    r.Pieces.assign(n + 2 * shift, std::vector<double>(r.Degree + 1, 0.0));
    std::vector<double> hi(r.Degree + 1), lo(r.Degree + 1);
    for (std::size_t i = 0; i < r.Pieces.size(); ++i)
    {
      // Output piece i starts at r.Begin + i Step: x + 1/2 lies in input piece i, x - 1/2 in i - 2 shift.
      antiderivative(static_cast<long long>(i), hi);
      antiderivative(static_cast<long long>(i) - 2 * shift, lo);
      for (int k = 0; k <= r.Degree; ++k)
        r.Pieces[i][k] = hi[k] - lo[k];
    }
    return r;
  }
};

/// beta^0(x) on the lattice of step 1 / (2 s) (2 s pieces of 1 on [-1/2, 1/2)).
MonomialPieces Box(int s)
{
  MonomialPieces b;
  b.Step = 0.5 / s;
  b.Begin = -0.5;
  b.Degree = 0;
  b.Pieces.assign(2 * s, std::vector<double>(1, 1.0));
  return b;
}
} // namespace

UniformPiecewisePolynomial ScaledCorrelation(int n, int g, int p, int m)
{
  if (n < 0 || n > bspline::MaxDegree || g < 0 || g > bspline::MaxDegree || p < 1 || m < 1)
  {
    throw std::invalid_argument("ScaledCorrelation: degrees in [0, 11], p and m >= 1");
  }
  const double h = static_cast<double>(p) / m;
  // Exactly, by repeated box convolutions of piecewise polynomials on a lattice fine enough for
  // every shift: beta^n in y = h x on the lattice 1 / (2 m) (that is 1 / (2 p) in x), scaled to
  // h beta^n(h x), then convolved with g + 1 unit boxes in x.
  MonomialPieces f = Box(m);
  for (int k = 0; k < n; ++k)
  {
    f = f.ConvolveBox(m);
  }
  f.Begin /= h;
  f.Step /= h;
  for (auto& piece : f.Pieces)
    for (double& c : piece)
      c *= h;
  for (int k = 0; k <= g; ++k)
  {
    f = f.ConvolveBox(p);
  }
  // Knots at -R + (i m + j p) / p: on the lattice -R + k / p, k = 0..(n+1) m + (g+1) p.
  const double R = 0.5 * (n + 1) * m / p + 0.5 * (g + 1);
  return UniformPiecewisePolynomial::Fit(-R, p, (n + 1) * m + (g + 1) * p, n + g + 1,
    [&](double e) { return f.Evaluate(e); });
}

namespace
{
template <class Make>
const UniformPiecewisePolynomial& Cached(int kind, int n, int g, int p, int m, Make make)
{
  static std::mutex lock;
  static std::map<std::tuple<int, int, int, int, int>, std::unique_ptr<UniformPiecewisePolynomial>> cache;
  const auto key = std::make_tuple(kind, n, g, p, m);
  {
    std::lock_guard<std::mutex> guard(lock);
    auto it = cache.find(key);
    if (it != cache.end())
    {
      return *it->second;
    }
  }
  std::unique_ptr<UniformPiecewisePolynomial> made(new UniformPiecewisePolynomial(make()));
  std::lock_guard<std::mutex> guard(lock);
  auto it = cache.emplace(key, std::move(made)).first; // another thread's copy wins: same values
  return *it->second;
}
} // namespace

const UniformPiecewisePolynomial& CachedScaledBSpline(int n, int p, int m)
{
  return Cached(0, n, 0, p, m, [&] { return ScaledBSpline(n, p, m); });
}

const UniformPiecewisePolynomial& CachedScaledCorrelation(int n, int g, int p, int m)
{
  return Cached(1, n, g, p, m, [&] { return ScaledCorrelation(n, g, p, m); });
}

namespace
{
/// out[j][i] += scale v[j] u[i] (rows of `stride`).
WSPLAT_LINE_CLONES
void AddOuterProduct(const double* u, int nu, const double* v, int nv, double scale, double* out, int stride)
{
  for (int j = 0; j < nv; ++j)
  {
    const double w = scale * v[j];
    double* row = out + static_cast<std::size_t>(j) * stride;
    for (int i = 0; i < nu; ++i)
    {
      row[i] += w * u[i];
    }
  }
}
} // namespace

void AccumulateLineIntegral(int N, const UniformPiecewisePolynomial& K1, const UniformPiecewisePolynomial& K2,
  double c1, double c2, double phi1, double phi2, int first1, int count1, int first2, int count2, double scale,
  double* out, int lattice1, int lattice2)
{
  if (count1 <= 0 || count2 <= 0)
  {
    return;
  }
  const int d1 = static_cast<int>(K1.GetDensity()), d2 = static_cast<int>(K2.GetDensity());
  if (lattice1 < 1 || lattice2 < 1 || d1 % lattice1 != 0 || d2 % lattice2 != 0)
  {
    throw std::invalid_argument("AccumulateLineIntegral: the lattice density must divide the knot density");
  }
  const double L1 = lattice1, L2 = lattice2;
  const double wHalf = 0.5 * (N + 1);
  // Breakpoints in w: the knots of beta^N, and where x_a - w c_a crosses a knot of K_a for some
  // lattice point x_a = l / L_a - phi_a. The knots of K_a lie at Begin_a + k / D_a with an integer
  // density D_a that L_a divides, so over all integers l the crossings are
  // w = (j / D_a - phi_a - Begin_a) / c_a, j integer.
  std::vector<double> br;
  br.reserve(64);
  for (int i = 0; i <= N + 1; ++i)
  {
    br.push_back(i - wHalf);
  }
  auto crossings = [&](const UniformPiecewisePolynomial& K, double c, double phi) {
    if (c == 0.0)
    {
      return;
    }
    const double D = K.GetDensity();
    const double a = (phi + K.GetBegin() - wHalf * std::fabs(c)) * D;
    const double b = (phi + K.GetBegin() + wHalf * std::fabs(c)) * D;
    for (double j = std::floor(a) + 1; j < b; j += 1.0)
    {
      br.push_back((j / D - phi - K.GetBegin()) / c);
    }
  };
  crossings(K1, c1, phi1);
  crossings(K2, c2, phi2);
  std::sort(br.begin(), br.end());
  const int degree = N + K1.GetDegree() + K2.GetDegree();
  const GaussLegendreRule& G = GaussLegendre(std::max(1, (degree + 2) / 2));
  std::vector<double> k1(count1), k2(count2);
  const double end1 = first1 + count1 - 1, end2 = first2 + count2 - 1;
  for (std::size_t b = 0; b + 1 < br.size(); ++b)
  {
    const double lo = std::max(br[b], -wHalf), hi = std::min(br[b + 1], wHalf);
    const double c = 0.5 * (lo + hi), r = 0.5 * (hi - lo);
    if (!(r > 0.0))
    {
      continue;
    }
    for (std::size_t g = 0; g < G.X.size(); ++g)
    {
      const double w = c + r * G.X[g];
      const double weight = scale * r * G.W[g] * BSplineValue(N, w);
      if (weight == 0.0)
      {
        continue;
      }
      // Lattice points where K_a(l / L_a - phi_a - w c_a) can be nonzero.
      const double s1 = phi1 + w * c1, s2 = phi2 + w * c2;
      const int a0 = std::max(first1, FloorInt(L1 * (s1 + K1.GetBegin())) + 1);
      const int a1 = std::min(static_cast<int>(end1), -FloorInt(-L1 * (s1 + K1.GetEnd())) - 1);
      const int b0 = std::max(first2, FloorInt(L2 * (s2 + K2.GetBegin())) + 1);
      const int b1 = std::min(static_cast<int>(end2), -FloorInt(-L2 * (s2 + K2.GetEnd())) - 1);
      if (a0 > a1 || b0 > b1)
      {
        continue;
      }
      K1.EvaluateSteps(a0 / L1 - s1, a1 - a0 + 1, lattice1, k1.data());
      K2.EvaluateSteps(b0 / L2 - s2, b1 - b0 + 1, lattice2, k2.data());
      AddOuterProduct(k1.data(), a1 - a0 + 1, k2.data(), b1 - b0 + 1, weight,
        out + static_cast<std::size_t>(b0 - first2) * count1 + (a0 - first1), count1);
    }
  }
}

double LineIntegral(int N, const UniformPiecewisePolynomial& K1, const UniformPiecewisePolynomial& K2, double c1,
  double c2, double x1, double x2)
{
  double v = 0.0;
  AccumulateLineIntegral(N, K1, K2, c1, c2, -x1, -x2, 0, 1, 0, 1, 1.0, &v);
  return v;
}
} // namespace wsplat
