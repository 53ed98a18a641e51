// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatScreen.h
 * @brief Where the volume sits in the world and what the screen sees of it (no VTK types).
 *
 * VolumeGeometry places the level-0 lattice in the world, Screen is one view (parallel, or a cone
 * beam from Screen::Camera), and LatticeMatrix is the lattice-to-world matrix A of a level: the
 * A of the splat chi(A^{-1} x) that every stage (splat, error model, engine) shares. ConeBeamPixel
 * is the pixel of a cone beam of N pixels across a full view angle A from distance D:
 * 2 D tan(A / 2) / N (SplatRenderer::ConeBeam, the mapper's perspective camera).
 *
 * Thread safety: plain value types and functions.
 */
#ifndef wsplatScreen_h
#define wsplatScreen_h

#include "wsplatMath.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace wsplat
{
/// World placement of the level-0 lattice: x(k) = Origin + Direction (Spacing * k).
struct VolumeGeometry
{
  glm::dvec3 Origin{ 0.0 };
  glm::dvec3 Spacing{ 1.0 };
  glm::dmat3 Direction{ 1.0 };
};

/**
 * A screen: parallel projection along Frame.Direction by default. With Perspective, the rays run
 * from Camera through the pixel centres on the focal plane (the plane normal to the direction
 * through Center, which must lie in front of the camera): a cone-beam X-ray (wsplatPerspective.h).
 * Pixels may be rectangular (Aspect); Center is the point of pixel ((W-1)/2, (H-1)/2), which need
 * not lie on the principal ray (a detector's principal point off its centre).
 */
struct Screen
{
  ScreenFrame Frame;
  glm::dvec3 Center{ 0.0 };
  int Width = 512, Height = 512;
  double Pixel = 1.0; ///< world width of a pixel (along Frame.X, on the focal plane)
  bool Perspective = false;
  glm::dvec3 Camera{ 0.0 }; ///< the perspective camera's position (world)
  double Aspect = 1.0; ///< pixel height / width (1: square pixels; a detector's dv / du)
};

/// The world height of a screen's pixels (along Frame.Y, on the focal plane): Pixel x Aspect.
inline double PixelHeight(const Screen& screen)
{
  return screen.Pixel * screen.Aspect;
}

/// The point of pixel (i, j) on the focal plane: Center + (i - (W-1)/2) Pixel X + (j - (H-1)/2) PixelHeight Y.
inline glm::dvec3 PixelPoint(const Screen& screen, double i, double j)
{
  return screen.Center + (i - 0.5 * (screen.Width - 1)) * screen.Pixel * screen.Frame.X +
    (j - 0.5 * (screen.Height - 1)) * PixelHeight(screen) * screen.Frame.Y;
}

/// The unit direction of the ray through a point of the focal plane: Frame.Direction, or from the camera.
inline glm::dvec3 RayDirection(const Screen& screen, const glm::dvec3& focalPoint)
{
  return screen.Perspective ? glm::normalize(focalPoint - screen.Camera) : screen.Frame.Direction;
}

/// Lattice-to-world matrix A of a level: Direction diag(Spacing 2^Log2Step).
inline glm::dmat3 LatticeMatrix(const VolumeGeometry& g, const std::array<int, 3>& log2Step)
{
  glm::dmat3 S(0.0);
  for (int a = 0; a < 3; ++a)
  {
    S[a][a] = g.Spacing[a] * std::ldexp(1.0, log2Step[a]);
  }
  return g.Direction * S;
}

/// The most a slice grid's step along one lattice axis widens over the grid's world step (see GridTargets).
constexpr double MaxGridAnisotropy = 2.0;

/**
 * The grid steps requested of level j at step h, in lattice steps of each axis of the level's
 * lattice A = LatticeMatrix(g, log2Step) (MakeSliceGrid's and MakePerspectiveSliceGrid's targets):
 * the world step H = h 2^j s_min (s_min the shortest level-0 lattice step) along an axis of the
 * shortest voxels, and H min(s_a / s_min, MaxGridAnisotropy) along an axis of longer ones (s_a
 * its level-0 step). Slices 3.6 times thicker than their in-plane voxels (a CT) then get a grid
 * twice coarser across them instead of one that resolves each slice 3.6 times: the frame costs
 * 2.3x less (a 512 x 512 x 133 CT of 0.7 x 0.7 x 2.5 mm voxels, cone beam, level 0) and the error
 * against the spline's X-ray moves from 1.63e-4 to 1.75e-4 (at 3.6x: 1.0e-3). An isotropic
 * lattice gets H along every axis.
 */
inline std::array<double, 3> GridTargets(const VolumeGeometry& g, const std::array<int, 3>& log2Step, int level, double step)
{
  const glm::dmat3 A = LatticeMatrix(g, log2Step), A0 = LatticeMatrix(g, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  const double H = step * std::ldexp(1.0, level) * sMin;
  std::array<double, 3> targets;
  for (int a = 0; a < 3; ++a)
  {
    targets[a] = H * std::min(glm::length(A0[a]) / sMin, MaxGridAnisotropy) / glm::length(A[a]);
  }
  return targets;
}

/// The focal-plane pixel of a cone beam: 2 D tan(A / 2) / N, A in degrees.
inline double ConeBeamPixel(double distance, double viewAngleDegrees, int pixels)
{
  return 2.0 * distance * std::tan(0.5 * viewAngleDegrees * Pi / 180.0) / pixels;
}
} // namespace wsplat

#endif
