// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatPerspective.h
 * @brief Perspective (cone-beam) splats: every coefficient's exact centre and its local affine splat, to second moments (no VTK types).
 *
 * Geometry. A camera at c looks along the unit t of a ScreenFrame (t, X, Y); the focal plane is
 * the plane normal to t through the screen's Center, at distance D = (Center - c) . t > 0. The
 * ray of screen offset y (from Center, along X and Y) runs from c through Center + y_u X + y_v Y;
 * the image holds line integrals along these rays in world units. Camera coordinates of a point
 * x are (a, b, z) = ((x - c) . X, (x - c) . Y, (x - c) . t); it projects to the screen offset
 * pi(x) = D (a, b) / z + y_c (y_c: the offset of the camera's foot, the principal point).
 *
 * The local affine splat (issue 18). The X-ray of one basis function phi_k (centre x_k, lattice
 * covariance Sigma = (n + 1) / 12 A A^T in camera axes) along the rays is, to second order in
 * phi_k's extent against its depth z_k, the pushforward of phi_k by pi weighted with the ray
 * Jacobian J(x) = dy ds / dx = D^2 |x - c| / z^3. Its moments, in closed form:
 *  - mass   |det A| J(x_k) (1 + 1/2 Sigma : (grad^2 J) / J),
 *  - centre pi(x_k) + 1/2 Sigma : grad^2 pi + grad pi Sigma grad log J,
 *  - covariance m^2 C(yhat), C(yhat) = (P - yhat e_z^T) Sigma (P - yhat e_z^T)^T,
 * with m = D / z_k the magnification and yhat = (a, b) / z_k the ray's slope. The parallel splat
 * along t (m = 1, yhat = 0) is the reference: its least-squares kernel xi_0 (one kernel table
 * per view, wsplatKernelTable.h) has covariance C(0). Every coefficient is splatted with xi_0 at
 * its exact centre and mass, into a grid G_0, and with m^2 times that weight into a grid G_2;
 * the change of covariance is then the heat-equation step
 *
 *   g = G_0 + 1/2 sum_ab d_a d_b [ C_ab(yhat(y)) G_2(y) - C_ab(0) G_0(y) ]     (CorrectSecondMoments)
 *
 * (the kernel of covariance C + dC is xi_0 + 1/2 dC : grad^2 xi_0 to first order, and the
 * derivatives of a sum of translated kernels are taken once on the grid, by fourth-order central
 * differences). Neglected: the change of the splat's cumulants beyond the second (the box-spline
 * shape of the oblique, magnified splat against the parallel one), the second order of the
 * heat step, and C(yhat) taken at the node instead of the coefficient's centre. For smooth
 * volumes these are far below the grid error: see docs/method.md "Perspective".
 *
 * Thread safety: value types and pure functions; CorrectSecondMoments runs rows through a ParallelFor.
 */
#ifndef wsplatPerspective_h
#define wsplatPerspective_h

#include "wsplatGridFilters.h"
#include "wsplatParallel.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <cmath>
#include <vector>

namespace wsplat
{
/// A perspective camera against a screen's focal plane.
struct PerspectiveCamera
{
  glm::dvec3 Position{ 0.0 };
  ScreenFrame Frame;
  double Distance = 1.0;           ///< D: depth of the focal plane
  glm::dvec2 PrincipalPoint{ 0.0 }; ///< screen offset (from the screen centre) of the camera's foot

  /// The camera of a screen (Center, Frame) with the camera at `position`; false when the
  /// focal plane is not in front of it.
  static bool Make(const glm::dvec3& position, const glm::dvec3& screenCenter, const ScreenFrame& frame,
    PerspectiveCamera& camera);
  /// Camera coordinates (a, b, z) of a world point.
  glm::dvec3 CameraCoordinates(const glm::dvec3& x) const
  {
    const glm::dvec3 r = x - this->Position;
    return glm::dvec3(glm::dot(r, this->Frame.X), glm::dot(r, this->Frame.Y), glm::dot(r, this->Frame.Direction));
  }
  /// Screen offset of camera coordinates q (q.z > 0).
  glm::dvec2 Project(const glm::dvec3& q) const
  {
    return this->PrincipalPoint + (this->Distance / q.z) * glm::dvec2(q.x, q.y);
  }
};

/**
 * The nearest depth reached by a basis function of the lattice box [lo, hi] (lattice indices of
 * x(k) = origin + A k, B-splines of `degree`): min over the box corners of z minus the support's
 * reach along the view direction. Positive when every basis function lies in front of the camera.
 */
double NearestSupportDepth(const PerspectiveCamera& camera, const glm::dvec3& origin, const glm::dmat3& A,
  const glm::dvec3& lo, const glm::dvec3& hi, int degree);

/// The local affine splats of one lattice seen by one perspective camera.
class PerspectiveSplats
{
public:
  /// Lattice A (world steps of the axes), B-splines of `degree`.
  PerspectiveSplats(const glm::dmat3& A, int degree, const PerspectiveCamera& camera);

  /// The moments of the splat of a coefficient at camera coordinates q (q.z > 0): its centre
  /// (screen offset), its mass relative to the parallel splat's |det A|, and m^2.
  void Local(const glm::dvec3& q, glm::dvec2& centre, double& mass, double& magnification2) const
  {
    const double iz = 1.0 / q.z, y1 = q.x * iz, y2 = q.y * iz, m = this->D * iz;
    const double w2 = 1.0 + y1 * y1 + y2 * y2, iw2 = 1.0 / w2;
    // v = w / |w|^2 - 3 e_z (w = (yhat, 1)): z grad log J; s = Sigma v.
    const double v1 = y1 * iw2, v2 = y2 * iw2, v3 = iw2 - 3.0;
    const double s1 = this->Saa * v1 + this->Sab * v2 + this->Saz * v3;
    const double s2 = this->Sab * v1 + this->Sbb * v2 + this->Sbz * v3;
    const double s3 = this->Saz * v1 + this->Sbz * v2 + this->Szz * v3;
    const double shift = m * iz; // D / z^2
    centre.x = this->Principal.x + this->D * y1 + shift * (-this->Saz + this->Szz * y1 + s1 - s3 * y1);
    centre.y = this->Principal.y + this->D * y2 + shift * (-this->Sbz + this->Szz * y2 + s2 - s3 * y2);
    // w^T Sigma w and Sigma : (grad^2 J) / J z^2 = tr Sigma / |w|^2 - 2 w^T Sigma w / |w|^4 + 3 Szz + v^T Sigma v.
    const double wSw = this->Saa * y1 * y1 + this->Sbb * y2 * y2 + this->Szz + 2.0 * (this->Sab * y1 * y2 + this->Saz * y1 + this->Sbz * y2);
    const double hessian = this->Trace * iw2 - 2.0 * wSw * iw2 * iw2 + 3.0 * this->Szz + v1 * s1 + v2 * s2 + v3 * s3;
    mass = m * m * std::sqrt(w2) * (1.0 + 0.5 * hessian * iz * iz);
    magnification2 = m * m;
  }

  /// C(yhat) (screen axes), the covariance of the local splat divided by m^2.
  glm::dmat2 Covariance(const glm::dvec2& yhat) const;
  /// The covariance of the reference (parallel) splat, C(0).
  glm::dmat2 Reference() const { return this->Covariance(glm::dvec2(0.0)); }
  const PerspectiveCamera& Camera() const { return this->Cam; }

private:
  PerspectiveCamera Cam;
  double D;
  glm::dvec2 Principal;
  double Saa, Sab, Saz, Sbb, Sbz, Szz, Trace; // Sigma in camera axes
};

/**
 * Turn the two splat grids into the dual grid of the perspective image (the heat step of the
 * file comment): `grid` holds G_0 on entry and g on return; `magnified` holds G_2 (same nodes).
 * Nodes beyond the grid are taken as zero (the grids carry a margin of empty nodes).
 */
void CorrectSecondMoments(Grid2D& grid, const std::vector<double>& magnified, const PerspectiveSplats& splats,
  const ParallelFor& pf = ParallelFor());
} // namespace wsplat
#endif
