// SPDX-License-Identifier: BSD-3-Clause
// Screens of the CLI contract, written out independently of the renderer (the references of the
// perspective tests).
#ifndef wsplatTestScreens_h
#define wsplatTestScreens_h

#include "wsplatMath.h"
#include "wsplatScreen.h"

#include <glm/glm.hpp>

#include <cmath>

namespace wsplat
{
namespace test
{
/// The cone beam of the CLI contract: camera at the centre minus D t, pixel 2 D tan(A/2) / N.
inline Screen ConeBeam(const glm::dvec3& centre, const ScreenFrame& f, double D, double angleDegrees, int N)
{
  Screen s;
  s.Frame = f;
  s.Center = centre;
  s.Width = s.Height = N;
  s.Pixel = 2 * D * std::tan(0.5 * angleDegrees * Pi / 180.0) / N;
  s.Perspective = true;
  s.Camera = centre - D * f.Direction;
  return s;
}

/// A parallel N x N screen of `pixel` world units centred on `centre`.
inline Screen ParallelScreen(const ScreenFrame& f, const glm::dvec3& centre, int N, double pixel)
{
  Screen s;
  s.Frame = f;
  s.Center = centre;
  s.Width = s.Height = N;
  s.Pixel = pixel;
  return s;
}

/// The point of pixel (i, j) on the focal plane.
inline glm::dvec3 FocalPoint(const Screen& s, double i, double j)
{
  return s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * s.Frame.X + (j - 0.5 * (s.Height - 1)) * s.Pixel * s.Frame.Y;
}
} // namespace test
} // namespace wsplat
#endif
