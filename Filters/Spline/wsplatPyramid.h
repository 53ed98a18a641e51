// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatPyramid.h
 * @brief The L2-optimal polynomial spline pyramid of Unser, Aldroubi and Eden on the object's domain (no VTK types).
 *
 * Contract. Level 0 holds the B-spline coefficients c_0 of the interpolating spline of degree n
 * (odd: 1, 3 or 5) of the input samples (mirror boundary conditions for the interpolation), and
 * the object is the level-0 spline f_0 = sum_k c_0(k) beta^n(x - k) over those N coefficients:
 * it lives on its support, the domain D = [-(n+1)/2, N - 1 + (n+1)/2] of every axis (level-0
 * steps). Level j+1 holds the orthogonal projection, in L2(D), of the level-j spline onto the
 * splines of twice the step restricted to D:
 *
 *   REDUCE: G_D c_{j+1} = A_D c_j,  G_D(l, m) = int_D beta_{j+1,l} beta_{j+1,m},  A_D(l, k) = int_D beta_{j,k} beta_{j+1,l}
 *   EXPAND: e_j = [c_{j+1}]_{up 2} * u_2^n   (exact refinement)
 *   DETAIL: d_j = c_j - e_j   (orthogonal to the level-(j+1) space in L2(D))
 *
 * Away from D's faces G_D = 2 b^{2n+1} and A_D = u_2^n * b^{2n+1}: the interior is exactly the
 * REDUCE of the paper (Unser, Aldroubi, Eden, "The L2 polynomial spline pyramid", IEEE TPAMI
 * 15(4), 1993, eqs. (3.8)-(3.10)). Near the faces the inner products are the exact integrals over
 * D (boundary-adapted projection). Because constants lie in every restricted space and D holds
 * the support of f_0, every level has the mass of level 0: int_D f_j = int f_0 = sum c_0, and
 * f_j -> f_0 as j falls; no mirror extension makes coarse levels larger or brighter than the
 * object. The nesting S_{j+1}|D in S_j|D makes P_{j+1} P_j = P_{j+1}, and Pythagoras holds in
 * L2(D): |f_j|^2 = |f_{j+1}|^2 + |d_j|^2.
 *
 * Lattices: level j holds every basis function that overlaps D; the outermost ones, with less than
 * 5 % of their energy in D, are tied to the nearest free coefficient (extended B-splines of degree
 * 0: the constants stay in the space and G_D well conditioned). Coefficient index i of an axis is lattice index
 * First + i, centred at 2^j (First + i) level-0 steps; First is 0 at level 0 and -1 or -2 at
 * coarse levels. Fraction[a][i] is the share of basis function i's mass inside D along axis a (1
 * in the interior): rendering level j means splatting c_j(k) Fraction(k) (the mass of f_j on D),
 * see LevelView::Fraction. The number of levels and the steps per axis follow the nominal lengths
 * N -> ReducedLength(N) (an axis is reduced while its nominal length is >= 3).
 *
 * This is the standard (not the centred) pyramid: the degrees are odd, and coarse node l sits on
 * fine node 2l.
 *
 * Thread safety: reentrant; the 3D passes run their lines through the given ParallelFor with a
 * chunking independent of the thread count (bit-identical results for any number of threads).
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

/// Nominal length after one REDUCE (it sets how many levels an axis has): (N + 1) / 2 rounded up
/// to the next odd padding, that is (PaddedLength(N) + 1) / 2 for N >= 3, N otherwise.
std::size_t PaddedLength(std::size_t n);
std::size_t ReducedLength(std::size_t n);
/// Whole-sample symmetric index into [0, n) for any integer i (the interpolation's boundary).
std::size_t MirrorIndex(long long i, std::size_t n);

/// Precomputed interior filters of one degree (1, 3 or 5).
struct Filters
{
  explicit Filters(int degree);
  int Degree;
  std::vector<double> Reduce;      ///< u_2^n * b^{2n+1}, centred (radius (3n+1)/2)
  std::vector<double> TwoScale;    ///< u_2^n, centred (radius (n+1)/2)
  std::vector<double> Gram;        ///< b^{2n+1}, centred (radius n)
};

/// The coefficients of one axis of one level: lattice indices [First, First + Count).
struct AxisLattice
{
  long long First = 0;
  std::size_t Count = 0;
  int Log2Step = 0; ///< the step, log2 of level-0 steps
};

/// int_lo^hi beta^n((x - c1) / s1) beta^n((x - c2) / s2) dx, exactly (Gauss on the knot intervals).
double ProductIntegral(int n, double c1, double s1, double c2, double s2, double lo, double hi);

/**
 * One REDUCE / EXPAND step along one axis on the domain [lo, hi] (level-0 steps): the restricted
 * Gram matrix of the coarse lattice (banded, Cholesky-factored once) and the exact boundary rows.
 */
class AxisStep
{
public:
  AxisStep(const Filters& f, const AxisLattice& fine, double lo, double hi);
  const AxisLattice& Fine() const { return this->FineLattice; }
  const AxisLattice& Coarse() const { return this->CoarseLattice; }
  /// coarse = G_D^-1 A_D fine (Fine().Count values in, Coarse().Count out).
  void Reduce(const double* fine, double* coarse) const;
  /// Lines handled together by ReduceLanes and ExpandLanes.
  static constexpr std::size_t Lanes = 16;
  /// Reduce of Lanes interleaved lines, fine[k * Lanes + w] -> coarse[i * Lanes + w]: every line
  /// gets Reduce's operations in Reduce's order (the same result to the last bit), vectorised
  /// across the lines.
  void ReduceLanes(const double* fine, double* coarse) const;
  /// The transpose of Reduce: fine = A_D^T T (T^T G_D T)^-1 T^T coarse (T: the ties), the same
  /// factors in reverse order (Coarse().Count values in, Fine().Count out).
  void ReduceTransposed(const double* coarse, double* fine) const;
  /// ReduceTransposed of Lanes interleaved lines (the layout of ReduceLanes).
  void ReduceTransposedLanes(const double* coarse, double* fine) const;
  /// Share of each coarse basis function's mass inside the domain.
  const std::vector<double>& CoarseFraction() const { return this->Fraction; }
  /// The untied (free) coarse coefficients, and how coefficient i follows them:
  /// c[i] = sum_k TieWeights(i)[k] free[TieFirst(i) + k] (one weight 1 for a free coefficient).
  std::size_t Free() const { return this->FreeCount; }
  std::size_t TieFirst(std::size_t i) const { return this->TieFirstIndex[i]; }
  const std::vector<double>& TieWeights(std::size_t i) const { return this->TieWeightList[i]; }

private:
  template <std::size_t W>
  void ReduceInterleaved(const double* fine, double* coarse) const;
  template <std::size_t W>
  void ReduceTransposedInterleaved(const double* coarse, double* fine) const;
  template <std::size_t W>
  void SolveTied(const double* in, double* out) const; // T S^-1 T^T, W lines interleaved
  int Degree;
  AxisLattice FineLattice, CoarseLattice;
  std::vector<double> TwoScale;
  std::vector<long long> RowFirst; // A_D row l: fine indices RowFirst[l] .. + RowWidth - 1 (lattice)
  int RowWidth = 0;
  std::vector<double> Rows;        // Coarse().Count x RowWidth
  std::vector<double> Band;        // Cholesky factor of the folded G_D: Free x (n + 1), [p][t] = L(p, p - t)
  std::size_t FreeCount = 0;                // untied coefficients
  std::vector<std::size_t> TieFirstIndex;   // per coefficient: first free coefficient it follows
  std::vector<std::vector<double>> TieWeightList;
  std::vector<double> Fraction;
};

/**
 * The spline of `coarse` (step 2^{j+1}) in the basis of the finer lattice `fine` (step 2^j), by
 * the two-scale relation: fine[i] = sum_l u(k - 2l) coarse[l], k = fine.First + i. Exact on the
 * domain when `fine` holds every fine basis function that meets it.
 */
void ExpandLine(const AxisLattice& coarse, const double* c, const AxisLattice& fine, double* e, const Filters& f);
/// ExpandLine of AxisStep::Lanes interleaved lines (c[l * Lanes + w] -> e[i * Lanes + w]), each
/// with ExpandLine's operations in its order.
void ExpandLanes(const AxisLattice& coarse, const double* c, const AxisLattice& fine, double* e, const Filters& f);

/// All basis functions of step 2^log2Step that meet the open domain (lo, hi) (level-0 steps).
AxisLattice LatticeOnDomain(int degree, int log2Step, double lo, double hi);

/// The Gram matrix of one axis's lattice restricted to [lo, hi] (banded): energies in L2(D).
class AxisGram
{
public:
  AxisGram(int degree, const AxisLattice& lattice, double lo, double hi);
  /// out = G c (Count values).
  void Apply(const double* c, double* out) const;
  /// The band's half width n (G(i, i + d) = 0 for |d| > n).
  int HalfWidth() const { return this->Degree; }
  /// G(i, i + d) for |d| <= HalfWidth(); 0 where i + d leaves the lattice.
  double At(std::size_t i, int d) const
  {
    const long long j = static_cast<long long>(i) + d;
    return j < 0 || j >= static_cast<long long>(this->Count) ? 0.0
                                                             : this->Band[i * (2 * this->Degree + 1) + (d + this->Degree)];
  }

private:
  int Degree;
  std::size_t Count;
  std::vector<double> Band; // Count x (2n + 1), [k][t] = G(k, k + t - n)
  std::vector<double> BandByTap; // the same, (2n + 1) x Count
};

/// One level of the pyramid (coefficient arrays, x fastest).
template <class T>
struct Level
{
  Dims Size{ { 0, 0, 0 } };                   ///< coefficients of the approximation
  std::array<int, 3> Log2Step{ { 0, 0, 0 } }; ///< step along each axis, log2 of level-0 samples
  std::array<long long, 3> First{ { 0, 0, 0 } }; ///< lattice index of coefficient 0 per axis
  std::vector<T> Approximation;               ///< B-spline coefficients of this level
  std::array<std::vector<double>, 3> Fraction; ///< per axis: share of each basis function's mass in D
  /// The residual's lattice: every basis function of this step that meets the domain (level 0:
  /// the N coefficients and the (n+1)/2 ... n next to them on each side, where c_0 = 0; coarse
  /// levels: their own lattice). 0 on the coarsest level.
  Dims DetailSize{ { 0, 0, 0 } };
  std::array<long long, 3> DetailFirst{ { 0, 0, 0 } };
  std::vector<T> Detail;                      ///< c_j - EXPAND(c_{j+1}) on the residual's lattice
  AxisLattice Axis(int a) const { return { this->First[a], this->Size[a], this->Log2Step[a] }; }
  std::array<AxisLattice, 3> Lattice() const { return { { this->Axis(0), this->Axis(1), this->Axis(2) } }; }
  std::array<AxisLattice, 3> DetailLattice() const
  {
    std::array<AxisLattice, 3> l;
    for (int a = 0; a < 3; ++a)
      l[a] = { this->DetailFirst[a], this->DetailSize[a], this->Log2Step[a] };
    return l;
  }
};

/// The object's domain [Lo[a], Hi[a]] per axis, level-0 steps, for level-0 size `size` and degree n.
struct Domain
{
  std::array<double, 3> Lo{ { 0, 0, 0 } }, Hi{ { 0, 0, 0 } };
  static Domain Of(const Dims& size, int degree);
};

/// Number of REDUCE steps until every axis has a nominal length of at most 2.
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

/// One separable 3D REDUCE of level `fine` (axes with reduce[a]) on the domain; fills the coarse
/// level's Size, First, Log2Step, Approximation and Fraction.
template <class T>
void Reduce3D(const Level<T>& fine, const std::array<bool, 3>& reduce, const Domain& domain, int degree,
  Level<T>& coarse, const ParallelFor& pf = ParallelFor());
/// The coarse level's spline on the lattice `target` (EXPAND along the axes whose step differs).
template <class T>
std::vector<T> Expand3D(const Level<T>& coarse, const std::array<AxisLattice, 3>& target, int degree,
  const ParallelFor& pf = ParallelFor());

/**
 * Squared L2(D) norm, in lattice units of its step, of the spline sum_k c(k) beta_j,k on the
 * lattice `lattice` (a level's Lattice() or DetailLattice()): c^T (G_x (x) G_y (x) G_z) c with the
 * restricted Gram matrices. Multiply by the cell volume of the level for world units.
 */
template <class T>
double SplineEnergy(const std::vector<T>& c, const std::array<AxisLattice, 3>& lattice, const Domain& domain, int degree,
  const ParallelFor& pf = ParallelFor());

/**
 * The lattices and domain shares of level `level` of Build's pyramid of a volume of `size`
 * (Size, First, Log2Step, Fraction; no coefficients), as Build makes them. Throws
 * std::invalid_argument beyond MaximumLevels(size).
 */
Level<double> LevelShape(const Dims& size, int degree, int level);

/**
 * The adjoint of Build's linear map from the samples (x fastest, `size`) to the coefficients of
 * level `level`: w holds values on that level's lattice (LevelShape), the result values on the
 * samples. Separable: per axis the transposes of the REDUCE steps (AxisStep::ReduceTransposed)
 * from the coarsest down, then of the interpolation prefilter (DirectTransformLineTransposed).
 * <Build(x)_level, w> = <x, LevelAdjoint(w)> to double rounding.
 */
std::vector<double> LevelAdjoint(const std::vector<double>& w, const Dims& size, int degree, int level,
  const ParallelFor& pf = ParallelFor());

/// Reconstruct level j's coefficients from level j+1 and detail j, on the residual's lattice
/// (level 0: zero beyond the N coefficients).
template <class T>
std::vector<T> Reconstruct(const Level<T>& fine, const Level<T>& coarse, int degree);

} // namespace pyramid
} // namespace wsplat
#endif
