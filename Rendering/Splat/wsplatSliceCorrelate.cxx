// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSliceCorrelate.h"

#include <algorithm>
#include <cstring>


namespace wsplat
{
#if defined(__GNUC__)
// The 64-byte vector type is internal to this file (no ABI crosses it): the baseline clone's
// warning about passing it by value does not apply.
#pragma GCC diagnostic ignored "-Wpsabi"
namespace
{
typedef float Float16 __attribute__((vector_size(64)));
inline Float16 Load16(const float* p)
{
  Float16 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
} // namespace
/// The float sums of 32 output nodes from x: sum[t] for t < Lanes.
__attribute__((always_inline)) static inline void Block(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int x, float* sum)
{
  // Four accumulator pairs, one per tap column modulo 4: independent FMA chains.
  Float16 acc[4][2] = {};
  for (int b = 0; b < sh; ++b)
  {
    const float* row = img - b * stride + x;
    const float* w = s + b * sw;
    int a = 0;
    for (; a + 4 <= sw; a += 4)
    {
      for (int k = 0; k < 4; ++k)
      {
        acc[k][0] += w[a + k] * Load16(row - a - k);
        acc[k][1] += w[a + k] * Load16(row - a - k + 16);
      }
    }
    for (; a < sw; ++a)
    {
      acc[0][0] += w[a] * Load16(row - a);
      acc[0][1] += w[a] * Load16(row - a + 16);
    }
  }
  const Float16 s0 = (acc[0][0] + acc[1][0]) + (acc[2][0] + acc[3][0]);
  const Float16 s1 = (acc[0][1] + acc[1][1]) + (acc[2][1] + acc[3][1]);
  std::memcpy(sum, &s0, sizeof(s0));
  std::memcpy(sum + 16, &s1, sizeof(s1));
}
WSPLAT_TARGET_CLONES
void CorrelateRow(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale,
  double* out)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block(img, stride, s, sw, sh, x, sum);
    const int n = std::min(Lanes, xb - x);
    for (int t = 0; t < n; ++t)
    {
      out[x + t] += scale * sum[t];
    }
  }
}
WSPLAT_TARGET_CLONES
void CorrelateRowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count)
{
  for (int x = xa; x < xb; x += Lanes)
  {
    float sum[Lanes];
    Block(img, stride, s, sw, sh, x, sum);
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
#else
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
