// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSplat.h
 * @brief Exact X-ray (wavelet splat, eq. (4)) of one tensor B-spline basis function (no VTK types).
 *
 * Contract. The basis function is phi(x) = beta^n(w1) beta^n(w2) beta^n(w3),
 * w = M (x - x_k), where M = A^{-1} maps a world offset to lattice units (A's
 * columns are the world steps of the lattice axes: direction matrix times
 * spacing times 2^j). Its X-ray along the unit direction t at the screen
 * offset y = u X + v Y from the projected centre is the line integral, in
 * world length units,
 *
 *   chi(u, v) = int phi(x_k + y + s t) ds = int prod_i beta^n(p_i + s q_i) ds,
 *   p = M y, q = M t.
 *
 * It is the box spline whose directions are the projected lattice axes, each
 * repeated n+1 times (eqs. (6)-(7) give its Fourier transform). Here it is
 * evaluated exactly: the integrand is a polynomial of degree <= 3n between
 * the knot crossings s = (kappa - p_i)/q_i, so a Gauss-Legendre rule with
 * ceil((3n+1)/2) nodes on each piece is exact up to rounding. Nothing divides
 * by a projected length: an axis with q_i = 0 (exactly axis-aligned views,
 * views inside a coordinate plane) contributes the constant beta^n(p_i), and
 * a nearly vanishing q_i only pushes its knots outside the common support.
 *
 * Thread safety: immutable after construction; Evaluate may be called from any thread.
 */
#ifndef wsplatSplat_h
#define wsplatSplat_h

#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

namespace wsplat
{
class BoxSplineSplat
{
public:
  /// degree n in [0, 5]; worldToLattice = M (must be invertible and finite).
  BoxSplineSplat(int degree, const glm::dmat3& worldToLattice, const ScreenFrame& frame);

  /// chi(u, v): the X-ray at screen offset (u, v) from the projected centre (world units).
  double Evaluate(double u, double v) const;

  /// Half-extents of the support of chi along X and Y (world units).
  double HalfExtentU() const { return this->HalfU; }
  double HalfExtentV() const { return this->HalfV; }

  /// Integral of chi over the screen plane: |det A| (the integral of phi).
  double Mass() const { return this->Volume; }

  int GetDegree() const { return this->Degree; }
  const glm::dmat3& GetLatticeToWorld() const { return this->A; }
  const ScreenFrame& GetFrame() const { return this->Frame; }

private:
  int Degree;
  glm::dmat3 M, A;
  ScreenFrame Frame;
  glm::dvec3 PU, PV, Q; // p = u PU + v PV, q = Q
  double HalfU, HalfV, Volume;
  int GaussNodes;
};

/// Fast centred B-spline of degree 0..5 (same values as bspline::Value).
double FastBSpline(int n, double x);
} // namespace wsplat
#endif
