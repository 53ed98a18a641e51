// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatApproximationError.h
 * @brief The least-squares approximation error of eqs. (10)-(11) (no VTK types).
 *
 * E(w) = 1 - |phi^(w)|^2 / sum_n |phi^(w + 2 pi n)|^2 is the error kernel of
 * the orthogonal projection onto splines of degree n_g (eq. (11)); for
 * phi = beta^{n_g} the denominator is the sampled kernel B^{2 n_g + 1}(w) in
 * closed form. The relative error on a grid of step h is
 * eps_r(h)^2 = int E(h w) |f^(w)|^2 dw / int |f^(w)|^2 dw (eq. (10)), the
 * exact error averaged over all shifts of f against the grid (Blu & Unser,
 * "Quantitative Fourier analysis of approximation techniques", IEEE TSP 47(10), 1999).
 *
 * Two signals: the 1D B-spline of degree n_v (f^ = beta^{n_v}^, the paper's
 * Table 1 and Figure 2) and the 2D splat of a tensor B-spline seen from a
 * view (f^ from the Fourier slice theorem, eqs. (6)-(7)).
 *
 * Thread safety: plain functions.
 */
#ifndef wsplatApproximationError_h
#define wsplatApproximationError_h

#include "wsplatSliceGrid.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

namespace wsplat
{
namespace error
{
/// Eq. (11) for grid B-splines of degree gridDegree at frequency w (rad per grid step).
double Kernel(int gridDegree, double w);

/// Eq. (10): relative L2 error of the projection of beta^{splatDegree}(x) onto splines of
/// degree gridDegree and step h (h relative to the B-spline's step).
double Relative1D(int splatDegree, int gridDegree, double h);

/// Eq. (10) with both integrals cut at |w| <= band (rad per B-spline step): the reading that
/// reproduces the fast decay of the printed Table 1 at small h (docs/table1.md).
double Relative1DBandLimited(int splatDegree, int gridDegree, double h, double band);

/**
 * Eq. (10) in 2D: relative L2 error of the projection of the splat of the tensor
 * B-spline beta^{splatDegree}(M x) seen along frame.Direction onto the 2D tensor
 * splines of degree gridDegree and step `step` (world units) on the axes X, Y.
 * latticeToWorld = A = M^{-1}.
 */
double RelativeSplat(int splatDegree, const glm::dmat3& latticeToWorld, const ScreenFrame& frame,
  int gridDegree, double step);
/**
 * Eq. (10) for a 1D cut of a splat: f(s) = chi(s cos(angle), s sin(angle)) through the centre of
 * the splat of beta^{splatDegree}(M x) seen along frame.Direction, projected on 1D splines of
 * degree gridDegree and step h (world units); f^ by quadrature of the exact splat. The
 * paper's Figure 2 plots the shortest and longest cuts (docs/table1.md).
 */
double RelativeCut(int splatDegree, const glm::dmat3& latticeToWorld, const ScreenFrame& frame,
  double angle, int gridDegree, double h);
/**
 * Eq. (10) on a slice grid (wsplatSliceGrid.h), exact up to rounding: the relative L2 error of
 * the least-squares projection of one splat onto the grid, averaged over the splat's shifts
 * against the grid. With xi the inner-product function of the splat (wsplatLineKernels.h) and
 * chi the splat in grid coordinates, Parseval turns eq. (10) into
 *   eps^2 = 1 - sum_D ginv(D_0) ginv(D_1) (xi * xi~)(D) / ||chi||^2,
 * ginv the inverse of the Gram sequence b^{2 n_g + 1}; the autocorrelation (xi * xi~)(D) and
 * ||chi||^2 are line integrals of B-splines of doubled degrees, evaluated exactly. A few hundred
 * microseconds instead of a 2D Fourier quadrature.
 */
double RelativeSplatOnSliceGrid(int splatDegree, int gridDegree, const SliceGrid& grid);
} // namespace error
} // namespace wsplat
#endif
