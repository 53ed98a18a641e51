// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatGridFilters.h
 * @brief Digital filters of Method 2 on the 2D splat grid (no VTK types).
 *
 * Grids are row-major (u fastest), node (i, j) at origin + step (i, j).
 *  - DualToSpline: inner products -> B-spline coefficients, the inverse of the
 *    Gram filter b^{2n+1} (x) b^{2n+1} (IIR, mirror boundaries).
 *  - UpsampleByTwo: the two-scale relation of odd degree n, step h -> h/2 (exact).
 *  - SplineToScreen: values of the spline at the pixel centres (separable; at
 *    grid nodes this is the spline -> cardinal FIR b^n).
 *  - SplineToScreenAffine: the same for a grid whose axes are an affine image of the screen's.
 *
 * Thread safety: reentrant; rows are processed through the given ParallelFor.
 */
#ifndef wsplatGridFilters_h
#define wsplatGridFilters_h

#include "wsplatParallel.h"

#include <cstddef>
#include <vector>

namespace wsplat
{
struct Grid2D
{
  int Nu = 0, Nv = 0;
  double OriginU = 0, OriginV = 0, Step = 1;
  std::vector<double> Values;
  double& At(int i, int j) { return this->Values[static_cast<std::size_t>(j) * this->Nu + i]; }
  double At(int i, int j) const { return this->Values[static_cast<std::size_t>(j) * this->Nu + i]; }
};

/// Apply (b^{2n+1} (x) b^{2n+1})^{-1} in place (n = grid degree; nothing to do for n = 0).
void DualToSpline(Grid2D& grid, int degree, const ParallelFor& pf = ParallelFor());

/// The same for several degrees at once, (b^{2 d_1 + 1} (x) ...)^{-1} for d in `degrees`, with the
/// recursions run across whole rows (SIMD): the perspective slice grid's two Gram inverses.
void DualToSpline(Grid2D& grid, const std::vector<int>& degrees, const ParallelFor& pf = ParallelFor());
/// The same for any symmetric all-pole filter: its poles (in (-1, 1)), the gain prod (1 - z)(1 - 1/z).
void ApplyPoles(Grid2D& grid, const std::vector<double>& poles, const ParallelFor& pf = ParallelFor());

/// Nodes of an IIR margin: beyond it the dual -> spline boundary error is below tol (relative).
int DualToSplineMargin(int degree, double tol = 1e-9);

/// Refine a spline grid of odd degree by two: same function, half the step (2N-1 nodes per axis).
Grid2D UpsampleByTwo(const Grid2D& grid, int degree, const ParallelFor& pf = ParallelFor());

/**
 * Values of the spline sum_l c(l) beta^n((y - o)/h - l) at the pixel centres
 * u_i = u0 + i P_u, v_j = v0 + j P_v, i < width, j < height (row-major float output; P_u, P_v:
 * the pixel's width and height).
 */
void SplineToScreen(const Grid2D& grid, int degree, double u0, double v0, double pixelU, double pixelV, int width,
  int height, float* out, const ParallelFor& pf = ParallelFor());
/**
 * Values of the spline sum_l c(l) beta^n(z_0 - l_0) beta^n(z_1 - l_1) (l: node indices of the
 * grid) at pixel (i, j) with grid coordinates z = z00 + i dzdi + j dzdj, i < width, j < height
 * (row-major float output): the cardinal form at screen resolution of a grid whose axes are not
 * the screen's (a slice grid, wsplatSliceGrid.h). For n = 0 the node nearest z (ties upwards).
 */
void SplineToScreenAffine(const Grid2D& grid, int degree, const double z00[2], const double dzdi[2],
  const double dzdj[2], int width, int height, float* out, const ParallelFor& pf = ParallelFor());
/**
 * The same for a projective map of the pixels onto the grid, times a weight: pixel (i, j) gets
 * w(i, j) S(z(i, j)), z_a = N_a(i, j) / D(i, j), w = |R(i, j)| / D(i, j), with N_a, D and the three
 * components of R affine in (i, j) (coefficients {constant, per i, per j}); pixels with D <= 0 are 0.
 * The perspective slice grid's pixels (wsplatPerspectiveSlices.h): z the ray's base point, w its
 * world length per unit of depth.
 */
void SplineToScreenProjective(const Grid2D& grid, int degree, const double num[2][3], const double den[3],
  const double ray[3][3], int width, int height, float* out, const ParallelFor& pf = ParallelFor());

/**
 * Transposes (adjoints) of the filters above, for the X-ray's adjoint (SplatRenderer::Adjoint):
 * <F a, b> = <a, F^T b> to double rounding. The mirror-boundary Gram inverses are W F W^-1 with W
 * halving the end nodes of every line (bspline::DirectTransformLineTransposed); the samplings at
 * the pixels scatter every pixel's value with the weights that its forward evaluation gathers.
 */
void DualToSplineAdjoint(Grid2D& grid, int degree, const ParallelFor& pf = ParallelFor());
void DualToSplineAdjoint(Grid2D& grid, const std::vector<int>& degrees, const ParallelFor& pf = ParallelFor());
void ApplyPolesAdjoint(Grid2D& grid, const std::vector<double>& poles, const ParallelFor& pf = ParallelFor());
/// Adds the transpose of SplineToScreen applied to `image` (width x height) to grid.Values (Nu x
/// Nv, sized by the caller; its OriginU, OriginV and Step place it as in the forward).
void SplineToScreenAdjoint(const double* image, int degree, double u0, double v0, double pixelU, double pixelV, int width, int height,
  Grid2D& grid);
/// Adds the transpose of SplineToScreenAffine applied to `image` (width x height) to grid.Values
/// (Nu x Nv, sized by the caller).
void SplineToScreenAffineAdjoint(const double* image, int degree, const double z00[2], const double dzdi[2],
  const double dzdj[2], int width, int height, Grid2D& grid);
/// Adds the transpose of SplineToScreenProjective applied to `image` to grid.Values.
void SplineToScreenProjectiveAdjoint(const double* image, int degree, const double num[2][3], const double den[3],
  const double ray[3][3], int width, int height, Grid2D& grid);
} // namespace wsplat
#endif
