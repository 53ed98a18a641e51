// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBricks.h"

#include "wsplatBSpline.h"
#include "wsplatMath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
int GhostFor(int degree, double tolerance)
{
  const std::vector<double> poles = bspline::Poles(degree);
  if (poles.empty())
  {
    return 0; // interpolating basis (degree 0 or 1): no prefilter
  }
  if (!(tolerance > 0) || !(tolerance < 1))
  {
    throw std::invalid_argument("GhostFor: tolerance must be in (0, 1)");
  }
  return static_cast<int>(std::ceil(std::log(tolerance) / std::log(std::fabs(poles[0]))));
}

std::vector<CoefficientBrick> BuildBricks(const SparseSamples& samples, const BrickOptions& o, BrickStats* stats)
{
  if (o.BrickSize < 4 || o.BrickSize > 4096)
  {
    throw std::invalid_argument("BuildBricks: brick size must be in [4, 4096]");
  }
  if (o.Degree != 1 && o.Degree != 3 && o.Degree != 5)
  {
    throw std::invalid_argument("BuildBricks: degree must be 1, 3 or 5");
  }
  if (!samples.Fill || !samples.Occupied)
  {
    throw std::invalid_argument("BuildBricks: the source needs Fill and Occupied");
  }
  for (int a = 0; a < 3; ++a)
  {
    if (samples.End[a] <= samples.Begin[a])
    {
      throw std::invalid_argument("BuildBricks: the volume has no active samples");
    }
  }
  const int ghost = o.Ghost >= 0 ? o.Ghost : GhostFor(o.Degree, 1e-9);
  const long long B = o.BrickSize;
  // Candidate cubes: those meeting the bounding box dilated by the ghosts.
  Index3 first, count;
  for (int a = 0; a < 3; ++a)
  {
    first[a] = FloorDiv(samples.Begin[a] - ghost, B);
    count[a] = FloorDiv(samples.End[a] - 1 + ghost, B) - first[a] + 1;
  }
  const double candidates = static_cast<double>(count[0]) * count[1] * count[2];
  if (candidates > 1e9)
  {
    throw std::invalid_argument("BuildBricks: too many bricks; raise the brick size");
  }
  std::vector<Index3> cubes;
  for (long long z = 0; z < count[2]; ++z)
    for (long long y = 0; y < count[1]; ++y)
      for (long long x = 0; x < count[0]; ++x)
      {
        const Index3 lo{ { (first[0] + x) * B, (first[1] + y) * B, (first[2] + z) * B } };
        const Index3 rlo{ { lo[0] - ghost, lo[1] - ghost, lo[2] - ghost } };
        const Index3 rhi{ { lo[0] + B + ghost, lo[1] + B + ghost, lo[2] + B + ghost } };
        if (samples.Occupied(rlo, rhi))
        {
          cubes.push_back(lo);
        }
      }
  if (o.Parts < 1 || o.Part < 0 || o.Part >= o.Parts)
  {
    throw std::invalid_argument("BuildBricks: Part must be in [0, Parts)");
  }
  if (o.Parts > 1)
  {
    const std::size_t n = cubes.size(), P = static_cast<std::size_t>(o.Parts), k = static_cast<std::size_t>(o.Part);
    std::vector<Index3>(cubes.begin() + static_cast<std::ptrdiff_t>(n * k / P),
      cubes.begin() + static_cast<std::ptrdiff_t>(n * (k + 1) / P)).swap(cubes);
  }
  std::vector<CoefficientBrick> bricks(cubes.size());
  const std::size_t side = static_cast<std::size_t>(B + 2 * ghost);
  const pyramid::Dims block{ { side, side, side } };
  const std::vector<double> poles = bspline::Poles(o.Degree); // found numerically: once, not per brick
  RunParallel(o.Parallel, cubes.size(), [&](std::size_t b0, std::size_t b1) {
    std::vector<float> samplesF(side * side * side);
    std::vector<double> scratch(side * side * side); // prefiltered in double, stored in float
    for (std::size_t b = b0; b < b1; ++b)
    {
      const Index3& lo = cubes[b];
      const Index3 rlo{ { lo[0] - ghost, lo[1] - ghost, lo[2] - ghost } };
      const Index3 rhi{ { lo[0] + B + ghost, lo[1] + B + ghost, lo[2] + B + ghost } };
      samples.Fill(rlo, rhi, samplesF.data());
      std::copy(samplesF.begin(), samplesF.end(), scratch.begin());
      bspline::DirectTransform3DPoles(scratch.data(), block, poles); // serial: the bricks are the parallel work
      CoefficientBrick& out = bricks[b];
      out.Min = std::numeric_limits<float>::max();
      out.Max = std::numeric_limits<float>::lowest();
      out.Offset = lo;
      out.Size = { { static_cast<std::size_t>(B), static_cast<std::size_t>(B), static_cast<std::size_t>(B) } };
      out.Coefficients.resize(static_cast<std::size_t>(B * B * B));
      float* dst = out.Coefficients.data();
      for (long long z = 0; z < B; ++z)
        for (long long y = 0; y < B; ++y)
        {
          const double* src = scratch.data() + ((z + ghost) * side + (y + ghost)) * side + ghost;
          for (long long x = 0; x < B; ++x)
          {
            const float c = static_cast<float>(src[x]);
            *dst++ = c;
            out.Min = std::min(out.Min, c);
            out.Max = std::max(out.Max, c);
            out.SumAbs += std::fabs(static_cast<double>(c));
            out.Energy += static_cast<double>(c) * c;
          }
        }
    }
  });
  if (stats)
  {
    stats->Candidates = static_cast<std::size_t>(candidates);
    stats->Built = bricks.size();
    stats->SamplesRead = bricks.size() * side * side * side;
    stats->Coefficients = bricks.size() * static_cast<std::size_t>(B * B * B);
    stats->Ghost = ghost;
  }
  return bricks;
}

std::vector<LevelBlock> BrickBlocks(const std::vector<CoefficientBrick>& bricks, const std::vector<LineSummary>* lines)
{
  if (lines && lines->size() != bricks.size())
  {
    throw std::invalid_argument("BrickBlocks: one line summary per brick is needed");
  }
  std::vector<LevelBlock> blocks;
  blocks.reserve(bricks.size());
  for (std::size_t i = 0; i < bricks.size(); ++i)
  {
    const CoefficientBrick& b = bricks[i];
    LevelBlock lb;
    lb.View.Float = b.Coefficients.data();
    lb.View.Size = b.Size;
    lb.View.Log2Step = { { b.Log2Step, b.Log2Step, b.Log2Step } };
    lb.View.Lines = lines ? &(*lines)[i] : nullptr;
    lb.Offset = b.Offset;
    lb.MaxAbs = b.MaxAbs();
    lb.SumAbs = b.SumAbs;
    blocks.push_back(lb);
  }
  return blocks;
}

std::vector<LineSummary> SummarizeBricks(const std::vector<CoefficientBrick>& bricks, const ParallelFor& pf)
{
  std::vector<LineSummary> out(bricks.size());
  RunParallel(pf, bricks.size(), [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
    {
      LevelView v;
      v.Float = bricks[b].Coefficients.data();
      v.Size = bricks[b].Size;
      out[b] = SummarizeLines(v);
    }
  });
  return out;
}
} // namespace wsplat
