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
  screen.Pixel = ConeBeamPixel(distance, viewAngleDegrees, screen.Height);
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

std::array<double, 3> SplatRenderer::PerspectiveRanges(
  const std::vector<LevelBlock>& blocks, const VolumeGeometry& g, const Screen& screen)
{
  std::array<double, 3> r{ { std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(), 1.0 } };
  PerspectiveCamera cam;
  if (!screen.Perspective || blocks.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return r;
  }
  const glm::dmat3 A = LatticeMatrix(g, blocks[0].View.Log2Step);
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    const glm::dvec3 q = cam.CameraCoordinates(g.Origin + A * k);
    r[0] = std::min(r[0], q.z);
    r[1] = std::max(r[1], q.z);
    if (q.z > 0)
    {
      r[2] = std::max(r[2], glm::length(q) / q.z);
    }
  }, false);
  return r;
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
  const RenderOptions::SkipScene* scene = f.Opt->Scene;
  if (scene && scene->DepthMin <= scene->DepthMax)
  {
    // One piece of a larger level: the ranges of all its blocks, so that every piece skips as one
    // process does (the depth check above stays the piece's own).
    zmin = scene->DepthMin;
    zmax = scene->DepthMax;
    f.Obliquity = scene->Obliquity;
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

// ---- The perspective slice grid (wsplatPerspectiveSlices.h) ----
#include "wsplatApproximationError.h"
#include "wsplatGridFilters.h"

#include <map>
#include <mutex>
#include <tuple>

namespace wsplat
{
namespace
{
/// error::Relative1D once per argument set for the process (a quadrature of about a millisecond;
/// thread-safe; the table is cleared past 4096 entries).
double CachedRelative1D(int n, int ng, double h)
{
  static std::mutex mutex;
  static std::map<std::tuple<int, int, double>, double> cache;
  const auto key = std::make_tuple(n, ng, h);
  {
    std::lock_guard<std::mutex> lock(mutex);
    const auto it = cache.find(key);
    if (it != cache.end())
      return it->second;
  }
  const double e = error::Relative1D(n, ng, h);
  std::lock_guard<std::mutex> lock(mutex);
  if (cache.size() > 4096)
    cache.clear();
  cache[key] = e;
  return e;
}

/// Grid coordinates of the base point of the ray from the camera through world point p; false
/// when the ray never reaches the base plane.
bool BasePoint(const PerspectiveSliceGrid& g, const glm::dmat3& Ainv, const glm::dvec3& origin, const glm::dvec3& camera,
  const glm::dvec3& p, glm::dvec2& z)
{
  const glm::dvec3 r = Ainv * (p - camera);
  const int S = g.SliceAxis;
  const double lambda = (g.BaseDepth - g.Camera[S]) / r[S];
  if (!(lambda > 0) || !std::isfinite(lambda))
  {
    return false;
  }
  (void)origin;
  const glm::dvec2 uv = g.CameraUV() + lambda * glm::dvec2(r[g.Axes[0]], r[g.Axes[1]]);
  z = uv / g.Steps;
  return std::isfinite(z.x) && std::isfinite(z.y);
}
} // namespace

bool SplatRenderer::SetUpPerspectiveSlices(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const RenderOptions& opt = *f.Opt;
  Cache& C = *this->State;
  const PerspectiveCamera& cam = f.Splats->Camera();
  glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    lo = glm::min(lo, k);
    hi = glm::max(hi, k);
  }, false);
  if (!(lo.x <= hi.x))
  {
    return false;
  }
  const std::array<double, 3> targets = GridTargets(*f.Geometry, blocks[0].View.Log2Step, f.Level, opt.Step);
  std::vector<glm::dvec3> corners;
  for (int corner = 0; corner < 4; ++corner)
  {
    corners.push_back(f.View->Center + ((corner & 1) ? -f.Su0 : f.Su0) * f.View->Frame.X +
      ((corner & 2) ? -f.Sv0 : f.Sv0) * f.View->Frame.Y);
  }
  PerspectiveSliceGrid g;
  if (!MakePerspectiveSliceGrid(f.A, f.Geometry->Origin, cam, f.View->Center, targets, lo, hi, opt.SplatDegree, g, corners) ||
    !(std::min(g.Steps.x, g.Steps.y) >= 1.0 / 16) || !(std::max(g.Steps.x, g.Steps.y) <= 16.0))
  {
    return false; // the cone-beam table path
  }
  f.PerspectiveGrid = g;
  f.UsePerspectiveSlices = true;
  const long long k0 = static_cast<long long>(lo[g.SliceAxis]), k1 = static_cast<long long>(hi[g.SliceAxis]);
  std::vector<double> key;
  for (int c = 0; c < 3; ++c)
  {
    for (int r = 0; r < 3; ++r)
    {
      key.push_back(f.A[c][r]);
    }
    key.push_back(f.Geometry->Origin[c]);
    key.push_back(cam.Position[c]);
    key.push_back(f.View->Center[c]);
  }
  key.insert(key.end(), { g.Steps.x, g.Steps.y, static_cast<double>(opt.SplatDegree), static_cast<double>(f.Ng),
                          static_cast<double>(k0), static_cast<double>(k1), opt.SeparableTolerance });
  if (key != C.PerspectiveKey)
  {
    C.PerspectiveKey.clear();
    C.PerspectiveStencils.Build(g, opt.SplatDegree, f.Ng, k0, k1, opt.Parallel, opt.SeparableTolerance);
    C.PerspectiveKey = key;
  }
  else
  {
    res.TableReused = true;
  }
  // Eq. (10) of the least magnified slice (a grid step h / m_min against its lattice), tensor model;
  // m_min rounded to three digits, so that a turning camera re-uses the quadratures.
  const double mScale = std::pow(10.0, std::floor(std::log10(res.MagnificationMin)) - 2);
  const double mRounded = std::round(res.MagnificationMin / mScale) * mScale;
  const double e = CachedRelative1D(opt.SplatDegree, f.Ng, opt.Step / mRounded);
  res.PredictedError = std::sqrt(std::max(0.0, 2 * e * e - e * e * e * e));
  res.SliceGrid = true;
  res.SliceAxis = g.SliceAxis;
  res.GridSteps = { { g.Steps.x, g.Steps.y } };
  res.Step = g.Steps.x * glm::length(f.A[g.Axes[0]]) / (std::ldexp(1.0, f.Level) * f.SMin);
  res.GridStep = std::sqrt(g.Steps.x * g.Steps.y * glm::length(glm::cross(f.A[g.Axes[0]], f.A[g.Axes[1]])));
  return true;
}

bool SplatRenderer::PerspectiveWindow(const std::vector<LevelBlock>& blocks, const Frame& f, std::array<long long, 2>& lo,
  std::array<long long, 2>& hi) const
{
  const RenderOptions& opt = *f.Opt;
  const Screen& screen = *f.View;
  const PerspectiveSliceGrid& g = f.PerspectiveGrid;
  const PerspectiveSliceStencils& st = this->State->PerspectiveStencils;
  const int n = opt.SplatDegree;
  const double inf = std::numeric_limits<double>::infinity();
  // The blocks' footprint on the base plane (the homothety of every corner), widened by the
  // resampling's reach, the stencils and the filters' margins.
  glm::dvec2 zmin(inf), zmax(-inf);
  double muMax = 0;
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    const glm::dvec2 z = g.Position(glm::dvec2(k[g.Axes[0]], k[g.Axes[1]]), k[g.SliceAxis]);
    zmin = glm::min(zmin, z);
    zmax = glm::max(zmax, z);
    muMax = std::max(muMax, g.Magnification(k[g.SliceAxis]));
  });
  const glm::dmat3 Ainv = glm::inverse(f.A);
  glm::dvec2 smin(inf), smax(-inf);
  bool screenBounded = true;
  for (int corner = 0; corner < 4; ++corner)
  {
    const glm::dvec3 p = screen.Center + ((corner & 1) ? -f.Su0 : f.Su0) * screen.Frame.X +
      ((corner & 2) ? -f.Sv0 : f.Sv0) * screen.Frame.Y;
    glm::dvec2 z;
    if (!BasePoint(g, Ainv, f.Geometry->Origin, screen.Camera, p, z))
    {
      screenBounded = false;
      break;
    }
    smin = glm::min(smin, z);
    smax = glm::max(smax, z);
  }
  // The filters' margin: beyond it the grid's Gram inverse and (b^{2n+1} Q)^{-1} (its slowest
  // pole, and the double pole of equal degrees: 6 nodes more than one) leave less than 1e-9; (H)
  // reaches two nodes.
  double slowest = 0;
  for (double z : st.Preconditioner().Poles(n))
    slowest = std::max(slowest, std::fabs(z));
  const int m = std::max(detail::FilterMargin(std::max(n, f.Ng)),
                  static_cast<int>(std::ceil(std::log(1e-9) / std::log(slowest))) + f.Ng + 2) + 6 + 2;
  for (int a = 0; a < 2; ++a)
  {
    if (!(zmin[a] <= zmax[a]))
    {
      return false;
    }
    const double reach = 0.5 * (n + 1) * (1.0 + muMax / g.Steps[a]);
    const double fl = std::floor(zmin[a] - reach) + st.First(a) - m;
    const double fh = std::floor(zmax[a] + reach) + st.First(a) + st.Width(a) + m;
    double l = fl, h = fh;
    if (screenBounded)
    {
      l = std::max(fl, std::floor(smin[a]) - (f.Ng + 2) - 2 * m);
      h = std::min(fh, std::ceil(smax[a]) + (f.Ng + 2) + 2 * m);
    }
    if (!(l <= h) || h - l > 1e9)
    {
      if (h - l > 1e9)
        throw std::invalid_argument("splat grid too large: raise the grid step h or the level");
      return false; // nothing on screen
    }
    lo[a] = static_cast<long long>(l);
    hi[a] = static_cast<long long>(h);
  }
  const double nodes = static_cast<double>(hi[0] - lo[0] + 1) * static_cast<double>(hi[1] - lo[1] + 1);
  if (8 * nodes * sizeof(double) > static_cast<double>(opt.MaxGridBytes))
  {
    throw std::invalid_argument("splat grid too large: raise the grid step h or the level");
  }
  return true;
}

bool SplatRenderer::SplatPerspectiveGrid(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const RenderOptions& opt = *f.Opt;
  const Screen& screen = *f.View;
  const PerspectiveSliceGrid& g = f.PerspectiveGrid;
  const PerspectiveSliceStencils& st = this->State->PerspectiveStencils;
  const int n = opt.SplatDegree;
  std::size_t coefficients = 0;
  for (const LevelBlock& b : blocks)
  {
    coefficients += b.View.Size[0] * b.View.Size[1] * b.View.Size[2];
  }
  std::array<long long, 2> lo, hi;
  if (!this->PerspectiveWindow(blocks, f, lo, hi))
  {
    res.Skipped = coefficients;
    return false; // nothing on screen
  }
  const std::array<int, 2> count{ { static_cast<int>(hi[0] - lo[0] + 1), static_cast<int>(hi[1] - lo[1] + 1) } };
  const ClipSet clip(opt.ClipPlanes, f.Geometry->Origin, f.A, n);
  SplatTally tally;
  Grid2D g2, g4;
  f.Grid = Grid2D();
  SplatPerspectiveSlices(blocks, st, lo, count, f.Skip, clip, opt.Parallel, *this->State->PerspectiveBuffers,
    f.Grid.Values, g2.Values, &g4.Values, tally);
  f.Grid.Nu = g2.Nu = g4.Nu = count[0];
  f.Grid.Nv = g2.Nv = g4.Nv = count[1];
  f.Grid.Step = res.GridStep;
  f.Lo = lo;
  // The resampled lattices' Gram inverse (step 1 of wsplatPerspectiveSlices.h) on both grids, then
  // (H); D(z) does not commute with that inverse (their commutator is first order in grad D, 15 %
  // of the step at level 2), so the order matters.
  // The nodes the splats reached; after the Gram inverses their tails decay like k 0.535^k, so
  // beyond 40 nodes of them (1e-9 of the peak) the ray step's correction is left out.
  std::array<int, 4> region{ { count[0], -1, count[1], -1 } };
  for (int j = 0; j < count[1]; ++j)
  {
    const double* row = g2.Values.data() + static_cast<std::size_t>(j) * count[0];
    int i0 = 0, i1 = count[0] - 1;
    while (i0 <= i1 && row[i0] == 0.0)
      ++i0;
    while (i1 >= i0 && row[i1] == 0.0)
      --i1;
    if (i1 < i0)
      continue;
    region = { { std::min(region[0], i0), std::max(region[1], i1), std::min(region[2], j), std::max(region[3], j) } };
  }
  const int tail = 40;
  region = { { region[0] - tail, region[1] + tail, region[2] - tail, region[3] + tail } };
  const std::vector<double> poles = st.Preconditioner().Poles(n);
  ApplyPoles(f.Grid, poles, opt.Parallel);
  ApplyPoles(g2, poles, opt.Parallel);
  ApplyPoles(g4, poles, opt.Parallel);
  CorrectRayDirections(f.Grid.Values, g2.Values, &g4.Values, lo, count, g, n, opt.Parallel, &region);
  detail::StoreTallies(tally, f.A, count[0], count[1], res);
  return true;
}

void SplatRenderer::PerspectivePixels(const Frame& f, double num[2][3], double den[3], double ray[3][3]) const
{
  const Screen& screen = *f.View;
  const PerspectiveSliceGrid& g = f.PerspectiveGrid;
  const glm::dmat3 Ainv = glm::inverse(f.A);
  // The ray of pixel (i, j): R = P00 - camera + i P X + j P Y (world), r = A^-1 R (lattice).
  const glm::dvec3 p00 = screen.Center + f.Su0 * screen.Frame.X + f.Sv0 * screen.Frame.Y;
  const glm::dvec3 R[3] = { p00 - screen.Camera, screen.Pixel * screen.Frame.X, PixelHeight(screen) * screen.Frame.Y };
  glm::dvec3 r[3];
  for (int k = 0; k < 3; ++k)
  {
    r[k] = Ainv * R[k];
  }
  const int S = g.SliceAxis;
  const double depth = g.BaseDepth - g.Camera[S];
  const double sigma = depth > 0 ? 1.0 : -1.0;
  for (int k = 0; k < 3; ++k)
  {
    den[k] = sigma * r[k][S];
    for (int a = 0; a < 2; ++a)
    {
      const int axis = g.Axes[a];
      // z_a = (c_a + depth r_a / r_S) / h_a - Lo_a.
      num[a][k] = sigma * ((g.Camera[axis] / g.Steps[a] - static_cast<double>(f.Lo[a])) * r[k][S] + depth / g.Steps[a] * r[k][axis]);
    }
    for (int c = 0; c < 3; ++c)
    {
      ray[c][k] = R[k][c];
    }
  }
}

void SplatRenderer::ShowPerspectivePixels(Frame& f, RenderResult& res)
{
  const Screen& screen = *f.View;
  double num[2][3], den[3], ray[3][3];
  this->PerspectivePixels(f, num, den, ray);
  SplineToScreenProjective(f.Grid, f.Ng, num, den, ray, screen.Width, screen.Height, res.Image.data(), f.Opt->Parallel);
}
} // namespace wsplat
