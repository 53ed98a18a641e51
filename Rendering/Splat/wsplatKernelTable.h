// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatKernelTable.h
 * @brief Per-view tables of the least-squares splat kernel xi_{h,theta} of eq. (12) (no VTK types).
 *
 * Contract. For a splat chi (wsplatSplat.h) and a grid of step H with tensor
 * B-splines of degree n_g, the dual-space coefficient that the splat centred
 * at screen point p adds to grid node l (position o + H l) is
 *
 *   g(l) = xi(H l + o - p),  xi(d) = 1/H^2 int chi(y) beta^{n_g}((y_u - d_u)/H) beta^{n_g}((y_v - d_v)/H) dy
 *
 * (eq. (12); the dual function of eq. (9) is taken to be the B-spline itself,
 * so the grid holds inner products and the dual -> spline step applies
 * (b^{2n_g+1} x b^{2n_g+1})^{-1}). With Method 1 (point sampling, Gross et
 * al.) the table holds chi itself: xi(d) = chi(-d) = chi(d).
 *
 * The table samples xi on a lattice of Q points per grid step and is read
 * with bilinear interpolation. Samples of chi are exact (box spline); the
 * integral against the grid B-spline is a midpoint rule on the lattice with
 * exactly integrated B-spline cell weights, so the table error is O(Q^-2):
 * see MeasureError and docs/kernels.md for the measured values.
 *
 * Layout: phase-major, so that all W x W nodes that one splat touches share
 * one set of bilinear weights and read contiguous rows.
 *
 * Thread safety: immutable after Build; lookups from any thread.
 */
#ifndef wsplatKernelTable_h
#define wsplatKernelTable_h

#include "wsplatParallel.h"
#include "wsplatSplat.h"

#include <vector>

namespace wsplat
{
class KernelTable
{
public:
  enum class Kind
  {
    LeastSquares, ///< eq. (12): inner products with the grid B-splines (Method 2)
    Sampled       ///< chi sampled at the nodes (Method 1, Gross et al.)
  };

  /**
   * Build the table of `splat` on a grid of step `step` (world units), grid
   * B-spline degree gridDegree (0, 1, 3 or 5; ignored for Sampled) and
   * oversampling (Q >= 1 lattice points per grid step).
   */
  void Build(const BoxSplineSplat& splat, double step, int gridDegree, int oversampling, Kind kind,
    const ParallelFor& pf = ParallelFor());

  /// Stencil size: a splat at continuous grid coordinate g touches nodes
  /// floor(g_u) - RadiusU() + a, a in [0, WidthU()) (same along v).
  int WidthU() const { return this->Wu; }
  int WidthV() const { return this->Wv; }
  int RadiusU() const { return this->Ru; }
  int RadiusV() const { return this->Rv; }
  int Oversampling() const { return this->Q; }
  double Step() const { return this->H; }
  int GridDegree() const { return this->GridDeg; }
  Kind GetKind() const { return this->TableKind; }

  /// xi(d) by bilinear interpolation, d in world units (0 outside the table).
  double Lookup(double du, double dv) const;

  /// Exact xi(d) at one point (slow; the reference the table approximates, up to the midpoint rule).
  double Direct(double du, double dv) const;

  /**
   * Stencil of phase (pu, pv), pu, pv in [0, Q]: entry [b][a] (b < WidthV rows of
   * WidthU) is xi(H (a - RadiusU) - pu H / Q, H (b - RadiusV) - pv H / Q). A splat at
   * grid coordinate g with fractional parts (f_u, f_v) reads phases floor(f Q) and
   * floor(f Q) + 1 with bilinear weights.
   */
  const float* Stencil(int pu, int pv) const
  {
    return this->Phases.data() +
      (static_cast<std::size_t>(pv) * (this->Q + 1) + pu) * static_cast<std::size_t>(this->Wu * this->Wv);
  }

  /// Build time of the last Build, in seconds.
  double BuildSeconds() const { return this->Seconds; }

  /// Sum of all table samples divided by Q^2 (equals the splat mass / H^2 up to the table error).
  double Mass() const;

private:
  double Sample(int iu, int iv) const; // xi at lattice point (iu, iv), 0 outside
  int Q = 1, Wu = 0, Wv = 0, Ru = 0, Rv = 0, GridDeg = 3;
  double H = 1.0;
  Kind TableKind = Kind::LeastSquares;
  int Nu = 0, Nv = 0, Cu = 0, Cv = 0; // lattice size and centre index
  std::vector<double> Lattice;        // xi on the lattice, Nu x Nv
  std::vector<float> Phases;          // (Q+1)^2 stencils of W x W
  const BoxSplineSplat* Splat = nullptr; // valid during Build and for Direct() while the splat lives
  double Seconds = 0;
};
} // namespace wsplat
#endif
