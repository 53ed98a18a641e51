// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatTableSplat.h"

#include "wsplatSliceCorrelate.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>

namespace wsplat
{
namespace
{
/// Parallel views: u(k) = (cu0 + k . du, cv0 + k . dv), affine along every line; unit weights.
struct AffinePlacement
{
  static constexpr bool Magnified = false;
  double Cu0, Cv0;
  glm::dvec3 Du, Dv;
  double OriginU, OriginV, InvH;
  double Gu = 0, Gv = 0, Sgu = 0, Sgv = 0;
  void Line(double x0, double y, double z)
  {
    this->Gu = (this->Cu0 + x0 * this->Du.x + y * this->Du.y + z * this->Du.z - this->OriginU) * this->InvH;
    this->Gv = (this->Cv0 + x0 * this->Dv.x + y * this->Dv.y + z * this->Dv.z - this->OriginV) * this->InvH;
    this->Sgu = this->Du.x * this->InvH;
    this->Sgv = this->Dv.x * this->InvH;
  }
  /// Grid coordinates of the line's first and last coefficient.
  void Ends(std::size_t nx, double& u0, double& v0, double& u1, double& v1) const
  {
    u0 = this->Gu;
    v0 = this->Gv;
    u1 = this->Gu + (static_cast<double>(nx) - 1) * this->Sgu;
    v1 = this->Gv + (static_cast<double>(nx) - 1) * this->Sgv;
  }
  void At(std::size_t x, double& pu, double& pv, double& weight, double& magnification2) const
  {
    pu = this->Gu + x * this->Sgu;
    pv = this->Gv + x * this->Sgv;
    weight = 1.0;
    magnification2 = 1.0;
  }
};

/// Perspective views: every centre projected exactly, weighted by its local splat's mass.
struct PerspectivePlacement
{
  static constexpr bool Magnified = true;
  const PerspectiveSplats* Splats;
  glm::dvec3 Q0;   // camera coordinates of lattice index 0
  glm::dmat3 QA;   // camera coordinates of the lattice steps (columns)
  double OriginU, OriginV, InvH;
  glm::dvec3 Q = glm::dvec3(0.0), Dq = glm::dvec3(0.0);
  void Line(double x0, double y, double z)
  {
    this->Q = this->Q0 + this->QA * glm::dvec3(x0, y, z);
    this->Dq = this->QA[0];
  }
  void Ends(std::size_t nx, double& u0, double& v0, double& u1, double& v1) const
  {
    // A line projects onto a segment: its ends bound it.
    const glm::dvec2 a = this->Splats->Camera().Project(this->Q);
    const glm::dvec2 b = this->Splats->Camera().Project(this->Q + (static_cast<double>(nx) - 1) * this->Dq);
    u0 = (a.x - this->OriginU) * this->InvH;
    v0 = (a.y - this->OriginV) * this->InvH;
    u1 = (b.x - this->OriginU) * this->InvH;
    v1 = (b.y - this->OriginV) * this->InvH;
  }
  void At(std::size_t x, double& pu, double& pv, double& weight, double& magnification2) const
  {
    glm::dvec2 c;
    this->Splats->Local(this->Q + static_cast<double>(x) * this->Dq, c, weight, magnification2);
    pu = (c.x - this->OriginU) * this->InvH;
    pv = (c.y - this->OriginV) * this->InvH;
  }
};

/// The perspective splat's inner loop: the stencil interpolated between four table phases, in
/// float, then added as (v, m2 v) to rows [b0, b1), columns [a0, a1) of a grid of pairs (`pairs`:
/// the stencil's first node; `stride`: doubles per grid row).
WSPLAT_TARGET_CLONES
void AddStencilPair(const float* const phases[4], const float weights[4], int Wu, int Wv, int a0, int a1, int b0,
  int b1, double m2, double* pairs, std::ptrdiff_t stride, float* scratch)
{
  const float *s0 = phases[0], *s1 = phases[1], *s2 = phases[2], *s3 = phases[3];
  const float f0 = weights[0], f1 = weights[1], f2 = weights[2], f3 = weights[3];
  for (int i = 0; i < Wu * Wv; ++i)
  {
    scratch[i] = f0 * s0[i] + f1 * s1[i] + f2 * s2[i] + f3 * s3[i];
  }
  for (int b = b0; b < b1; ++b)
  {
    double* row = pairs + b * stride;
    const float* sr = scratch + b * Wu;
    for (int a = a0; a < a1; ++a)
    {
      const double v = sr[a];
      row[2 * a] += v;
      row[2 * a + 1] += v * m2;
    }
  }
}

/// The table splat's inner loop: the four phases' stencils, bilinearly weighted, added to rows
/// [b0, b1), columns [a0, a1) of the grid (`first`: the stencil's first node; `stride`: row length).
template <class Acc>
inline void AddStencil(const float* s00, const float* s10, const float* s01, const float* s11, const Acc w[4], int Wu,
  int a0, int a1, int b0, int b1, Acc* first, int stride)
{
  for (int b = b0; b < b1; ++b)
  {
    Acc* row = first + static_cast<std::size_t>(b) * stride;
    const int o = b * Wu;
    for (int a = a0; a < a1; ++a)
    {
      row[a] += w[0] * s00[o + a] + w[1] * s10[o + a] + w[2] * s01[o + a] + w[3] * s11[o + a];
    }
  }
}

/// grids[0] += grids[1] + ... in chunk order (the others released); returns grids[0].
template <class T>
std::vector<T>& SumInChunkOrder(std::vector<std::vector<T>>& grids)
{
  std::vector<T>& sum = grids[0];
  for (std::size_t c = 1; c < grids.size(); ++c)
  {
    for (std::size_t i = 0; i < sum.size(); ++i)
    {
      sum[i] += grids[c][i];
    }
    std::vector<T>().swap(grids[c]);
  }
  return sum;
}

/// One coefficient's splat at grid coordinates (pu, pv): the table stencil at its phase, times
/// coef (perspective: times its mass `weight`, and m2 into the pair grid). False when it misses
/// the Nu x Nv grid.
template <bool magnify, class Acc>
inline bool SplatCoefficient(const KernelTable& T, int Nu, int Nv, double pu, double pv, double coef, double weight,
  double m2, Acc* g, float* scratch)
{
  const int Q = T.Oversampling(), Wu = T.WidthU(), Wv = T.WidthV(), Ru = T.RadiusU(), Rv = T.RadiusV();
  const double fiu = std::floor(pu), fiv = std::floor(pv);
  const int iu = static_cast<int>(fiu), iv = static_cast<int>(fiv);
  const int au = iu - Ru, av = iv - Rv; // first node
  const int a0 = std::max(0, -au), a1 = std::min(Wu, Nu - au);
  const int b0 = std::max(0, -av), b1 = std::min(Wv, Nv - av);
  if (a0 >= a1 || b0 >= b1)
  {
    return false;
  }
  const double xq = (pu - fiu) * Q, yq = (pv - fiv) * Q;
  const int phu = std::min(Q - 1, static_cast<int>(xq)), phv = std::min(Q - 1, static_cast<int>(yq));
  const double tu = xq - phu, tv = yq - phv;
  if (magnify)
  {
    coef *= weight;
  }
  const float* s00 = T.Stencil(phu, phv);
  const float* s10 = T.Stencil(phu + 1, phv);
  const float* s01 = T.Stencil(phu, phv + 1);
  const float* s11 = T.Stencil(phu + 1, phv + 1);
  if constexpr (magnify && std::is_same<Acc, double>::value)
  {
    // g holds (G_0, G_2) pairs (wsplatPerspective.h).
    const float* phases[4] = { s00, s10, s01, s11 };
    const float weights[4] = { static_cast<float>(coef * (1 - tu) * (1 - tv)), static_cast<float>(coef * tu * (1 - tv)),
      static_cast<float>(coef * (1 - tu) * tv), static_cast<float>(coef * tu * tv) };
    // Row and column 0 of every stencil lie at the support's edge (RadiusU H >= its half-width),
    // where the kernel is 0: left out.
    AddStencilPair(phases, weights, Wu, Wv, std::max(a0, 1), a1, std::max(b0, 1), b1, m2,
      g + 2 * (static_cast<std::ptrdiff_t>(av) * Nu + au), 2 * static_cast<std::ptrdiff_t>(Nu), scratch);
    return true;
  }
  const Acc weights[4] = { static_cast<Acc>(coef * (1 - tu) * (1 - tv)), static_cast<Acc>(coef * tu * (1 - tv)),
    static_cast<Acc>(coef * (1 - tu) * tv), static_cast<Acc>(coef * tu * tv) };
  AddStencil(s00, s10, s01, s11, weights, Wu, a0, a1, b0, b1, g + static_cast<std::size_t>(av) * Nu + au, Nu);
  return true;
}

/**
 * Splat the coefficients of one x line (`line` of the level, at lattice (x0, y, z)) times their
 * domain shares, clipped, those above skipBelow, into the accumulation grid g; adds to the tallies.
 */
template <bool Magnify, class Placement, class Acc>
void SplatLine(const KernelTable& T, const LevelView& level, std::size_t line, double x0, double y, double z,
  const ClipSet& clip, double skipBelow, const Grid2D& grid, Placement& place, Acc* g, float* stencil,
  std::size_t& nSkipped, std::size_t& nSplatted, double& mSkipped, double& mTotal)
{
  const std::size_t nx = level.Size[0], offset = line * nx;
  // Shares of the domain (coarse levels): a factor per line and one per element.
  const std::size_t ly = line % level.Size[1], lz = line / level.Size[1];
  const double lineShare =
    (level.Fraction[1] ? level.Fraction[1][ly] : 1.0) * (level.Fraction[2] ? level.Fraction[2][lz] : 1.0);
  for (std::size_t x = 0; x < nx; ++x)
  {
    double coef = level.At(offset + x) * lineShare * (level.Fraction[0] ? level.Fraction[0][x] : 1.0);
    if (!clip.Empty() && coef != 0.0)
    {
      coef *= clip.KeptFraction(x0 + static_cast<double>(x), y, z);
    }
    const double mag = std::fabs(coef);
    mTotal += mag;
    if (mag <= skipBelow)
    {
      mSkipped += mag;
      ++nSkipped;
      continue;
    }
    double pu, pv, weight, m2;
    place.At(x, pu, pv, weight, m2);
    if (!SplatCoefficient<Magnify>(T, grid.Nu, grid.Nv, pu, pv, coef, weight, m2, g, stencil))
    {
      ++nSkipped;
      continue;
    }
    ++nSplatted;
  }
}

/// The chunks' private grids summed in chunk order into grid (and, magnified, the (G_0, G_2)
/// pairs split into grid and *magnified).
void SumChunks(std::vector<std::vector<double>>& grids, std::vector<std::vector<float>>& gridsF, bool floatAccumulation,
  bool magnify, std::size_t gridSize, Grid2D& grid, std::vector<double>* magnified)
{
  if (floatAccumulation)
  {
    const std::vector<float>& sum = SumInChunkOrder(gridsF);
    grid.Values.assign(sum.begin(), sum.end());
  }
  else if (magnify)
  {
    const std::vector<double>& sum = SumInChunkOrder(grids);
    grid.Values.resize(gridSize);
    magnified->resize(gridSize);
    for (std::size_t i = 0; i < gridSize; ++i)
    {
      grid.Values[i] = sum[2 * i];
      (*magnified)[i] = sum[2 * i + 1];
    }
  }
  else
  {
    grid.Values.swap(SumInChunkOrder(grids));
  }
}

template <class Placement>
void SplatLines(const std::vector<LevelBlock>& blocks, const KernelTable& T, const Placement& placement, double skipBelow,
  const ClipSet& clip, bool floatAccumulation, std::size_t maxGridBytes, const ParallelFor& pf, Grid2D& grid,
  std::vector<double>* magnified, SplatTally& tally)
{
  constexpr bool magnify = Placement::Magnified;
  const std::size_t gridSize = static_cast<std::size_t>(grid.Nu) * grid.Nv;
  // Chunks of (y, z) lines of all blocks, one private grid each, summed in chunk order.
  std::vector<std::size_t> firstLine(blocks.size() + 1, 0); // global index of each block's first line
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    firstLine[b + 1] = firstLine[b] + blocks[b].View.Size[1] * blocks[b].View.Size[2];
  }
  const std::size_t lines = firstLine.back();
  std::size_t chunks = std::min<std::size_t>(8, lines);
  chunks = std::max<std::size_t>(1,
    std::min(chunks, maxGridBytes / std::max<std::size_t>(1, gridSize * sizeof(double))));
  if (magnify)
  {
    floatAccumulation = false;
    chunks = std::max<std::size_t>(1, chunks / 2); // a grid of (G_0, G_2) pairs per chunk
  }
  std::vector<std::vector<double>> grids(floatAccumulation ? 0 : chunks);
  std::vector<std::vector<float>> gridsF(floatAccumulation ? chunks : 0);
  std::vector<SplatTally> tallies(chunks);
  const int Wu = T.WidthU(), Wv = T.WidthV(), Ru = T.RadiusU(), Rv = T.RadiusV();
  // Splat the lines of one chunk into the accumulation grid g (double, or float for comparison).
  auto splatChunk = [&](std::size_t c, auto* g) {
    Placement place = placement; // per chunk: it holds the current line
    // The float stencils of the tails of smooth data (~1e-40) would be denormal: flushed.
    std::optional<DenormalsOff> ftz;
    if (magnify)
    {
      ftz.emplace();
    }
    std::vector<float> stencil(magnify ? static_cast<std::size_t>(Wu) * Wv : 0);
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
      if (clip.Empty() && blocks[block].MaxAbs <= skipBelow && blocks[block].SumAbs >= 0 && line == 0 &&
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
      place.Line(x0, y, z);
      // Viewport culling: a line whose every stencil misses the grid is not splatted (its
      // coefficients still count in the mass totals).
      double gu, gv, uEnd, vEnd;
      place.Ends(nx, gu, gv, uEnd, vEnd);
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
            mTotal += std::fabs(level.At(offset + x));
          }
        }
        continue;
      }
      SplatLine<magnify>(T, level, line, x0, y, z, clip, skipBelow, grid, place, g, stencil.data(), nSkipped,
        nSplatted, mSkipped, mTotal);
    }
    tallies[c].Skipped = nSkipped;
    tallies[c].Splats = nSplatted;
    tallies[c].SkippedMass = mSkipped;
    tallies[c].TotalMass = mTotal;
    tallies[c].StencilNodes = nSplatted * static_cast<std::size_t>(Wu) * static_cast<std::size_t>(Wv);
  };
  RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c)
    {
      if (floatAccumulation)
      {
        gridsF[c].assign(gridSize, 0.0f);
        splatChunk(c, gridsF[c].data());
      }
      else
      {
        grids[c].assign(magnify ? 2 * gridSize : gridSize, 0.0);
        splatChunk(c, grids[c].data());
      }
    }
  });
  SumChunks(grids, gridsF, floatAccumulation, magnify, gridSize, grid, magnified);
  for (const SplatTally& t : tallies)
  {
    tally.Add(t);
  }
}
} // namespace

void SplatWithTable(const std::vector<LevelBlock>& blocks, const KernelTable& T, double cu0, double cv0,
  const glm::dvec3& du, const glm::dvec3& dv, double skipBelow, const ClipSet& clip, bool floatAccumulation,
  std::size_t maxGridBytes, const ParallelFor& pf, Grid2D& grid, SplatTally& tally)
{
  const AffinePlacement place{ cu0, cv0, du, dv, grid.OriginU, grid.OriginV, 1.0 / grid.Step };
  SplatLines(blocks, T, place, skipBelow, clip, floatAccumulation, maxGridBytes, pf, grid, nullptr, tally);
}

void SplatWithTableAdjoint(const LevelBlock& blk, const KernelTable& T, double cu0, double cv0, const glm::dvec3& du,
  const glm::dvec3& dv, const Grid2D& grid, double* out, const ParallelFor& pf)
{
  const LevelView& level = blk.View;
  const std::size_t nx = level.Size[0], lines = level.Size[1] * level.Size[2];
  const int Q = T.Oversampling(), Wu = T.WidthU(), Ru = T.RadiusU(), Rv = T.RadiusV();
  const int Nu = grid.Nu, Nv = grid.Nv;
  const AffinePlacement placement{ cu0, cv0, du, dv, grid.OriginU, grid.OriginV, 1.0 / grid.Step };
  RunParallel(pf, lines, [&](std::size_t l0, std::size_t l1) {
    AffinePlacement place = placement;
    for (std::size_t line = l0; line < l1; ++line)
    {
      double* dst = out + line * nx;
      std::fill(dst, dst + nx, 0.0);
      const std::size_t ly = line % level.Size[1], lz = line / level.Size[1];
      const double y = static_cast<double>(static_cast<long long>(ly) + blk.Offset[1]);
      const double z = static_cast<double>(static_cast<long long>(lz) + blk.Offset[2]);
      place.Line(static_cast<double>(blk.Offset[0]), y, z);
      double gu, gv, uEnd, vEnd;
      place.Ends(nx, gu, gv, uEnd, vEnd);
      if (std::max(gu, uEnd) < -Ru - 1.0 || std::min(gu, uEnd) > Nu + Ru + 1.0 || std::max(gv, vEnd) < -Rv - 1.0 ||
        std::min(gv, vEnd) > Nv + Rv + 1.0)
      {
        continue; // culled by the forward too
      }
      const double lineShare =
        (level.Fraction[1] ? level.Fraction[1][ly] : 1.0) * (level.Fraction[2] ? level.Fraction[2][lz] : 1.0);
      for (std::size_t x = 0; x < nx; ++x)
      {
        // SplatCoefficient's stencil, gathered.
        double pu, pv, weight, m2;
        place.At(x, pu, pv, weight, m2);
        const double fiu = std::floor(pu), fiv = std::floor(pv);
        const int au = static_cast<int>(fiu) - Ru, av = static_cast<int>(fiv) - Rv;
        const int a0 = std::max(0, -au), a1 = std::min(Wu, Nu - au);
        const int b0 = std::max(0, -av), b1 = std::min(T.WidthV(), Nv - av);
        if (a0 >= a1 || b0 >= b1)
          continue;
        const double xq = (pu - fiu) * Q, yq = (pv - fiv) * Q;
        const int phu = std::min(Q - 1, static_cast<int>(xq)), phv = std::min(Q - 1, static_cast<int>(yq));
        const double tu = xq - phu, tv = yq - phv;
        const float* s00 = T.Stencil(phu, phv);
        const float* s10 = T.Stencil(phu + 1, phv);
        const float* s01 = T.Stencil(phu, phv + 1);
        const float* s11 = T.Stencil(phu + 1, phv + 1);
        const double w[4] = { (1 - tu) * (1 - tv), tu * (1 - tv), (1 - tu) * tv, tu * tv };
        double sum = 0.0;
        for (int b = b0; b < b1; ++b)
        {
          const double* row = grid.Values.data() + static_cast<std::size_t>(av + b) * Nu + au;
          const int o = b * Wu;
          for (int a = a0; a < a1; ++a)
            sum += (w[0] * s00[o + a] + w[1] * s10[o + a] + w[2] * s01[o + a] + w[3] * s11[o + a]) * row[a];
        }
        dst[x] = sum * lineShare * (level.Fraction[0] ? level.Fraction[0][x] : 1.0);
      }
    }
  });
}

void SplatPerspective(const std::vector<LevelBlock>& blocks, const KernelTable& T, const glm::dvec3& origin,
  const glm::dmat3& A, const PerspectiveSplats& splats, double skipBelow, const ClipSet& clip,
  std::size_t maxGridBytes, const ParallelFor& pf, Grid2D& grid, std::vector<double>& magnified, SplatTally& tally)
{
  const PerspectiveCamera& cam = splats.Camera();
  const glm::dmat3 R = glm::transpose(glm::dmat3(cam.Frame.X, cam.Frame.Y, cam.Frame.Direction));
  PerspectivePlacement place{ &splats, cam.CameraCoordinates(origin), R * A, grid.OriginU, grid.OriginV,
    1.0 / grid.Step };
  SplatLines(blocks, T, place, skipBelow, clip, false, maxGridBytes, pf, grid, &magnified, tally);
}
} // namespace wsplat
