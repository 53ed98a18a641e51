// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatPyramid.h
 * @brief The L2-optimal polynomial spline pyramid of Unser, Aldroubi and Eden (no VTK types).
 *
 * Contract. Level 0 holds the B-spline coefficients c_0 of the interpolating
 * spline of degree n (odd: 1, 3 or 5) of the input samples. Level j+1 holds
 * the coefficients of the orthogonal projection, in L2, of the level-j spline
 * onto the splines of twice the step:
 *
 *   REDUCE: c_{j+1} = 1/2 (b^{2n+1})^{-1} * [ (u_2^n * b^{2n+1}) * c_j ]_{down 2}
 *   EXPAND: e_j     = [c_{j+1}]_{up 2} * u_2^n               (exact refinement)
 *   DETAIL: d_j     = c_j - e_j   (orthogonal to the level-(j+1) space)
 *
 * (Unser, Aldroubi, Eden, "The L2 polynomial spline pyramid", IEEE TPAMI
 * 15(4), 1993, eqs. (3.8)-(3.10)), so c_j = e_j + d_j exactly (to rounding).
 *
 * This is the standard (not the centred) pyramid: the degrees are odd, and
 * coarse node l sits on fine node 2l, so coefficient k of level j is centred
 * at world position origin + 2^j k spacing on every reduced axis. The
 * centred pyramid is only needed for even degrees.
 *
 * Boundaries: every level is extended by whole-sample symmetry (mirror) at
 * both ends, which needs an odd length N (period 2N-2 on the fine grid maps
 * onto period N-1 on the coarse one). A level of even length is first padded
 * by one mirrored coefficient, c(N) = c(N-2); its detail then has N+1
 * coefficients, and its coarse level (N+2)/2. An axis is reduced while it has
 * 3 or more coefficients; shorter axes (and single-slice axes) keep their
 * step, so "down to 1-2 coefficients per axis".
 *
 * Thread safety: reentrant; the 3D passes run their lines through the given
 * ParallelFor with a chunking independent of the thread count (bit-identical
 * results for any number of threads).
 */
#ifndef wsplatPyramid_h
#define wsplatPyramid_h

#include "wsplatParallel.h"

#include <array>
#include <cstddef>
#include <functional>
#include <vector>

namespace wsplat
{
namespace pyramid
{
using Dims = std::array<std::size_t, 3>;

/// Length after mirror padding: N if N is odd or N < 3, else N + 1.
std::size_t PaddedLength(std::size_t n);
/// Coarse length: (PaddedLength(N) + 1) / 2 for N >= 3, N otherwise.
std::size_t ReducedLength(std::size_t n);
/// Whole-sample symmetric index into [0, n) for any integer i.
std::size_t MirrorIndex(long long i, std::size_t n);

/// Precomputed filters of one degree (1, 3 or 5).
struct Filters
{
  explicit Filters(int degree);
  int Degree;
  std::vector<double> Reduce;      ///< u_2^n * b^{2n+1}, centred (radius (3n+1)/2)
  std::vector<double> TwoScale;    ///< u_2^n, centred (radius (n+1)/2)
  std::vector<double> GramPoles;   ///< poles of b^{2n+1}
};

/// REDUCE of one line: c has n >= 3 samples, d gets ReducedLength(n).
void ReduceLine(const double* c, std::size_t n, double* d, const Filters& f);
/// EXPAND of one line: d has L samples, e gets nOut <= 2L-1 samples.
void ExpandLine(const double* d, std::size_t L, double* e, std::size_t nOut, const Filters& f);

/// One level of the pyramid (coefficient arrays, x fastest).
template <class T>
struct Level
{
  Dims Size{ { 0, 0, 0 } };        ///< coefficients of the approximation
  std::array<int, 3> Log2Step{ { 0, 0, 0 } }; ///< step along each axis, log2 of level-0 samples
  std::vector<T> Approximation;    ///< B-spline coefficients of this level
  Dims DetailSize{ { 0, 0, 0 } };  ///< padded size of the residual (0 on the coarsest level)
  std::vector<T> Detail;           ///< c_j - EXPAND(c_{j+1}) on the padded grid of this level
};

/// Number of REDUCE steps until every axis has at most 2 coefficients.
int MaximumLevels(const Dims& size);

/// Options of a pyramid build.
struct BuildOptions
{
  int Degree = 3;          ///< 1, 3 or 5
  int Levels = -1;         ///< REDUCE steps; -1 = MaximumLevels
  bool ComputeDetails = true;
  ParallelFor Parallel;    ///< threading hook
  /// Progress in [0, 1]; return false to abort (the build then throws wsplat::pyramid::Aborted).
  std::function<bool(double)> Progress;
};

struct Aborted
{
};

/**
 * Build the pyramid of samples (x fastest) of the given size. Levels[0] holds
 * the interpolating coefficients. Samples must be finite (checked by callers).
 */
template <class T, class S>
std::vector<Level<T>> Build(const S* samples, const Dims& size, const BuildOptions& options);

/// Separable 3D REDUCE (axes with >= 3 coefficients) and EXPAND (back onto `fine` size).
template <class T>
std::vector<T> Reduce3D(const std::vector<T>& c, const Dims& size, Dims& coarseSize, const Filters& f,
  const ParallelFor& pf = ParallelFor());
template <class T>
std::vector<T> Expand3D(const std::vector<T>& d, const Dims& coarseSize, const Dims& fineSize,
  const std::array<bool, 3>& reduced, const Filters& f, const ParallelFor& pf = ParallelFor());

/**
 * Squared L2 norm, in lattice units, of the mirror-extended spline sum_k c~(k) beta^n(x - k) over
 * the domain [0, N-1] of each axis (R for axes of length 1): the inner product in which REDUCE
 * is an orthogonal projection, so |c_j|^2 = |c_{j+1}|^2 + |d_j|^2 holds exactly on odd-length
 * levels. Computed from exact B-spline inner products b^{2n+1}. Multiply by the voxel volume
 * for world units.
 */
template <class T>
double SplineEnergy(
  const std::vector<T>& c, const Dims& size, int degree, const ParallelFor& pf = ParallelFor());

/// Reconstruct level j's coefficients from level j+1 and detail j (cropped to Levels[j].Size).
template <class T>
std::vector<T> Reconstruct(const Level<T>& fine, const Level<T>& coarse, const Filters& f);

} // namespace pyramid
} // namespace wsplat
#endif
