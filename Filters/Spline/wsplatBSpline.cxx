// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBSpline.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace bspline
{
namespace
{
void CheckDegree(int n)
{
  if (n < 0 || n > MaxDegree)
  {
    throw std::invalid_argument("B-spline degree " + std::to_string(n) + " is outside [0, " +
      std::to_string(MaxDegree) + "]");
  }
}

double Binomial(int n, int k)
{
  if (k < 0 || k > n)
  {
    return 0.0;
  }
  double r = 1.0;
  for (int i = 1; i <= k; ++i)
  {
    r = r * (n - k + i) / i;
  }
  return std::round(r);
}

double Factorial(int n)
{
  double r = 1.0;
  for (int i = 2; i <= n; ++i)
  {
    r *= i;
  }
  return r;
}
} // namespace

double Value(int n, double x)
{
  CheckDegree(n);
  const double ax = std::fabs(x);
  const double half = 0.5 * (n + 1);
  if (!(ax < half))
  {
    return (n == 0 && ax == 0.5) ? 0.5 : 0.0;
  }
  if (n == 0)
  {
    return 1.0;
  }
  // Truncated powers from the left end, evaluated at -|x| so that few terms enter.
  const double y = -ax + half;
  double sum = 0.0;
  for (int k = 0; k <= n + 1 && y - k > 0.0; ++k)
  {
    const double term = Binomial(n + 1, k) * std::pow(y - k, n);
    sum += (k & 1) ? -term : term;
  }
  return sum / Factorial(n);
}

double Derivative(int n, double x)
{
  if (n < 1)
  {
    throw std::invalid_argument("beta^0 has no derivative");
  }
  return Value(n - 1, x + 0.5) - Value(n - 1, x - 0.5);
}

double Integral(int n, double x)
{
  CheckDegree(n);
  if (n + 1 > MaxDegree)
  {
    throw std::invalid_argument("Integral needs degree n+1 <= MaxDegree");
  }
  const double half = 0.5 * (n + 1);
  if (x <= -half)
  {
    return 0.0;
  }
  if (x >= half)
  {
    return 1.0;
  }
  if (x > 0.0)
  {
    return 1.0 - Integral(n, -x);
  }
  // int_{-inf}^x beta^n = sum_{k>=0} beta^{n+1}(x - 1/2 - k).
  double sum = 0.0;
  for (int k = 0; k <= n + 2; ++k)
  {
    sum += Value(n + 1, x - 0.5 - k);
  }
  return sum;
}

double FourierTransform(int n, double w)
{
  CheckDegree(n);
  const double h = 0.5 * w;
  const double s = (std::fabs(h) < 1e-8) ? 1.0 - h * h / 6.0 : std::sin(h) / h;
  double p = s; // s^{n+1} by multiplication (std::pow dominated the error models' quadratures)
  for (int k = 0; k < n; ++k)
  {
    p *= s;
  }
  return p;
}

int KernelRadius(int n)
{
  CheckDegree(n);
  return n / 2;
}

std::vector<double> SampledKernel(int n)
{
  CheckDegree(n);
  const int K = n / 2;
  std::vector<double> b(2 * K + 1, 0.0);
  if (n == 0)
  {
    b[0] = 1.0;
    return b;
  }
  // n! 2^n beta^n(k) = sum_i (-1)^i C(n+1,i) (2k + n + 1 - 2i)_+^n, exact in 64-bit integers.
  for (int k = -K; k <= K; ++k)
  {
    std::int64_t sum = 0;
    for (int i = 0; i <= n + 1; ++i)
    {
      const std::int64_t base = 2 * k + n + 1 - 2 * i;
      if (base <= 0)
      {
        continue;
      }
      std::int64_t p = 1;
      for (int e = 0; e < n; ++e)
      {
        p *= base;
      }
      const std::int64_t term = static_cast<std::int64_t>(Binomial(n + 1, i)) * p;
      sum += (i & 1) ? -term : term;
    }
    b[k + K] = static_cast<double>(sum) / (Factorial(n) * std::ldexp(1.0, n));
  }
  return b;
}

double SampledKernelFourier(int n, double w)
{
  CheckDegree(n);
  // The kernels of every degree, computed once (static initialisation is thread-safe).
  static const std::vector<std::vector<double>> kernels = [] {
    std::vector<std::vector<double>> k;
    for (int d = 0; d <= MaxDegree; ++d)
      k.push_back(SampledKernel(d));
    return k;
  }();
  const std::vector<double>& b = kernels[static_cast<std::size_t>(n)];
  const int K = n / 2;
  double s = b[K];
  // cos(k w) by the Chebyshev recurrence cos(k w) = 2 cos(w) cos((k-1) w) - cos((k-2) w).
  const double c1 = std::cos(w);
  double previous = 1.0, current = c1;
  for (int k = 1; k <= K; ++k)
  {
    s += 2.0 * b[K + k] * current;
    const double next = 2.0 * c1 * current - previous;
    previous = current;
    current = next;
  }
  return s;
}

namespace
{
std::vector<double> FindPoles(int n)
{
  const int K = n / 2;
  std::vector<double> poles;
  if (K == 0)
  {
    return poles;
  }
  const std::vector<double> b = SampledKernel(n);
  // B(z) = b0 + sum_k bk (z^k + z^-k) = Q(y), y = z + 1/z; z^k + z^-k = p_k(y),
  // p_0 = 2, p_1 = y, p_{k+1} = y p_k - p_{k-1}. The roots of Q are real and < -2.
  auto Q = [&](long double y) {
    long double pkm1 = 2.0L, pk = y, q = b[K];
    for (int k = 1; k <= K; ++k)
    {
      q += b[K + k] * pk;
      const long double next = y * pk - pkm1;
      pkm1 = pk;
      pk = next;
    }
    return q;
  };
  // Bracket sign changes on a log-spaced grid of |y| in (2, 1e9), then bisect.
  // (3000 points, 200 a decade: the roots of degrees <= 11 lie at least a decade apart.)
  const int samples = 3000;
  const long double ratio = std::pow(10.0L, 15.0L / samples);
  long double offset = 1e-6L;
  long double prevY = -2.0L, prevQ = Q(prevY);
  for (int i = 1; i <= samples && static_cast<int>(poles.size()) < K; ++i)
  {
    offset *= ratio;
    const long double y = -2.0L - offset;
    const long double q = Q(y);
    if ((q < 0) != (prevQ < 0))
    {
      long double lo = prevY, hi = y; // Q(lo), Q(hi) of opposite signs
      const bool loNeg = prevQ < 0;
      for (int it = 0; it < 200; ++it)
      {
        const long double mid = 0.5L * (lo + hi);
        if ((Q(mid) < 0) == loNeg)
        {
          lo = mid;
        }
        else
        {
          hi = mid;
        }
      }
      const long double yr = 0.5L * (lo + hi);
      // |z| < 1 root of z + 1/z = y, written without cancellation.
      long double z = 2.0L / (yr - std::sqrt(yr * yr - 4.0L));
      // Newton polish on z^K B(z).
      for (int it = 0; it < 4; ++it)
      {
        long double f = 0, df = 0;
        for (int k = -K; k <= K; ++k)
        {
          const long double zk = std::pow(z, static_cast<long double>(k + K));
          f += b[K + k] * zk;
          if (k + K > 0)
          {
            df += b[K + k] * (k + K) * std::pow(z, static_cast<long double>(k + K - 1));
          }
        }
        if (df != 0)
        {
          z -= f / df;
        }
      }
      poles.push_back(static_cast<double>(z));
    }
    prevY = y;
    prevQ = q;
  }
  if (static_cast<int>(poles.size()) != K)
  {
    throw std::runtime_error("B-spline pole search failed for degree " + std::to_string(n));
  }
  std::sort(poles.begin(), poles.end(), [](double a, double c) { return std::fabs(a) > std::fabs(c); });
  return poles;
}
} // namespace

std::vector<double> Poles(int n)
{
  // Found numerically (a root search of a fraction of a millisecond): once per degree, then shared.
  CheckDegree(n);
  static std::mutex mutex;
  static std::map<int, std::vector<double>> cache;
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(n);
    if (it != cache.end())
    {
      return it->second;
    }
  }
  std::vector<double> poles = FindPoles(n);
  std::lock_guard<std::mutex> lock(mutex);
  return cache.emplace(n, poles).first->second;
}

std::vector<double> TwoScaleFilter(int n)
{
  CheckDegree(n);
  if (n % 2 == 0)
  {
    throw std::invalid_argument("TwoScaleFilter is defined here for odd degrees only");
  }
  const int R = (n + 1) / 2;
  std::vector<double> u(2 * R + 1);
  for (int k = -R; k <= R; ++k)
  {
    u[k + R] = Binomial(n + 1, k + R) / std::ldexp(1.0, n);
  }
  return u;
}

void DirectTransformLine(double* c, std::size_t n, const std::vector<double>& poles)
{
  if (n < 2 || poles.empty())
  {
    return; // a single sample: the mirrored signal is constant and sum_k b(k) = 1
  }
  double lambda = 1.0;
  for (double z : poles)
  {
    lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  }
  for (std::size_t k = 0; k < n; ++k)
  {
    c[k] *= lambda;
  }
  const std::size_t period = 2 * n - 2;
  for (double z : poles)
  {
    // Causal start: c+(0) = sum_{k>=0} z^k s~(k) over the mirrored, (2n-2)-periodic signal.
    const std::size_t horizon =
      static_cast<std::size_t>(std::ceil(std::log(1e-19) / std::log(std::fabs(z))));
    double sum = 0.0, zk = 1.0;
    if (horizon < period)
    {
      for (std::size_t k = 0; k <= horizon; ++k, zk *= z)
      {
        const std::size_t m = k < n ? k : period - k;
        sum += zk * c[m];
      }
    }
    else
    {
      for (std::size_t k = 0; k < period; ++k, zk *= z)
      {
        const std::size_t m = k < n ? k : period - k;
        sum += zk * c[m];
      }
      sum /= (1.0 - zk); // zk = z^period
    }
    c[0] = sum;
    for (std::size_t k = 1; k < n; ++k)
    {
      c[k] += z * c[k - 1];
    }
    // Anti-causal start for mirror boundaries (Unser 1999, eq. (A.9)).
    c[n - 1] = (z / (z * z - 1.0)) * (c[n - 1] + z * c[n - 2]);
    for (std::size_t k = n - 1; k-- > 0;)
    {
      c[k] = z * (c[k + 1] - c[k]);
    }
  }
}

void DirectTransformLineTransposed(double* c, std::size_t n, const std::vector<double>& poles)
{
  if (n < 2 || poles.empty())
  {
    return;
  }
  c[0] *= 2.0;
  c[n - 1] *= 2.0;
  DirectTransformLine(c, n, poles);
  c[0] *= 0.5;
  c[n - 1] *= 0.5;
}

void DirectTransformLines(double* c, std::size_t n, std::size_t W, const std::vector<double>& poles)
{
  if (n < 2 || poles.empty())
  {
    return;
  }
  double lambda = 1.0;
  for (double z : poles)
  {
    lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  }
  for (std::size_t i = 0; i < n * W; ++i)
  {
    c[i] *= lambda;
  }
  const std::size_t period = 2 * n - 2;
  std::vector<double> sum(W);
  for (double z : poles)
  {
    const std::size_t horizon =
      static_cast<std::size_t>(std::ceil(std::log(1e-19) / std::log(std::fabs(z))));
    std::fill(sum.begin(), sum.end(), 0.0);
    double zk = 1.0;
    const std::size_t terms = horizon < period ? horizon + 1 : period;
    for (std::size_t k = 0; k < terms; ++k, zk *= z)
    {
      const double* cm = c + (k < n ? k : period - k) * W;
      for (std::size_t w = 0; w < W; ++w)
        sum[w] += zk * cm[w];
    }
    if (!(horizon < period))
    {
      for (std::size_t w = 0; w < W; ++w)
        sum[w] /= (1.0 - zk); // zk = z^period
    }
    std::copy(sum.begin(), sum.end(), c);
    for (std::size_t k = 1; k < n; ++k)
    {
      double* ck = c + k * W;
      const double* cp = ck - W;
      for (std::size_t w = 0; w < W; ++w)
        ck[w] += z * cp[w];
    }
    // Anti-causal start for mirror boundaries (Unser 1999, eq. (A.9)).
    double* last = c + (n - 1) * W;
    for (std::size_t w = 0; w < W; ++w)
      last[w] = (z / (z * z - 1.0)) * (last[w] + z * last[w - W]);
    for (std::size_t k = n - 1; k-- > 0;)
    {
      double* ck = c + k * W;
      const double* cn = ck + W;
      for (std::size_t w = 0; w < W; ++w)
        ck[w] = z * (cn[w] - ck[w]);
    }
  }
}

template <class T>
void DirectTransform3DPoles(
  T* data, const std::array<std::size_t, 3>& dims, const std::vector<double>& poles, const ParallelFor& pf)
{
  if (poles.empty())
  {
    return;
  }
  const std::size_t stride[3] = { 1, dims[0], dims[0] * dims[1] };
  for (int axis = 0; axis < 3; ++axis)
  {
    const std::size_t n = dims[axis];
    if (n < 2)
    {
      continue;
    }
    // Neighbouring lines start at neighbouring addresses (x fastest unless the lines run along x).
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
    const std::size_t lines = dims[a1] * dims[a2];
    if (axis != 0)
    {
      // Lines across x: tiles of `lanes` neighbouring lines filtered together, so that every read
      // and write is a run along x.
      const std::size_t lanes = 16, nx = dims[0], tilesX = (nx + lanes - 1) / lanes;
      const std::size_t s = stride[axis], other = dims[a2];
      RunParallel(pf, tilesX * other, [&](std::size_t t0, std::size_t t1) {
        std::vector<double> buf(n * lanes);
        for (std::size_t tile = t0; tile < t1; ++tile)
        {
          const std::size_t x0 = (tile % tilesX) * lanes, W = std::min(lanes, nx - x0);
          T* p = data + x0 + (tile / tilesX) * stride[a2];
          bool any = false;
          for (std::size_t k = 0; k < n; ++k)
            for (std::size_t w = 0; w < W; ++w)
            {
              buf[k * W + w] = static_cast<double>(p[k * s + w]);
              any = any || buf[k * W + w] != 0.0;
            }
          if (!any)
            continue; // zero lines stay zero
          DirectTransformLines(buf.data(), n, W, poles);
          for (std::size_t k = 0; k < n; ++k)
            for (std::size_t w = 0; w < W; ++w)
              p[k * s + w] = static_cast<T>(buf[k * W + w]);
        }
      });
      continue;
    }
    const std::size_t chunk = 64;
    const std::size_t chunks = (lines + chunk - 1) / chunk;
    RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
      std::vector<double> buf(n);
      for (std::size_t line = c0 * chunk; line < std::min(lines, c1 * chunk); ++line)
      {
        const std::size_t i1 = line % dims[a1], i2 = line / dims[a1];
        T* p = data + i1 * stride[a1] + i2 * stride[a2];
        const std::size_t s = stride[axis];
        bool any = false;
        for (std::size_t k = 0; k < n; ++k)
        {
          buf[k] = static_cast<double>(p[k * s]);
          any = any || buf[k] != 0.0;
        }
        if (!any)
        {
          continue; // a zero line stays zero (air around an object, the ghosts of a brick)
        }
        DirectTransformLine(buf.data(), n, poles);
        for (std::size_t k = 0; k < n; ++k)
        {
          p[k * s] = static_cast<T>(buf[k]);
        }
      }
    });
  }
}

template <class T>
void DirectTransform3D(T* data, const std::array<std::size_t, 3>& dims, int degree, const ParallelFor& pf)
{
  DirectTransform3DPoles(data, dims, Poles(degree), pf);
}

template void DirectTransform3D<float>(float*, const std::array<std::size_t, 3>&, int, const ParallelFor&);
template void DirectTransform3D<double>(double*, const std::array<std::size_t, 3>&, int, const ParallelFor&);
template void DirectTransform3DPoles<float>(
  float*, const std::array<std::size_t, 3>&, const std::vector<double>&, const ParallelFor&);
template void DirectTransform3DPoles<double>(
  double*, const std::array<std::size_t, 3>&, const std::vector<double>&, const ParallelFor&);

} // namespace bspline
} // namespace wsplat
