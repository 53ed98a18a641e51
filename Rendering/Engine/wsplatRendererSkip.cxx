// SPDX-License-Identifier: BSD-3-Clause
// SplatRenderer's automatic skip: the threshold of bound (*) of wsplatSkip.h and the kept boxes.
#include "wsplatRenderer.h"
#include "wsplatRendererFrame.h"
#include "wsplatSkip.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
using detail::ForEachCorner;

void SplatRenderer::ChooseSkip(std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res)
{
  const RenderOptions& opt = *f.Opt;
  f.Skip = std::max(0.0, opt.SkipBelow);
  res.SkipThreshold = f.Skip;
  if (!(opt.SkipFraction > 0) || !opt.ClipPlanes.empty())
  {
    return;
  }
  // The level's mass by exponent: the scene's, or the blocks' (summarised here if they have none).
  MagnitudeHistogram h;
  glm::dvec3 kmin(std::numeric_limits<double>::infinity()), kmax(-std::numeric_limits<double>::infinity());
  if (opt.Scene && opt.Scene->LatticeMin.x <= opt.Scene->LatticeMax.x)
  {
    h = opt.Scene->Histogram;
    kmin = opt.Scene->LatticeMin;
    kmax = opt.Scene->LatticeMax;
  }
  else
  {
    f.OwnLines.reserve(blocks.size());
    for (LevelBlock& b : blocks)
    {
      if (!b.View.Lines)
      {
        f.OwnLines.push_back(SummarizeLines(b.View, opt.Parallel));
        b.View.Lines = &f.OwnLines.back();
      }
      h += b.View.Lines->Histogram;
    }
    ForEachCorner(
      blocks,
      [&](const glm::dvec3& k) {
        kmin = glm::min(kmin, k);
        kmax = glm::max(kmax, k);
      },
      false);
  }
  if (!(kmin.x <= kmax.x))
  {
    return;
  }
  // Bound (*): the support of the X-ray lies in the projected box of the basis functions' supports.
  const ScreenFrame& frame = f.View->Frame;
  const double r = 0.5 * (opt.SplatDegree + 1);
  double wu = 0, wv = 0;
  for (int a = 0; a < 3; ++a)
  {
    const double len = kmax[a] - kmin[a] + 2 * r;
    wu += len * std::fabs(glm::dot(f.A[a], frame.X));
    wv += len * std::fabs(glm::dot(f.A[a], frame.Y));
  }
  f.SupportArea = wu * wv;
  f.SplatNorm = SplatL2Norm(opt.SplatDegree, f.A, frame.Direction);
  const double cell = std::fabs(glm::determinant(f.A));
  f.SignedMass = h.SignedMass * cell;
  if (f.Splats)
  {
    // Perspective: a splat's L2 norm grows with m and the ray's obliquity, its mass with m^2, the
    // support's area with m^2 (the bound then holds for data whose projected mass keeps the sign
    // of its sum, e.g. nonnegative data).
    f.SplatNorm *= res.MagnificationMax * f.Obliquity;
    f.SupportArea *= res.MagnificationMax * res.MagnificationMax;
    f.SignedMass *= res.MagnificationMin * res.MagnificationMin;
  }
  const double g = opt.DetailRatio * res.PredictedError;
  const double budget = opt.SkipBudget > 0 ? opt.SkipBudget : std::sqrt(opt.LevelError * opt.LevelError + g * g);
  res.SkipBudget = budget;
  const double automatic = AutoSkipThreshold(h, opt.SkipFraction * budget, f.SplatNorm, cell, f.SupportArea);
  // A threshold on a bin edge: the histograms give the skipped mass exactly (KeepAboveThreshold).
  f.SkipAtBinEdge = automatic > 0 && automatic >= f.Skip;
  f.Skip = std::max(f.Skip, automatic);
  res.SkipThreshold = f.Skip;
  if (opt.Scene && opt.Scene->LatticeMin.x <= opt.Scene->LatticeMax.x)
  {
    for (LevelBlock& b : blocks)
    {
      if (!b.View.Lines)
      {
        f.OwnLines.push_back(SummarizeLines(b.View, opt.Parallel));
        b.View.Lines = &f.OwnLines.back();
      }
    }
  }
}

void SplatRenderer::KeepAboveThreshold(std::vector<LevelBlock>& blocks, Frame& f)
{
  if (!f.SkipAtBinEdge || !f.Opt->ClipPlanes.empty())
  {
    return;
  }
  // Every coefficient above the threshold lies in its block's kept box: the grid window, the
  // slices splatted and the filters follow the boxes, not the blocks.
  bool restricted = true;
  for (const LevelBlock& b : blocks)
  {
    restricted = restricted && b.View.Lines && b.View.Lines->Boxes.size() == MagnitudeHistogram::Bins;
  }
  if (!restricted)
  {
    return; // every block or none (the skipped mass: the blocks' histograms or the tallies)
  }
  f.MassFromHistogram = true;
  f.Local = MagnitudeHistogram();
  for (LevelBlock& b : blocks)
  {
    f.Local += b.View.Lines->Histogram;
    b.Restricted = true;
    if (!b.View.Lines->KeptBox(f.Skip, b.KeptLo, b.KeptHi))
    {
      b.KeptLo = { { 0, 0, 0 } };
      b.KeptHi = { { -1, -1, -1 } };
    }
  }
}
} // namespace wsplat
