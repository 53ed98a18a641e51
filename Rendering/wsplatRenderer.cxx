// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatRenderer.h"

#include "wsplatBSpline.h"
#include "wsplatErrorModel.h"
#include "wsplatGridFilters.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>
#include <type_traits>

namespace wsplat
{
namespace
{
using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

struct TableKey
{
  std::array<double, 9 + 3 + 3> View; // lattice matrix, direction, X
  double Step;
  int GridDegree, Oversampling, Kind, SplatDegree;
  bool operator==(const TableKey& o) const
  {
    return View == o.View && Step == o.Step && GridDegree == o.GridDegree &&
      Oversampling == o.Oversampling && Kind == o.Kind && SplatDegree == o.SplatDegree;
  }
};

TableKey MakeKey(const glm::dmat3& A, const ScreenFrame& f, double step, int ng, int q, int kind, int nv)
{
  TableKey k;
  for (int c = 0; c < 3; ++c)
  {
    for (int r = 0; r < 3; ++r)
    {
      k.View[3 * c + r] = A[c][r];
    }
    k.View[9 + c] = f.Direction[c];
    k.View[12 + c] = f.X[c];
  }
  k.Step = step;
  k.GridDegree = ng;
  k.Oversampling = q;
  k.Kind = kind;
  k.SplatDegree = nv;
  return k;
}
} // namespace

LineSummary SummarizeLines(const LevelView& level)
{
  const std::size_t nx = level.Size[0], lines = level.Size[1] * level.Size[2];
  LineSummary out;
  out.MaxAbs.assign(lines, 0.0f);
  out.SumAbs.assign(lines, 0.0);
  for (std::size_t l = 0; l < lines; ++l)
  {
    double v = 0, sum = 0;
    for (std::size_t x = 0; x < nx; ++x)
    {
      const double c = std::fabs(level.Float ? static_cast<double>(level.Float[l * nx + x]) : level.Double[l * nx + x]);
      v = std::max(v, c);
      sum += c;
    }
    // Rounded up, so that a line is passed over only when every |c| is at most the threshold.
    float m = static_cast<float>(v);
    if (static_cast<double>(m) < v)
    {
      m = std::nextafter(m, std::numeric_limits<float>::infinity());
    }
    out.MaxAbs[l] = m;
    out.SumAbs[l] = sum;
  }
  return out;
}

struct SplatRenderer::Cache
{
  bool Valid = false;
  TableKey Key;
  std::unique_ptr<BoxSplineSplat> Splat;
  KernelTable Table;
  bool ErrorValid = false;
  bool ErrorAccurate = false;
  TableKey ErrorKey;
  double Error = 0;
  std::map<std::tuple<int, int, double>, double> Error1D;
};

SplatRenderer::SplatRenderer()
  : State(new Cache)
{
}

SplatRenderer::~SplatRenderer() = default;

const KernelTable* SplatRenderer::LastTable() const
{
  return this->State->Valid ? &this->State->Table : nullptr;
}

glm::dmat3 SplatRenderer::LatticeMatrix(const VolumeGeometry& g, const std::array<int, 3>& log2Step)
{
  glm::dmat3 S(0.0);
  for (int a = 0; a < 3; ++a)
  {
    S[a][a] = g.Spacing[a] * std::ldexp(1.0, log2Step[a]);
  }
  return g.Direction * S;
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

RenderResult SplatRenderer::Render(const std::vector<LevelBlock>& blocks, int levelIndex,
  const VolumeGeometry& geometry, const Screen& screen, const RenderOptions& opt)
{
  const auto tStart = Clock::now();
  if (blocks.empty())
  {
    throw std::invalid_argument("no coefficients to render");
  }
  for (const LevelBlock& b : blocks)
  {
    if (!b.View.Float && !b.View.Double)
    {
      throw std::invalid_argument("no coefficients to render");
    }
    if (b.View.Log2Step != blocks[0].View.Log2Step)
    {
      throw std::invalid_argument("blocks of one render must belong to one level (same Log2Step)");
    }
  }
  const std::array<int, 3>& log2Step = blocks[0].View.Log2Step;
  if (screen.Width < 1 || screen.Height < 1 || screen.Width > 16384 || screen.Height > 16384)
  {
    throw std::invalid_argument("screen size must be in [1, 16384]");
  }
  if (!(screen.Pixel > 0) || !std::isfinite(screen.Pixel))
  {
    throw std::invalid_argument("pixel size must be positive and finite");
  }
  if (!(opt.Step > 0) || !std::isfinite(opt.Step))
  {
    throw std::invalid_argument("grid step h must be positive and finite");
  }
  const bool lsq = opt.Method == SplatMethod::LeastSquares;
  const int ng = lsq ? opt.GridDegree : 0;
  if (lsq && ng != 0 && ng != 1 && ng != 3 && ng != 5)
  {
    throw std::invalid_argument("grid degree must be 0, 1, 3 or 5");
  }
  RenderResult res;
  res.Width = screen.Width;
  res.Height = screen.Height;
  res.Level = levelIndex;
  res.Step = opt.Step;
  res.GridDegree = ng;
  res.Image.assign(static_cast<std::size_t>(screen.Width) * screen.Height, 0.0f);

  const glm::dmat3 A = LatticeMatrix(geometry, log2Step);
  const glm::dmat3 A0 = LatticeMatrix(geometry, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  if (!(sMin > 0) || !std::isfinite(sMin) || !std::isfinite(glm::determinant(A)) || glm::determinant(A) == 0)
  {
    throw std::invalid_argument("volume geometry is degenerate (zero or non-finite spacing or direction)");
  }
  const double H = lsq ? opt.Step * std::ldexp(1.0, levelIndex) * sMin : screen.Pixel;
  // Table points per grid step. Method 2: Q per grid step, but no finer than Q per voxel of the
  // level when the grid is finer than the voxels (h < 1), since the splat then sets the scale.
  // Method 1: per pixel, such that the lattice resolves the level's basis function as finely as
  // Q points per voxel would.
  const double voxel = std::ldexp(1.0, levelIndex) * sMin;
  int q = lsq ? std::max(2, static_cast<int>(std::ceil(opt.Oversampling * std::min(1.0, H / voxel))))
              : std::max(2, std::min(opt.Oversampling, static_cast<int>(std::ceil(opt.Oversampling * screen.Pixel / voxel))));
  res.GridStep = H;

  // Kernel table (cached per view).
  const auto tTables = Clock::now();
  Cache& C = *this->State;
  const TableKey key = MakeKey(A, screen.Frame, H, ng, opt.Oversampling, lsq ? 0 : 1, opt.SplatDegree);
  if (!C.Valid || !(C.Key == key))
  {
    C.Valid = false;
    C.Splat.reset(new BoxSplineSplat(opt.SplatDegree, glm::inverse(A), screen.Frame));
    // Very anisotropic lattices make the splat long in units of H: keep the table lattice below
    // 4096 points per axis (the table then resolves the splat less finely).
    const double half = std::max(C.Splat->HalfExtentU(), C.Splat->HalfExtentV()) + 0.5 * (ng + 1) * H;
    const int qMax = std::max(1, static_cast<int>(std::floor(2048.0 * H / half)));
    if (q > qMax)
    {
      q = qMax;
    }
    C.Table.Build(*C.Splat, H, ng, q,
      lsq ? KernelTable::Kind::LeastSquares : KernelTable::Kind::Sampled, opt.Parallel);
    C.Key = key;
    C.Valid = true;
  }
  else
  {
    res.TableReused = true;
  }
  // Predicted error of the grid approximation, eq. (10).
  if (lsq)
  {
    if (opt.AccurateError)
    {
      // Eq. (10) depends on the lattice only through A / H.
      const TableKey ekey = MakeKey(A / H, screen.Frame, 1.0, ng, 0, 0, opt.SplatDegree);
      if (!C.ErrorValid || !C.ErrorAccurate || !(C.ErrorKey == ekey))
      {
        C.Error = error::RelativeSplat(opt.SplatDegree, A / H, screen.Frame, ng, 1.0);
        C.ErrorKey = ekey;
        C.ErrorValid = true;
        C.ErrorAccurate = true;
      }
      res.PredictedError = C.Error;
    }
    else
    {
      // Tensor model: the exact value for axis-aligned views of a cubic lattice.
      const double hRel = opt.Step;
      auto k = std::make_tuple(opt.SplatDegree, ng, hRel);
      auto it = C.Error1D.find(k);
      if (it == C.Error1D.end())
      {
        it = C.Error1D.emplace(k, error::Relative1D(opt.SplatDegree, ng, hRel)).first;
      }
      const double e = it->second;
      res.PredictedError = std::sqrt(std::max(0.0, 2 * e * e - e * e * e * e));
    }
  }
  const KernelTable& T = C.Table;
  res.TablesSeconds = Seconds(tTables, Clock::now());

  // Screen coordinates of the coefficient centres: u(k) = u0 + k . du.
  const glm::dvec3 base = geometry.Origin - screen.Center;
  const double cu0 = glm::dot(base, screen.Frame.X), cv0 = glm::dot(base, screen.Frame.Y);
  const glm::dvec3 du(glm::dot(A[0], screen.Frame.X), glm::dot(A[1], screen.Frame.X),
    glm::dot(A[2], screen.Frame.X));
  const glm::dvec3 dv(glm::dot(A[0], screen.Frame.Y), glm::dot(A[1], screen.Frame.Y),
    glm::dot(A[2], screen.Frame.Y));
  const double inf = std::numeric_limits<double>::infinity();
  double umin = inf, umax = -inf, vmin = inf, vmax = -inf;
  std::size_t coefficients = 0;
  for (const LevelBlock& b : blocks)
  {
    const LevelView& level = b.View;
    coefficients += level.Size[0] * level.Size[1] * level.Size[2];
    if (level.Size[0] * level.Size[1] * level.Size[2] == 0)
    {
      continue;
    }
    for (int corner = 0; corner < 8; ++corner)
    {
      const glm::dvec3 k(static_cast<double>(b.Offset[0]) + ((corner & 1) ? level.Size[0] - 1.0 : 0.0),
        static_cast<double>(b.Offset[1]) + ((corner & 2) ? level.Size[1] - 1.0 : 0.0),
        static_cast<double>(b.Offset[2]) + ((corner & 4) ? level.Size[2] - 1.0 : 0.0));
      const double u = cu0 + glm::dot(k, du), v = cv0 + glm::dot(k, dv);
      umin = std::min(umin, u);
      umax = std::max(umax, u);
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
    }
  }
  const double su0 = -0.5 * (screen.Width - 1) * screen.Pixel;
  const double sv0 = -0.5 * (screen.Height - 1) * screen.Pixel;
  Grid2D grid;
  grid.Step = H;
  if (lsq)
  {
    const int m = DualToSplineMargin(ng) + ng + 2;
    const double lu = std::max(umin - (T.RadiusU() + m) * H, su0 - 2 * m * H);
    const double hu = std::min(umax + (T.RadiusU() + m) * H, -su0 + 2 * m * H);
    const double lv = std::max(vmin - (T.RadiusV() + m) * H, sv0 - 2 * m * H);
    const double hv = std::min(vmax + (T.RadiusV() + m) * H, -sv0 + 2 * m * H);
    if (!(lu < hu) || !(lv < hv))
    {
      res.Skipped = coefficients;
      res.TotalSeconds = Seconds(tStart, Clock::now());
      return res; // nothing on screen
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
    grid.OriginU = su0;
    grid.OriginV = sv0;
    grid.Nu = screen.Width;
    grid.Nv = screen.Height;
  }
  res.GridNu = grid.Nu;
  res.GridNv = grid.Nv;
  const std::size_t gridSize = static_cast<std::size_t>(grid.Nu) * grid.Nv;

  // Splat: chunks of (y, z) lines of all blocks, one private double grid each, summed in chunk order.
  const auto tSplat = Clock::now();
  std::vector<std::size_t> firstLine(blocks.size() + 1, 0); // global index of each block's first line
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    firstLine[b + 1] = firstLine[b] + blocks[b].View.Size[1] * blocks[b].View.Size[2];
  }
  const std::size_t lines = firstLine.back();
  std::size_t chunks = std::min<std::size_t>(8, lines);
  chunks = std::max<std::size_t>(1,
    std::min(chunks, opt.MaxGridBytes / std::max<std::size_t>(1, gridSize * sizeof(double))));
  std::vector<std::vector<double>> grids(opt.FloatAccumulation ? 0 : chunks);
  std::vector<std::vector<float>> gridsF(opt.FloatAccumulation ? chunks : 0);
  std::vector<std::size_t> splatted(chunks, 0), skipped(chunks, 0);
  std::vector<double> skippedMass(chunks, 0.0), totalMass(chunks, 0.0);
  const double skipBelow = std::max(0.0, opt.SkipBelow);
  const double invH = 1.0 / H;
  const int Q = T.Oversampling(), Wu = T.WidthU(), Wv = T.WidthV(), Ru = T.RadiusU(), Rv = T.RadiusV();
  // Clipping: per plane, the signed distance of coefficient k's centre is d0 + k . dk (affine in
  // k), and the basis function's extent along the normal is sum_i |n . a_i| (n+1)/2.
  struct Clip
  {
    double D0;
    glm::dvec3 Dk, Proj; // n . a_i per lattice axis
    double Sigma, Reach;
    int Axis;             // the lattice axis the normal is parallel to, or -1
  };
  std::vector<Clip> clips;
  for (const glm::dvec4& pl : opt.ClipPlanes)
  {
    glm::dvec3 n(pl.x, pl.y, pl.z);
    const double len = glm::length(n);
    if (!(len > 0) || !std::isfinite(len))
    {
      throw std::invalid_argument("clipping plane with a zero or non-finite normal");
    }
    n /= len;
    Clip c;
    c.D0 = glm::dot(n, geometry.Origin) + pl.w / len;
    c.Dk = glm::dvec3(glm::dot(n, A[0]), glm::dot(n, A[1]), glm::dot(n, A[2]));
    c.Proj = c.Dk;
    double var = 0, reach = 0;
    int nonzero = 0, axis = -1;
    for (int i = 0; i < 3; ++i)
    {
      var += c.Proj[i] * c.Proj[i] * (opt.SplatDegree + 1) / 12.0; // variance of beta^n is (n+1)/12
      reach += std::fabs(c.Proj[i]) * 0.5 * (opt.SplatDegree + 1);
      if (std::fabs(c.Proj[i]) > 1e-12 * glm::length(A[i]))
      {
        ++nonzero;
        axis = i;
      }
    }
    c.Sigma = std::sqrt(var);
    c.Reach = reach;
    c.Axis = nonzero == 1 ? axis : -1;
    clips.push_back(c);
  }
  // Fraction of a basis function's mass on the kept side of every plane (product over planes).
  auto keptFraction = [&](double x, double y, double z) {
    double f = 1.0;
    for (const Clip& c : clips)
    {
      const double dist = c.D0 + c.Dk.x * x + c.Dk.y * y + c.Dk.z * z;
      if (dist >= c.Reach)
      {
        continue;
      }
      if (dist <= -c.Reach)
      {
        return 0.0;
      }
      if (c.Axis >= 0)
      {
        // Exact: the mass of beta^n(w) with proj w >= -dist.
        const double a = c.Proj[c.Axis];
        f *= 1.0 - bspline::Integral(opt.SplatDegree, -dist / std::fabs(a));
      }
      else
      {
        f *= 0.5 * std::erfc(-dist / (std::sqrt(2.0) * c.Sigma));
      }
    }
    return f;
  };
  // Splat the lines of one chunk into the accumulation grid g (double, or float for comparison).
  auto splatChunk = [&](std::size_t c, auto* g) {
    using Acc = std::remove_pointer_t<decltype(g)>;
    const std::size_t l0 = lines * c / chunks, l1 = lines * (c + 1) / chunks;
    // Local tallies (kept in registers in the scan over mostly-empty lines).
    std::size_t nSkipped = 0, nSplatted = 0;
    double mSkipped = 0, mTotal = 0;
    std::size_t block = static_cast<std::size_t>(
      std::upper_bound(firstLine.begin(), firstLine.end(), l0) - firstLine.begin()) - 1;
    for (std::size_t global = l0; global < l1; ++global)
    {
      while (global >= firstLine[block + 1])
      {
        ++block;
      }
      const LevelView& level = blocks[block].View;
      const std::array<long long, 3>& off = blocks[block].Offset;
      const std::size_t nx = level.Size[0], line = global - firstLine[block];
      if (clips.empty() && blocks[block].MaxAbs <= skipBelow && blocks[block].SumAbs >= 0 && line == 0 &&
        firstLine[block + 1] <= l1)
      {
        // A whole block below the threshold, inside this chunk: passed over, its mass from its summary.
        nSkipped += level.Size[0] * level.Size[1] * level.Size[2];
        mSkipped += blocks[block].SumAbs;
        mTotal += blocks[block].SumAbs;
        global = firstLine[block + 1] - 1;
        continue;
      }
      if (level.Lines && static_cast<double>(level.Lines->MaxAbs[line]) <= skipBelow)
      {
        // Every coefficient of the line would be skipped: pass over it without reading it.
        nSkipped += nx;
        mSkipped += level.Lines->SumAbs[line];
        mTotal += level.Lines->SumAbs[line];
        continue;
      }
      const double x0 = static_cast<double>(off[0]);
      const double y = static_cast<double>(static_cast<long long>(line % level.Size[1]) + off[1]);
      const double z = static_cast<double>(static_cast<long long>(line / level.Size[1]) + off[2]);
      const std::size_t offset = line * nx;
      const double gu = (cu0 + x0 * du.x + y * du.y + z * du.z - grid.OriginU) * invH;
      const double gv = (cv0 + x0 * dv.x + y * dv.y + z * dv.z - grid.OriginV) * invH;
      const double sgu = du.x * invH, sgv = dv.x * invH;
      // Viewport culling: a line whose every stencil misses the grid is not splatted (its
      // coefficients still count in the mass totals).
      const double uEnd = gu + (static_cast<double>(nx) - 1) * sgu, vEnd = gv + (static_cast<double>(nx) - 1) * sgv;
      if (std::max(gu, uEnd) < -Ru - 1.0 || std::min(gu, uEnd) > grid.Nu + Ru + 1.0 ||
        std::max(gv, vEnd) < -Rv - 1.0 || std::min(gv, vEnd) > grid.Nv + Rv + 1.0)
      {
        nSkipped += nx;
        if (level.Lines)
        {
          mTotal += level.Lines->SumAbs[line];
        }
        else
        {
          for (std::size_t x = 0; x < nx; ++x)
          {
            mTotal += std::fabs(level.Float ? static_cast<double>(level.Float[offset + x]) : level.Double[offset + x]);
          }
        }
        continue;
      }
      for (std::size_t x = 0; x < nx; ++x)
      {
        double coef = level.Float ? static_cast<double>(level.Float[offset + x]) : level.Double[offset + x];
        if (!clips.empty() && coef != 0.0)
        {
          coef *= keptFraction(x0 + static_cast<double>(x), y, z);
        }
        const double mag = std::fabs(coef);
        mTotal += mag;
        if (mag <= skipBelow)
        {
          mSkipped += mag;
          ++nSkipped;
          continue;
        }
        const double pu = gu + x * sgu, pv = gv + x * sgv;
        const double fiu = std::floor(pu), fiv = std::floor(pv);
        const int iu = static_cast<int>(fiu), iv = static_cast<int>(fiv);
        const int au = iu - Ru, av = iv - Rv; // first node
        const int a0 = std::max(0, -au), a1 = std::min(Wu, grid.Nu - au);
        const int b0 = std::max(0, -av), b1 = std::min(Wv, grid.Nv - av);
        if (a0 >= a1 || b0 >= b1)
        {
          ++nSkipped;
          continue;
        }
        const double xq = (pu - fiu) * Q, yq = (pv - fiv) * Q;
        const int phu = std::min(Q - 1, static_cast<int>(xq)), phv = std::min(Q - 1, static_cast<int>(yq));
        const double tu = xq - phu, tv = yq - phv;
        const Acc w00 = static_cast<Acc>(coef * (1 - tu) * (1 - tv)), w10 = static_cast<Acc>(coef * tu * (1 - tv));
        const Acc w01 = static_cast<Acc>(coef * (1 - tu) * tv), w11 = static_cast<Acc>(coef * tu * tv);
        const float* s00 = T.Stencil(phu, phv);
        const float* s10 = T.Stencil(phu + 1, phv);
        const float* s01 = T.Stencil(phu, phv + 1);
        const float* s11 = T.Stencil(phu + 1, phv + 1);
        for (int b = b0; b < b1; ++b)
        {
          Acc* row = g + static_cast<std::size_t>(av + b) * grid.Nu + au;
          const int o = b * Wu;
          for (int a = a0; a < a1; ++a)
          {
            row[a] += w00 * s00[o + a] + w10 * s10[o + a] + w01 * s01[o + a] + w11 * s11[o + a];
          }
        }
        ++nSplatted;
      }
    }
    skipped[c] = nSkipped;
    splatted[c] = nSplatted;
    skippedMass[c] = mSkipped;
    totalMass[c] = mTotal;
  };
  RunParallel(opt.Parallel, chunks, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c)
    {
      if (opt.FloatAccumulation)
      {
        gridsF[c].assign(gridSize, 0.0f);
        splatChunk(c, gridsF[c].data());
      }
      else
      {
        grids[c].assign(gridSize, 0.0);
        splatChunk(c, grids[c].data());
      }
    }
  });
  if (opt.FloatAccumulation)
  {
    for (std::size_t c = 1; c < chunks; ++c)
    {
      for (std::size_t i = 0; i < gridSize; ++i)
      {
        gridsF[0][i] += gridsF[c][i];
      }
    }
    grid.Values.assign(gridsF[0].begin(), gridsF[0].end());
  }
  else
  {
    grid.Values.swap(grids[0]);
    for (std::size_t c = 1; c < chunks; ++c)
    {
      const std::vector<double>& g = grids[c];
      for (std::size_t i = 0; i < gridSize; ++i)
      {
        grid.Values[i] += g[i];
      }
      std::vector<double>().swap(grids[c]);
    }
  }
  const double cell = std::fabs(glm::determinant(A));
  res.StencilNodes = 0;
  for (std::size_t c = 0; c < chunks; ++c)
  {
    res.Splats += splatted[c];
    res.Skipped += skipped[c];
    res.StencilNodes += splatted[c] * static_cast<std::size_t>(Wu) * static_cast<std::size_t>(Wv);
    res.SkippedMass += skippedMass[c] * cell;
    res.TotalMass += totalMass[c] * cell;
  }
  res.SplatSeconds = Seconds(tSplat, Clock::now());

  // Filters.
  const auto tFilters = Clock::now();
  if (lsq)
  {
    DualToSpline(grid, ng, opt.Parallel);
    SplineToScreen(grid, ng, su0, sv0, screen.Pixel, screen.Width, screen.Height, res.Image.data(),
      opt.Parallel);
  }
  else
  {
    for (std::size_t i = 0; i < gridSize; ++i)
    {
      res.Image[i] = static_cast<float>(grid.Values[i]);
    }
  }
  res.FiltersSeconds = Seconds(tFilters, Clock::now());
  res.TotalSeconds = Seconds(tStart, Clock::now());
  return res;
}
} // namespace wsplat
