// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatBricks.h
 * @brief Level-0 spline coefficients of a sparse volume, in bricks, without a dense copy (no VTK types).
 *
 * A sparse volume (an OpenVDB grid: active voxels, background 0 everywhere else) is the
 * lattice Z^3 with finitely many nonzero samples. Its interpolating spline has coefficients
 * c = (b^n)^{-1} * f on all of Z^3; they decay away from the samples as |z_1|^d (z_1 the
 * dominant pole of the prefilter: 0.268 for cubic, 0.430 for quintic). BuildBricks tiles index
 * space into cubes of BrickSize coefficients aligned to multiples of BrickSize, and for every
 * cube whose neighbourhood holds a possibly nonzero sample:
 *
 * 1. fills the cube plus Ghost samples on each side from the source (the only dense memory, one
 *    block per worker),
 * 2. prefilters that block in double (mirror ends; the ghosts keep their influence on the cube below
 *    |z_1|^Ghost), and
 * 3. keeps the cube's coefficients.
 *
 * Cubes farther than Ghost from every sample are never touched: their coefficients are below
 * |z_1|^Ghost max|f| (|z_1|^Ghost = 7e-10 for cubic with the default Ghost of 16 = ceil(log(1e-9) /
 * log|z_1|); 25 for quintic, 0 for linear, whose prefilter is the identity). The bricks render
 * with SplatRenderer::Render(blocks, ...) as one volume; ReduceBricks makes the coarser levels.
 *
 * The model differs from the dense path only at the bounding box of the samples: the dense path
 * mirrors the samples there, the sparse path continues with the background 0 (which is what an
 * OpenVDB grid means).
 *
 * Thread safety: BuildBricks calls Fill and Occupied from the workers of options.Parallel, at the
 * same time for different blocks; they must be safe for that (read-only accessors are).
 */
#ifndef wsplatBricks_h
#define wsplatBricks_h

#include "wsplatParallel.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace wsplat
{
using Index3 = std::array<long long, 3>;

/// An unbounded lattice whose samples are 0 outside a bounded active set.
struct SparseSamples
{
  Index3 Begin{ { 0, 0, 0 } }, End{ { 0, 0, 0 } }; ///< bounding box of the active samples, [Begin, End)
  /// True when a sample in the box [lo, hi) may be nonzero (over-approximation allowed).
  std::function<bool(const Index3& lo, const Index3& hi)> Occupied;
  /// Write the samples of the box [lo, hi), x fastest, to out (0 where inactive).
  std::function<void(const Index3& lo, const Index3& hi, float* out)> Fill;
};

struct BrickOptions
{
  int BrickSize = 32; ///< coefficients per brick edge (>= 4)
  int Ghost = -1;     ///< samples read around a brick; -1: GhostFor(Degree, 1e-9)
  int Degree = 3;     ///< volume spline degree 1, 3 or 5
  /// Build only part Part of Parts (0 <= Part < Parts): the occupied cubes, in brick-index order,
  /// are cut into Parts contiguous runs of nearly equal length. Each brick is computed alone, so the
  /// parts of all Part together are the bricks of one build, to the last bit (MPI ranks).
  int Part = 0, Parts = 1;
  /// ReduceBricks: the relative size below which the coarse levels' tails are cut (the ghost of
  /// the inverse Gram filter, and tiles whose max |c| is at most this x the level's max |c|), in
  /// (0, 1e-3).
  double ReduceTolerance = 1e-6;
  /// ReduceBricks: the coarse bricks' edge (0 or >= the input's: the input's size); must divide the
  /// input's size. Smaller coarse bricks follow the data (and cut the tails) more closely.
  int CoarseBrickSize = 16;
  ParallelFor Parallel;
};

/// Ghost width at which the prefilter's dominant pole has decayed below `tolerance`.
int GhostFor(int degree, double tolerance);

struct CoefficientBrick
{
  Index3 Offset{ { 0, 0, 0 } }; ///< lattice index of the first coefficient
  pyramid::Dims Size{ { 0, 0, 0 } };
  int Log2Step = 0; ///< the level: lattice step 2^Log2Step level-0 samples on every axis
  std::vector<float> Coefficients; ///< x fastest
  /// Summaries of the coefficients: smallest, largest, sum of |c|, sum of c^2 (the spline's
  /// energy in lattice units up to the Gram weights; a bound on what skipping the brick drops).
  float Min = 0, Max = 0;
  double SumAbs = 0, Energy = 0;
  double MaxAbs() const { return std::max(std::fabs(static_cast<double>(this->Min)), std::fabs(static_cast<double>(this->Max))); }
};

struct BrickStats
{
  std::size_t Candidates = 0;   ///< cubes of the box dilated by the ghosts
  std::size_t Built = 0;        ///< cubes near samples, prefiltered and kept
  std::size_t SamplesRead = 0;  ///< samples filled (ghosts included)
  std::size_t Coefficients = 0; ///< coefficients kept
  int Ghost = 0;
};

/**
 * The coefficients of every brick near a possibly nonzero sample, ordered by brick index (z,
 * then y, then x). Throws std::invalid_argument for bad options or an empty box.
 */
std::vector<CoefficientBrick> BuildBricks(
  const SparseSamples& samples, const BrickOptions& options, BrickStats* stats = nullptr);

/**
 * One L2-optimal REDUCE of a level's bricks on Z^3 (the sparse path's pyramid): the coarse
 * coefficients, on the lattice of twice the step (coarse node l on fine node 2l), of the
 * orthogonal projection in L2(R^3) of the bricks' spline onto the splines of twice the step:
 *
 *   2 b^{2n+1} * c_{j+1} = [u_2^n * b^{2n+1} * c_j]_{down 2}   per axis (eqs. (3.8)-(3.10) of Unser,
 *   Aldroubi and Eden, "The L2 polynomial spline pyramid", IEEE TPAMI 15(4), 1993)
 *
 * which is the dense pyramid's REDUCE (wsplatPyramid.h) away from the faces of its domain; the
 * sparse volume has no faces: it continues with the background 0. Each axis is one pass over
 * runs of bricks along whole lines; the inverse Gram filter runs as the causal / anti-causal
 * recursions of the poles of b^{2n+1} with zero initial values, Ghost coarse samples beyond
 * what the data reach (options.Ghost; -1: ReduceGhostFor(Degree, ReduceTolerance): 23 for cubic,
 * where the dominant pole is -0.535). After each pass, tiles whose values are all at most
 * ReduceTolerance x the largest are dropped (the filter's tails far from the data). The coarse
 * bricks are the cubes left, cut to CoarseBrickSize (cubes of one size at multiples of it) and
 * dropped by the same rule, in brick-index order, with Log2Step + 1. The mass is kept (sum c_{j+1} = sum c_j / 8) up to the
 * tolerance. Uses Degree, Ghost, ReduceTolerance, CoarseBrickSize and Parallel of the options (not Part:
 * a coarse brick needs fine bricks of every part; render a part with PartOfBricks). Throws
 * std::invalid_argument for bricks of mixed sizes, levels or alignment, or none.
 *
 * Memory: the first pass reads the float bricks in place and frees them once it is done (move the
 * level in to let it go); the passes store float tiles (as the dense pyramid's passes), each line
 * computed in double.
 *
 * Thread safety: reentrant; rows of bricks run through options.Parallel, each row's sums in a
 * fixed order (the same result for any number of threads).
 */
std::vector<CoefficientBrick> ReduceBricks(
  std::vector<CoefficientBrick>&& fine, const BrickOptions& options, BrickStats* stats = nullptr);
/// ReduceBricks of a level that stays (not freed).
std::vector<CoefficientBrick> ReduceBricks(
  const std::vector<CoefficientBrick>& fine, const BrickOptions& options, BrickStats* stats = nullptr);

/// Coarse samples the inverse Gram filter of degree 2n+1 needs for `tolerance` (|z_1|^Ghost).
int ReduceGhostFor(int degree, double tolerance);

/**
 * The energy of the bricks' spline on Z^3 in lattice units of its step, c^T (G (x) G (x) G) c with
 * G = b^{2n+1} (multiply by the cell volume 8^Log2Step for level-0 units). With it the relative
 * L2 error of level J against level 0 is sqrt(1 - 8^J E_J / E_0) (Pythagoras: each level is the
 * orthogonal projection of the finer one; CLI.sparse_levels: within 3e-7 of the dense pyramid's,
 * which sums its details). The float coefficients limit 1 - 8^J E_J / E_0 to about 1e-7 of E_0.
 * Each brick's G c reads n coefficients of its neighbours; one block of (B + 2n)^3 doubles per
 * worker. Throws std::invalid_argument for bricks of mixed sizes.
 */
double BrickEnergy(const std::vector<CoefficientBrick>& bricks, int degree, const ParallelFor& pf = ParallelFor());

/// Part `part` of `parts` of bricks: contiguous runs of nearly equal length in their order (the
/// split of BrickOptions::Part), so that the parts together are the bricks.
std::vector<CoefficientBrick> PartOfBricks(std::vector<CoefficientBrick> bricks, int part, int parts);

/// Render views of bricks (valid while the bricks live), with their line summaries when given
/// (one per brick, SummarizeBricks) so that a skip threshold passes over empty lines unread, and
/// each brick's max |c| and sum |c| so that a brick below the threshold is passed over whole.
std::vector<LevelBlock> BrickBlocks(
  const std::vector<CoefficientBrick>& bricks, const std::vector<LineSummary>* lines = nullptr);

/// SummarizeLines of every brick.
std::vector<LineSummary> SummarizeBricks(const std::vector<CoefficientBrick>& bricks, const ParallelFor& pf = ParallelFor());
} // namespace wsplat
#endif
