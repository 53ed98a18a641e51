// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSplat.h"

#include "wsplatBSpline.h"
#include "wsplatMath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
double FastBSpline(int n, double x)
{
  const double a = std::fabs(x);
  switch (n)
  {
    case 0:
      return a < 0.5 ? 1.0 : (a == 0.5 ? 0.5 : 0.0);
    case 1:
      return a < 1.0 ? 1.0 - a : 0.0;
    case 2:
      if (a < 0.5)
      {
        return 0.75 - a * a;
      }
      if (a < 1.5)
      {
        const double t = 1.5 - a;
        return 0.5 * t * t;
      }
      return 0.0;
    case 3:
      if (a < 1.0)
      {
        return 2.0 / 3.0 - a * a * (1.0 - 0.5 * a);
      }
      if (a < 2.0)
      {
        const double t = 2.0 - a;
        return t * t * t / 6.0;
      }
      return 0.0;
    default:
      return bspline::Value(n, x);
  }
}

BoxSplineSplat::BoxSplineSplat(int degree, const glm::dmat3& worldToLattice, const ScreenFrame& frame)
  : Degree(degree)
  , M(worldToLattice)
  , Frame(frame)
{
  if (degree < 0 || degree > 5)
  {
    throw std::invalid_argument("splat degree must be in [0, 5]");
  }
  const double det = glm::determinant(worldToLattice);
  if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
  {
    throw std::invalid_argument("lattice matrix is singular or not finite");
  }
  this->A = glm::inverse(worldToLattice);
  this->PU = this->M * frame.X;
  this->PV = this->M * frame.Y;
  this->Q = this->M * frame.Direction;
  const double h = 0.5 * (degree + 1);
  this->HalfU = this->HalfV = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    this->HalfU += h * std::fabs(glm::dot(frame.X, this->A[i]));
    this->HalfV += h * std::fabs(glm::dot(frame.Y, this->A[i]));
  }
  this->Volume = std::fabs(glm::determinant(this->A));
  this->GaussNodes = std::max(1, (3 * degree + 2) / 2);
}

double BoxSplineSplat::Evaluate(double u, double v) const
{
  const int n = this->Degree;
  const double h = 0.5 * (n + 1);
  double p[3], q[3];
  double lo = -std::numeric_limits<double>::infinity(), hi = -lo;
  double constant = 1.0;
  int moving[3], nm = 0;
  for (int i = 0; i < 3; ++i)
  {
    p[i] = u * this->PU[i] + v * this->PV[i];
    q[i] = this->Q[i];
    if (q[i] == 0.0)
    {
      if (!(std::fabs(p[i]) < h))
      {
        return 0.0;
      }
      constant *= FastBSpline(n, p[i]);
      continue;
    }
    const double s1 = (-h - p[i]) / q[i], s2 = (h - p[i]) / q[i];
    lo = std::max(lo, std::min(s1, s2));
    hi = std::min(hi, std::max(s1, s2));
    moving[nm++] = i;
  }
  if (!(lo < hi) || constant == 0.0)
  {
    return 0.0;
  }
  // Knot crossings inside (lo, hi): at most 3 n interior knots.
  double br[3 * 6 + 2];
  int nb = 0;
  br[nb++] = lo;
  for (int m = 0; m < nm; ++m)
  {
    const int i = moving[m];
    for (int k = 1; k <= n; ++k)
    {
      const double s = (-h + k - p[i]) / q[i];
      if (s > lo && s < hi)
      {
        br[nb++] = s;
      }
    }
  }
  br[nb++] = hi;
  std::sort(br + 1, br + nb - 1);
  const GaussRule& g = GaussRuleOf(this->GaussNodes);
  double sum = 0.0;
  for (int b = 0; b + 1 < nb; ++b)
  {
    const double c = 0.5 * (br[b] + br[b + 1]), r = 0.5 * (br[b + 1] - br[b]);
    if (!(r > 0.0))
    {
      continue;
    }
    double piece = 0.0;
    for (int k = 0; k < g.N; ++k)
    {
      const double s = c + r * g.X[k];
      double f = g.W[k];
      for (int m = 0; m < nm; ++m)
      {
        const int i = moving[m];
        f *= FastBSpline(n, p[i] + s * q[i]);
      }
      piece += f;
    }
    sum += r * piece;
  }
  return constant * sum;
}
} // namespace wsplat
