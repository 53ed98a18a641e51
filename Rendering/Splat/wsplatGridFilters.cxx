// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatGridFilters.h"

#include "wsplatBSpline.h"
#include "wsplatSplat.h"
#include "wsplatSplineWeights.h"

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

void SplineToScreen(const Grid2D& g, int n, double u0, double v0, double pixelU, double pixelV, int width, int height,
  float* out, const ParallelFor& pf)
{
  // Per-pixel first node and weights along each axis.
  const detail::ScreenWeights weights = detail::ScreenWeightsOf(g, n, u0, v0, pixelU, pixelV, width, height);
  const int taps = weights.Taps;
  const std::vector<int>&fu = weights.FirstU, &fv = weights.FirstV;
  const std::vector<double>&wu = weights.WeightU, &wv = weights.WeightV;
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

namespace
{
using detail::FloorInt;
using detail::SplineWeights;

/// The grid spline of degree N at grid coordinates (x, y), nodes beyond the grid taken as zero.
template <int N>
double SplineAt(const Grid2D& g, double x, double y)
{
  double wu[N + 1], wv[N + 1];
  const int lu = SplineWeights<N>(x, wu), lv = SplineWeights<N>(y, wv);
  double s = 0.0;
  for (int b = 0; b <= N; ++b)
  {
    const int m = lv + b;
    if (m < 0 || m >= g.Nv)
      continue;
    double r = 0.0;
    for (int a = 0; a <= N; ++a)
    {
      const int l = lu + a;
      if (l >= 0 && l < g.Nu)
        r += wu[a] * g.Values[static_cast<std::size_t>(m) * g.Nu + l];
    }
    s += wv[b] * r;
  }
  return s;
}

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(WSPLAT_NO_TARGET_CLONES)
#define WSPLAT_AFFINE_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define WSPLAT_AFFINE_CLONES
#endif

/// The cubic B-spline weights of point (x, y) into lane k of blocks of 8, and its first nodes.
__attribute__((always_inline)) inline void CubicWeights(double x, double y, double (*wu)[8], double (*wv)[8], int* lu,
  int* lv, int k)
{
  const int fx = static_cast<int>(x) - (x < static_cast<int>(x) ? 1 : 0);
  const int fy = static_cast<int>(y) - (y < static_cast<int>(y) ? 1 : 0);
  const double t = x - fx, q = y - fy;
  const double t2 = t * t, t3 = t2 * t, q2 = q * q, q3 = q2 * q;
  wu[0][k] = (1 - t) * (1 - t) * (1 - t) * (1.0 / 6.0);
  wu[1][k] = (4.0 - 6.0 * t2 + 3.0 * t3) * (1.0 / 6.0);
  wu[2][k] = (1.0 + 3.0 * (t + t2 - t3)) * (1.0 / 6.0);
  wu[3][k] = t3 * (1.0 / 6.0);
  wv[0][k] = (1 - q) * (1 - q) * (1 - q) * (1.0 / 6.0);
  wv[1][k] = (4.0 - 6.0 * q2 + 3.0 * q3) * (1.0 / 6.0);
  wv[2][k] = (1.0 + 3.0 * (q + q2 - q3)) * (1.0 / 6.0);
  wv[3][k] = q3 * (1.0 / 6.0);
  lu[k] = fx - 1;
  lv[k] = fy - 1;
}

/// The 16 taps of lane k: sum_b wv[b] sum_a wu[a] c(lv + b, lu + a).
__attribute__((always_inline)) inline double CubicTaps(const double* c, int nu, const double (*wu)[8],
  const double (*wv)[8], const int* lu, const int* lv, int k)
{
  const double* p = c + static_cast<std::ptrdiff_t>(lv[k]) * nu + lu[k];
  double s = 0.0;
  for (int b = 0; b < 4; ++b, p += nu)
  {
    s += wv[b][k] * (wu[0][k] * p[0] + wu[1][k] * p[1] + wu[2][k] * p[2] + wu[3][k] * p[3]);
  }
  return s;
}

/// The cubic interior case of a pixel row, blocks of 8 pixels: weights computed side by side (SIMD),
/// then 16 taps per pixel. Pixels whose taps leave the grid are left to the generic loop (flag 0).
WSPLAT_AFFINE_CLONES
void CubicRowBlocks(const double* c, int nu, int nv, double zu, double zv, double du, double dv, int width,
  float* dst, unsigned char* done)
{
  constexpr int B = 8;
  for (int i0 = 0; i0 + B <= width; i0 += B)
  {
    double wu[4][B], wv[4][B];
    int lu[B], lv[B];
    bool inside = true;
    for (int k = 0; k < B; ++k)
    {
      const double x = zu + (i0 + k) * du, y = zv + (i0 + k) * dv;
      CubicWeights(x, y, wu, wv, lu, lv, k);
      inside = inside && x > 1.0 && x < nu - 3.0 && y > 1.0 && y < nv - 3.0;
    }
    if (!inside)
    {
      continue;
    }
    for (int k = 0; k < B; ++k)
    {
      dst[i0 + k] = static_cast<float>(CubicTaps(c, nu, wu, wv, lu, lv, k));
      done[i0 + k] = 1;
    }
  }
}

/// Pixels i of a row whose grid position z + i dz lies in (lo, hi) for both axes: [first, end).
void RowRange(double zu, double zv, double du, double dv, double lo, double hiU, double hiV, int width, int& first, int& end)
{
  double a = 0, b = width;
  const double z[2] = { zu, zv }, d[2] = { du, dv }, hi[2] = { hiU, hiV };
  for (int k = 0; k < 2; ++k)
  {
    if (d[k] == 0)
    {
      if (!(z[k] > lo && z[k] < hi[k]))
        b = a;
      continue;
    }
    const double t0 = (lo - z[k]) / d[k], t1 = (hi[k] - z[k]) / d[k];
    a = std::max(a, std::min(t0, t1));
    b = std::min(b, std::max(t0, t1));
  }
  // One pixel of slack on each side: the per-pixel tests below decide exactly.
  first = b > a ? static_cast<int>(std::max(0.0, std::floor(a) - 1)) : 0;
  end = b > a ? static_cast<int>(std::min<double>(width, std::ceil(b) + 1)) : 0;
}

template <int N>
void AffineRowInside(const Grid2D& g, double zu, double zv, double du, double dv, int width, float* dst);

/// One pixel row of SplineToScreenAffine for grid degree N: pixels no grid node reaches are 0, the
/// others are evaluated.
template <int N>
void AffineRow(const Grid2D& g, double zu, double zv, double du, double dv, int width, float* dst)
{
  const double reach = 0.5 * (N + 1);
  int first = 0, end = 0;
  RowRange(zu, zv, du, dv, -reach, g.Nu - 1 + reach, g.Nv - 1 + reach, width, first, end);
  std::fill(dst, dst + first, 0.0f);
  std::fill(dst + std::max(first, end), dst + width, 0.0f);
  if (end > first)
  {
    AffineRowInside<N>(g, zu + first * du, zv + first * dv, du, dv, end - first, dst + first);
  }
}

template <int N>
void AffineRowInside(const Grid2D& g, double zu, double zv, double du, double dv, int width, float* dst)
{
  const double reach = 0.5 * (N + 1);
  std::vector<unsigned char> done(N == 3 ? width : 0, 0);
  if (N == 3)
  {
    CubicRowBlocks(g.Values.data(), g.Nu, g.Nv, zu, zv, du, dv, width, dst, done.data());
  }
  for (int i = 0; i < width; ++i)
  {
    if (N == 3 && done[i])
    {
      continue;
    }
    const double x = zu + i * du, y = zv + i * dv;
    if (!(x > -reach) || !(x < g.Nu - 1 + reach) || !(y > -reach) || !(y < g.Nv - 1 + reach))
    {
      dst[i] = 0.0f; // no node of the grid reaches this pixel
      continue;
    }
    const double s = SplineAt<N>(g, x, y);
    dst[i] = static_cast<float>(s);
  }
}
} // namespace

void SplineToScreenAffine(const Grid2D& g, int n, const double z00[2], const double dzdi[2], const double dzdj[2],
  int width, int height, float* out, const ParallelFor& pf)
{
  if (n != 0 && n != 1 && n != 3 && n != 5)
  {
    throw std::invalid_argument("SplineToScreenAffine: grid degree 0, 1, 3 or 5");
  }
  const std::size_t rows = static_cast<std::size_t>(height);
  RunParallel(pf, (rows + 7) / 8, [&](std::size_t b, std::size_t e) {
    for (std::size_t jj = 8 * b; jj < std::min(rows, 8 * e); ++jj)
    {
      const double j = static_cast<double>(jj);
      const double zu = z00[0] + j * dzdj[0], zv = z00[1] + j * dzdj[1];
      float* dst = out + jj * width;
      switch (n)
      {
        case 0:
          AffineRow<0>(g, zu, zv, dzdi[0], dzdi[1], width, dst);
          break;
        case 1:
          AffineRow<1>(g, zu, zv, dzdi[0], dzdi[1], width, dst);
          break;
        case 3:
          AffineRow<3>(g, zu, zv, dzdi[0], dzdi[1], width, dst);
          break;
        default:
          AffineRow<5>(g, zu, zv, dzdi[0], dzdi[1], width, dst);
          break;
      }
    }
  });
}
namespace
{
/// The cubic interior pixels of one row of SplineToScreenProjective, blocks of 8: weights side by
/// side (SIMD), then 16 taps per pixel. Pixels whose taps leave the grid are left (flag 0).
WSPLAT_AFFINE_CLONES
void CubicProjectiveBlocks(const double* c, int nu, int nv, const double* xs, const double* ys, const double* ws,
  int first, int end, float* dst, unsigned char* done)
{
  constexpr int B = 8;
  for (int i0 = first; i0 + B <= end; i0 += B)
  {
    double wu[4][B], wv[4][B];
    int lu[B], lv[B];
    bool inside = true;
    for (int k = 0; k < B; ++k)
    {
      const double x = xs[i0 + k], y = ys[i0 + k];
      CubicWeights(x, y, wu, wv, lu, lv, k);
      inside = inside && ws[i0 + k] > 0 && x > 1.0 && x < nu - 3.0 && y > 1.0 && y < nv - 3.0;
    }
    if (!inside)
    {
      continue;
    }
    for (int k = 0; k < B; ++k)
    {
      dst[i0 + k] = static_cast<float>(ws[i0 + k] * CubicTaps(c, nu, wu, wv, lu, lv, k));
      done[i0 + k] = 1;
    }
  }
}

/// One pixel row of SplineToScreenProjective for grid degree N on pixels [first, end) (the others
/// are 0): grid coordinates x[i], y[i] and weights w[i] (w <= 0: no ray, the pixel is 0).
template <int N>
void ProjectiveRow(const Grid2D& g, const double* x, const double* y, const double* w, int first, int end, int width,
  float* dst, unsigned char* done)
{
  const double reach = 0.5 * (N + 1);
  std::fill(dst, dst + first, 0.0f);
  std::fill(dst + std::max(first, end), dst + width, 0.0f);
  std::fill(done + first, done + std::max(first, end), 0);
  if (N == 3)
  {
    CubicProjectiveBlocks(g.Values.data(), g.Nu, g.Nv, x, y, w, first, end, dst, done);
  }
  for (int i = first; i < end; ++i)
  {
    if (N == 3 && done[i])
    {
      continue;
    }
    if (!(w[i] > 0) || !(x[i] > -reach) || !(x[i] < g.Nu - 1 + reach) || !(y[i] > -reach) || !(y[i] < g.Nv - 1 + reach))
    {
      dst[i] = 0.0f; // no ray, or no node of the grid reaches this pixel
      continue;
    }
    const double s = SplineAt<N>(g, x[i], y[i]);
    dst[i] = static_cast<float>(w[i] * s);
  }
}

/// The projective coordinates and weights of pixels [first, end) of row j (SIMD: no errno from sqrt).
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-math-errno")))
#endif
WSPLAT_AFFINE_CLONES
void ProjectiveCoordinates(const double n0[2], const double n1[2], double d0, double d1, const double (*ray)[3], double j,
  int first, int end, double* x, double* y, double* w)
{
  const double r00 = ray[0][0] + j * ray[0][2], r10 = ray[1][0] + j * ray[1][2], r20 = ray[2][0] + j * ray[2][2];
  const double r01 = ray[0][1], r11 = ray[1][1], r21 = ray[2][1];
  for (int i = first; i < end; ++i)
  {
    const double d = d0 + i * d1;
    const double r0 = r00 + i * r01, r1 = r10 + i * r11, r2 = r20 + i * r21;
    const double inv = d > 0 ? 1.0 / d : 0.0;
    x[i] = (n0[0] + i * n1[0]) * inv;
    y[i] = (n0[1] + i * n1[1]) * inv;
    w[i] = std::sqrt(r0 * r0 + r1 * r1 + r2 * r2) * inv;
  }
}

/// Pixels i of a row (D = d0 + d1 i > 0) whose projective coordinates (n_a0 + n_a1 i) / D lie in
/// (lo, hi_a): [first, end), one pixel of slack on each side (the per-pixel tests decide).
void ProjectiveRowRange(const double n0[2], const double n1[2], double d0, double d1, double lo, const double hi[2],
  int width, int& first, int& end)
{
  double a = 0, b = width;
  // Linear inequalities in i: D > 0, N_a - lo D > 0, hi_a D - N_a > 0.
  auto positive = [&](double c0, double c1) {
    if (c1 == 0)
    {
      if (!(c0 > 0))
        b = a;
      return;
    }
    const double r = -c0 / c1;
    if (c1 > 0)
      a = std::max(a, r);
    else
      b = std::min(b, r);
  };
  positive(d0, d1);
  for (int k = 0; k < 2; ++k)
  {
    positive(n0[k] - lo * d0, n1[k] - lo * d1);
    positive(hi[k] * d0 - n0[k], hi[k] * d1 - n1[k]);
  }
  first = b > a ? static_cast<int>(std::max(0.0, std::floor(a) - 1)) : 0;
  end = b > a ? static_cast<int>(std::min<double>(width, std::ceil(b) + 1)) : 0;
}
} // namespace

void SplineToScreenProjective(const Grid2D& g, int n, const double num[2][3], const double den[3], const double ray[3][3],
  int width, int height, float* out, const ParallelFor& pf)
{
  if (n != 0 && n != 1 && n != 3 && n != 5)
  {
    throw std::invalid_argument("SplineToScreenProjective: grid degree 0, 1, 3 or 5");
  }
  const std::size_t rows = static_cast<std::size_t>(height);
  const double reach = 0.5 * (n + 1), hi[2] = { g.Nu - 1 + reach, g.Nv - 1 + reach };
  RunParallel(pf, (rows + 7) / 8, [&](std::size_t b, std::size_t e) {
    std::vector<double> x(width), y(width), w(width);
    std::vector<unsigned char> done(width);
    for (std::size_t jj = 8 * b; jj < std::min(rows, 8 * e); ++jj)
    {
      const double j = static_cast<double>(jj);
      const double n0[2] = { num[0][0] + j * num[0][2], num[1][0] + j * num[1][2] }, n1[2] = { num[0][1], num[1][1] };
      const double d0 = den[0] + j * den[2];
      int first = 0, end = 0;
      ProjectiveRowRange(n0, n1, d0, den[1], -reach, hi, width, first, end);
      ProjectiveCoordinates(n0, n1, d0, den[1], ray, j, first, end, x.data(), y.data(), w.data());
      float* dst = out + jj * width;
      switch (n)
      {
        case 0:
          ProjectiveRow<0>(g, x.data(), y.data(), w.data(), first, end, width, dst, done.data());
          break;
        case 1:
          ProjectiveRow<1>(g, x.data(), y.data(), w.data(), first, end, width, dst, done.data());
          break;
        case 3:
          ProjectiveRow<3>(g, x.data(), y.data(), w.data(), first, end, width, dst, done.data());
          break;
        default:
          ProjectiveRow<5>(g, x.data(), y.data(), w.data(), first, end, width, dst, done.data());
          break;
      }
    }
  });
}
namespace
{
/// The Gram inverse of one pole along the rows' index of a block of `width` columns (rows of
/// `stride` doubles, `n` of them): the steps of bspline::DirectTransformLine applied to every
/// column at once (whole rows, SIMD across the columns).
WSPLAT_AFFINE_CLONES
void PoleAlongColumns(double* data, std::ptrdiff_t stride, int width, int n, double z, std::size_t horizon)
{
  const std::size_t period = 2 * static_cast<std::size_t>(n) - 2;
  std::vector<double> sum(width, 0.0);
  double zk = 1.0;
  const std::size_t terms = horizon < period ? horizon + 1 : period;
  for (std::size_t k = 0; k < terms; ++k, zk *= z)
  {
    const std::size_t m = k < static_cast<std::size_t>(n) ? k : period - k;
    const double* r = data + static_cast<std::ptrdiff_t>(m) * stride;
    for (int i = 0; i < width; ++i)
      sum[i] += zk * r[i];
  }
  const double wrap = horizon < period ? 1.0 : 1.0 / (1.0 - zk);
  for (int i = 0; i < width; ++i)
    data[i] = sum[i] * wrap;
  for (int k = 1; k < n; ++k)
  {
    double* r = data + k * stride;
    const double* p = r - stride;
    for (int i = 0; i < width; ++i)
      r[i] += z * p[i];
  }
  double* last = data + (n - 1) * stride;
  const double* before = last - stride;
  const double g = z / (z * z - 1.0);
  for (int i = 0; i < width; ++i)
    last[i] = g * (last[i] + z * before[i]);
  for (int k = n - 1; k-- > 0;)
  {
    double* r = data + k * stride;
    const double* q = r + stride;
    for (int i = 0; i < width; ++i)
      r[i] = z * (q[i] - r[i]);
  }
}

/// The Gram inverse with `poles` along the rows' index of columns [c0, c1) of an n-row block.
void PolesAlongColumns(double* data, std::ptrdiff_t stride, int c0, int c1, int n, const std::vector<double>& poles)
{
  if (n < 2 || c1 <= c0)
    return;
  double lambda = 1.0;
  for (double z : poles)
    lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  for (int k = 0; k < n; ++k)
  {
    double* r = data + k * stride + c0;
    for (int i = 0; i < c1 - c0; ++i)
      r[i] *= lambda;
  }
  for (double z : poles)
  {
    const std::size_t horizon = static_cast<std::size_t>(std::ceil(std::log(1e-19) / std::log(std::fabs(z))));
    PoleAlongColumns(data + c0, stride, c1 - c0, n, z, horizon);
  }
}
} // namespace

void DualToSpline(Grid2D& g, const std::vector<int>& degrees, const ParallelFor& pf)
{
  std::vector<double> poles;
  for (int d : degrees)
  {
    if (d != 0)
    {
      const std::vector<double> p = bspline::Poles(2 * d + 1);
      poles.insert(poles.end(), p.begin(), p.end());
    }
  }
  ApplyPoles(g, poles, pf);
}

void ApplyPoles(Grid2D& g, const std::vector<double>& poles, const ParallelFor& pf)
{
  if (poles.empty() || g.Nu < 1 || g.Nv < 1)
  {
    return;
  }
  const int nu = g.Nu, nv = g.Nv;
  // Along v: whole rows, in blocks of 64 columns.
  const std::size_t blocks = (static_cast<std::size_t>(nu) + 63) / 64;
  RunParallel(pf, blocks, [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      PolesAlongColumns(g.Values.data(), nu, static_cast<int>(64 * k), std::min(nu, static_cast<int>(64 * (k + 1))), nv, poles);
  });
  // Along u: 16 rows at a time transposed into a block of 16 columns.
  const std::size_t groups = (static_cast<std::size_t>(nv) + 15) / 16;
  RunParallel(pf, groups, [&](std::size_t b, std::size_t e) {
    std::vector<double> t(static_cast<std::size_t>(nu) * 16);
    for (std::size_t k = b; k < e; ++k)
    {
      const int j0 = static_cast<int>(16 * k), rows = std::min(16, nv - j0);
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < nu; ++i)
          t[static_cast<std::size_t>(i) * 16 + r] = g.Values[static_cast<std::size_t>(j0 + r) * nu + i];
      PolesAlongColumns(t.data(), 16, 0, rows, nu, poles);
      for (int r = 0; r < rows; ++r)
        for (int i = 0; i < nu; ++i)
          g.Values[static_cast<std::size_t>(j0 + r) * nu + i] = t[static_cast<std::size_t>(i) * 16 + r];
    }
  });
}
} // namespace wsplat
