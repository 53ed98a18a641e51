// SPDX-License-Identifier: BSD-3-Clause
// Independent references for the tests: Gauss-Legendre rules and adaptive Gauss-Kronrod
// quadrature. Nothing here calls the code under test.
#ifndef wsplatTestQuadrature_h
#define wsplatTestQuadrature_h

#include "wsplatMath.h"

#include <cmath>
#include <functional>
#include <utility>
#include <vector>

namespace wsplat
{
namespace test
{
/// n-point Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n).
inline std::vector<std::pair<double, double>> GaussLegendre(int n)
{
  std::vector<std::pair<double, double>> rule(n);
  for (int i = 0; i < n; ++i)
  {
    long double x = std::cos(wsplat::Pi * (i + 0.75) / (n + 0.5));
    long double dp = 0;
    for (int it = 0; it < 100; ++it)
    {
      long double p0 = 1, p1 = x;
      for (int k = 2; k <= n; ++k)
      {
        const long double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      if (n == 1)
      {
        p1 = x;
        p0 = 1;
      }
      dp = n * (x * p1 - p0) / (x * x - 1);
      const long double dx = p1 / dp;
      x -= dx;
      if (std::fabs(static_cast<double>(dx)) < 1e-19)
      {
        break;
      }
    }
    rule[i] = { static_cast<double>(x), static_cast<double>(2 / ((1 - x * x) * dp * dp)) };
  }
  return rule;
}

/// Integral of f over [a, b] split at the given sorted breakpoints, n-point Gauss on each piece.
inline double PiecewiseGauss(const std::function<double(double)>& f, std::vector<double> knots, int n)
{
  static thread_local std::vector<std::pair<double, double>> rule;
  if (static_cast<int>(rule.size()) != n)
  {
    rule = GaussLegendre(n);
  }
  double s = 0;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i)
  {
    const double a = knots[i], b = knots[i + 1];
    const double c = 0.5 * (a + b), h = 0.5 * (b - a);
    for (const auto& r : rule)
    {
      s += h * r.second * f(c + h * r.first);
    }
  }
  return s;
}

/// Adaptive Gauss-Kronrod (7-15) quadrature of f on [a, b] to absolute tolerance tol.
inline double AdaptiveGK(const std::function<double(double)>& f, double a, double b, double tol,
  int depth = 0)
{
  static const double xk[8] = { 0.991455371120812639, 0.949107912342758525, 0.864864423359769073,
    0.741531185599394440, 0.586087235467691130, 0.405845151377397167, 0.207784955007898468, 0.0 };
  static const double wk[8] = { 0.022935322010529225, 0.063092092629978553, 0.104790010322250184,
    0.140653259715525919, 0.169004726639267903, 0.190350578064785410, 0.204432940075298892,
    0.209482141084727828 };
  static const double wg[4] = { 0.129484966168869693, 0.279705391489276668, 0.381830050505118945,
    0.417959183673469388 };
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  double kr = wk[7] * f(c), ga = wg[3] * f(c);
  for (int i = 0; i < 7; ++i)
  {
    const double f1 = f(c - h * xk[i]), f2 = f(c + h * xk[i]);
    kr += wk[i] * (f1 + f2);
    if (i % 2 == 1)
    {
      ga += wg[i / 2] * (f1 + f2);
    }
  }
  kr *= h;
  ga *= h;
  if (std::fabs(kr - ga) <= tol || depth > 40)
  {
    return kr;
  }
  return AdaptiveGK(f, a, c, 0.5 * tol, depth + 1) + AdaptiveGK(f, c, b, 0.5 * tol, depth + 1);
}
/// 15-point Kronrod rule on [a, b].
inline double Kronrod15(const std::function<double(double)>& f, double a, double b)
{
  static const double xk[8] = { 0.991455371120812639, 0.949107912342758525, 0.864864423359769073,
    0.741531185599394440, 0.586087235467691130, 0.405845151377397167, 0.207784955007898468, 0.0 };
  static const double wk[8] = { 0.022935322010529225, 0.063092092629978553, 0.104790010322250184,
    0.140653259715525919, 0.169004726639267903, 0.190350578064785410, 0.204432940075298892,
    0.209482141084727828 };
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  double s = wk[7] * f(c);
  for (int i = 0; i < 7; ++i)
  {
    s += wk[i] * (f(c - h * xk[i]) + f(c + h * xk[i]));
  }
  return s * h;
}

/// Adaptive bisection that accepts a piece when the whole-piece rule agrees with the sum over its
/// halves (robust at kinks, where the Gauss-Kronrod difference can understate the error).
inline double AdaptiveBisection(
  const std::function<double(double)>& f, double a, double b, double tol, double whole, int depth = 0)
{
  const double c = 0.5 * (a + b);
  const double left = Kronrod15(f, a, c), right = Kronrod15(f, c, b);
  if (std::fabs(left + right - whole) <= tol || depth > 50)
  {
    return left + right;
  }
  return AdaptiveBisection(f, a, c, 0.5 * tol, left, depth + 1) +
    AdaptiveBisection(f, c, b, 0.5 * tol, right, depth + 1);
}
} // namespace test
} // namespace wsplat
#endif
