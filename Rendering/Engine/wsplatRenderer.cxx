// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatRenderer.h"
#include "wsplatRendererFrame.h"

#include "wsplatBSpline.h"
#include "wsplatClip.h"
#include "wsplatApproximationError.h"
#include "wsplatGridFilters.h"
#include "wsplatPerspective.h"
#include "wsplatSliceGrid.h"
#include "wsplatSliceSplat.h"
#include "wsplatTableSplat.h"
#include "wsplatSkip.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

namespace wsplat
{
namespace
{
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

/// Everything a view set-up depends on, as a flat list (compared for equality).
std::vector<double> ViewKey(const glm::dmat3& A, const ScreenFrame& f, std::initializer_list<double> more)
{
  std::vector<double> k;
  k.reserve(15 + more.size());
  for (int c = 0; c < 3; ++c)
  {
    for (int r = 0; r < 3; ++r)
    {
      k.push_back(A[c][r]);
    }
    k.push_back(f.Direction[c]);
    k.push_back(f.X[c]);
  }
  k.insert(k.end(), more.begin(), more.end());
  return k;
}
} // namespace
using detail::FilterMargin;
using detail::ForEachCorner;

SplatRenderer::SplatRenderer()
  : State(new Cache)
{
}

SplatRenderer::~SplatRenderer() = default;

const KernelTable* SplatRenderer::LastTable() const
{
  return this->State->TableValid ? &this->State->Table : nullptr;
}

Screen SplatRenderer::FitScreen(const VolumeGeometry& g, const pyramid::Dims& size,
  const ScreenFrame& frame, int width, int height, double margin)
{
  Screen s;
  s.Frame = frame;
  s.Width = width;
  s.Height = height;
  const glm::dmat3 A = LatticeMatrix(g, { { 0, 0, 0 } });
  const glm::dvec3 last(size[0] - 1.0, size[1] - 1.0, size[2] - 1.0);
  s.Center = g.Origin + A * (0.5 * last);
  double eu = 0, ev = 0;
  for (int a = 0; a < 3; ++a)
  {
    // Half-extent of the box of sample positions plus two voxels of cubic support.
    const double half = 0.5 * last[a] + 2.0;
    eu += half * std::fabs(glm::dot(A[a], frame.X));
    ev += half * std::fabs(glm::dot(A[a], frame.Y));
  }
  const double px = 2 * eu / std::max(1, width - 1), py = 2 * ev / std::max(1, height - 1);
  s.Pixel = std::max(px, py) * margin;
  if (!(s.Pixel > 0))
  {
    s.Pixel = 1.0;
  }
  return s;
}

RenderResult SplatRenderer::Render(const LevelView& level, int levelIndex, const VolumeGeometry& geometry,
  const Screen& screen, const RenderOptions& opt)
{
  return this->Render(std::vector<LevelBlock>{ LevelBlock{ level, { { 0, 0, 0 } } } }, levelIndex, geometry, screen, opt);
}

std::vector<LevelBlock> SplatRenderer::BeginFrame(const std::vector<LevelBlock>& input, int levelIndex,
  const VolumeGeometry& geometry, const Screen& screen, const RenderOptions& opt, Frame& f)
{
  if (input.empty())
  {
    throw std::invalid_argument("no coefficients to render");
  }
  // The views' lattice origins folded into the block offsets (every stage places Offset + i).
  std::vector<LevelBlock> blocks = input;
  for (LevelBlock& b : blocks)
  {
    for (int a = 0; a < 3; ++a)
    {
      b.Offset[a] += b.View.First[a];
      b.View.First[a] = 0;
    }
  }
  for (const LevelBlock& b : blocks)
  {
    if (b.View.Log2Step != blocks[0].View.Log2Step)
    {
      throw std::invalid_argument("blocks of one render must belong to one level (same Log2Step)");
    }
  }
  if (screen.Width < 1 || screen.Height < 1 || screen.Width > 16384 || screen.Height > 16384)
  {
    throw std::invalid_argument("screen size must be in [1, 16384]");
  }
  if (!(screen.Pixel > 0) || !std::isfinite(screen.Pixel) || !(screen.Aspect > 0) || !std::isfinite(PixelHeight(screen)))
  {
    throw std::invalid_argument("pixel size must be positive and finite");
  }
  if (opt.Method == SplatMethod::FullResolution && screen.Aspect != 1.0)
  {
    throw std::invalid_argument("full-resolution splats (Method 1) need square pixels (Aspect 1)");
  }
  if (!(opt.Step > 0) || !std::isfinite(opt.Step))
  {
    throw std::invalid_argument("grid step h must be positive and finite");
  }
  f.Level = levelIndex;
  f.Geometry = &geometry;
  f.View = &screen;
  f.Opt = &opt;
  f.Lsq = opt.Method == SplatMethod::LeastSquares;
  f.Ng = f.Lsq ? opt.GridDegree : 0;
  if (f.Lsq && f.Ng != 0 && f.Ng != 1 && f.Ng != 3 && f.Ng != 5)
  {
    throw std::invalid_argument("grid degree must be 0, 1, 3 or 5");
  }
  f.A = LatticeMatrix(geometry, blocks[0].View.Log2Step);
  const glm::dmat3 A0 = LatticeMatrix(geometry, { { 0, 0, 0 } });
  f.SMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  if (!(f.SMin > 0) || !std::isfinite(f.SMin) || !std::isfinite(glm::determinant(f.A)) || glm::determinant(f.A) == 0)
  {
    throw std::invalid_argument("volume geometry is degenerate (zero or non-finite spacing or direction)");
  }
  f.Su0 = -0.5 * (screen.Width - 1) * screen.Pixel;
  f.Sv0 = -0.5 * (screen.Height - 1) * PixelHeight(screen);
  return blocks;
}

RenderResult SplatRenderer::Render(const std::vector<LevelBlock>& input, int levelIndex,
  const VolumeGeometry& geometry, const Screen& screen, const RenderOptions& opt)
{
  const auto tStart = Clock::now();
  for (const LevelBlock& b : input)
  {
    if (!b.View.Float && !b.View.Double)
    {
      throw std::invalid_argument("no coefficients to render");
    }
  }
  Frame f;
  std::vector<LevelBlock> blocks = this->BeginFrame(input, levelIndex, geometry, screen, opt, f);
  RenderResult res;
  if (screen.Perspective)
  {
    PrepareCamera(blocks, f, res);
  }
  res.Width = screen.Width;
  res.Height = screen.Height;
  res.Level = levelIndex;
  res.Step = opt.Step;
  res.GridDegree = f.Ng;
  res.Image.assign(static_cast<std::size_t>(screen.Width) * screen.Height, 0.0f);

  // 1. View set-up.
  const auto tSetUp = Clock::now();
  this->SetUpView(blocks, f, res);
  this->ChooseSkip(blocks, f, res);
  this->KeepAboveThreshold(blocks, f);
  res.TablesSeconds = Seconds(tSetUp, Clock::now());
  // 2. Splat onto the dual grid.
  const auto tSplat = Clock::now();
  const bool onScreen = this->SplatOntoGrid(blocks, f, res);
  res.SplatSeconds = Seconds(tSplat, Clock::now());
  if (onScreen)
  {
    // 3. Dual -> spline, 4. the spline's values at the pixels.
    const auto tFilters = Clock::now();
    if (f.UsePerspectiveSlices)
    {
      DualToSpline(f.Grid, std::vector<int>{ f.Ng }, opt.Parallel); // the SIMD form of the same filter
    }
    else if (f.Lsq)
    {
      DualToSpline(f.Grid, f.Ng, opt.Parallel);
    }
    double sum = 0.0;
    for (double c : f.Grid.Values)
    {
      sum += c;
    }
    // Perspective slice grid: cells of the base plane in lattice units times |det A|, so that the
    // sum is the mass of the slices weighted by mu_k^2 (the base plane's ray-space mass).
    const double cell = f.UsePerspectiveSlices
      ? f.PerspectiveGrid.Steps.x * f.PerspectiveGrid.Steps.y * std::fabs(glm::determinant(f.A))
      : (f.UseSlices ? std::fabs(glm::determinant(f.Slices.Basis)) : (f.Lsq ? f.H * f.H : screen.Pixel * screen.Pixel));
    res.GridMass = sum * cell;
    this->ShowAtPixels(f, res);
    if (f.MassFromHistogram)
    {
      // The skipped mass of the threshold from the histogram: also the coefficients whose slices or
      // lines were passed over unread, or lay outside the kept boxes.
      const double cellVolume = std::fabs(glm::determinant(f.A));
      res.SkippedMass = f.Local.MassAtOrBelow(f.Skip) * cellVolume;
      res.TotalMass = f.Local.AbsMass() * cellVolume;
    }
    if (f.SplatNorm > 0)
    {
      res.SkipL2Bound = SkipL2Bound(res.SkippedMass, f.SignedMass, f.SplatNorm, std::fabs(glm::determinant(f.A)), f.SupportArea);
    }
    res.FiltersSeconds = Seconds(tFilters, Clock::now());
  }
  res.TotalSeconds = Seconds(tStart, Clock::now());
  return res;
}

void SplatRenderer::SetUpView(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const RenderOptions& opt = *f.Opt;
  const ScreenFrame& frame = f.View->Frame;
  Cache& C = *this->State;
  const double Hw = opt.Step * std::ldexp(1.0, f.Level) * f.SMin; // requested grid step, world units
  if (f.Lsq && opt.Kernel == SplatKernel::SliceStencils && f.Splats && this->SetUpPerspectiveSlices(blocks, f, res))
  {
    return;
  }
  if (f.Lsq && opt.Kernel == SplatKernel::SliceStencils && !f.Splats)
  {
    f.UseSlices = MakeSliceGrid(f.A, f.Geometry->Origin, frame, GridTargets(*f.Geometry, blocks[0].View.Log2Step, f.Level, opt.Step),
      f.Slices);
  }
  if (f.UseSlices)
  {
    const SliceGrid& g = f.Slices;
    long long k0 = std::numeric_limits<long long>::max(), k1 = std::numeric_limits<long long>::min();
    for (const LevelBlock& b : blocks)
    {
      if (b.View.Size[0] * b.View.Size[1] * b.View.Size[2] > 0)
      {
        k0 = std::min(k0, b.Offset[g.SliceAxis]);
        k1 = std::max(k1, b.Offset[g.SliceAxis] + static_cast<long long>(b.View.Size[g.SliceAxis]) - 1);
      }
    }
    if (k1 < k0)
    {
      k0 = k1 = 0;
    }
    const std::vector<double> key = ViewKey(f.A, frame,
      { f.Geometry->Origin.x, f.Geometry->Origin.y, f.Geometry->Origin.z, static_cast<double>(g.Steps[0].P),
        static_cast<double>(g.Steps[0].M), static_cast<double>(g.Steps[1].P), static_cast<double>(g.Steps[1].M),
        static_cast<double>(opt.SplatDegree), static_cast<double>(f.Ng), static_cast<double>(k0),
        static_cast<double>(k1) });
    if (key != C.SliceKey)
    {
      C.SliceKey.clear();
      C.Stencils.Build(g, opt.SplatDegree, f.Ng, k0, k1, opt.Parallel);
      C.SliceError = error::RelativeSplatOnSliceGrid(opt.SplatDegree, f.Ng, g);
      C.SliceKey = key;
    }
    else
    {
      res.TableReused = true;
    }
    res.PredictedError = C.SliceError;
    res.SliceGrid = true;
    res.SliceAxis = g.SliceAxis;
    res.GridSteps = { { g.Steps[0].Value(), g.Steps[1].Value() } };
    res.Step = g.Steps[0].Value() * glm::length(f.A[g.Axes[0]]) / (std::ldexp(1.0, f.Level) * f.SMin);
    res.GridStep = std::sqrt(std::fabs(glm::determinant(g.Basis)));
    return;
  }
  // Screen-aligned grid with a kernel table.
  f.H = f.Lsq ? Hw : f.View->Pixel;
  // Table points per grid step. Method 2: Q per grid step, but no finer than Q per voxel of the
  // level when the grid is finer than the voxels (h < 1), since the splat then sets the scale.
  // Method 1: per pixel, such that the lattice resolves the level's basis function as finely as
  // Q points per voxel would.
  const double voxel = std::ldexp(1.0, f.Level) * f.SMin;
  f.Q = f.Lsq ? std::max(2, static_cast<int>(std::ceil(opt.Oversampling * std::min(1.0, f.H / voxel))))
              : std::max(2, std::min(opt.Oversampling, static_cast<int>(std::ceil(opt.Oversampling * f.View->Pixel / voxel))));
  if (f.Splats)
  {
    // Perspective: halve the phases per level above 1 (a new table per view direction while the
    // camera turns; its error, about 9e-6 (32 / Q)^2, stays below the coarse levels' own).
    f.Q = std::max(4, f.Q >> std::max(0, f.Level - 1));
  }
  res.GridStep = f.H;
  const std::vector<double> key = ViewKey(f.A, frame,
    { f.H, static_cast<double>(f.Ng), static_cast<double>(f.Q), f.Lsq ? 0.0 : 1.0,
      static_cast<double>(opt.SplatDegree) });
  if (!C.TableValid || key != C.TableKey)
  {
    C.TableValid = false;
    C.Splat.reset(new BoxSplineSplat(opt.SplatDegree, glm::inverse(f.A), frame));
    // Very anisotropic lattices make the splat long in units of H: keep the table lattice below
    // 4096 points per axis (the table then resolves the splat less finely).
    const double half = std::max(C.Splat->HalfExtentU(), C.Splat->HalfExtentV()) + 0.5 * (f.Ng + 1) * f.H;
    const int qMax = std::max(1, static_cast<int>(std::floor(2048.0 * f.H / half)));
    f.Q = std::min(f.Q, qMax);
    C.Table.Build(*C.Splat, f.H, f.Ng, f.Q, f.Lsq ? KernelTable::Kind::LeastSquares : KernelTable::Kind::Sampled,
      opt.Parallel);
    C.TableKey = key;
    C.TableValid = true;
  }
  else
  {
    res.TableReused = true;
  }
  if (!f.Lsq)
  {
    return;
  }
  if (f.Splats)
  {
    // Eq. (10) of the most reduced splat (magnification m_min: a grid step h / m_min against it),
    // by the tensor model: the 2D one would cost a quadrature per camera position.
    const double e = error::Relative1D(opt.SplatDegree, f.Ng, opt.Step / res.MagnificationMin);
    res.PredictedError = std::sqrt(std::max(0.0, 2 * e * e - e * e * e * e));
    return;
  }
  // Predicted error of the grid approximation, eq. (10).
  if (opt.AccurateError)
  {
    // Eq. (10) depends on the lattice only through A / H.
    const std::vector<double> ekey = ViewKey(f.A / f.H, frame, { static_cast<double>(f.Ng), static_cast<double>(opt.SplatDegree) });
    if (ekey != C.ErrorKey)
    {
      C.Error = error::RelativeSplat(opt.SplatDegree, f.A / f.H, frame, f.Ng, 1.0);
      C.ErrorKey = ekey;
    }
    res.PredictedError = C.Error;
  }
  else
  {
    // Tensor model: the exact value for axis-aligned views of a cubic lattice.
    const auto k = std::make_tuple(opt.SplatDegree, f.Ng, opt.Step);
    auto it = C.Error1D.find(k);
    if (it == C.Error1D.end())
    {
      it = C.Error1D.emplace(k, error::Relative1D(opt.SplatDegree, f.Ng, opt.Step)).first;
    }
    const double e = it->second;
    res.PredictedError = std::sqrt(std::max(0.0, 2 * e * e - e * e * e * e));
  }
}

bool SplatRenderer::SliceWindow(const std::vector<LevelBlock>& blocks, const Frame& f, std::array<long long, 2>& lo,
  std::array<long long, 2>& hi, bool& whole) const
{
  const Screen& screen = *f.View;
  const double inf = std::numeric_limits<double>::infinity();
  // The window of grid nodes: the blocks' footprint (stencil and filter margin included) within
  // the screen's (with the same margin).
  const SliceGrid& g = f.Slices;
  const SliceStencils& st = this->State->Stencils;
  glm::dvec2 zmin(inf), zmax(-inf);
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    const glm::dvec2 z = g.Position(k);
    zmin = glm::min(zmin, z);
    zmax = glm::max(zmax, z);
  });
  const glm::dvec2 cs(glm::dot(screen.Center, screen.Frame.X), glm::dot(screen.Center, screen.Frame.Y));
  glm::dvec2 smin(inf), smax(-inf);
  for (int corner = 0; corner < 4; ++corner)
  {
    const glm::dvec2 p = cs + glm::dvec2((corner & 1) ? -f.Su0 : f.Su0, (corner & 2) ? -f.Sv0 : f.Sv0);
    const glm::dvec2 z = g.Inverse * p;
    smin = glm::min(smin, z);
    smax = glm::max(smax, z);
  }
  const int m = FilterMargin(f.Ng);
  whole = true;
  for (int a = 0; a < 2; ++a)
  {
    if (!(zmin[a] <= zmax[a]) || !std::isfinite(smin[a]) || !std::isfinite(smax[a]))
    {
      return false;
    }
    const double fl = std::floor(zmin[a]) + st.First(a) - m, fh = std::floor(zmax[a]) + st.First(a) + st.Width(a) + m;
    const double l = std::max(fl, std::floor(smin[a]) - (f.Ng + 2) - 2 * m);
    const double h = std::min(fh, std::ceil(smax[a]) + (f.Ng + 2) + 2 * m);
    whole = whole && l == fl && h == fh;
    if (!(l <= h) || h - l > 1e9)
    {
      if (h - l > 1e9)
        throw std::invalid_argument("splat grid too large: raise the grid step h or the level");
      return false; // nothing on screen
    }
    const long long M = g.Steps[a].M;
    lo[a] = static_cast<long long>(l);
    lo[a] -= ((lo[a] % M) + M) % M; // a multiple of M
    hi[a] = static_cast<long long>(h);
  }
  const double nodes = static_cast<double>(hi[0] - lo[0] + 1) * static_cast<double>(hi[1] - lo[1] + 1);
  if (nodes * sizeof(double) > static_cast<double>(f.Opt->MaxGridBytes))
  {
    throw std::invalid_argument("splat grid too large: raise the grid step h or the level");
  }
  return true;
}

bool SplatRenderer::TableGrid(const std::vector<LevelBlock>& blocks, Frame& f, double& cu0, double& cv0, glm::dvec3& du,
  glm::dvec3& dv) const
{
  const RenderOptions& opt = *f.Opt;
  const Screen& screen = *f.View;
  const double inf = std::numeric_limits<double>::infinity();
  // Screen-aligned grid: screen coordinates of the coefficient centres u(k) = u0 + k . du
  // (perspective: the exact projections; the box's projection is the hull of its corners').
  const KernelTable& T = this->State->Table;
  const glm::dvec3 base = f.Geometry->Origin - screen.Center;
  cu0 = glm::dot(base, screen.Frame.X);
  cv0 = glm::dot(base, screen.Frame.Y);
  du = glm::dvec3(glm::dot(f.A[0], screen.Frame.X), glm::dot(f.A[1], screen.Frame.X), glm::dot(f.A[2], screen.Frame.X));
  dv = glm::dvec3(glm::dot(f.A[0], screen.Frame.Y), glm::dot(f.A[1], screen.Frame.Y), glm::dot(f.A[2], screen.Frame.Y));
  double umin = inf, umax = -inf, vmin = inf, vmax = -inf;
  ForEachCorner(blocks, [&](const glm::dvec3& k) {
    glm::dvec2 p(cu0 + glm::dot(k, du), cv0 + glm::dot(k, dv));
    if (f.Splats)
    {
      const PerspectiveCamera& cam = f.Splats->Camera();
      p = cam.Project(cam.CameraCoordinates(f.Geometry->Origin + f.A * k));
    }
    umin = std::min(umin, p.x);
    umax = std::max(umax, p.x);
    vmin = std::min(vmin, p.y);
    vmax = std::max(vmax, p.y);
  });
  Grid2D& grid = f.Grid;
  const double H = f.H;
  grid.Step = H;
  if (f.Lsq)
  {
    // Perspective: the heat step of wsplatPerspective.h reaches two nodes further.
    const int m = FilterMargin(f.Ng) + (f.Splats ? 2 : 0);
    const double lu = std::max(umin - (T.RadiusU() + m) * H, f.Su0 - 2 * m * H);
    const double hu = std::min(umax + (T.RadiusU() + m) * H, -f.Su0 + 2 * m * H);
    const double lv = std::max(vmin - (T.RadiusV() + m) * H, f.Sv0 - 2 * m * H);
    const double hv = std::min(vmax + (T.RadiusV() + m) * H, -f.Sv0 + 2 * m * H);
    if (!(lu < hu) || !(lv < hv))
    {
      return false; // nothing on screen
    }
    grid.OriginU = H * std::floor(lu / H);
    grid.OriginV = H * std::floor(lv / H);
    const double nu = std::floor((hu - grid.OriginU) / H) + 1, nv = std::floor((hv - grid.OriginV) / H) + 1;
    if (nu * nv * sizeof(double) > static_cast<double>(opt.MaxGridBytes))
    {
      throw std::invalid_argument("splat grid too large: raise the grid step h or the level");
    }
    grid.Nu = static_cast<int>(nu);
    grid.Nv = static_cast<int>(nv);
  }
  else
  {
    grid.OriginU = f.Su0;
    grid.OriginV = f.Sv0;
    grid.Nu = screen.Width;
    grid.Nv = screen.Height;
  }
  return true;
}

bool SplatRenderer::SplatOntoGrid(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const RenderOptions& opt = *f.Opt;
  const ClipSet clip(opt.ClipPlanes, f.Geometry->Origin, f.A, opt.SplatDegree);
  const double skipBelow = f.Skip;
  std::size_t coefficients = 0;
  for (const LevelBlock& b : blocks)
  {
    coefficients += b.View.Size[0] * b.View.Size[1] * b.View.Size[2];
  }
  if (f.UsePerspectiveSlices)
  {
    return this->SplatPerspectiveGrid(blocks, f, res);
  }
  SplatTally tally;
  if (f.UseSlices)
  {
    std::array<long long, 2> lo, hi;
    bool whole = true; // the window holds every stencil (not cut by the screen)
    if (!this->SliceWindow(blocks, f, lo, hi, whole))
    {
      res.Skipped = coefficients;
      return false; // nothing on screen
    }
    const SliceStencils& st = this->State->Stencils;
    f.Lo = lo;
    f.Grid.Nu = static_cast<int>(hi[0] - lo[0] + 1);
    f.Grid.Nv = static_cast<int>(hi[1] - lo[1] + 1);
    f.Grid.Step = res.GridStep;
    f.Grid.Values = SplatSlices(blocks, st, lo, { { f.Grid.Nu, f.Grid.Nv } }, skipBelow, clip, opt.Parallel,
      *this->State->Workspace, tally, whole);
  }
  else
  {
    double cu0, cv0;
    glm::dvec3 du, dv;
    if (!this->TableGrid(blocks, f, cu0, cv0, du, dv))
    {
      res.Skipped = coefficients;
      return false; // nothing on screen
    }
    const KernelTable& T = this->State->Table;
    Grid2D& grid = f.Grid;
    if (f.Splats)
    {
      std::vector<double> magnified;
      SplatPerspective(blocks, T, f.Geometry->Origin, f.A, *f.Splats, skipBelow, clip, opt.MaxGridBytes,
        opt.Parallel, grid, magnified, tally);
      CorrectSecondMoments(grid, magnified, *f.Splats, opt.Parallel);
    }
    else
    {
      SplatWithTable(blocks, T, cu0, cv0, du, dv, skipBelow, clip, opt.FloatAccumulation, opt.MaxGridBytes,
        opt.Parallel, grid, tally);
    }
  }
  detail::StoreTallies(tally, f.A, f.Grid.Nu, f.Grid.Nv, res);
  return true;
}

void SplatRenderer::SlicePixels(const Frame& f, double z00[2], double dzdi[2], double dzdj[2]) const
{
  const Screen& screen = *f.View;
  // Pixel (i, j) in node coordinates of the grid window.
  const SliceGrid& g = f.Slices;
  const glm::dvec2 cs(glm::dot(screen.Center, screen.Frame.X), glm::dot(screen.Center, screen.Frame.Y));
  const glm::dvec2 z = g.Inverse * (cs + glm::dvec2(f.Su0, f.Sv0)) - glm::dvec2(f.Lo[0], f.Lo[1]);
  const glm::dvec2 di = g.Inverse * glm::dvec2(screen.Pixel, 0.0), dj = g.Inverse * glm::dvec2(0.0, PixelHeight(screen));
  z00[0] = z.x;
  z00[1] = z.y;
  dzdi[0] = di.x;
  dzdi[1] = di.y;
  dzdj[0] = dj.x;
  dzdj[1] = dj.y;
}

void SplatRenderer::ShowAtPixels(Frame& f, RenderResult& res)
{
  const Screen& screen = *f.View;
  if (f.UsePerspectiveSlices)
  {
    this->ShowPerspectivePixels(f, res);
  }
  else if (f.UseSlices)
  {
    double z00[2], dzdi[2], dzdj[2];
    this->SlicePixels(f, z00, dzdi, dzdj);
    SplineToScreenAffine(f.Grid, f.Ng, z00, dzdi, dzdj, screen.Width, screen.Height, res.Image.data(), f.Opt->Parallel);
  }
  else if (f.Lsq)
  {
    SplineToScreen(f.Grid, f.Ng, f.Su0, f.Sv0, screen.Pixel, PixelHeight(screen), screen.Width, screen.Height, res.Image.data(),
      f.Opt->Parallel);
  }
  else
  {
    for (std::size_t i = 0; i < f.Grid.Values.size(); ++i)
    {
      res.Image[i] = static_cast<float>(f.Grid.Values[i]);
    }
  }
}
} // namespace wsplat
