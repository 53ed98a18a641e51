// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSkip.h
 * @brief What a frame may skip: the coefficients whose splats cannot change the X-ray by more than a
 * given fraction of its L2 norm (no VTK types).
 *
 * Contract. The X-ray of a level is I = sum_k c_k s_k chi_k, s_k the domain share of coefficient k
 * (wsplatLevelView.h) and chi_k the X-ray of its basis function phi(A^{-1} x - k), all translates of
 * one splat chi. Dropping a set K of coefficients changes I by D = sum_{k in K} c_k s_k chi_k, so
 *
 *   ||D||_2 <= S ||chi||_2,   S = sum_{k in K} |c_k s_k|                    (triangle inequality)
 *   ||I||_2 >= |int I| / sqrt(area) = |sum_k c_k s_k| |det A| / sqrt(area) (Cauchy-Schwarz)
 *
 * with `area` that of a rectangle holding the support of I. Skipping every |c s| < t keeps
 * ||D||_2 <= fraction x budget x ||I||_2 when
 *
 *   S(t) ||chi||_2 sqrt(area) <= fraction budget |sum_k c_k s_k| |det A|,     (*)
 *
 * and AutoSkipThreshold returns the largest power of two t (less one ulp) that satisfies (*), from
 * the mass of the coefficients by binary exponent (MagnitudeHistogram). The bound holds for any
 * data; it is tight for nonnegative volumes whose skipped part is concentrated, and loose by the
 * square root of the area ratio for small coefficients scattered over the volume (the usual case:
 * the tails of B-spline prefilters around objects in air). The least-squares grid and the display
 * only shrink D (orthogonal projection, then sampling of the grid spline), so the bound holds for
 * the rendered image relative to the L2 norm of the whole projection.
 *
 * ||chi||_2 in closed form: ||chi||_2^2 = |det A| int beta^{2n+1}(tau w_0) beta^{2n+1}(tau w_1)
 * beta^{2n+1}(tau w_2) dtau with w = A^{-1} t (the autocorrelation of the tensor B-spline along the
 * ray), by Gauss-Legendre between the breakpoints (exact up to rounding).
 *
 * Thread safety: plain value types and functions.
 */
#ifndef wsplatSkip_h
#define wsplatSkip_h

#include "wsplatLevelView.h"

#include <glm/glm.hpp>

#include <array>
#include <cstddef>
#include <vector>

namespace wsplat
{
/// ||chi||_2 of the X-ray of beta^degree(A^{-1} x) along the unit direction t (world units).
double SplatL2Norm(int degree, const glm::dmat3& A, const glm::dvec3& t);

/**
 * The automatic skip threshold of (*): skip |c s| <= the result. relative = fraction x budget
 * (relative L2 of the whole projection); cell = |det A|; area: of a rectangle that holds the
 * support of the X-ray (world units). 0 when nothing may be skipped (also for relative <= 0).
 */
double AutoSkipThreshold(const MagnitudeHistogram& h, double relative, double splatNorm, double cell, double area);

/// The bound (*) gives for a skipped mass S = sum |c s| |det A|: ||D||_2 / ||I||_2 <= the result
/// (infinity when the signed mass is 0 and S > 0).
double SkipL2Bound(double skippedMass, double signedMass, double splatNorm, double cell, double area);
} // namespace wsplat
#endif
