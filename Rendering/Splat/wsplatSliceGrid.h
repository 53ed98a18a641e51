// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSliceGrid.h
 * @brief The splat grid of a parallel view put on the projected lattice (shear-warp), and its exact stencils (no VTK types).
 *
 * Contract. A level's lattice x(k) = O + A k seen along t projects to screen offsets
 * u(k) = u(O) + sum_i k_i p_i, p_i = (a_i . X, a_i . Y). Cut the lattice into slices along the
 * axis S whose two other axes (U, V) project to the widest parallelogram, |det[p_U p_V]| maximal
 * (the shear-warp principal axis). The 2D B-spline grid of Method 2 is put on that projected
 * slice lattice: node l sits at screen offset Basis l, Basis = [h_U p_U, h_V p_V], with grid steps
 * h_a = P_a / M_a lattice steps (SnapStep: the nearest such ratio to the requested step, P <= 4,
 * M <= 16), node 0 at the projection of the world origin. In grid coordinates the coefficients of
 * slice k_S sit at z(k) = Origin + (k_U / h_U, k_V / h_V) + k_S Shear, so within one class
 * (k_U mod P_U, k_V mod P_V) of a slice they all have the same fractional phase, and the
 * least-squares kernel of eq. (12) of the whole class is one exact stencil
 *
 *   g(l) = MassFactor xi(l - z(k)),  xi as in wsplatLineKernels.h,  MassFactor = |det A| / |det Basis|
 *
 * (the dual function of eq. (9) is the grid B-spline, as in wsplatKernelTable.h, so the grid holds
 * inner products normalised by the cell area and the Gram filter is the same b^{2n_g+1} pair).
 * Every stencil sums to MassFactor exactly in its float form (rounding corrected), so mass is
 * conserved to double rounding. The grid approximates the splat in the same least-squares sense
 * as the paper's Cartesian grid; its cells are parallelograms, and the eq. (10) error of this grid
 * is error::RelativeSplatOnSliceGrid.
 *
 * Stencils are stored polyphase: for output class rho (node l = M lambda + rho) the coefficient of
 * class index alpha (k = P alpha + sigma) reaches plane lambda = alpha + beta + Q through the
 * sub-stencil S_delta(beta) = g(M beta + delta), so that the splat is a dense 2D correlation per
 * (slice, class, output class) (wsplatSliceSplat.h).
 *
 * Thread safety: value types; SliceStencils is immutable after Build.
 */
#ifndef wsplatSliceGrid_h
#define wsplatSliceGrid_h

#include "wsplatParallel.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <array>
#include <vector>

namespace wsplat
{
/// A grid step of P / M lattice steps.
struct RationalStep
{
  int P = 1, M = 1;
  double Value() const { return static_cast<double>(this->P) / this->M; }
};

/// The ratio P / M (P in [1, 4], M in [1, 16], P M <= 16) nearest to `target` in log scale (ties:
/// the finer). False when target is not within [1/16, 4] up to 10 % (no slice grid then).
bool SnapStep(double target, RationalStep& step);

struct SliceGrid
{
  int SliceAxis = 2;                            ///< S
  std::array<int, 2> Axes{ { 0, 1 } };          ///< U, V: the lattice axes of grid axes 0 and 1
  std::array<RationalStep, 2> Steps;            ///< h_U, h_V in lattice steps
  glm::dmat2 Basis{ 1.0 };                      ///< columns: screen offset of one grid step per axis
  glm::dmat2 Inverse{ 1.0 };
  glm::dvec2 Shear{ 0.0 };                      ///< grid coordinates of one slice step
  glm::dvec2 Origin{ 0.0 };                     ///< grid coordinates of lattice index 0
  double MassFactor = 1.0;                      ///< |det A| / |det Basis|
  /// Grid coordinates of lattice index k.
  glm::dvec2 Position(const glm::dvec3& k) const
  {
    return this->Origin + glm::dvec2(k[this->Axes[0]] / this->Steps[0].Value(), k[this->Axes[1]] / this->Steps[1].Value()) +
      k[this->SliceAxis] * this->Shear;
  }
};

/**
 * The slice grid of lattice A (columns: world steps of the lattice axes), lattice index 0 at world
 * point `origin`, seen in `frame`, with requested grid steps targets[i] (lattice steps of axis i;
 * only the two in-slice axes are used). Screen offsets are measured from the projection of the
 * world origin. False when a step cannot be snapped (SnapStep) or the view is degenerate.
 */
bool MakeSliceGrid(const glm::dmat3& A, const glm::dvec3& origin, const ScreenFrame& frame,
  const std::array<double, 3>& targets, SliceGrid& grid);

/// The stencils of one view for slices [FirstSlice, LastSlice] of a slice grid (see the file comment).
class SliceStencils
{
public:
  void Build(const SliceGrid& grid, int splatDegree, int gridDegree, long long firstSlice, long long lastSlice,
    const ParallelFor& pf = ParallelFor());

  /// Offsets d of the full stencil along grid axis a: [First(a), First(a) + Width(a)).
  int First(int a) const { return this->D0[a]; }
  int Width(int a) const { return this->W[a]; }
  /// Sub-stencil of output residue delta along axis a: beta in [BetaFirst(a, delta), + BetaCount(a, delta)).
  int BetaFirst(int a, int delta) const { return this->B0[a][delta]; }
  int BetaCount(int a, int delta) const { return this->BN[a][delta]; }
  /// Largest sub-stencil extent along axis a.
  int MaxBetaCount(int a) const { return this->BMax[a]; }

  /// Key of slice kS (global lattice index) and coefficient class (sigma0, sigma1).
  std::size_t Key(long long kS, int sigma0, int sigma1) const
  {
    return (static_cast<std::size_t>(kS - this->FirstSlice) * this->Grid.Steps[1].P + sigma1) * this->Grid.Steps[0].P +
      sigma0;
  }
  /// Integer node base I (node of class element alpha: M alpha + I + d) of a key.
  const std::array<long long, 2>& Base(std::size_t key) const { return this->Bases[key]; }
  /// Fractional phase of a key (z = M alpha + I + phase).
  const glm::dvec2& Phase(std::size_t key) const { return this->Phases[key]; }
  /// Sub-stencil of a key for residues (delta0, delta1): BetaCount(1) rows of BetaCount(0) floats.
  const float* SubStencil(std::size_t key, int delta0, int delta1) const
  {
    return this->Values.data() + key * this->PerKey + this->SubOffset[static_cast<std::size_t>(delta1) * this->Grid.Steps[0].M + delta0];
  }
  /// g(d) of a key at full-stencil offset d (d in the window), from the stored floats.
  float At(std::size_t key, int d0, int d1) const;

  const SliceGrid& GetGrid() const { return this->Grid; }
  long long GetFirstSlice() const { return this->FirstSlice; }
  long long GetLastSlice() const { return this->LastSlice; }
  std::size_t Size() const { return this->Bases.size(); }

private:
  SliceGrid Grid;
  long long FirstSlice = 0, LastSlice = -1;
  std::array<int, 2> D0{ { 0, 0 } }, W{ { 0, 0 } }, BMax{ { 0, 0 } };
  std::array<std::vector<int>, 2> B0, BN;
  std::vector<std::size_t> SubOffset;
  std::size_t PerKey = 0;
  std::vector<std::array<long long, 2>> Bases;
  std::vector<glm::dvec2> Phases;
  std::vector<float> Values;
};

/// Round to float and correct the largest entry of every binary exponent so that the floats sum
/// to `target` in double (to about 2^-24 of the smallest exponent present; ~1e-12 relative for stencils).
void RoundPreservingSum(const double* values, std::size_t n, double target, float* out);
} // namespace wsplat
#endif
