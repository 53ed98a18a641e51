// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatPerspectiveSlices.h
 * @brief Perspective (cone-beam) splats as dense slice correlations: the perspective shear-warp
 * factorisation of Lacroute and Levoy on the least-squares slice grid (no VTK types).
 *
 * Geometry (issue 23). Let the level's lattice be x(k) = O + A k and the camera sit at lattice
 * coordinates c. Cut the lattice into slices along an axis S that the camera lies outside of
 * (every ray then crosses the slices once), U and V the two others. The central projection from c
 * maps slice k_S onto the base plane w = w_b (a plane of the lattice parallel to the slices) by a
 * homothety, exactly:
 *
 *   u_base = c_UV + mu_k (u - c_UV),   mu_k = (w_b - c_S) / (k_S - c_S).
 *
 * Along the ray through base point u_base the in-plane lattice coordinate is linear in the depth
 * w, with slope s(u_base) = (u_base - c_UV) / (w_b - c_S). So the cone-beam X-ray of the level is,
 * with no approximation,
 *
 *   I(u_base) = L(u_base) sum_k c_k int beta(w) beta^2((u_base - x_k) / mu_k - w s(u_base)) dw,   (P)
 *
 * x_k = c_UV + mu_k (k_UV - c_UV), L the world length of the ray per unit of w. In grid
 * coordinates z_a = u_a / h_a of the base plane (grid step h_a lattice steps), slice k_S is a 2D
 * spline of step rho_a = mu_k / h_a smeared along the ray.
 *
 * The splat of slice k_S (three steps):
 *  1. Resample: the slice's spline is projected (least squares) onto the unit-step spline of the
 *     slice's resampled lattice {phi_k + m} (phi_k: the phase of the slice's reference point, so
 *     that a far camera, rho = 1, resamples nothing): b = T c with the cross-Gram
 *     T(m, k) = tau_rho(phi_k + m - z_k), tau_rho(d) = int beta^n(y) beta^n((y + d) / rho) dy
 *     (ScaledGram, exact), separable and banded; the Gram inverse (b^{2n+1})^{-1} of the
 *     resampled lattice commutes with every stencil (all slices' lattices are unit lattices of the
 *     grid), so it is applied once to the summed grid.
 *  2. Correlate: every resampled slice is one dense 2D correlation with its exact stencil, the
 *     parallel slice grid's eq. (12) kernel (wsplatLineKernels.h) of unit in-plane steps at phase
 *     phi_k, smeared along the reference ray: c = -mu_k s_0 / h grid steps per slice step.
 *  3. Ray directions: the smear of the ray through z differs from the reference one; to first
 *     order its covariance change is (n+1)/12 mu_k^2 (s(z) s(z)^T - s_0 s_0^T) / h^2 (heat step,
 *     evaluated at the ray, outside the derivatives: it belongs to the ray, not the splat):
 *
 *       g = G_0 + 1/2 (n+1)/12 sum_ab D_ab(z) d_a d_b G_2,  D = s s^T - s_0 s_0^T (grid units),  (H)
 *
 *     G_2 the same splats weighted by mu_k^2 (one more accumulator in the same correlation).
 *     The pixels take the grid's spline at the ray's base point times L (projective map).
 * Neglected: beyond the second order of (H) and the fourth cumulant (CorrectRayDirections), what
 * the smear's exact transform beta^(w . s) / beta^(w . s_0) differs by (ErrorModel::
 * PerspectiveSliceError), and the resampling's own projection error (the unit lattice of a slice of
 * step rho != 1 does not contain its spline; of the order of the grid's own error).
 *
 * Thread safety: value types; PerspectiveSliceStencils is immutable after Build; the splat step
 * is reentrant and runs its work through the given ParallelFor, bit-identical for any thread count.
 */
#ifndef wsplatPerspectiveSlices_h
#define wsplatPerspectiveSlices_h

#include "wsplatClip.h"
#include "wsplatLevelView.h"
#include "wsplatParallel.h"
#include "wsplatPerspective.h"
#include "wsplatSliceCorrelate.h"
#include "wsplatSliceSplat.h"

#include <glm/glm.hpp>

#include <array>
#include <memory>
#include <vector>

namespace wsplat
{
/// tau_rho(d) = int beta^n(y) beta^n((y + d) / rho) dy (n odd in [1, 5], rho > 0), exact (truncated powers).
double ScaledGram(int n, double rho, double d);

/// tau_rho of one rho as polynomials between its knots (exact to rounding), for fast evaluation.
class ScaledGramPolynomial
{
public:
  ScaledGramPolynomial() = default;
  ScaledGramPolynomial(int n, double rho);
  double Evaluate(double d) const;
  /// out[i] = tau(d[i]) for ascending d[0..n) (the pieces walked, not searched).
  void EvaluateAscending(const double* d, int n, double* out) const;
  /// tau vanishes for |d| >= Radius() = (n + 1)(1 + rho) / 2.
  double Radius() const { return this->R; }

private:
  double R = 0;
  int Terms = 0;                        // 2n + 2 coefficients per piece
  std::vector<double> Left;              // left ends of the pieces of [-R, 0], ascending
  std::vector<double> Coefficients;      // per piece, Terms coefficients in (x - Left[i]), lowest first
};

/**
 * The preconditioner of the resampled lattices' Gram inverse (b^{2n+1})^{-1}: the FIR
 * Q = [q1, q0, q1] with Q^(0) = 1 and Q^(pi) = b^{2n+1}^(pi)^(-3/4), applied to every resampled
 * slice before its float correlation, and (b^{2n+1} Q)^{-1} to the summed grid after it (one more
 * pole, `Pole`). The product is the same filter; but what the float sums round is then amplified
 * near the grid's Nyquist frequency by 2.1 per axis for n = 3, not by 18.5 (the float noise of a
 * level-0 frame: 3e-6 -> 3e-7).
 */
struct GramPreconditioner
{
  double Q0 = 1, Q1 = 0, Pole = 0;
  static GramPreconditioner For(int n);
  /// The poles of (b^{2n+1} Q)^{-1}.
  std::vector<double> Poles(int n) const;
};

/// The banded cross-Gram of one lattice line resampled onto a unit lattice: input k (k < count)
/// sits at y0 + rho k (units of the output lattice); output m receives tau_rho(m - y_k) c_k
/// (convolved with the preconditioner Q when one is given).
struct LineResample
{
  long long First = 0;          ///< first output index
  int Outputs = 0;              ///< number of outputs
  int Width = 0;                ///< weights per input
  std::vector<int> Offset;      ///< per input: its first output, relative to First
  std::vector<double> Weights;  ///< per input: Width weights
  void Build(const ScaledGramPolynomial& tau, double rho, double y0, int count, const GramPreconditioner* q = nullptr);
};

/// The perspective slice grid of one view of one level (see the file comment).
struct PerspectiveSliceGrid
{
  int SliceAxis = 2;
  std::array<int, 2> Axes{ { 0, 1 } };
  glm::dvec2 Steps{ 1.0 };      ///< h_U, h_V: lattice steps per grid step
  glm::dvec3 Camera{ 0.0 };     ///< the camera in lattice coordinates
  double BaseDepth = 0;         ///< w_b
  glm::dvec2 Reference{ 0.0 };  ///< in-plane lattice index that fixes every slice's phase
  glm::dvec2 Slope{ 0.0 };      ///< s_0: the reference ray's in-plane lattice shift per unit depth

  double Magnification(double kS) const
  {
    return (this->BaseDepth - this->Camera[this->SliceAxis]) / (kS - this->Camera[this->SliceAxis]);
  }
  glm::dvec2 CameraUV() const { return glm::dvec2(this->Camera[this->Axes[0]], this->Camera[this->Axes[1]]); }
  /// Grid coordinates of the base-plane image of in-plane lattice point uv of slice kS.
  glm::dvec2 Position(const glm::dvec2& uv, double kS) const
  {
    const glm::dvec2 c = this->CameraUV();
    return (c + this->Magnification(kS) * (uv - c)) / this->Steps;
  }
  /// phi_k: the fractional grid coordinates of the reference point's image.
  glm::dvec2 Phase(long long kS) const;
  /// The stencil's smear: grid steps per slice step along the reference ray.
  glm::dvec2 Smear(long long kS) const { return -this->Magnification(static_cast<double>(kS)) * this->Slope / this->Steps; }
  /// The ray's slope through grid point z, in grid steps per slice step at unit magnification.
  glm::dvec2 SlopeAt(const glm::dvec2& z) const
  {
    return (z - this->CameraUV() / this->Steps) / (this->BaseDepth - this->Camera[this->SliceAxis]);
  }
};

/**
 * The perspective slice grid of lattice A (world steps of its axes, lattice index 0 at `origin`)
 * for `camera`, the basis functions of lattice box [lo, hi] (B-splines of `degree`) and grid
 * steps targets[a] (lattice steps of axis a). The base plane and the reference ray pass through
 * `center` (the screen's centre: every piece of a distributed volume gets the same grid). The
 * slice axis is the one whose slices the reference ray crosses most squarely among those the
 * camera lies outside of and where the reference ray runs at most `maxSlope` lattice steps across
 * per slice step (the stencils' smear) and the rays through the box's coefficients turn from it by
 * at most `maxTurn` per component (the reach of eq. (H)); with the four `screenCorners` (world
 * points of the screen's corner rays) only the rays on the screen count. False when no axis
 * qualifies (the cone-beam table path renders those views).
 */
bool MakePerspectiveSliceGrid(const glm::dmat3& A, const glm::dvec3& origin, const PerspectiveCamera& camera,
  const glm::dvec3& center, const std::array<double, 3>& targets, const glm::dvec3& lo, const glm::dvec3& hi,
  int degree, PerspectiveSliceGrid& grid, const std::vector<glm::dvec3>& screenCorners = {}, double maxSlope = 1.5,
  double maxTurn = 3.0);

/// The stencils and the resampling polynomials of slices [FirstSlice, LastSlice] of one view.
class PerspectiveSliceStencils
{
public:
  /// separableTolerance > 0: each stencil also as at most two separable terms within that relative
  /// Frobenius residual (SeparateStencil), where they cost less to correlate than the 2D stencil.
  void Build(const PerspectiveSliceGrid& grid, int splatDegree, int gridDegree, long long firstSlice,
    long long lastSlice, const ParallelFor& pf = ParallelFor(), double separableTolerance = 0.0);
  /// Offsets d of the stencils along grid axis a: [First(a), First(a) + Width(a)) holds every
  /// slice's (the window of the slice nearest the camera, whose smear is the widest).
  int First(int a) const { return this->D0[a]; }
  int Width(int a) const { return this->W[a]; }
  /// The stencil of slice kS: offsets [First(kS, a), First(kS, a) + Width(kS, a)) per axis.
  int First(long long kS, int a) const { return this->SliceD0[2 * static_cast<std::size_t>(kS - this->FirstSlice) + a]; }
  int Width(long long kS, int a) const { return this->SliceW[2 * static_cast<std::size_t>(kS - this->FirstSlice) + a]; }
  /// g(d) = xi(d - phi_k) of slice kS, Width(kS, 1) rows of Width(kS, 0) floats, summing to 1.
  const float* Stencil(long long kS) const { return this->Values.data() + this->Offsets[static_cast<std::size_t>(kS - this->FirstSlice)]; }
  /// The separable terms of slice kS's stencil (Rank 0: correlate the 2D stencil).
  const SeparableStencil& Separable(long long kS) const { return this->Terms[static_cast<std::size_t>(kS - this->FirstSlice)]; }
  const ScaledGramPolynomial& Gram(long long kS, int a) const { return this->Tau[2 * static_cast<std::size_t>(kS - this->FirstSlice) + a]; }
  const GramPreconditioner& Preconditioner() const { return this->Q; }
  const PerspectiveSliceGrid& GetGrid() const { return this->Grid; }
  long long GetFirstSlice() const { return this->FirstSlice; }
  long long GetLastSlice() const { return this->LastSlice; }
  int GetSplatDegree() const { return this->Degree; }

private:
  PerspectiveSliceGrid Grid;
  long long FirstSlice = 0, LastSlice = -1;
  int Degree = 3;
  std::array<int, 2> D0{ { 0, 0 } }, W{ { 0, 0 } };
  std::vector<int> SliceD0, SliceW;
  std::vector<std::size_t> Offsets;
  std::vector<float> Values;
  std::vector<SeparableStencil> Terms;
  std::vector<ScaledGramPolynomial> Tau;
  GramPreconditioner Q;
};

/// Buffers that SplatPerspectiveSlices keeps between calls (one per renderer).
struct PerspectiveWorkspace;
using PerspectiveWorkspacePtr = std::unique_ptr<PerspectiveWorkspace, void (*)(PerspectiveWorkspace*)>;
PerspectiveWorkspacePtr MakePerspectiveWorkspace();

/**
 * Steps 1-2 of the file comment: g0 (and g2, g4: the same weighted by mu_k^2, mu_k^4; g4 may be
 * null) receive, at the nodes [lo[a], lo[a] + count[a]) of the base grid (row-major, axis 0
 * fastest), the stencils of every resampled slice of `blocks` (c' = c x domain shares x kept
 * fraction of the clipping planes, those with |c'| <= skipBelow left out); the Gram inverse of the
 * resampled lattice is not applied yet.
 */
void SplatPerspectiveSlices(const std::vector<LevelBlock>& blocks, const PerspectiveSliceStencils& stencils,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, double skipBelow, const ClipSet& clip,
  const ParallelFor& pf, PerspectiveWorkspace& workspace, std::vector<double>& g0, std::vector<double>& g2,
  std::vector<double>* g4, SplatTally& tally);

/**
 * Step 3, eq. (H) to second order on the window [lo, lo + count) of the grid:
 *   g0 += 1/2 s2 D(z) : grad^2 g2 + 1/8 s2^2 (D(z) : grad^2)^2 g4,   s2 = (n+1)/12
 * (the second term when g4 is given: the smear's Gaussian part exactly to second order in D);
 * fourth-order central differences for the first term, second-order ones for the second, zero
 * beyond the window. With `region` (window nodes u0, u1, v0, v1, inclusive) only the nodes there.
 */
void CorrectRayDirections(std::vector<double>& g0, const std::vector<double>& g2, const std::vector<double>* g4,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const PerspectiveSliceGrid& grid, int splatDegree,
  const ParallelFor& pf = ParallelFor(), const std::array<int, 4>* region = nullptr);

/**
 * The transposes of SplatPerspectiveSlices (no skip, no clipping) and of CorrectRayDirections
 * (on the whole window), for the X-ray's adjoint (SplatRenderer::Adjoint).
 *
 * SplatPerspectiveSlicesAdjoint: out(k) = share(k) sum over slice k_S's resampled nodes m of
 * T(m, k) sum_l (y0 + mu^2 y2 + mu^4 y4)(l) s(l - m), with the forward's float stencils s and
 * cross-Gram weights T (preconditioned), for every coefficient of `block` (x fastest).
 * CorrectRayDirectionsAdjoint: y2 = L2^T y0 and y4 = L4^T y0 for g0 += L2 g2 + L4 g4 (eq. (H));
 * the difference operators are even, so each transpose is the same differences of the node-
 * weighted y0.
 */
void SplatPerspectiveSlicesAdjoint(const LevelBlock& block, const PerspectiveSliceStencils& stencils,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const double* y0, const double* y2,
  const double* y4, double* out, const ParallelFor& pf);
void CorrectRayDirectionsAdjoint(const std::vector<double>& y0, std::vector<double>& y2, std::vector<double>& y4,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const PerspectiveSliceGrid& grid, int splatDegree,
  const ParallelFor& pf = ParallelFor());
} // namespace wsplat
#endif
