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

template <class V>
__attribute__((always_inline)) inline void RowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa,
  int xb, const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block<V>(img, stride, s, sw, sh, x, sum);
    const int n = std::min(Lanes, xb - x);
    for (int k = 0; k < count; ++k)
    {
      double* o = out[k] + x;
      const double f = scale[k];
      for (int t = 0; t < n; ++t)
      {
        o[t] += f * sum[t];
      }
    }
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
  {
    const double c = static_cast<double>(src[i]) * scale * (share ? share[i] : 1.0);
    const double m = std::fabs(c);
    const bool keep = m > skip;
    t[0] += m;
    sk[0] += keep ? 0.0 : m;
    ke[0] += keep ? c : 0.0;
    ma[0] = std::max(ma[0], keep ? m : 0.0);
    ct[0] += keep ? 1 : 0;
    dst[i] = keep ? c : 0.0;
  }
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

RowFunction RowFor(SimdLevel level)
{
#if defined(WSPLAT_CORRELATE_X86)
  if (level == SimdLevel::AVX512)
    return RowAVX512;
  if (level == SimdLevel::AVX2)
    return RowAVX2;
#endif
  (void)level;
  return RowBaseline;
}
RowMomentsFunction RowMomentsFor(SimdLevel level)
{
#if defined(WSPLAT_CORRELATE_X86)
  if (level == SimdLevel::AVX512)
    return RowMomentsAVX512;
  if (level == SimdLevel::AVX2)
    return RowMomentsAVX2;
#endif
  (void)level;
  return RowMomentsBaseline;
}
GatherFunction GatherFor(SimdLevel level)
{
#if defined(WSPLAT_CORRELATE_X86)
  if (level == SimdLevel::AVX512)
    return GatherAVX512;
  if (level == SimdLevel::AVX2)
    return GatherAVX2;
#endif
  (void)level;
  return GatherBaseline;
}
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
  RowFor(Active())(img, stride, s, sw, sh, xa, xb, scale, out);
}
void CorrelateRowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  RowMomentsFor(Active())(img, stride, s, sw, sh, xa, xb, scale, out, count);
}
void GatherKeptFloats(const float* src, const double* share, int n, double skip, double scale, double* dst, double* sums,
  long long& kept)
{
  GatherFor(Active())(src, share, n, skip, scale, dst, sums, kept);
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
  {
    const double c = static_cast<double>(src[i]) * scale * (share ? share[i] : 1.0);
    const double m = std::fabs(c);
    const bool keep = m > skip;
    sums[0] += m;
    sums[1] += keep ? 0.0 : m;
    sums[2] += keep ? c : 0.0;
    sums[3] = std::max(sums[3], keep ? m : 0.0);
    kept += keep ? 1 : 0;
    dst[i] = keep ? c : 0.0;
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
} // namespace wsplat
