// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatClip.h"

#include "wsplatBSpline.h"

#include <cmath>
#include <stdexcept>

namespace wsplat
{
ClipSet::ClipSet(const std::vector<glm::dvec4>& planes, const glm::dvec3& origin, const glm::dmat3& A, int degree)
  : Degree(degree)
{
  for (const glm::dvec4& pl : planes)
  {
    glm::dvec3 n(pl.x, pl.y, pl.z);
    const double len = glm::length(n);
    if (!(len > 0) || !std::isfinite(len))
    {
      throw std::invalid_argument("clipping plane with a zero or non-finite normal");
    }
    n /= len;
    // Signed distance of coefficient k's centre: D0 + k . Dk (affine in k); the basis function
    // reaches sum_i |n . a_i| (n+1)/2 along the normal.
    Plane c;
    c.D0 = glm::dot(n, origin) + pl.w / len;
    c.Dk = glm::dvec3(glm::dot(n, A[0]), glm::dot(n, A[1]), glm::dot(n, A[2]));
    double var = 0, reach = 0;
    int nonzero = 0, axis = -1;
    for (int i = 0; i < 3; ++i)
    {
      var += c.Dk[i] * c.Dk[i] * (degree + 1) / 12.0; // variance of beta^n is (n+1)/12
      reach += std::fabs(c.Dk[i]) * 0.5 * (degree + 1);
      if (std::fabs(c.Dk[i]) > 1e-12 * glm::length(A[i]))
      {
        ++nonzero;
        axis = i;
      }
    }
    c.Sigma = std::sqrt(var);
    c.Reach = reach;
    c.Axis = nonzero == 1 ? axis : -1;
    this->Planes.push_back(c);
  }
}

double ClipSet::KeptFraction(double x, double y, double z) const
{
  double f = 1.0;
  for (const Plane& c : this->Planes)
  {
    const double dist = c.D0 + c.Dk.x * x + c.Dk.y * y + c.Dk.z * z;
    if (dist >= c.Reach)
    {
      continue;
    }
    if (dist <= -c.Reach)
    {
      return 0.0;
    }
    if (c.Axis >= 0)
    {
      // Exact: the mass of beta^n(w) with proj w >= -dist.
      f *= 1.0 - bspline::Integral(this->Degree, -dist / std::fabs(c.Dk[c.Axis]));
    }
    else
    {
      f *= 0.5 * std::erfc(-dist / (std::sqrt(2.0) * c.Sigma));
    }
  }
  return f;
}
} // namespace wsplat
