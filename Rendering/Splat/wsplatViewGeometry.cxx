// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatViewGeometry.h"

#include <cmath>
#include <stdexcept>

namespace wsplat
{
glm::dmat3 RotationFromAngles(double a, double b)
{
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  glm::dmat3 R;
  R[0] = glm::dvec3(-ca * cb, -sa * cb, -sb); // e_t
  R[1] = glm::dvec3(ca * sb, sa * sb, -cb);   // e_u
  R[2] = glm::dvec3(-sa, ca, 0.0);            // e_v
  return R;
}

void AnglesFromDirection(const glm::dvec3& t, double& alpha, double& beta)
{
  const double len = glm::length(t);
  if (!(len > 0.0) || !std::isfinite(len))
  {
    throw std::invalid_argument("view direction must be finite and nonzero");
  }
  const glm::dvec3 d = t / len;
  // e_t = -(cos a cos b, sin a cos b, sin b)
  beta = std::atan2(-d.z, std::hypot(d.x, d.y));
  alpha = (d.x == 0.0 && d.y == 0.0) ? 0.0 : std::atan2(-d.y, -d.x);
}

ScreenFrame FrameFromDirectionUp(const glm::dvec3& direction, const glm::dvec3& up)
{
  const double len = glm::length(direction);
  if (!(len > 0.0) || !std::isfinite(len))
  {
    throw std::invalid_argument("view direction must be finite and nonzero");
  }
  ScreenFrame f;
  f.Direction = direction / len;
  glm::dvec3 y = up - glm::dot(up, f.Direction) * f.Direction;
  const double ylen = glm::length(y);
  if (!(ylen > 1e-12 * std::max(1.0, glm::length(up))) || !std::isfinite(ylen))
  {
    throw std::invalid_argument("view up vector is zero or parallel to the view direction");
  }
  f.Y = y / ylen;
  f.X = glm::normalize(glm::cross(f.Direction, f.Y));
  f.Y = glm::cross(f.X, f.Direction); // exactly orthonormal
  return f;
}

ScreenFrame FrameFromAngles(double alpha, double beta)
{
  const glm::dmat3 R = RotationFromAngles(alpha, beta);
  ScreenFrame f;
  f.Direction = R[0];
  f.X = R[1];
  f.Y = R[2];
  return f;
}

double ScreenRotation(const ScreenFrame& frame)
{
  double a, b;
  AnglesFromDirection(frame.Direction, a, b);
  const glm::dmat3 R = RotationFromAngles(a, b);
  return std::atan2(glm::dot(frame.X, R[2]), glm::dot(frame.X, R[1]));
}
} // namespace wsplat
