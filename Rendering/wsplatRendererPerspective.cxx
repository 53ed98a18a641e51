// SPDX-License-Identifier: BSD-3-Clause
// SplatRenderer and perspective screens: the camera, its checks and its local affine splats.
#include "wsplatRenderer.h"
#include "wsplatRendererFrame.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
using detail::ForEachCorner;

Screen SplatRenderer::ConeBeam(Screen screen, double distance, double viewAngleDegrees)
{
  screen.Perspective = true;
  screen.Camera = screen.Center - distance * screen.Frame.Direction;
  screen.Pixel = 2.0 * distance * std::tan(0.5 * viewAngleDegrees * 3.14159265358979323846 / 180.0) / screen.Height;
  return screen;
}

bool SplatRenderer::InFrontOfCamera(const LevelView& level, const VolumeGeometry& g, const Screen& screen, int degree)
{
  PerspectiveCamera cam;
  if (!screen.Perspective)
  {
    return true;
  }
  if (!PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return false;
  }
  const glm::dvec3 lo(level.First[0], level.First[1], level.First[2]);
  const glm::dvec3 hi = lo + glm::dvec3(level.Size[0], level.Size[1], level.Size[2]) - 1.0;
  return NearestSupportDepth(cam, g.Origin, LatticeMatrix(g, level.Log2Step), lo, hi, degree) > 1e-9 * cam.Distance;
}

void SplatRenderer::PrepareCamera(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const Screen& screen = *f.View;
  if (!f.Lsq)
  {
    throw std::invalid_argument("a perspective screen needs Method 2 (least squares)");
  }
  PerspectiveCamera cam;
  if (!std::isfinite(screen.Camera.x) || !std::isfinite(screen.Camera.y) || !std::isfinite(screen.Camera.z) ||
    !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    throw std::invalid_argument("the perspective camera must be finite and in front of the focal plane");
  }
  // Every basis function's support must lie in front of the camera (rays start there); the
  // magnification and obliquity ranges from the blocks' corners.
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    lo = glm::min(lo, k);
    hi = glm::max(hi, k);
    const glm::dvec3 q = cam.CameraCoordinates(f.Geometry->Origin + f.A * k);
    zmin = std::min(zmin, q.z);
    zmax = std::max(zmax, q.z);
    if (q.z > 0)
    {
      f.Obliquity = std::max(f.Obliquity, glm::length(q) / q.z);
    }
  }, false);
  if (lo.x <= hi.x && !(NearestSupportDepth(cam, f.Geometry->Origin, f.A, lo, hi, f.Opt->SplatDegree) > 1e-9 * cam.Distance))
  {
    throw std::invalid_argument("the perspective camera is inside the volume's box, or this level's basis functions "
                                "reach behind it: move the camera away or render a finer level");
  }
  f.Splats.reset(new PerspectiveSplats(f.A, f.Opt->SplatDegree, cam));
  res.Perspective = true;
  if (zmin <= zmax)
  {
    res.MagnificationMin = cam.Distance / zmax;
    res.MagnificationMax = cam.Distance / zmin;
  }
}
} // namespace wsplat
