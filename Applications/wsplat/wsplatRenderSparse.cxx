// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render cloud.vdb --sparse`: vtkOpenVDBSparseReader's blocks around the active voxels,
// level-0 coefficients in bricks near them (wsplatBricks.h), one render of all bricks. Memory
// follows the occupied blocks, not the active bounding box.
#include "wsplatRender.h"

#include "wsplatCommon.h"
#include "wsplatFileCheck.h"

#ifdef WSPLAT_HAVE_OPENVDB
#include "vtkExecutive.h"
#include "vtkNew.h"
#include "vtkOpenVDBSparseReader.h"
#include "vtkPartitionedDataSet.h"
#include "wsplatBricks.h"
#include "wsplatImageBlocks.h"
#endif

#include <algorithm>
#include <iostream>
#include <cmath>
#include <limits>
#include <sstream>

namespace wsplatcli
{
#ifdef WSPLAT_HAVE_OPENVDB
namespace
{
/**
 * The skip of the whole volume for one rank's bricks (mpirun --sparse): the maximum |c| (cmax, in
 * and out), the mass by exponent, the lattice box of every brick's corners (as
 * SplatRenderer::ChooseSkip forms it) and a cone beam's depth and obliquity ranges, each reduced
 * over the ranks, so that every rank skips as one process does.
 */
wsplat::RenderOptions::SkipScene WholeVolumeSkip(const RankShare& share, const std::vector<wsplat::CoefficientBrick>& bricks,
  const std::vector<wsplat::LineSummary>& lines, const wsplat::VolumeGeometry& geometry, const wsplat::Screen& screen,
  double& cmax)
{
  std::vector<double> m{ cmax };
  share.Max(m);
  cmax = m[0];
  wsplat::MagnitudeHistogram h;
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> box(6, inf);
  for (std::size_t b = 0; b < bricks.size(); ++b)
  {
    h += lines[b].Histogram;
    for (int a = 0; a < 3; ++a)
    {
      box[a] = std::min(box[a], static_cast<double>(bricks[b].Offset[a]));
      box[3 + a] = std::min(box[3 + a], -(static_cast<double>(bricks[b].Offset[a]) + bricks[b].Size[a] - 1.0));
    }
  }
  std::vector<double> flat = h.Flat();
  share.Sum(flat);
  share.Min(box);
  wsplat::RenderOptions::SkipScene scene;
  scene.Histogram = wsplat::MagnitudeHistogram::FromFlat(flat.data());
  for (int a = 0; a < 3; ++a)
  {
    scene.LatticeMin[a] = box[a];
    scene.LatticeMax[a] = -box[3 + a];
  }
  const std::array<double, 3> ranges = wsplat::SplatRenderer::PerspectiveRanges(wsplat::BrickBlocks(bricks), geometry, screen);
  std::vector<double> low{ ranges[0] }, high{ ranges[1], ranges[2] };
  share.Min(low);
  share.Max(high);
  scene.DepthMin = low[0];
  scene.DepthMax = high[0];
  scene.Obliquity = high[1];
  return scene;
}

/// The bricks of the level --sparse renders (--level J, or auto's choice by the truncation
/// error), this rank's share under mpirun, with what each level built.
struct SparseLevel
{
  std::vector<wsplat::CoefficientBrick> Bricks;
  wsplat::BrickStats Level0;
  Json::Value Levels{ Json::arrayValue }; ///< bricks, coefficients and ghost per level built
  int Level = 0;
  double Truncation = 0; ///< the level's relative L2 error against level 0
};

SparseLevel BuildSparseLevel(const RenderRequest& q, const wsplat::ImageBlockSamples& samples, const RankShare* share,
  const wsplat::RenderOptions& opt)
{
  wsplat::BrickOptions bo;
  bo.Degree = opt.SplatDegree;
  bo.Parallel = opt.Parallel;
  // Level 0 in parts (each rank its share); a coarse brick needs the fine bricks of every part,
  // so coarse levels (and --level auto) are reduced from all of level 0 and then shared.
  const bool reduced = q.Level > 0 || q.AutoLevel;
  if (share && !reduced)
  {
    bo.Part = share->Rank;
    bo.Parts = share->Ranks;
  }
  SparseLevel built;
  wsplat::BrickStats& st = built.Level0;
  std::vector<wsplat::CoefficientBrick>& bricks = built.Bricks;
  Json::Value& levelStats = built.Levels;
  auto record = [&](const wsplat::BrickStats& s) {
    Json::Value l;
    l["bricks"] = static_cast<Json::UInt64>(s.Built);
    l["coefficients"] = static_cast<Json::UInt64>(s.Coefficients);
    l["ghost"] = static_cast<Json::UInt64>(s.Ghost);
    levelStats.append(l);
  };
  const bool talk = !q.Json && (!share || share->Rank == 0);
  // The level's relative L2 error against level 0, by Pythagoras from the bricks' energies.
  double energy0 = 0;
  auto truncationOf = [&](const std::vector<wsplat::CoefficientBrick>& b) {
    const double e = b.empty() ? 0.0 : std::ldexp(wsplat::BrickEnergy(b, bo.Degree, bo.Parallel), 3 * b[0].Log2Step);
    return energy0 > 0 ? std::sqrt(std::max(0.0, 1.0 - e / energy0)) : 0.0;
  };
  int& level = built.Level;
  level = q.Level;
  try
  {
    bricks = wsplat::BuildBricks(samples.Samples(), bo, &st);
    record(st);
    if (reduced)
    {
      energy0 = wsplat::BrickEnergy(bricks, bo.Degree, bo.Parallel);
    }
    if (q.AutoLevel)
    {
      // The coarsest of levels 0-3 whose truncation error meets --error-budget (the error grows
      // with the level: each is the projection of the finer one).
      level = 0;
      for (int j = 1; j <= 3; ++j)
      {
        if (talk)
        {
          std::fprintf(stderr, "\rwsplat render: sparse level %d of at most 3 (%zu bricks)", j, bricks.size());
          std::fflush(stderr);
        }
        wsplat::BrickStats next;
        std::vector<wsplat::CoefficientBrick> coarse = wsplat::ReduceBricks(bricks, bo, &next);
        const double t = truncationOf(coarse);
        if (t > q.Budget)
        {
          break;
        }
        record(next);
        bricks = std::move(coarse);
        level = j;
        built.Truncation = t;
      }
    }
    else
    {
      for (int j = 1; j <= q.Level; ++j)
      {
        if (talk)
        {
          std::fprintf(stderr, "\rwsplat render: sparse level %d of %d (%zu bricks)", j, q.Level, bricks.size());
          std::fflush(stderr);
        }
        wsplat::BrickStats next;
        bricks = wsplat::ReduceBricks(std::move(bricks), bo, &next);
        record(next);
      }
      if (q.Level > 0)
      {
        built.Truncation = truncationOf(bricks);
      }
    }
    if (reduced && talk)
    {
      std::fprintf(stderr, "\n");
    }
    if (share && reduced)
    {
      bricks = wsplat::PartOfBricks(std::move(bricks), share->Rank, share->Ranks);
    }
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  return built;
}
} // namespace
#endif

RenderOutcome RenderSparse(const RenderRequest& q, const RankShare* share)
{
  if (!EndsWith(q.Input, ".vdb"))
  {
    Fail("wsplat render: --sparse needs a .vdb INPUT", 2);
  }
#ifdef WSPLAT_HAVE_OPENVDB
  RenderOutcome out;
  wsplat::RenderOptions opt = q.Options;
  const auto tLoad = Clock::now();
  FileHeader header;
  std::string bad;
  if (!CheckVolumeFile(q.Input, header, bad))
  {
    Fail(q.Input + ": " + bad);
  }
  vtkNew<vtkOpenVDBSparseReader> reader;
  vtkNew<ErrorObserver> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(q.Input.c_str());
  if (!q.Grid.empty())
  {
    reader->SetGridName(q.Grid.c_str());
  }
  reader->LevelSetToDensityOn();
  reader->Update();
  if (errors->Failed)
  {
    Fail(q.Input + ": " + errors->Message);
  }
  out.Times["load"] = Since(tLoad);
  wsplat::ImageBlockSamples samples;
  std::string error;
  if (!samples.Set(reader->GetOutput(), error))
  {
    Fail("'" + q.Input + "': " + error);
  }
  const auto tBricks = Clock::now();
  SparseLevel built = BuildSparseLevel(q, samples, share, opt);
  std::vector<wsplat::CoefficientBrick> bricks = std::move(built.Bricks);
  const wsplat::BrickStats& st = built.Level0;
  const int level = built.Level;
  out.Truncation = built.Truncation;
  out.Times["pyramid"] = Since(tBricks);
  out.Levels = level + 1;
  // The screen fits the blocks' bounding box, as the dense path fits the active box.
  const wsplat::SparseSamples box = samples.Samples();
  wsplat::VolumeGeometry fit = samples.GetGeometry();
  fit.Origin += wsplat::LatticeMatrix(fit, { { 0, 0, 0 } }) *
    glm::dvec3(static_cast<double>(box.Begin[0]), static_cast<double>(box.Begin[1]), static_cast<double>(box.Begin[2]));
  const wsplat::pyramid::Dims boxSize{ { static_cast<std::size_t>(box.End[0] - box.Begin[0]),
    static_cast<std::size_t>(box.End[1] - box.Begin[1]), static_cast<std::size_t>(box.End[2] - box.Begin[2]) } };
  out.Screen = RequestScreen(q, fit, boxSize);
  // Line summaries give the thresholds of --skip-below and the automatic skip, and let the splat
  // pass over empty lines.
  std::vector<wsplat::LineSummary> lines;
  const bool summarize = q.SkipBelow > 0 || opt.SkipFraction > 0;
  const auto tSummary = Clock::now();
  wsplat::RenderOptions::SkipScene scene;
  if (summarize)
  {
    lines = wsplat::SummarizeBricks(bricks, opt.Parallel);
    double cmax = 0;
    for (const auto& l : lines)
      for (float m : l.MaxAbs)
        cmax = std::max(cmax, static_cast<double>(m));
    if (share)
    {
      scene = WholeVolumeSkip(*share, bricks, lines, samples.GetGeometry(), out.Screen, cmax);
      opt.Scene = &scene;
    }
    opt.SkipBelow = q.SkipBelow * cmax;
  }
  out.Times["summary"] = Since(tSummary);
  out.Times["model"] = 0.0;
  opt.LevelError = out.Truncation; // the automatic skip's budget, as on the dense path
  opt.SkipBudget = q.AutoLevel ? q.Budget : 0.0;
  wsplat::SplatRenderer renderer;
  try
  {
    if (!bricks.empty())
    {
      out.Result = renderer.Render(
        wsplat::BrickBlocks(bricks, summarize ? &lines : nullptr), level, samples.GetGeometry(), out.Screen, opt);
    }
    else
    {
      // A rank without bricks adds a zero image.
      out.Result.Width = out.Screen.Width;
      out.Result.Height = out.Screen.Height;
      out.Result.Image.assign(static_cast<std::size_t>(out.Screen.Width) * out.Screen.Height, 0.0f);
      out.Result.Step = opt.Step;
      out.Result.GridDegree = opt.GridDegree;
      out.Result.Level = level;
    }
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  // As the dense path predicts (with a detail ratio of 1: the details are not formed here).
  out.Predicted = std::sqrt(out.Truncation * out.Truncation + out.Result.PredictedError * out.Result.PredictedError);
  if (q.AutoLevel)
  {
    out.BudgetMet = out.Predicted <= q.Budget ? 1 : 0;
    if (!share && out.BudgetMet == 0)
    {
      std::cerr << "wsplat: warning: sparse level " << level << " (the coarsest whose truncation error meets --error-budget "
                << q.Budget << ") predicts " << out.Predicted << " with its grid error (detail ratio 1: the sparse path forms no details)\n";
    }
  }
  Json::Value& s = out.Extra["sparse"];
  s["blocks"] = static_cast<Json::UInt64>(samples.GetNumberOfBlocks());
  s["voxels"] = static_cast<Json::UInt64>(samples.GetNumberOfSamples());
  // The bricks rendered (--level J's, this rank's share under mpirun); "levels": what this process
  // built of each level 0 .. J.
  std::size_t coefficients = 0;
  for (const auto& b : bricks)
    coefficients += b.Coefficients.size();
  s["bricks"] = static_cast<Json::UInt64>(bricks.size());
  s["brick_candidates"] = static_cast<Json::UInt64>(st.Candidates);
  s["coefficients"] = static_cast<Json::UInt64>(coefficients);
  s["ghost"] = static_cast<Json::UInt64>(st.Ghost);
  s["levels"] = built.Levels;
  s["box_voxels"] = JsonNumber(static_cast<double>(boxSize[0]) * boxSize[1] * boxSize[2]);
  std::ostringstream line;
  line << "level " << level << " (sparse: " << samples.GetNumberOfBlocks() << " blocks, " << st.Built << " bricks of "
       << st.Candidates;
  if (level > 0)
  {
    line << ", " << bricks.size() << " at level " << level;
  }
  line << "), predicted error " << out.Predicted << ", frame "
       << out.Result.TablesSeconds + out.Result.SplatSeconds + out.Result.FiltersSeconds << " s (bricks "
       << out.Times["pyramid"].asDouble() << " s)";
  out.Summary = line.str();
  return out;
#else
  (void)q;
  Fail("wsplat render: --sparse needs the OpenVDB module (this wsplat was built with WSPLAT_OPENVDB=OFF)", 2);
#endif
}
} // namespace wsplatcli
