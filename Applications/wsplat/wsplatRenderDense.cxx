// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render` of a dense INPUT in one process: the rendered values (--hu), the scene (values,
// pyramid, error models, line summaries; shared by --poses) and one render of it.
#include "wsplatRender.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatErrorModel.h"
#include "wsplatCommon.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace wsplatcli
{
vtkSmartPointer<vtkImageData> RenderedValues(const RenderRequest& q, vtkImageData* input, bool warn)
{
  if (q.Hounsfield)
  {
    return HounsfieldToAttenuation(input, q.MuWater);
  }
  const double lowest = warn ? SmallestValue(input) : 0.0;
  if (warn && LooksLikeHounsfield(lowest))
  {
    std::cerr << "wsplat: warning: '" << q.Input << "' reaches " << lowest
              << ", which looks like air in Hounsfield units: its negative values subtract from the line "
                 "integrals; --hu renders the attenuation mu = W (1 + HU / 1000) (--mu-water W)\n";
  }
  return input;
}

DenseScene LoadDenseScene(const RenderRequest& q, int levels)
{
  DenseScene s;
  if (EndsWith(q.Input, ".vtm"))
  {
    // A written pyramid: its levels as they are (the file's degree must be --degree's).
    s.Pyramid = LoadPyramidFile(q.Input, q.Options.SplatDegree);
    s.LoadSeconds = s.Pyramid.Seconds;
    s.Pyramid.Seconds = 0;
    wsplat::LevelFromImage(s.Pyramid.Filter->GetLevelImage(0), s.View0, s.Geometry);
    return s;
  }
  const auto tLoad = Clock::now();
  s.Image = RenderedValues(q, Load(q.Input, q.Grid), true);
  s.LoadSeconds = Since(tLoad);
  s.Pyramid = BuildPyramid(s.Image, q.Options.SplatDegree, levels, true, false, q.Input);
  wsplat::LevelFromImage(s.Pyramid.Filter->GetLevelImage(0), s.View0, s.Geometry);
  return s;
}

int DensePyramidLevels(const RenderRequest& q)
{
  // Method 2's predicted error is the error model's, which takes the low band of the spectrum from
  // level 2 (wsplatErrorModel.h): at least three levels (the coarser two cost 1/7 of level 0's work).
  const bool lsq = q.Options.Method == wsplat::SplatMethod::LeastSquares;
  return q.AutoLevel ? -1 : std::max(q.Level + 1, lsq ? 3 : 1);
}

RenderOutcome RenderDense(const RenderRequest& q)
{
  DenseScene scene = LoadDenseScene(q, DensePyramidLevels(q));
  return RenderDensePose(q, scene);
}

RenderOutcome RenderDensePose(const RenderRequest& q, DenseScene& scene)
{
  RenderOutcome out;
  wsplat::RenderOptions opt = q.Options;
  out.Times["load"] = scene.LoadSeconds;
  PyramidData& p = scene.Pyramid;
  out.Times["pyramid"] = p.Seconds;
  out.Levels = p.Filter->GetNumberOfOutputLevels();
  int level = q.Level;
  if (level >= out.Levels)
  {
    Fail("--level " + std::to_string(level) + " does not exist: this volume has levels 0.." +
      std::to_string(out.Levels - 1));
  }
  const wsplat::VolumeGeometry& geom = scene.Geometry;
  out.Screen = RequestScreen(q, geom, scene.View0.Size);
  const bool lsq = opt.Method == wsplat::SplatMethod::LeastSquares;
  double modelSeconds = 0;
  if (q.AutoLevel && !lsq)
  {
    // Method 1 samples the exact splats: only the dropped details err.
    bool met = true;
    level = CoarsestWithin(out.Levels, q.Budget, [&](int j) { return p.Filter->GetTruncationError(j); }, met);
    out.BudgetMet = met ? 1 : 0;
  }
  else if (lsq)
  {
    // The error model of the pyramid (wsplatErrorModel.h), the one predicted error of Method 2 at
    // every level (--model-error is the default): with --level auto the cheapest level and grid step
    // h whose modelled error meets the budget (the one decision, from level 0; --step fixes h), else
    // the model's value for the given level and h. Built once per scene and number of levels
    // modelled (many poses share it).
    const auto tModel = Clock::now();
    const std::vector<wsplat::LevelView> all = wsplat::ErrorModelLevels(p.Filter, q.AutoLevel ? 4 : level + 1);
    auto& cached = scene.Models[static_cast<int>(all.size())];
    if (!cached)
    {
      cached = std::make_shared<wsplat::ErrorModel>();
      cached->Build(all, geom, opt.SplatDegree, opt.Parallel);
    }
    const wsplat::ErrorModel& model = *cached;
    if (q.AutoLevel)
    {
      int coarsest = static_cast<int>(all.size()) - 1;
      // A close cone beam: no level whose basis functions reach behind the camera.
      while (coarsest > 0 && !wsplat::SplatRenderer::InFrontOfCamera(all[coarsest], geom, out.Screen, opt.SplatDegree))
      {
        --coarsest;
      }
      const wsplat::FrameChoice choice = q.StepGiven
        ? wsplat::ChooseFrame(model, out.Screen, opt.GridDegree, 0, coarsest, q.Budget, opt.Step, opt.Parallel)
        : wsplat::ChooseFrame(model, out.Screen, opt.GridDegree, 0, coarsest, q.Budget, opt.Parallel);
      level = choice.Level;
      opt.Step = choice.Step;
      out.ModelError = choice.PredictedError;
      out.BudgetMet = choice.BudgetMet ? 1 : 0;
      out.SamplingMargin = choice.SamplingMargin;
    }
    else if (level < model.Levels())
    {
      out.ModelError = model.Predict(level, out.Screen, opt.GridDegree, opt.Step, opt.Parallel);
    }
    modelSeconds = Since(tModel);
  }
  out.Times["model"] = modelSeconds;
  out.Truncation = p.Filter->GetTruncationError(level);
  wsplat::LevelView view;
  wsplat::VolumeGeometry unused;
  wsplat::LevelFromImage(p.Filter->GetLevelImage(level), view, unused);
  double summarySeconds = 0;
  if (q.SkipBelow > 0 || opt.SkipFraction > 0)
  {
    // One pass per level of the scene: line maxima and the mass by exponent give the thresholds
    // and let the splat pass over empty lines.
    auto& lines = scene.Lines[level];
    if (!lines)
    {
      const auto tSummary = Clock::now();
      lines = std::make_shared<wsplat::LineSummary>(wsplat::SummarizeLines(view, opt.Parallel));
      summarySeconds = Since(tSummary);
    }
    view.Lines = lines.get();
    double cmax = 0;
    for (float m : lines->MaxAbs)
    {
      cmax = std::max(cmax, static_cast<double>(m));
    }
    opt.SkipBelow = q.SkipBelow * cmax;
  }
  out.Times["summary"] = summarySeconds;
  // The automatic skip's budget: --error-budget with --level auto, else the frame's own error (the
  // error model's where it is built, the one predicted_error reports).
  opt.SkipBudget = q.AutoLevel ? q.Budget : (out.ModelError > 0 ? out.ModelError : 0.0);
  opt.LevelError = out.Truncation;
  opt.DetailRatio = p.Filter->GetDetailRatio(level);
  wsplat::SplatRenderer renderer;
  try
  {
    out.Result = renderer.Render(view, level, geom, out.Screen, opt);
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  // Method 2: the error model's e(j, h) (wsplatErrorModel.h) where it models the frame; Method 1
  // samples the exact splats: only the dropped details err.
  out.Predicted = lsq ? (out.ModelError >= 0 ? out.ModelError : p.Filter->PredictError(level, out.Result.PredictedError))
                      : out.Truncation;
  if (out.BudgetMet == 0)
  {
    std::cerr << "wsplat: warning: no level and grid step meets --error-budget " << q.Budget
              << "; rendering the most accurate one (level " << level << ", h " << out.Result.Step
              << ", predicted error " << out.Predicted << ")\n";
  }
  std::ostringstream line;
  line << "level " << level << ", h = " << out.Result.Step << ", grid degree " << out.Result.GridDegree
       << ", predicted error " << out.Predicted << ", frame "
       << out.Result.TablesSeconds + out.Result.SplatSeconds + out.Result.FiltersSeconds << " s (pyramid "
       << p.Seconds << " s)";
  out.Summary = line.str();
  return out;
}

} // namespace wsplatcli
