// SPDX-License-Identifier: BSD-3-Clause
/**
 * `mpirun -np K wsplat render ...`: rank r reads the slab of slices it owns plus ghost slices,
 * builds the pyramid of that piece, splats the level-J coefficients it owns onto the same screen,
 * and the float images are summed (in double) on rank 0. Ghosts: 24 + 26 2^J slices on each
 * side, where the prefilter's pole (|z| = 0.27) and the REDUCE poles (|z| <= 0.54 per coarse
 * sample) have decayed below 1e-13 and 1e-7; piece starts are aligned to 2^J slices so that coarse
 * coefficient k of the piece is global coefficient k + start / 2^J. With --level auto the pieces
 * are cut for levels up to DistributedAutoCoarsest and every rank builds the single-process error
 * model of the whole volume (its axis projections and 3D spectra summed over the owned slices), so
 * that all pick the same level and grid step h as one process would; a fixed level of Method 2
 * reports that model's predicted error, as one process does (the pieces cut for levels up to 2 at
 * least, for the model's low band). The skips
 * (--skip-below, the automatic one) use the whole volume's maximum and histogram.
 */
#include "wsplatRender.h"

#include "wsplatCommon.h"

#ifdef WSPLAT_HAVE_MPI
#include "vtkCommunicator.h"
#include "vtkMPIController.h"
#include "vtkNew.h"
#include "wsplatApproximationError.h"
#include "wsplatCollective.h"
#include "wsplatErrorModel.h"
#include "wsplatIO.h"
#include "wsplatSlabs.h"
#include "wsplatVTKBridge.h"
#endif

#include <algorithm>
#include <iostream>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

namespace wsplatcli
{
int LaunchedRanks()
{
#ifdef WSPLAT_HAVE_MPI
  for (const char* v : { "OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS" })
  {
    const char* s = std::getenv(v);
    if (s && std::atoi(s) > 1)
    {
      return std::atoi(s);
    }
  }
#endif
  return 1;
}

#ifdef WSPLAT_HAVE_MPI
namespace
{
/// Coarsest level `--level auto` considers under mpirun (ghosts 24 + 26 2^3 slices).
constexpr int DistributedAutoCoarsest = 3;

/// The failure of a collective step, already reported by every rank: exit 1 without a message.
[[noreturn]] void FailQuietly()
{
  Fail(std::string(), 1);
}

/// MPI for one render: initialised here, finalised when it goes out of scope.
struct MpiSession
{
  MpiSession(int& argc, char**& argv)
  {
    this->MPI->Initialize(&argc, &argv);
    this->Rank = this->MPI->GetLocalProcessId();
    this->K = this->MPI->GetNumberOfProcesses();
  }
  ~MpiSession() { this->MPI->Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  /// The reductions and agreements over all ranks (wsplatCollective.h, as the mapper's).
  wsplat::Collective All() const { return wsplat::Collective{ this->MPI }; }
  vtkNew<vtkMPIController> MPI;
  int Rank = 0, K = 1;
};

/// The ranks of the launch; AllOk agrees on a collective step's success (a failing rank reports
/// its error, the others that one failed), so that no rank is left waiting.
struct Ranks
{
  wsplat::Collective All;
  int Rank, K;
  bool AllOk(bool ok, const std::string& error) const
  {
    const bool all = this->All.All(ok);
    if (!all)
    {
      std::fprintf(stderr, "wsplat: error (rank %d of %d): %s\n", this->Rank, this->K,
        ok ? "another rank failed, see its message" : error.c_str());
    }
    return all;
  }
};

/// This rank's slab of INPUT (ghosts included; none when it owns no slice) and its pyramid;
/// collective, every failure agreed on and reported.
vtkSmartPointer<vtkImageData> ReadPieceAndPyramid(const RenderRequest& q, const Ranks& ranks,
  const wsplat::SlabPiece& slab, int coarsest, int dims[3], PyramidData& p, double& loadSeconds)
{
  const int rank = ranks.Rank, J = q.Level;
  const bool owns = slab.OwnedEnd > slab.OwnedBegin;
  std::string error;
  auto allOk = [&](bool ok) { return ranks.AllOk(ok, error); };
  const auto tLoad = Clock::now();
  vtkSmartPointer<vtkImageData> piece;
  const char* failRank = std::getenv("WSPLAT_TEST_FAIL_RANK");
  if (failRank && std::atoi(failRank) == rank)
  {
    error = "cannot read '" + q.Input + "' (failure injected by WSPLAT_TEST_FAIL_RANK)";
  }
  else if (owns)
  {
    piece = ReadVolumePiece(q.Input, error, q.Grid, slab.ReadBegin, slab.ReadEnd, dims);
    if (piece)
    {
      piece = RenderedValues(q, piece, rank == 0); // --hu per piece (a pointwise map)
    }
  }
  loadSeconds = Since(tLoad);
  if (!allOk(!owns || piece))
  {
    FailQuietly();
  }
  // Pyramid of the piece.
  bool ok = true;
  try
  {
    if (piece)
    {
      p = BuildPyramid(piece, q.Options.SplatDegree, coarsest + 1, true, false, q.Input);
      if (!q.AutoLevel && p.Filter->GetNumberOfOutputLevels() <= J)
      {
        throw std::runtime_error("--level " + std::to_string(J) + " does not exist for this volume");
      }
    }
  }
  catch (const Failure& f)
  {
    error = f.Message;
    ok = false;
  }
  catch (const std::exception& e)
  {
    error = e.what();
    ok = false;
  }
  if (!allOk(ok))
  {
    FailQuietly();
  }
  return piece;
}

/**
 * --level auto with Method 2 under mpirun: every rank builds the single-process error model of
 * the whole volume (its axis projections and spectra summed over the owned slices,
 * wsplatErrorModel.h) and chooses level and grid step h (h fixed by --step). Ranks without a piece
 * (p null) join the reductions and take the others' choice.
 */
/// The single-process error model of the whole volume from every rank's owned slices of levels
/// 0 .. usable - 1 (collective; ranks without a piece, p null, join with nothing).
wsplat::ErrorModel DistributedModel(const PyramidData* p, int usable, const wsplat::SlabPiece& slab,
  const wsplat::VolumeGeometry& global, const wsplat::RenderOptions& opt, const wsplat::Reduction& sumAll,
  const wsplat::Reduction& minAll)
{
  std::vector<wsplat::LevelView> views(static_cast<std::size_t>(usable));
  for (int j = 0; p && j < usable; ++j)
  {
    wsplat::LevelView v;
    wsplat::VolumeGeometry unused, go0 = global;
    wsplat::LevelFromImage(p->Filter->GetLevelImage(j), v, unused);
    views[j] = wsplat::OwnedSlices(v, slab, go0);
    views[j].First[2] += slab.ReadBegin >> v.Log2Step[2]; // the whole volume's lattice
  }
  wsplat::ErrorModel model;
  model.Build(views, global, opt.SplatDegree, opt.Parallel, sumAll, minAll);
  return model;
}

wsplat::FrameChoice ModelChoice(const PyramidData* p, int usable, const wsplat::SlabPiece& slab,
  const wsplat::VolumeGeometry& global, const wsplat::Screen& screen, const wsplat::RenderOptions& opt,
  const RenderRequest& q, int footprint, const wsplat::Reduction& sumAll, const wsplat::Reduction& minAll,
  const wsplat::Reduction& maxAll)
{
  const wsplat::ErrorModel model = DistributedModel(p, usable, slab, global, opt, sumAll, minAll);
  // The one budget decision (wsplatErrorModel.h): every level from 0; the footprint never overrides it.
  (void)footprint;
  const int top = model.Levels() - 1, finest = 0;
  const wsplat::FrameChoice c = q.StepGiven
    ? wsplat::ChooseFrame(model, screen, opt.GridDegree, finest, top, q.Budget, opt.Step, opt.Parallel)
    : wsplat::ChooseFrame(model, screen, opt.GridDegree, finest, top, q.Budget, opt.Parallel);
  // Ranks without a piece have no screen: the choice of those that have one (all the same).
  std::vector<double> choice{ p ? double(c.Level) : -1.0, p ? c.Step : -1.0, p ? c.PredictedError : -1.0,
    p ? (c.BudgetMet ? 0.0 : 1.0) : -1.0, p ? c.SamplingMargin : -1.0 };
  maxAll(choice);
  wsplat::FrameChoice agreed;
  agreed.Level = static_cast<int>(choice[0]);
  agreed.Step = choice[1];
  agreed.PredictedError = choice[2];
  agreed.BudgetMet = choice[3] < 0.5;
  agreed.SamplingMargin = choice[4];
  return agreed;
}

/// This rank's coefficients of level J and what the skips need of the whole level.
struct OwnedPart
{
  wsplat::LevelView View;
  wsplat::VolumeGeometry Geometry;
  wsplat::LineSummary Lines;
  wsplat::RenderOptions::SkipScene Scene;
};

/**
 * The owned coefficients of level J (global k with 2^J k in the owned slices, all remaining ones
 * on the last rank), their line summaries, and the skips of the whole level: --skip-below from the
 * maximum over all ranks, the automatic skip's histogram summed over them (collective; ranks
 * without a piece, p null, join with nothing). Sets opt.SkipBelow and opt.Scene (into `part`).
 */
void OwnedLevel(const PyramidData* p, int J, const wsplat::SlabPiece& slab, const RenderRequest& q,
  const wsplat::Reduction& sumAll, const wsplat::Reduction& minAll, const wsplat::Reduction& maxAll,
  wsplat::RenderOptions& opt, OwnedPart& part)
{
  if (p)
  {
    wsplat::LevelView v0, v;
    wsplat::VolumeGeometry g0, gJ;
    wsplat::LevelFromImage(p->Filter->GetLevelImage(0), v0, g0);
    wsplat::LevelFromImage(p->Filter->GetLevelImage(J), v, gJ);
    part.Geometry = g0;
    part.View = wsplat::OwnedSlices(v, slab, part.Geometry);
  }
  if (p && (q.SkipBelow > 0 || opt.SkipFraction > 0))
  {
    part.Lines = wsplat::SummarizeLines(part.View, opt.Parallel);
    part.View.Lines = &part.Lines;
  }
  if (q.SkipBelow > 0)
  {
    std::vector<double> cmax{ 0.0 };
    for (float m : part.Lines.MaxAbs)
    {
      cmax[0] = std::max(cmax[0], static_cast<double>(m));
    }
    maxAll(cmax);
    opt.SkipBelow = q.SkipBelow * cmax[0];
  }
  if (opt.SkipFraction > 0)
  {
    part.Scene = wsplat::SkipSceneOfSlabs(part.View, slab, sumAll, minAll);
    opt.Scene = &part.Scene;
  }
}

/// The counts and masses summed over the ranks (counts) and the worst of their errors, thresholds
/// and stage times (worst), into the writing rank's result.
void ApplySums(const std::vector<double>& counts, const std::vector<double>& worst, wsplat::RenderResult& r)
{
  r.Splats = static_cast<std::size_t>(counts[0]);
  r.Skipped = static_cast<std::size_t>(counts[1]);
  r.SkippedMass = counts[2];
  r.TotalMass = counts[3];
  r.GridMass = counts[4];
  r.SkipL2Bound = counts[5];
  r.PredictedError = worst[0];
  r.SkipThreshold = worst[1];
  r.SkipBudget = worst[2];
  r.TablesSeconds = worst[3];
  r.SplatSeconds = worst[4];
  r.FiltersSeconds = worst[5];
}

/// The ranks' frames summed: the image on rank 0 (in double), the counts and masses on every rank,
/// and the worst errors, thresholds and stage times (ApplySums's order, then `extraWorst`).
struct SummedFrame
{
  std::vector<double> Image, Counts, Worst;
  double Seconds = 0; ///< of the image's reduction
};
SummedFrame SumFrames(vtkMPIController* mpi, const wsplat::RenderResult& r, std::size_t pixels,
  const wsplat::Reduction& sum, const wsplat::Reduction& max, const std::vector<double>& extraWorst = {})
{
  SummedFrame f;
  const auto t = Clock::now();
  std::vector<double> partial(pixels, 0.0);
  std::copy(r.Image.begin(), r.Image.begin() + static_cast<std::ptrdiff_t>(std::min(pixels, r.Image.size())), partial.begin());
  f.Image.assign(pixels, 0.0);
  mpi->Reduce(partial.data(), f.Image.data(), static_cast<vtkIdType>(pixels), vtkCommunicator::SUM_OP, 0);
  f.Seconds = Since(t);
  f.Counts = { static_cast<double>(r.Splats), static_cast<double>(r.Skipped), r.SkippedMass, r.TotalMass, r.GridMass,
    r.SkipL2Bound };
  sum(f.Counts);
  f.Worst = { r.PredictedError, r.SkipThreshold, r.SkipBudget, r.TablesSeconds, r.SplatSeconds, r.FiltersSeconds };
  f.Worst.insert(f.Worst.end(), extraWorst.begin(), extraWorst.end());
  max(f.Worst);
  return f;
}

/// The JSON "per_rank" entries from the gathered (load, pyramid, tables, splat, filters, splats,
/// slices) of every rank; maxPyramid gets the slowest pyramid.
Json::Value PerRankReport(const std::vector<double>& all, int K, double& maxPyramid)
{
  Json::Value per(Json::arrayValue);
  for (int k = 0; k < K; ++k)
  {
    const double* t = all.data() + 7 * k;
    maxPyramid = std::max(maxPyramid, t[1]);
    Json::Value e(Json::objectValue);
    e["rank"] = k;
    e["slices"] = static_cast<Json::Int64>(t[6]);
    e["splats"] = static_cast<Json::Int64>(t[5]);
    e["load"] = JsonNumber(t[0]);
    e["pyramid"] = JsonNumber(t[1]);
    e["tables"] = JsonNumber(t[2]);
    e["splat"] = JsonNumber(t[3]);
    e["filters"] = JsonNumber(t[4]);
    per.append(e);
  }
  return per;
}
} // namespace

RenderOutcome RenderDistributed(int& argc, char**& argv, const RenderRequest& q)
{
  MpiSession session(argc, argv);
  vtkMPIController* mpi = session.MPI;
  const int rank = session.Rank, K = session.K;
  const wsplat::Collective all = session.All();
  const Ranks ranks{ all, rank, K };
  std::string error;
  auto allOk = [&](bool ok) { return ranks.AllOk(ok, error); };
  const wsplat::Reduction sumAll = [&](std::vector<double>& v) { all.Sum(v); };
  const wsplat::Reduction minAll = [&](std::vector<double>& v) { all.Min(v); };
  const wsplat::Reduction maxAll = [&](std::vector<double>& v) { all.Max(v); };

  RenderOutcome out;
  out.Writer = rank == 0;
  wsplat::RenderOptions opt = q.Options;
  const auto tStart = Clock::now();
  int dims[3] = { 0, 0, 0 };
  if (!allOk(VolumeDimensions(q.Input, error, q.Grid, dims)))
  {
    FailQuietly();
  }
  int J = q.Level;
  // Method 2's predicted error is the error model's, whose low band comes from level 2: the pieces
  // are cut for levels up to 2 at least (ghosts 24 + 26 2^2 slices).
  const bool lsq = opt.Method == wsplat::SplatMethod::LeastSquares;
  const int coarsest = q.AutoLevel ? DistributedAutoCoarsest : std::min(std::max(J, lsq ? 2 : 0), 20);
  const wsplat::SlabPiece slab = wsplat::SlabForRank(dims[2], rank, K, coarsest);
  PyramidData p;
  double loadSeconds = 0;
  const vtkSmartPointer<vtkImageData> piece = ReadPieceAndPyramid(q, ranks, slab, coarsest, dims, p, loadSeconds);
  // Global geometry and the single-process screen.
  wsplat::VolumeGeometry global;
  if (piece)
  {
    wsplat::LevelView v0;
    wsplat::VolumeGeometry g0;
    wsplat::LevelFromImage(p.Filter->GetLevelImage(0), v0, g0);
    global = g0;
    global.Origin =
      g0.Origin - wsplat::LatticeMatrix(g0, { { 0, 0, 0 } }) * glm::dvec3(0, 0, slab.ReadBegin);
    out.Screen = RequestScreen(
      q, global, { { std::size_t(dims[0]), std::size_t(dims[1]), std::size_t(dims[2]) } });
  }
  // Whole-volume energies of levels 0..coarsest, summed over the owned slices.
  std::vector<double> levelEnergies = piece ? wsplat::OwnedLevelEnergies(p.Filter, slab, coarsest)
                                            : std::vector<double>(2 * static_cast<std::size_t>(coarsest + 1), 0.0);
  sumAll(levelEnergies);
  const int levels = all.Min(piece ? p.Filter->GetNumberOfOutputLevels() : 1 << 30);
  double modelSeconds = 0;
  if (q.AutoLevel)
  {
    const int footprint = all.Max(piece ? wsplat::FootprintLevel(global, out.Screen.Pixel) : 0);
    const int usable = std::min(levels, coarsest + 1);
    if (opt.Method == wsplat::SplatMethod::LeastSquares)
    {
      const auto tModel = Clock::now();
      const wsplat::FrameChoice c =
        ModelChoice(piece ? &p : nullptr, usable, slab, global, out.Screen, opt, q, footprint, sumAll, minAll, maxAll);
      J = c.Level;
      opt.Step = c.Step;
      out.ModelError = c.PredictedError;
      out.BudgetMet = c.BudgetMet ? 1 : 0;
      out.SamplingMargin = c.SamplingMargin;
      modelSeconds = Since(tModel);
    }
    else
    {
      // Method 1 samples the exact splats: only the dropped details err.
      bool met = true;
      J = CoarsestWithin(usable, q.Budget, [&](int j) {
        return wsplat::ErrorFromEnergies(wsplat::EnergiesForLevel(levelEnergies, j), 0.0, true);
      }, met);
      out.BudgetMet = met ? 1 : 0;
    }
  }
  else if (lsq)
  {
    // A fixed level: the single-process model's e(j, h), the one predicted error (and the skip's
    // budget) of `wsplat render --level J` in one process.
    const auto tModel = Clock::now();
    const int usable = std::min(levels, coarsest + 1);
    const wsplat::ErrorModel model = DistributedModel(piece ? &p : nullptr, usable, slab, global, opt, sumAll, minAll);
    // Ranks without a piece have no screen: the value of those that have one (all the same).
    double e = piece && J < model.Levels() ? model.Predict(J, out.Screen, opt.GridDegree, opt.Step, opt.Parallel) : -1.0;
    e = all.Max(e);
    out.ModelError = e >= 0 ? e : -1.0;
    modelSeconds = Since(tModel);
  }
  // The automatic skip's budget: --error-budget with --level auto, else the frame's own predicted
  // error (the model's; the same on every rank).
  const std::array<double, 5> levelJ = wsplat::EnergiesForLevel(levelEnergies, J);
  opt.SkipBudget = q.AutoLevel ? q.Budget : (out.ModelError > 0 ? out.ModelError : 0.0);
  opt.LevelError = wsplat::ErrorFromEnergies(levelJ, 0.0, true);
  opt.DetailRatio = wsplat::DetailRatioFromEnergies(levelJ);
  OwnedPart owned;
  OwnedLevel(piece ? &p : nullptr, J, slab, q, sumAll, minAll, maxAll, opt, owned);
  wsplat::RenderResult& r = out.Result;
  bool ok = true;
  try
  {
    if (piece && owned.View.Size[2] > 0)
    {
      wsplat::SplatRenderer renderer;
      r = renderer.Render(owned.View, J, owned.Geometry, out.Screen, opt);
    }
  }
  catch (const std::exception& e)
  {
    error = std::string("wsplat render: ") + e.what();
    ok = false;
  }
  if (!allOk(ok))
  {
    FailQuietly();
  }
  // Sum the images on rank 0 (in double), the counts and masses everywhere; gather per-rank times.
  const SummedFrame summed =
    SumFrames(mpi, r, static_cast<std::size_t>(q.Width) * q.Height, sumAll, maxAll, { out.Screen.Pixel });
  const std::vector<double>& image = summed.Image;
  const std::vector<double>& counts = summed.Counts;
  const std::vector<double>& worst = summed.Worst;
  const double reduceSeconds = summed.Seconds;
  double mine[7] = { loadSeconds, p.Seconds, r.TablesSeconds, r.SplatSeconds, r.FiltersSeconds,
    static_cast<double>(r.Splats), static_cast<double>(slab.OwnedEnd - slab.OwnedBegin) };
  std::vector<double> perRank(7 * static_cast<std::size_t>(K), 0.0);
  mpi->Gather(mine, perRank.data(), 7, 0);
  if (!out.Writer)
  {
    return out;
  }
  r.Image.assign(image.begin(), image.end());
  r.Width = q.Width;
  r.Height = q.Height;
  r.Level = J;
  ApplySums(counts, worst, r);
  out.Screen.Pixel = worst[6];
  out.Screen.Width = q.Width;
  out.Screen.Height = q.Height;
  // Predicted error: the model's, else the single-process formulas on the energies summed over the
  // owned slices.
  out.Predicted = out.ModelError >= 0 ? out.ModelError : wsplat::ErrorFromEnergies(levelJ, r.PredictedError, !lsq);
  if (out.BudgetMet == 0 && rank == 0)
  {
    std::cerr << "wsplat: warning: no level and grid step meets --error-budget " << q.Budget
              << "; rendering the most accurate one (level " << J << ", predicted error " << out.Predicted << ")\n";
  }
  out.Truncation = wsplat::ErrorFromEnergies(levelJ, 0.0, true);
  out.Levels = levels;
  double maxPyramid = 0;
  out.Extra["per_rank"] = PerRankReport(perRank, K, maxPyramid);
  out.Extra["ranks"] = K;
  out.Times["load"] = JsonNumber(loadSeconds);
  out.Times["pyramid"] = JsonNumber(maxPyramid);
  out.Times["summary"] = 0.0;
  out.Times["model"] = JsonNumber(modelSeconds);
  out.Times["reduce"] = JsonNumber(reduceSeconds);
  out.Times["total"] = JsonNumber(Since(tStart));
  std::ostringstream line;
  line << "level " << J << " on " << K << " ranks, predicted error " << out.Predicted << ", reduce " << reduceSeconds
       << " s";
  out.Summary = line.str();
  return out;
}
RenderOutcome RenderSparseDistributed(int& argc, char**& argv, const RenderRequest& q)
{
  MpiSession session(argc, argv);
  vtkMPIController* mpi = session.MPI;
  const int rank = session.Rank, K = session.K;
  const wsplat::Collective all = session.All();
  RankShare share;
  share.Rank = rank;
  share.Ranks = K;
  share.Sum = [&](std::vector<double>& v) { all.Sum(v); };
  share.Min = [&](std::vector<double>& v) { all.Min(v); };
  share.Max = [&](std::vector<double>& v) { all.Max(v); };
  const auto tStart = Clock::now();
  // Every rank reads the blocks and builds 1/K of the level-0 bricks, or all bricks of levels 0 .. J
  // and splats 1/K of level J's (a failing rank ends the launch).
  RenderOutcome out = RenderSparse(q, &share);
  out.Writer = rank == 0;
  wsplat::RenderResult& r = out.Result;
  const SummedFrame summed = SumFrames(
    mpi, r, static_cast<std::size_t>(out.Screen.Width) * out.Screen.Height, share.Sum, share.Max);
  const std::vector<double>& image = summed.Image;
  const double reduceSeconds = summed.Seconds;
  Json::Value& sp = out.Extra["sparse"];
  std::vector<double> built{ sp["bricks"].asDouble(), sp["coefficients"].asDouble(), out.Times["pyramid"].asDouble() };
  std::vector<double> builtSum = built, builtMax = built;
  share.Sum(builtSum);
  share.Max(builtMax);
  if (!out.Writer)
  {
    return out;
  }
  r.Image.assign(image.begin(), image.end());
  ApplySums(summed.Counts, summed.Worst, r);
  out.Predicted = std::sqrt(out.Truncation * out.Truncation + r.PredictedError * r.PredictedError);
  if (q.AutoLevel)
  {
    out.BudgetMet = out.Predicted <= q.Budget ? 1 : 0;
    if (out.BudgetMet == 0)
    {
      std::cerr << "wsplat: warning: sparse level " << r.Level << " (the coarsest whose truncation error meets --error-budget "
                << q.Budget << ") predicts " << out.Predicted << " with its grid error (detail ratio 1: the sparse path forms no details)\n";
    }
  }
  sp["bricks"] = static_cast<Json::UInt64>(builtSum[0]);
  sp["coefficients"] = static_cast<Json::UInt64>(builtSum[1]);
  out.Extra["ranks"] = K;
  out.Times["pyramid"] = JsonNumber(builtMax[2]); // the slowest rank's bricks
  out.Times["reduce"] = JsonNumber(reduceSeconds);
  out.Times["total"] = JsonNumber(Since(tStart));
  std::ostringstream line;
  line << "level " << r.Level << " (sparse: " << sp["blocks"].asUInt64() << " blocks, " << sp["bricks"].asUInt64() << " bricks on " << K
       << " ranks), predicted error " << out.Predicted << ", reduce " << reduceSeconds << " s";
  out.Summary = line.str();
  return out;
}
#else
RenderOutcome RenderSparseDistributed(int&, char**&, const RenderRequest&)
{
  Fail("wsplat render: this wsplat was built without MPI (WSPLAT_MPI=OFF)", 2);
}
RenderOutcome RenderDistributed(int&, char**&, const RenderRequest&)
{
  Fail("wsplat render: launched under mpirun, but this wsplat was built without MPI (WSPLAT_MPI=OFF)", 2);
}
#endif
} // namespace wsplatcli
