// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSkip.h"

#include "wsplatBSpline.h"
#include "wsplatLineKernels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace wsplat
{
double SplatL2Norm(int n, const glm::dmat3& A, const glm::dvec3& t)
{
  const glm::dvec3 w = glm::inverse(A) * t;
  const double cell = std::fabs(glm::determinant(A));
  const int m = 2 * n + 1; // the autocorrelation of beta^n is beta^{2n+1} (integer knots)
  // Breakpoints of the integrand: tau |w_i| integer, within the common support |tau w_i| < (m + 1) / 2.
  double reach = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i)
  {
    if (std::fabs(w[i]) > 0)
    {
      reach = std::min(reach, 0.5 * (m + 1) / std::fabs(w[i]));
    }
  }
  if (!std::isfinite(reach) || !(cell > 0))
  {
    return 0.0;
  }
  std::vector<double> knots{ 0.0, reach };
  for (int i = 0; i < 3; ++i)
  {
    const double a = std::fabs(w[i]);
    for (int k = 1; a > 0 && k / a < reach; ++k)
    {
      knots.push_back(k / a);
    }
  }
  std::sort(knots.begin(), knots.end());
  // The integrand is even in tau; a product of three pieces of degree m: exact with 3m/2 + 1 nodes.
  const GaussLegendreRule& g = GaussLegendre((3 * m + 2) / 2);
  double sum = 0.0;
  for (std::size_t k = 0; k + 1 < knots.size(); ++k)
  {
    const double a = knots[k], b = knots[k + 1];
    if (!(b > a))
    {
      continue;
    }
    const double c = 0.5 * (a + b), r = 0.5 * (b - a);
    for (std::size_t q = 0; q < g.X.size(); ++q)
    {
      const double tau = c + r * g.X[q];
      sum += r * g.W[q] * bspline::Value(m, tau * w[0]) * bspline::Value(m, tau * w[1]) * bspline::Value(m, tau * w[2]);
    }
  }
  return std::sqrt(std::max(0.0, 2.0 * sum * cell));
}

double AutoSkipThreshold(const MagnitudeHistogram& h, double relative, double splatNorm, double cell, double area)
{
  if (!(relative > 0) || !(splatNorm > 0) || !(cell > 0) || !(area > 0) || !std::isfinite(area))
  {
    return 0.0;
  }
  // (*) in coefficient units: S <= relative |sum c s| |det A| / (||chi|| sqrt(area)).
  const double allowed = relative * std::fabs(h.SignedMass) * cell / (splatNorm * std::sqrt(area));
  return h.Threshold(allowed);
}

double SkipL2Bound(double skippedMass, double signedMass, double splatNorm, double cell, double area)
{
  if (!(skippedMass > 0))
  {
    return 0.0;
  }
  const double den = cell * std::fabs(signedMass);
  return den > 0 ? skippedMass * splatNorm * std::sqrt(area) / den : std::numeric_limits<double>::infinity();
}
} // namespace wsplat
