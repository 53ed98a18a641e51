// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatClip.h"

#include "wsplatBSpline.h"

#include <algorithm>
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
  // Slabs: pairs of planes with opposite normals.
  for (std::size_t i = 0; i < this->Planes.size(); ++i)
  {
    for (std::size_t j = i + 1; j < this->Planes.size() && this->Planes[i].Partner < 0; ++j)
    {
      const glm::dvec3 sum = this->Planes[i].Dk + this->Planes[j].Dk;
      if (this->Planes[j].Partner < 0 && glm::length(sum) <= 1e-12 * glm::length(this->Planes[i].Dk))
      {
        this->Planes[i].Partner = static_cast<int>(j);
        this->Planes[j].Partner = static_cast<int>(i);
      }
    }
  }
}

double ClipSet::Fraction(const Plane& c, double dist) const
{
  if (dist >= c.Reach)
    return 1.0;
  if (dist <= -c.Reach)
    return 0.0;
  // Exact along a lattice axis: the mass of beta^n(w) with proj w >= -dist; else the normal law.
  return c.Axis >= 0 ? 1.0 - bspline::Integral(this->Degree, -dist / std::fabs(c.Dk[c.Axis]))
                     : 0.5 * std::erfc(-dist / (std::sqrt(2.0) * c.Sigma));
}

double ClipSet::KeptFraction(double x, double y, double z) const
{
  double f = 1.0;
  for (std::size_t i = 0; i < this->Planes.size(); ++i)
  {
    const Plane& c = this->Planes[i];
    const double dist = c.D0 + c.Dk.x * x + c.Dk.y * y + c.Dk.z * z;
    if (dist <= -c.Reach)
    {
      return 0.0;
    }
    if (c.Partner >= 0)
    {
      if (static_cast<std::size_t>(c.Partner) < i)
      {
        continue; // the pair was taken at its first plane
      }
      // A slab: the mass between the planes, F(inside 1) + F(inside 2) - 1.
      const Plane& p = this->Planes[static_cast<std::size_t>(c.Partner)];
      const double other = p.D0 + p.Dk.x * x + p.Dk.y * y + p.Dk.z * z;
      f *= std::max(0.0, this->Fraction(c, dist) + this->Fraction(p, other) - 1.0);
      continue;
    }
    if (dist < c.Reach)
    {
      f *= this->Fraction(c, dist);
    }
  }
  return f;
}

bool ClipSet::BoxOutside(const double lo[3], const double hi[3]) const
{
  for (const Plane& c : this->Planes)
  {
    // The largest signed distance over the box: the distance is affine in the coordinates.
    double dist = c.D0;
    for (int a = 0; a < 3; ++a)
    {
      dist += std::max(c.Dk[a] * lo[a], c.Dk[a] * hi[a]);
    }
    if (dist <= -c.Reach)
    {
      return true;
    }
  }
  return false;
}
} // namespace wsplat
