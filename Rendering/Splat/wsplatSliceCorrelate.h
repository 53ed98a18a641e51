// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSliceCorrelate.h
 * @brief The inner loops of the slice splats (wsplatSliceSplat.h, wsplatPerspectiveSlices.h): one
 * output row of the float correlation of a slice image with a stencil, the same with a stencil of
 * separable terms (a row pass and a column pass), the perspective gather, and the denormal guard
 * around them (no VTK types).
 *
 * The correlation is compiled for AVX-512, AVX2+FMA and the baseline (SSE2 on x86-64), each with
 * vectors of its own register width, and the widest the CPU has is used (picked at first use;
 * WSPLAT_SIMD=avx2 or baseline in the environment, or SetCorrelateSimd, asks for a narrower one).
 * The levels differ only in the order of the float sums (relative 1e-7). Thread safety: plain
 * functions; SetCorrelateSimd must not run beside a correlation; DenormalsOff changes the calling
 * thread's FP mode.
 */
#ifndef wsplatSliceCorrelate_h
#define wsplatSliceCorrelate_h

#include <cstddef>
#include <vector>
#if defined(__SSE__) || defined(__x86_64__)
#include <xmmintrin.h>
#endif

// Inner loops compiled for AVX-512, AVX2+FMA and the baseline, picked at load time.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(WSPLAT_NO_TARGET_CLONES)
#define WSPLAT_TARGET_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define WSPLAT_TARGET_CLONES
#endif

namespace wsplat
{
/// Flush denormal floats to zero in this thread while it lives (products of tiny coefficients and
/// stencil tails are below float's normal range; denormal arithmetic is ~100x slower on x86).
struct DenormalsOff
{
#if defined(__SSE__) || defined(__x86_64__)
  unsigned Saved = _mm_getcsr();
  DenormalsOff() { _mm_setcsr(this->Saved | 0x8040u); } // FTZ | DAZ
  ~DenormalsOff() { _mm_setcsr(this->Saved); }
#endif
};

constexpr int Lanes = 32; // output nodes per accumulator block (the image rows carry this much slack)

/// The instruction sets the correlation is compiled for, narrowest first.
enum class SimdLevel
{
  Baseline = 0, ///< the build's own target (SSE2 on x86-64)
  AVX2 = 1,     ///< AVX2 and FMA (x86-64-v3)
  AVX512 = 2    ///< AVX-512 F, BW, DQ, VL (x86-64-v4)
};
/// "baseline", "avx2", "avx512".
const char* SimdName(SimdLevel level);
/// The widest level this CPU runs.
SimdLevel SupportedSimd();
/// The level the correlation uses now.
SimdLevel CorrelateSimd();
/// Use `level`, capped at SupportedSimd() (tests, benchmarks).
void SetCorrelateSimd(SimdLevel level);

/// A zero-padded float image of one slice's splat inputs (rows of Stride floats: the pad, N0
/// elements, the pad and Lanes of slack), with each row's nonzero columns (First > Last: none).
struct PaddedImage
{
  std::vector<float> Data;
  int N0 = 0, N1 = 0;
  std::ptrdiff_t Stride = 0;
  std::vector<int> RowFirst, RowLast;
  double Scale = 1.0; // a power of two: the image holds its values / Scale
  bool Empty = true;
};

/**
 * out[x] += scale sum_{b < sh} sum_{a < sw} s[b sw + a] img[x - a - b stride] for x in [xa, xb): the
 * float accumulation of one output row of one slice image, added to the double row once. The
 * image rows must carry Lanes floats of slack past xb.
 */
void CorrelateRow(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb, double scale,
  double* out);

/// The same float sums added to `count` rows, out[k][x] += scale[k] sum (the perspective slice
/// splat's G_0, G_2 and G_4, wsplatPerspectiveSlices.h).
void CorrelateRowMoments(const float* img, std::ptrdiff_t stride, const float* s, int sw, int sh, int xa, int xb,
  const double* scale, double* const* out, int count);

/**
 * A stencil as a sum of Rank separable terms, g(a, b) ~ sum_{r < Rank} U[r w0 + a] V[r w1 + b]
 * (the first terms of its singular value decomposition); Residual = ||g - sum||_F / ||g||_F.
 */
struct SeparableStencil
{
  int Rank = 0;
  std::vector<float> U, V;
  double Residual = 1.0;
};
/**
 * The fewest terms (at most maxRank; widths at most MaxSeparableWidth) whose Residual <= tolerance,
 * scaled so that they sum as g does (g: w1 rows of w0 doubles). Rank 0 when none qualifies.
 */
constexpr int MaxSeparableWidth = 64;
SeparableStencil SeparateStencil(const double* g, int w0, int w1, double tolerance, int maxRank);

/// out[x] = sum_{a < sw} s[a] img[x - a] for x in [xa, xb), in float (the separable stencil's row
/// pass; sw <= MaxSeparableWidth, img needs Lanes floats of slack past xb).
void CorrelateLine(const float* img, const float* s, int sw, int xa, int xb, float* out);
/**
 * out[k][x] += scale[k] sum_{r < rank} sum_{b < sh} v[r sh + b] top[r plane - b stride + x] for x in
 * [xa, xb) (Lanes floats of slack past xb): the separable stencil's column pass.
 */
void CorrelateColumnsMoments(const float* top, std::ptrdiff_t stride, std::ptrdiff_t plane, const float* v, int rank,
  int sh, int xa, int xb, const double* scale, double* const* out, int count);

/**
 * The kept elements of n contiguous floats times `scale` (and share[i] where share is given) into
 * dst (zero where |c| <= skip), with their tallies: sums[0..3] = the sum of |c|, of the skipped
 * |c|, of the kept c, the largest kept |c|; kept = how many (the perspective splat's gather).
 */
void GatherKeptFloats(const float* src, const double* share, int n, double skip, double scale, double* dst, double* sums,
  long long& kept);

/**
 * The output columns [xa, xb) of row y that a sw x sh stencil reaches from the nonzero elements of
 * image rows y - sh + 1 .. y (rowFirst/rowLast: each row's first and last nonzero column, last <
 * first when none), clamped to [xLo, xHi). False when none.
 */
inline bool ReachedColumns(const int* rowFirst, const int* rowLast, int n0, long long n1, long long y, int sw, int sh,
  long long xLo, long long xHi, long long& xa, long long& xb)
{
  int first = n0, last = -1;
  for (long long r = (y - sh + 1 > 0 ? y - sh + 1 : 0); r <= (y < n1 - 1 ? y : n1 - 1); ++r)
  {
    first = rowFirst[r] < first ? rowFirst[r] : first;
    last = rowLast[r] > last ? rowLast[r] : last;
  }
  if (last < first)
  {
    return false;
  }
  xa = xLo > first ? xLo : first;
  xb = xHi < last + sw ? xHi : last + sw;
  return xa < xb;
}

/**
 * The correlation of a slice image with a separable stencil (sw x sh, st.Rank terms), output rows
 * [ya, yb) (image output coordinates, as CorrelateRowMoments' y) at the columns ReachedColumns
 * gives within [xLo, xHi): out[k][origin + y rowStride + x] += scale[k] sum. The row passes of the
 * image rows the band reads, ya - sh + 1 .. yb - 1, go to `rowsBuffer` (st.Rank planes; the
 * caller's, reused), the column pass reads them: st.Rank ((1 + (sh - 1) / (yb - ya)) sw + sh)
 * taps per node instead of sw sh.
 */
void CorrelateSeparable(const PaddedImage& img, int padX, int padY, const SeparableStencil& st, int sw, int sh,
  long long ya, long long yb, long long xLo, long long xHi, const double* scale, double* const* out, int count,
  std::ptrdiff_t origin, std::ptrdiff_t rowStride, std::vector<float>& rowsBuffer);
} // namespace wsplat
#endif
