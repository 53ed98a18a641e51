// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatLineKernels.h
 * @brief Exact 1D piecewise polynomials and the line integral behind the slice stencils (no VTK types).
 *
 * Contract. On a grid aligned with the projected lattice (wsplatSliceGrid.h), the least-squares
 * splat kernel of eq. (12) of every basis function of one lattice slice is the same function
 *
 *   xi(x1, x2) = int beta^N(w) K1(x1 - w c1) K2(x2 - w c2) dw,                       (*)
 *
 * where w runs through the basis function along the slice axis, c is the shift of its projection
 * per slice step in grid units, and K_a is the 1D inner product of the lattice B-spline (step
 * 1/h_a grid steps) with the grid B-spline,
 *
 *   K_a(e) = int h_a beta^n(h_a u) beta^{n_g}(e - u) du          (ScaledCorrelation),
 *
 * a piecewise polynomial of degree n + n_g + 1 whose knots lie on a lattice of step 1/p_a for
 * h_a = p_a / m_a. The integrand of (*) is a piecewise polynomial in w whose breakpoints are known,
 * so Gauss-Legendre rules on the pieces make (*) exact up to rounding: no table, no phase
 * interpolation. The eq. (10) error of the grid uses (*) with doubled degrees (the autocorrelation
 * of xi), wsplatApproximationError.h.
 *
 * K_a is stored on its pieces as polynomials of the local coordinate s in [-1, 1], fitted to exact
 * values at Chebyshev points (max deviation from brute-force quadrature ~1e-15 relative, tested).
 *
 * Thread safety: value types; GaussLegendre is thread-safe (rules built once, then read-only).
 */
#ifndef wsplatLineKernels_h
#define wsplatLineKernels_h

#include "wsplatMath.h"

#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

namespace wsplat
{
/// Gauss-Legendre nodes and weights on [-1, 1].
struct GaussLegendreRule
{
  std::vector<double> X, W;
};

/// The n-point rule (n in [1, 64]), exact for polynomials of degree 2n - 1.
const GaussLegendreRule& GaussLegendre(int n);

/**
 * f(x) = sum_k C[i][k] T_k(s) (Chebyshev polynomials, evaluated by Clenshaw's recurrence) on piece
 * i = floor((x - Begin) Density), s = 2 ((x - Begin) Density - i) - 1; zero outside
 * (Begin, Begin + Pieces / Density).
 */
class UniformPiecewisePolynomial
{
public:
  double Evaluate(double x) const
  {
    const double y = (x - this->Begin) * this->Density;
    if (!(y > 0.0) || !(y < static_cast<double>(this->Pieces)))
    {
      return 0.0;
    }
    const int i = static_cast<int>(y);
    const double s = 2.0 * (y - i) - 1.0;
    // Clenshaw's recurrence; coefficient k of piece i at [k * Pieces + i].
    const double* c = this->Coefficients.data() + i;
    double b1 = 0.0, b2 = 0.0;
    for (int k = this->Degree; k >= 1; --k)
    {
      const double b = c[static_cast<std::size_t>(k) * this->Stride] + 2.0 * s * b1 - b2;
      b2 = b1;
      b1 = b;
    }
    return c[0] + s * b1 - b2;
  }

  /**
   * out[k] = f(x0 + k / lattice), k < count (lattice must divide the integer Density): all points
   * share one local coordinate, so the recurrence runs across them side by side (SIMD).
   */
  void EvaluateSteps(double x0, int count, int lattice, double* out) const;

  double GetBegin() const { return this->Begin; }
  double GetEnd() const { return this->Begin + this->Pieces / this->Density; }
  /// Breakpoints lie at Begin + k / Density.
  double GetDensity() const { return this->Density; }
  int GetDegree() const { return this->Degree; }

  /// Interpolate f on every piece at Degree + 1 Chebyshev-Lobatto points (exact when f is a
  /// polynomial of that degree on each piece).
  template <class F>
  static UniformPiecewisePolynomial Fit(double begin, double density, int pieces, int degree, F f);

private:
  double Begin = 0.0, Density = 1.0;
  int Pieces = 0, Degree = 0;
  std::vector<double> Coefficients; // Degree + 1 rows of Stride = Pieces + Slack (zero slack)
  std::size_t Stride = 0;
  static constexpr int Slack = 16;
  /// Chebyshev coefficients from the values at s_k = cos(pi k / degree), k = 0..degree.
  static void Solve(int degree, const double* values, double* coefficients);
};

/// h beta^n(h x), h = p / m, as a piecewise polynomial (knots on the lattice of step 1/p).
UniformPiecewisePolynomial ScaledBSpline(int n, int p, int m);

/// K(e) = int h beta^n(h u) beta^g(e - u) du, h = p / m (degree n + g + 1; g = 0..11).
UniformPiecewisePolynomial ScaledCorrelation(int n, int g, int p, int m);

/// ScaledBSpline and ScaledCorrelation built once per argument set for the process (thread-safe;
/// the reference stays valid for the process's lifetime).
const UniformPiecewisePolynomial& CachedScaledBSpline(int n, int p, int m);
const UniformPiecewisePolynomial& CachedScaledCorrelation(int n, int g, int p, int m);

/// Same values by adaptive brute force (Gauss on every knot interval): the reference of the tests.
double ScaledCorrelationDirect(int n, int g, double h, double e);

/**
 * Accumulate (*) on a lattice: out[(l2 - first2) count1 + (l1 - first1)] += scale xi(l1 / L1 - phi1,
 * l2 / L2 - phi2) for l_a in [first_a, first_a + count_a), with beta^N the slice B-spline and K1,
 * K2 as above (Gauss rules exact for the degree N + deg K1 + deg K2 on every piece between
 * breakpoints). The lattice densities L_a (default 1) must divide the knot densities of K_a.
 */
void AccumulateLineIntegral(int N, const UniformPiecewisePolynomial& K1, const UniformPiecewisePolynomial& K2,
  double c1, double c2, double phi1, double phi2, int first1, int count1, int first2, int count2, double scale,
  double* out, int lattice1 = 1, int lattice2 = 1);

/// (*) at one point (x1, x2) (the same rule, one lattice point).
double LineIntegral(int N, const UniformPiecewisePolynomial& K1, const UniformPiecewisePolynomial& K2, double c1,
  double c2, double x1, double x2);

template <class F>
UniformPiecewisePolynomial UniformPiecewisePolynomial::Fit(double begin, double density, int pieces, int degree, F f)
{
  UniformPiecewisePolynomial p;
  p.Begin = begin;
  p.Density = density;
  p.Pieces = pieces;
  p.Degree = degree;
  p.Stride = static_cast<std::size_t>(pieces) + Slack;
  p.Coefficients.assign(p.Stride * (degree + 1), 0.0);
  if (degree > 63)
  {
    throw std::invalid_argument("UniformPiecewisePolynomial: degree above 63");
  }
  std::vector<double> values(degree + 1);
  for (int i = 0; i < pieces; ++i)
  {
    for (int k = 0; k <= degree; ++k)
    {
      const double s = degree == 0 ? 0.0 : std::cos(Pi * k / degree);
      values[k] = f(begin + (i + 0.5 * (s + 1.0)) / density);
    }
    double c[64];
    Solve(degree, values.data(), c);
    for (int k = 0; k <= degree; ++k)
    {
      p.Coefficients[static_cast<std::size_t>(k) * p.Stride + i] = c[k];
    }
  }
  return p;
}
} // namespace wsplat
#endif
