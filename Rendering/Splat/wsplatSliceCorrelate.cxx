// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSliceCorrelate.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

namespace wsplat
{
const char* SimdName(SimdLevel level)
{
  switch (level)
  {
    case SimdLevel::AVX512:
      return "avx512";
    case SimdLevel::AVX2:
      return "avx2";
    default:
      return "baseline";
  }
}

namespace
{
/// One element of GatherKeptFloats: dst[i] and its tallies (total, skipped, kept sum, largest, count).
inline void GatherOne(const float* src, const double* share, int i, double skip, double scale, double* dst, double& total,
  double& skipped, double& keptSum, double& largest, long long& count)
{
  const double c = static_cast<double>(src[i]) * scale * (share ? share[i] : 1.0);
  const double m = std::fabs(c);
  const bool keep = m > skip;
  total += m;
  skipped += keep ? 0.0 : m;
  keptSum += keep ? c : 0.0;
  largest = std::max(largest, keep ? m : 0.0);
  count += keep ? 1 : 0;
  dst[i] = keep ? c : 0.0;
}
} // namespace

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define WSPLAT_CORRELATE_X86 1
#endif

#if defined(__GNUC__)
// The vector types are internal to this file (no ABI crosses them): the warnings about passing
// them by value where the file's baseline lacks the instruction set do not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
namespace
{
typedef float Float16 __attribute__((vector_size(64)));
typedef float Float8 __attribute__((vector_size(32)));
typedef float Float4 __attribute__((vector_size(16)));

template <class V>
__attribute__((always_inline)) inline V Load(const float* p)
{
  V v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

/**
 * The float sums of Lanes output nodes from x: sum[t] for t < Lanes, in vectors V of the
 * instruction set's own width (a vector wider than the target's registers is lowered through the
 * stack, 30x slower). Eight accumulators: C independent FMA chains (one per tap column modulo C)
 * of NV vectors each. For V = Float16 this is the summation order of every earlier release.
 */
template <class V>
__attribute__((always_inline)) inline void Block(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int x, float* sum)
{
  constexpr int VL = static_cast<int>(sizeof(V) / sizeof(float)), NV = Lanes / VL, C = NV >= 8 ? 1 : 8 / NV;
  V acc[C][NV] = {};
  for (int b = 0; b < sh; ++b)
  {
    const float* row = img - b * stride + x;
    const float* w = s + b * sw;
    int a = 0;
    for (; a + C <= sw; a += C)
    {
      for (int k = 0; k < C; ++k)
      {
        for (int v = 0; v < NV; ++v)
        {
          acc[k][v] += w[a + k] * Load<V>(row - a - k + v * VL);
        }
      }
    }
    for (; a < sw; ++a)
    {
      for (int v = 0; v < NV; ++v)
      {
        acc[0][v] += w[a] * Load<V>(row - a + v * VL);
      }
    }
  }
  for (int v = 0; v < NV; ++v)
  {
    V t = acc[0][v];
    if (C == 4)
    {
      t = (acc[0][v] + acc[1 % C][v]) + (acc[2 % C][v] + acc[3 % C][v]);
    }
    else
    {
      for (int k = 1; k < C; ++k)
        t += acc[k][v];
    }
    std::memcpy(sum + v * VL, &t, sizeof(t));
  }
}

template <class V>
__attribute__((always_inline)) inline void Row(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  double scale, double* out)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block<V>(img, stride, s, sw, sh, x, sum);
    const int n = std::min(Lanes, xb - x);
    for (int t = 0; t < n; ++t)
    {
      out[x + t] += scale * sum[t];
    }
  }
}

/// out[k][x + t] += scale[k] sum[t] for t < n, k < count.
__attribute__((always_inline)) inline void AddMoments(const float* sum, int n, const double* scale, double* const* out, int count, int x)
{
  for (int k = 0; k < count; ++k)
  {
    double* o = out[k] + x;
    const double f = scale[k];
    for (int t = 0; t < n; ++t)
      o[t] += f * sum[t];
  }
}

template <class V>
__attribute__((always_inline)) inline void RowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa,
  int xb, const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block<V>(img, stride, s, sw, sh, x, sum);
    AddMoments(sum, std::min(Lanes, xb - x), scale, out, count, x);
  }
}

/**
 * Block's sums for a column stencil of `rank` terms over planes `plane` floats apart: sum[t] =
 * sum_{r < rank} sum_{b < sh} v[r sh + b] top[r plane - b stride + x + t] (the same C chains).
 */
template <class V>
__attribute__((always_inline)) inline void ColumnBlock(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v,
  int rank, int sh, int x, float* sum)
{
  constexpr int VL = static_cast<int>(sizeof(V) / sizeof(float)), NV = Lanes / VL, C = NV >= 8 ? 1 : 8 / NV;
  V acc[C][NV] = {};
  for (int r = 0; r < rank; ++r)
  {
    const float* p = top + r * plane + x;
    const float* w = v + r * sh;
    int b = 0;
    for (; b + C <= sh; b += C)
      for (int k = 0; k < C; ++k)
        for (int u = 0; u < NV; ++u)
          acc[k][u] += w[b + k] * Load<V>(p - (b + k) * stride + u * VL);
    for (; b < sh; ++b)
      for (int u = 0; u < NV; ++u)
        acc[b % C][u] += w[b] * Load<V>(p - b * stride + u * VL);
  }
  for (int u = 0; u < NV; ++u)
  {
    V t = acc[0][u];
    for (int k = 1; k < C; ++k)
      t += acc[k][u];
    std::memcpy(sum + u * VL, &t, sizeof(t));
  }
}

template <class V>
__attribute__((always_inline)) inline void Line(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block<V>(img, 0, s, sw, 1, x, sum);
    std::memcpy(out + x, sum, sizeof(float) * static_cast<std::size_t>(std::min(Lanes, xb - x)));
  }
}

template <class V>
__attribute__((always_inline)) inline void ColumnsMoments(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane,
  const float* v, int rank, int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    ColumnBlock<V>(top, stride, plane, v, rank, sh, x, sum);
    AddMoments(sum, std::min(Lanes, xb - x), scale, out, count, x);
  }
}

/// Vectors of L doubles, floats and 64-bit masks.
template <int L>
struct GatherVectors
{
  typedef double D __attribute__((vector_size(8 * L)));
  typedef float F __attribute__((vector_size(4 * L)));
  typedef long long M __attribute__((vector_size(8 * L)));
};

/// GatherKeptFloats in vectors of L doubles (L = 8: the order of every earlier release).
template <int L>
__attribute__((always_inline)) inline void Gather(const float* src, const double* share, int n, double skip, double scale,
  double* dst, double* sums, long long& kept)
{
  typedef typename GatherVectors<L>::D D;
  typedef typename GatherVectors<L>::F F;
  typedef typename GatherVectors<L>::M M;
  D tot = {}, skp = {}, kep = {}, mx = {};
  M cnt = {};
  const D zero = {};
  int i = 0;
  for (; i + L <= n; i += L)
  {
    F f;
    std::memcpy(&f, src + i, sizeof(f));
    D c = __builtin_convertvector(f, D) * scale;
    if (share)
    {
      D w;
      std::memcpy(&w, share + i, sizeof(w));
      c *= w;
    }
    const D m = c < zero ? -c : c;
    const M keep = m > skip;
    tot += m;
    skp += keep ? zero : m;
    const D k = keep ? c : zero;
    kep += k;
    mx = (k < zero ? -k : k) > mx ? (k < zero ? -k : k) : mx;
    cnt -= keep; // true is -1
    std::memcpy(dst + i, &k, sizeof(k));
  }
  double t[L], sk[L], ke[L], ma[L];
  long long ct[L];
  std::memcpy(t, &tot, sizeof(t));
  std::memcpy(sk, &skp, sizeof(sk));
  std::memcpy(ke, &kep, sizeof(ke));
  std::memcpy(ma, &mx, sizeof(ma));
  std::memcpy(ct, &cnt, sizeof(ct));
  for (; i < n; ++i)
    GatherOne(src, share, i, skip, scale, dst, t[0], sk[0], ke[0], ma[0], ct[0]);
  sums[0] = sums[1] = sums[2] = sums[3] = 0.0;
  kept = 0;
  for (int k = 0; k < L; ++k)
  {
    sums[0] += t[k];
    sums[1] += sk[k];
    sums[2] += ke[k];
    sums[3] = std::max(sums[3], ma[k]);
    kept += ct[k];
  }
}

typedef void (*GatherFunction)(const float*, const double*, int, double, double, double*, double*, long long&);
typedef void (*RowFunction)(const float*, std::ptrdiff_t, const float*, int, int, int, int, double, double*);
typedef void (*RowMomentsFunction)(const float*, std::ptrdiff_t, const float*, int, int, int, int, const double*, double* const*, int);
typedef void (*LineFunction)(const float*, const float*, int, int, int, float*);
typedef void (*ColumnsFunction)(const float*, std::ptrdiff_t, std::ptrdiff_t, const float*, int, int, int, int, const double*,
  double* const*, int);

void RowBaseline(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale, double* out)
{
  Row<Float4>(img, stride, s, sw, sh, xa, xb, scale, out);
}
void RowMomentsBaseline(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  RowMoments<Float4>(img, stride, s, sw, sh, xa, xb, scale, out, count);
}
void GatherBaseline(const float* src, const double* share, int n, double skip, double scale, double* dst, double* sums,
  long long& kept)
{
  Gather<2>(src, share, n, skip, scale, dst, sums, kept);
}
void LineBaseline(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  Line<Float4>(img, s, sw, xa, xb, out);
}
void ColumnsBaseline(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  ColumnsMoments<Float4>(top, stride, plane, v, rank, sh, xa, xb, scale, out, count);
}
#if defined(WSPLAT_CORRELATE_X86)
#define WSPLAT_AVX2 __attribute__((target("avx2,fma")))
#define WSPLAT_AVX512 __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma")))
WSPLAT_AVX2 void RowAVX2(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale, double* out)
{
  Row<Float8>(img, stride, s, sw, sh, xa, xb, scale, out);
}
WSPLAT_AVX2 void RowMomentsAVX2(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  RowMoments<Float8>(img, stride, s, sw, sh, xa, xb, scale, out, count);
}
WSPLAT_AVX2 void GatherAVX2(const float* src, const double* share, int n, double skip, double scale, double* dst,
  double* sums, long long& kept)
{
  Gather<4>(src, share, n, skip, scale, dst, sums, kept);
}
WSPLAT_AVX512 void GatherAVX512(const float* src, const double* share, int n, double skip, double scale, double* dst,
  double* sums, long long& kept)
{
  Gather<8>(src, share, n, skip, scale, dst, sums, kept);
}
WSPLAT_AVX512 void RowAVX512(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale, double* out)
{
  Row<Float16>(img, stride, s, sw, sh, xa, xb, scale, out);
}
WSPLAT_AVX512 void RowMomentsAVX512(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  RowMoments<Float16>(img, stride, s, sw, sh, xa, xb, scale, out, count);
}
WSPLAT_AVX2 void LineAVX2(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  Line<Float8>(img, s, sw, xa, xb, out);
}
WSPLAT_AVX2 void ColumnsAVX2(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  ColumnsMoments<Float8>(top, stride, plane, v, rank, sh, xa, xb, scale, out, count);
}
WSPLAT_AVX512 void LineAVX512(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  Line<Float16>(img, s, sw, xa, xb, out);
}
WSPLAT_AVX512 void ColumnsAVX512(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  ColumnsMoments<Float16>(top, stride, plane, v, rank, sh, xa, xb, scale, out, count);
}
#endif

SimdLevel DetectSimd()
{
#if defined(WSPLAT_CORRELATE_X86)
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
    __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma"))
    return SimdLevel::AVX512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma"))
    return SimdLevel::AVX2;
#endif
  return SimdLevel::Baseline;
}

/// The level in use: the widest the CPU has, or WSPLAT_SIMD (avx512, avx2, baseline) where narrower.
SimdLevel& Active()
{
  static SimdLevel level = [] {
    SimdLevel l = DetectSimd();
    if (const char* env = std::getenv("WSPLAT_SIMD"))
    {
      const std::string e(env);
      const SimdLevel asked = e == "baseline" ? SimdLevel::Baseline : e == "avx2" ? SimdLevel::AVX2 : l;
      l = std::min(l, asked);
    }
    return l;
  }();
  return level;
}

/// The function of `level` among its three builds (one build off x86).
template <class F>
F Pick(SimdLevel level, F avx512, F avx2, F baseline)
{
  return level == SimdLevel::AVX512 ? avx512 : level == SimdLevel::AVX2 ? avx2 : baseline;
}
#if defined(WSPLAT_CORRELATE_X86)
#define WSPLAT_PICK(name) Pick(Active(), name##AVX512, name##AVX2, name##Baseline)
#else
#define WSPLAT_PICK(name) name##Baseline
#endif
} // namespace

SimdLevel SupportedSimd()
{
  static const SimdLevel level = DetectSimd();
  return level;
}
SimdLevel CorrelateSimd()
{
  return Active();
}
void SetCorrelateSimd(SimdLevel level)
{
  Active() = std::min(level, SupportedSimd());
}

void CorrelateRow(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale,
  double* out)
{
  WSPLAT_PICK(Row)(img, stride, s, sw, sh, xa, xb, scale, out);
}
void CorrelateRowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  WSPLAT_PICK(RowMoments)(img, stride, s, sw, sh, xa, xb, scale, out, count);
}
void CorrelateLine(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  WSPLAT_PICK(Line)(img, s, sw, xa, xb, out);
}
void CorrelateColumnsMoments(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  WSPLAT_PICK(Columns)(top, stride, plane, v, rank, sh, xa, xb, scale, out, count);
}
void GatherKeptFloats(const float* src, const double* share, int n, double skip, double scale, double* dst, double* sums,
  long long& kept)
{
  WSPLAT_PICK(Gather)(src, share, n, skip, scale, dst, sums, kept);
}
#else
SimdLevel SupportedSimd()
{
  return SimdLevel::Baseline;
}
SimdLevel CorrelateSimd()
{
  return SimdLevel::Baseline;
}
void SetCorrelateSimd(SimdLevel) {}

void GatherKeptFloats(const float* src, const double* share, int n, double skip, double scale, double* dst, double* sums,
  long long& kept)
{
  sums[0] = sums[1] = sums[2] = sums[3] = 0.0;
  kept = 0;
  for (int i = 0; i < n; ++i)
    GatherOne(src, share, i, skip, scale, dst, sums[0], sums[1], sums[2], sums[3], kept);
}

void CorrelateLine(const float* img, const float* s, int sw, int xa, int xb, float* out)
{
  for (int x = xa; x < xb; ++x)
  {
    float acc = 0.0f;
    for (int a = 0; a < sw; ++a)
      acc += s[a] * img[x - a];
    out[x] = acc;
  }
}
void CorrelateColumnsMoments(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; ++x)
  {
    float acc = 0.0f;
    for (int r = 0; r < rank; ++r)
      for (int b = 0; b < sh; ++b)
        acc += v[r * sh + b] * top[r * plane - b * stride + x];
    for (int k = 0; k < count; ++k)
      out[k][x] += scale[k] * acc;
  }
}
void CorrelateRow(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale,
  double* out)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float acc[Lanes] = {};
    for (int b = 0; b < sh; ++b)
    {
      const float* row = img - b * stride + x;
      const float* w = s + b * sw;
      for (int a = 0; a < sw; ++a)
      {
        for (int t = 0; t < Lanes; ++t)
        {
          acc[t] += w[a] * row[t - a];
        }
      }
    }
    const int n = std::min(Lanes, xb - x);
    for (int t = 0; t < n; ++t)
    {
      out[x + t] += scale * acc[t];
    }
  }
}
void CorrelateRowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    double total[Lanes] = {};
    for (int b = 0; b < sh; ++b)
    {
      float acc[Lanes] = {};
      const float* row = img - b * stride + x;
      const float* w = s + b * sw;
      for (int a = 0; a < sw; ++a)
      {
        for (int t = 0; t < Lanes; ++t)
        {
          acc[t] += w[a] * row[t - a];
        }
      }
      for (int t = 0; t < Lanes; ++t)
      {
        total[t] += acc[t];
      }
    }
    const int n = std::min(Lanes, xb - x);
    for (int k = 0; k < count; ++k)
    {
      for (int t = 0; t < n; ++t)
      {
        out[k][x + t] += scale[k] * total[t];
      }
    }
  }
}
#endif

void CorrelateSeparable(const PaddedImage& img, int padX, int padY, const SeparableStencil& st, int sw, int sh,
  long long ya, long long yb, long long xLo, long long xHi, const double* scale, double* const* out, int count,
  std::ptrdiff_t origin, std::ptrdiff_t rowStride, std::vector<float>& rowsBuffer)
{
  if (yb <= ya)
    return;
  // The row passes of image rows [j0, yb) (those the band's outputs read), term by term in planes.
  const int R = st.Rank;
  const long long j0 = ya - sh + 1;
  const std::ptrdiff_t stride = (img.N0 + sw - 1 + Lanes + 15) / 16 * 16, plane = stride * (yb - j0);
  rowsBuffer.resize(static_cast<std::size_t>(R * plane));
  for (long long j = j0; j < yb; ++j)
  {
    const bool inside = j >= 0 && j < img.N1;
    const int xa = inside ? img.RowFirst[static_cast<std::size_t>(j)] : 0;
    const int xb = inside ? img.RowLast[static_cast<std::size_t>(j)] + sw : 0;
    for (int r = 0; r < R; ++r)
    {
      float* row = rowsBuffer.data() + r * plane + (j - j0) * stride;
      if (xb <= xa)
      {
        std::fill(row, row + stride, 0.0f);
        continue;
      }
      std::fill(row, row + xa, 0.0f);
      std::fill(row + xb, row + stride, 0.0f);
      CorrelateLine(img.Data.data() + (padY + j) * img.Stride + padX, st.U.data() + static_cast<std::size_t>(r) * sw, sw, xa,
        xb, row);
    }
  }
  double* rows[3] = { nullptr, nullptr, nullptr };
  for (long long y = ya; y < yb; ++y)
  {
    long long xa = 0, xb = 0;
    if (!ReachedColumns(img.RowFirst.data(), img.RowLast.data(), img.N0, img.N1, y, sw, sh, xLo, xHi, xa, xb))
      continue;
    for (int k = 0; k < count; ++k)
      rows[k] = out[k] + origin + y * rowStride;
    CorrelateColumnsMoments(rowsBuffer.data() + (y - j0) * stride, stride, plane, st.V.data(), R, sh, static_cast<int>(xa),
      static_cast<int>(xb), scale, rows, count);
  }
}

SeparableStencil SeparateStencil(const double* g, int w0, int w1, double tolerance, int maxRank)
{
  SeparableStencil out;
  if (w0 < 1 || w1 < 1 || w0 > MaxSeparableWidth || w1 > MaxSeparableWidth || maxRank < 1)
    return out;
  // The eigenpairs of M = g g^T (w1 x w1, cyclic Jacobi): g's left singular vectors, sigma^2.
  const int n = w1;
  std::vector<double> M(static_cast<std::size_t>(n) * n, 0.0), E(static_cast<std::size_t>(n) * n, 0.0);
  double norm2 = 0.0, sum = 0.0;
  for (int i = 0; i < n; ++i)
  {
    E[static_cast<std::size_t>(i) * n + i] = 1.0;
    for (int j = 0; j < n; ++j)
    {
      double d = 0.0;
      for (int a = 0; a < w0; ++a)
        d += g[i * w0 + a] * g[j * w0 + a];
      M[static_cast<std::size_t>(i) * n + j] = d;
    }
    norm2 += M[static_cast<std::size_t>(i) * n + i];
    for (int a = 0; a < w0; ++a)
      sum += g[i * w0 + a];
  }
  if (!(norm2 > 0.0) || !std::isfinite(norm2))
    return out;
  for (int sweep = 0; sweep < 60; ++sweep)
  {
    double off = 0.0;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q)
        off += M[static_cast<std::size_t>(p) * n + q] * M[static_cast<std::size_t>(p) * n + q];
    if (off <= 1e-34 * norm2 * norm2)
      break;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q)
      {
        const double apq = M[static_cast<std::size_t>(p) * n + q];
        if (apq == 0.0)
          continue;
        const double theta = 0.5 * (M[static_cast<std::size_t>(q) * n + q] - M[static_cast<std::size_t>(p) * n + p]) / apq;
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), sn = t * c;
        for (int k = 0; k < n; ++k)
        {
          double* row = M.data();
          const double mkp = row[static_cast<std::size_t>(k) * n + p], mkq = row[static_cast<std::size_t>(k) * n + q];
          row[static_cast<std::size_t>(k) * n + p] = c * mkp - sn * mkq;
          row[static_cast<std::size_t>(k) * n + q] = sn * mkp + c * mkq;
        }
        for (int k = 0; k < n; ++k)
        {
          const double mpk = M[static_cast<std::size_t>(p) * n + k], mqk = M[static_cast<std::size_t>(q) * n + k];
          M[static_cast<std::size_t>(p) * n + k] = c * mpk - sn * mqk;
          M[static_cast<std::size_t>(q) * n + k] = sn * mpk + c * mqk;
          const double epk = E[static_cast<std::size_t>(k) * n + p], eqk = E[static_cast<std::size_t>(k) * n + q];
          E[static_cast<std::size_t>(k) * n + p] = c * epk - sn * eqk;
          E[static_cast<std::size_t>(k) * n + q] = sn * epk + c * eqk;
        }
      }
  }
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return M[static_cast<std::size_t>(a) * n + a] > M[static_cast<std::size_t>(b) * n + b];
  });
  // Terms r: V_r = e_r (column of E), U_r = g^T e_r; the residual measured on g itself.
  std::vector<double> U, V, approx(static_cast<std::size_t>(w0) * w1, 0.0);
  for (int r = 0; r < std::min(maxRank, n); ++r)
  {
    const int e = order[static_cast<std::size_t>(r)];
    for (int b = 0; b < w1; ++b)
      V.push_back(E[static_cast<std::size_t>(b) * n + e]);
    for (int a = 0; a < w0; ++a)
    {
      double d = 0.0;
      for (int b = 0; b < w1; ++b)
        d += g[b * w0 + a] * E[static_cast<std::size_t>(b) * n + e];
      U.push_back(d);
    }
    double res = 0.0, approxSum = 0.0;
    for (int b = 0; b < w1; ++b)
      for (int a = 0; a < w0; ++a)
      {
        double& x = approx[static_cast<std::size_t>(b) * w0 + a];
        x += U[static_cast<std::size_t>(r) * w0 + a] * V[static_cast<std::size_t>(r) * w1 + b];
        res += (g[b * w0 + a] - x) * (g[b * w0 + a] - x);
        approxSum += x;
      }
    if (std::sqrt(res / norm2) <= tolerance)
    {
      // The terms' sum made g's (the splat's mass), in U.
      const double f = approxSum != 0.0 ? sum / approxSum : 1.0;
      out.Rank = r + 1;
      out.Residual = std::sqrt(res / norm2);
      out.U.resize(U.size());
      out.V.resize(V.size());
      for (std::size_t i = 0; i < U.size(); ++i)
        out.U[i] = static_cast<float>(U[i] * f);
      for (std::size_t i = 0; i < V.size(); ++i)
        out.V[i] = static_cast<float>(V[i]);
      return out;
    }
  }
  return out;
}
} // namespace wsplat
