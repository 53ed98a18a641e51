// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatPerspective.h"

#include <algorithm>
#include <cstddef>
#include <limits>

namespace wsplat
{
bool PerspectiveCamera::Make(const glm::dvec3& position, const glm::dvec3& screenCenter, const ScreenFrame& frame,
  PerspectiveCamera& camera)
{
  const glm::dvec3 r = screenCenter - position;
  const double D = glm::dot(r, frame.Direction);
  if (!(D > 0) || !std::isfinite(D))
  {
    return false;
  }
  camera.Position = position;
  camera.Frame = frame;
  camera.Distance = D;
  camera.PrincipalPoint = glm::dvec2(-glm::dot(r, frame.X), -glm::dot(r, frame.Y));
  return true;
}

double NearestSupportDepth(const PerspectiveCamera& camera, const glm::dvec3& origin, const glm::dmat3& A,
  const glm::dvec3& lo, const glm::dvec3& hi, int degree)
{
  double reach = 0;
  for (int a = 0; a < 3; ++a)
  {
    reach += 0.5 * (degree + 1) * std::fabs(glm::dot(A[a], camera.Frame.Direction));
  }
  double nearest = std::numeric_limits<double>::infinity();
  for (int corner = 0; corner < 8; ++corner)
  {
    const glm::dvec3 k((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y, (corner & 4) ? hi.z : lo.z);
    nearest = std::min(nearest, camera.CameraCoordinates(origin + A * k).z - reach);
  }
  return nearest;
}

PerspectiveSplats::PerspectiveSplats(const glm::dmat3& A, int degree, const PerspectiveCamera& camera)
  : Cam(camera)
  , D(camera.Distance)
  , Principal(camera.PrincipalPoint)
{
  // Sigma = (n + 1) / 12 A A^T (the variance of beta^n is (n + 1) / 12), in camera axes.
  const glm::dmat3 R = glm::transpose(glm::dmat3(camera.Frame.X, camera.Frame.Y, camera.Frame.Direction));
  const glm::dmat3 RA = R * A;
  const glm::dmat3 S = ((degree + 1) / 12.0) * (RA * glm::transpose(RA));
  this->Saa = S[0][0];
  this->Sab = S[1][0];
  this->Saz = S[2][0];
  this->Sbb = S[1][1];
  this->Sbz = S[2][1];
  this->Szz = S[2][2];
  this->Trace = this->Saa + this->Sbb + this->Szz;
}

glm::dmat2 PerspectiveSplats::Covariance(const glm::dvec2& y) const
{
  const double c11 = this->Saa - 2.0 * y.x * this->Saz + y.x * y.x * this->Szz;
  const double c12 = this->Sab - y.y * this->Saz - y.x * this->Sbz + y.x * y.y * this->Szz;
  const double c22 = this->Sbb - 2.0 * y.y * this->Sbz + y.y * y.y * this->Szz;
  return glm::dmat2(c11, c12, c12, c22);
}

namespace
{
// Fourth-order central differences (zero beyond the grid): first and second derivative at i of
// n values f[i * stride], in units of the node spacing.
inline double At(const double* f, int i, int n, std::ptrdiff_t stride)
{
  return i >= 0 && i < n ? f[i * stride] : 0.0;
}
inline double First(const double* f, int i, int n, std::ptrdiff_t s)
{
  return (At(f, i - 2, n, s) - 8.0 * At(f, i - 1, n, s) + 8.0 * At(f, i + 1, n, s) - At(f, i + 2, n, s)) / 12.0;
}
inline double Second(const double* f, int i, int n, std::ptrdiff_t s)
{
  return (-At(f, i - 2, n, s) + 16.0 * At(f, i - 1, n, s) - 30.0 * At(f, i, n, s) + 16.0 * At(f, i + 1, n, s) -
           At(f, i + 2, n, s)) / 12.0;
}
} // namespace

void CorrectSecondMoments(Grid2D& grid, const std::vector<double>& magnified, const PerspectiveSplats& splats,
  const ParallelFor& pf)
{
  const int Nu = grid.Nu, Nv = grid.Nv;
  const std::size_t n = static_cast<std::size_t>(Nu) * Nv;
  if (n == 0 || magnified.size() != n)
  {
    return;
  }
  const glm::dmat2 C0 = splats.Reference();
  const PerspectiveCamera& cam = splats.Camera();
  // F_ab = C_ab(yhat) G_2 - C_ab(0) G_0 at every node.
  std::vector<double> F11(n), F12(n), F22(n), F12v(n);
  RunParallel(pf, static_cast<std::size_t>(Nv), [&](std::size_t j0, std::size_t j1) {
    for (std::size_t j = j0; j < j1; ++j)
    {
      const double v = grid.OriginV + grid.Step * static_cast<double>(j);
      for (int i = 0; i < Nu; ++i)
      {
        const double u = grid.OriginU + grid.Step * i;
        const glm::dmat2 C = splats.Covariance((glm::dvec2(u, v) - cam.PrincipalPoint) / cam.Distance);
        const std::size_t k = j * Nu + i;
        const double g0 = grid.Values[k], g2 = magnified[k];
        F11[k] = C[0][0] * g2 - C0[0][0] * g0;
        F12[k] = C[0][1] * g2 - C0[0][1] * g0;
        F22[k] = C[1][1] * g2 - C0[1][1] * g0;
      }
    }
  });
  // d_v F_12, then g += 1/2 (d_uu F_11 + 2 d_u d_v F_12 + d_vv F_22).
  RunParallel(pf, static_cast<std::size_t>(Nv), [&](std::size_t j0, std::size_t j1) {
    for (std::size_t j = j0; j < j1; ++j)
    {
      for (int i = 0; i < Nu; ++i)
      {
        F12v[j * Nu + i] = First(F12.data() + i, static_cast<int>(j), Nv, Nu);
      }
    }
  });
  const double scale = 0.5 / (grid.Step * grid.Step);
  RunParallel(pf, static_cast<std::size_t>(Nv), [&](std::size_t j0, std::size_t j1) {
    for (std::size_t j = j0; j < j1; ++j)
    {
      const double* row11 = F11.data() + j * Nu;
      const double* row12 = F12v.data() + j * Nu;
      for (int i = 0; i < Nu; ++i)
      {
        const double uu = Second(row11, i, Nu, 1);
        const double uv = First(row12, i, Nu, 1);
        const double vv = Second(F22.data() + i, static_cast<int>(j), Nv, Nu);
        grid.Values[j * Nu + i] += scale * (uu + 2.0 * uv + vv);
      }
    }
  });
}
} // namespace wsplat
