// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatViewGeometry.h
 * @brief View geometry of the paper's section 2.1 (no VTK types).
 *
 * The rotation of eq. (2), R = [e_t e_u e_v], with (the text extraction of
 * the paper garbles it)
 *   e_t = (-cos a cos b, -sin a cos b, -sin b),
 *   e_u = ( cos a sin b,  sin a sin b, -cos b),
 *   e_v = (-sin a,        cos a,        0    ).
 * R is orthogonal with det R = -1: (e_t, e_u, e_v) is a left-handed frame.
 *
 * A ScreenFrame is the renderer's view: unit direction t (rays run along +t),
 * and screen axes X (image x, columns) and Y (image y, rows). From a
 * direction and an up vector it follows VTK's camera convention
 * X = t x Y, Y = up made orthogonal to t (right-handed). From angles it is
 * t = e_t, X = e_u, Y = e_v (left-handed: the image is the mirror of the one
 * that direction e_t with up e_v gives).
 *
 * Thread safety: plain functions and value types.
 */
#ifndef wsplatViewGeometry_h
#define wsplatViewGeometry_h

#include <glm/glm.hpp>

namespace wsplat
{
/// Eq. (2): columns e_t, e_u, e_v for Euler angles alpha, beta (radians).
glm::dmat3 RotationFromAngles(double alpha, double beta);

/// Angles with e_t(alpha, beta) = t/|t|; beta in [-pi/2, pi/2], alpha in (-pi, pi]
/// (alpha = 0 when t is along +-z). Throws std::invalid_argument for a zero or non-finite t.
void AnglesFromDirection(const glm::dvec3& t, double& alpha, double& beta);

struct ScreenFrame
{
  glm::dvec3 Direction{ 0, 0, 1 }; ///< t, unit
  glm::dvec3 X{ 1, 0, 0 };         ///< screen x (image columns), unit, orthogonal to t
  glm::dvec3 Y{ 0, 1, 0 };         ///< screen y (image rows), unit, orthogonal to t and X
};

/// VTK convention: Y = up orthogonalised against t, X = t x Y. Throws when up is parallel to t.
ScreenFrame FrameFromDirectionUp(const glm::dvec3& direction, const glm::dvec3& up);

/// t = e_t, X = e_u, Y = e_v of eq. (2).
ScreenFrame FrameFromAngles(double alpha, double beta);

/// In-plane angle gamma of a frame against the paper's axes of its direction:
/// X = cos(gamma) e_u + sin(gamma) e_v up to the frame's handedness.
double ScreenRotation(const ScreenFrame& frame);
} // namespace wsplat
#endif
