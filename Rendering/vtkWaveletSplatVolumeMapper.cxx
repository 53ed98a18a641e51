// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMath.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkPointData.h"
#include "vtkRayCastImageDisplayHelper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkTimerLog.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatVolumeMapperInternals.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatBricks.h"
#include "wsplatErrorModel.h"
#include "wsplatHounsfield.h"
#include "wsplatImageBlocks.h"
#include "wsplatRenderer.h"
#include "wsplatSlabs.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <array>
#include <climits>
#include <cstring>
#include <cmath>
#include <map>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkWaveletSplatVolumeMapper);
vtkCxxSetObjectMacro(vtkWaveletSplatVolumeMapper, Controller, vtkMultiProcessController);

using wsplat::Collective;
using wsplat::detail::FrameKey;

vtkWaveletSplatVolumeMapper::vtkWaveletSplatVolumeMapper()
  : Internal(new Internals)
{
  this->SetController(vtkMultiProcessController::GetGlobalController());
  // The pyramid build (the long part of a first frame) reports progress as this mapper's own.
  wsplat::RelayProgress(this->Internal->Pyramid, this);
}

vtkWaveletSplatVolumeMapper::~vtkWaveletSplatVolumeMapper()
{
  this->SetController(nullptr);
  delete this->Internal;
}

bool vtkWaveletSplatVolumeMapper::IsParallel() const
{
  return this->Controller && this->Controller->GetNumberOfProcesses() > 1;
}

void vtkWaveletSplatVolumeMapper::Update(int port)
{
  if (this->IsParallel())
  {
    this->UpdateInput();
    return;
  }
  this->Superclass::Update(port);
}

void vtkWaveletSplatVolumeMapper::Update()
{
  if (this->IsParallel())
  {
    this->UpdateInput();
    return;
  }
  this->Superclass::Update();
}

int vtkWaveletSplatVolumeMapper::FillInputPortInformation(int port, vtkInformation* info)
{
  this->Superclass::FillInputPortInformation(port, info);
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPartitionedDataSet");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkMultiBlockDataSet");
  return 1;
}

vtkSplineWaveletPyramid* vtkWaveletSplatVolumeMapper::GetPyramidFilter()
{
  return this->Internal->Pyramid;
}

vtkImageData* vtkWaveletSplatVolumeMapper::GetLastProjection()
{
  return this->Internal->LastProjection;
}

void vtkWaveletSplatVolumeMapper::ReleaseGraphicsResources(vtkWindow* w)
{
  if (this->Internal->Display)
  {
    this->Internal->Display->ReleaseGraphicsResources(w);
  }
}

int vtkWaveletSplatVolumeMapper::GetNumberOfLevels()
{
  if (!this->IsParallel() && this->UpdateInput() && vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0)) &&
    !vtkSplineWaveletPyramid::IsPyramid(this->GetInputDataObject(0, 0)))
  {
    return 7; // image blocks: levels 0-6, reduced from the bricks when a frame needs them
  }
  if (!this->UpdatePyramid(nullptr))
  {
    return 0;
  }
  return this->Internal->Pyramid->GetNumberOfOutputLevels();
}

bool vtkWaveletSplatVolumeMapper::UpdatePyramid(vtkVolume* vol, bool inputUpdated)
{
  if (!inputUpdated && !this->UpdateInput())
  {
    vtkErrorMacro("No input image with point scalars to render.");
    return false;
  }
  if (this->IsParallel() && this->Internal->Slab.Empty())
  {
    return true; // this process owns no slice: it joins the reductions with an empty image
  }
  vtkSplineWaveletPyramid* p = this->Internal->Pyramid;
  // The internal filter on `source`: an image's pyramid is built, a pyramid's passed through.
  // `hounsfield`: the pyramid converts Hounsfield units to attenuation (off for a copy that is
  // converted already).
  auto run = [&](vtkDataObject* source, const char* failure, bool hounsfield) {
    if (p->GetInputDataObject(0, 0) != source)
    {
      p->SetInputData(source);
    }
    p->SetSplineDegree(this->SplineDegree);
    p->SetHounsfieldInput(hounsfield);
    p->SetMuWater(this->MuWater);
    p->Update();
    if (p->GetNumberOfOutputLevels() == 0)
    {
      vtkErrorMacro(<< failure << " (see the error above).");
      return false;
    }
    if (!this->HounsfieldInput && !this->Internal->HounsfieldWarned && wsplat::LooksLikeHounsfield(p->GetInputMinimum()))
    {
      this->Internal->HounsfieldWarned = true;
      vtkWarningMacro("The input reaches " << p->GetInputMinimum()
                                           << ", which looks like air in Hounsfield units: its negative values subtract from "
                                              "the line integrals. HounsfieldInputOn() renders the attenuation "
                                              "mu = MuWater (1 + HU / 1000), as wsplat render --hu.");
    }
    return true;
  };
  vtkDataObject* in = this->GetInputDataObject(0, 0);
  if (!this->IsParallel() && vtkSplineWaveletPyramid::IsPyramid(in))
  {
    // A pyramid built upstream (or read from a .vtm): passed through, not rebuilt.
    if (this->PreClassify)
    {
      vtkErrorMacro("PreClassify needs the volume's samples; the input is a pyramid of coefficients.");
      return false;
    }
    return run(in, "The input pyramid could not be used", this->HounsfieldInput != 0);
  }
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!input || input->GetNumberOfPoints() == 0)
  {
    vtkErrorMacro("No input image with point scalars to render.");
    return false;
  }
  // The array SelectScalarArray / ScalarMode / VectorMode name, then its classification
  // (PreClassify, or the emission of the Additive and AverageIntensity modes).
  vtkImageData* source = this->Internal->SelectScalars(this, input);
  vtkImageData* classified = source ? this->Internal->Classify(this, source, vol) : nullptr;
  if (!classified)
  {
    return false;
  }
  if (classified != source)
  {
    return run(classified, "The spline pyramid of the input could not be built", false);
  }
  return run(source, "The spline pyramid of the input could not be built", this->HounsfieldInput != 0);
}

void vtkWaveletSplatVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  Internals& I = *this->Internal;
  if (!ren || !vol)
  {
    return;
  }
  // A frame prepared for this render (by a parallel engine on every process) is shown as it is;
  // otherwise it is made now. Under an engine that names the drawing process a render never
  // communicates: a second draw of the same frame (a render pass that draws volumes twice)
  // shows the prepared frame again.
  const bool engine = this->IsParallel() && this->DisplayProcess >= 0;
  if (!I.FramePending && (engine ? !I.FramePrepared : !this->PrepareFrame(ren, vol)))
  {
    return;
  }
  I.FramePending = false;
  const double shown = vtkTimerLog::GetUniversalTime();
  const bool draws = !this->IsParallel() || this->DisplayProcess < 0 ||
    this->DisplayProcess == this->Controller->GetLocalProcessId();
  if (draws)
  {
    I.Show(this, ren, vol, I.Frame, I.FrameScreen);
  }
  this->LastDisplaySeconds = vtkTimerLog::GetUniversalTime() - shown;
  this->TimeToDraw = I.FramePrepareSeconds + this->LastDisplaySeconds;
  this->LastFrameSeconds = this->TimeToDraw;
}

bool vtkWaveletSplatVolumeMapper::PrepareFrame(vtkRenderer* ren, vtkVolume* vol)
{
  Internals& I = *this->Internal;
  I.FramePending = false;
  I.FramePrepared = false;
  I.FrameEmission = false; // image blocks and failed frames draw no emission screen
  I.FrameDepthLimited = false;
  if (!ren || !vol)
  {
    return false;
  }
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  const bool inputUpdated = !this->IsParallel() && this->UpdateInput();
  if (inputUpdated)
  {
    auto* blocks = vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
    if (blocks && !vtkSplineWaveletPyramid::IsPyramid(blocks))
    {
      I.FramePending = I.FramePrepared = this->PrepareBlocks(ren, vol, blocks);
      timer->StopTimer();
      I.FramePrepareSeconds = timer->GetElapsedTime();
      return I.FramePending;
    }
  }
  // In a parallel render every step below that others wait on is agreed by all processes.
  const Collective all{ this->IsParallel() ? this->Controller : nullptr };
  if (vtkCompositeDataSet* blocks = all.Active() ? this->UpdateBlocksInParallel() : nullptr)
  {
    const bool ok = this->PrepareBlocksInParallel(ren, vol, blocks, all);
    timer->StopTimer();
    I.FramePrepareSeconds = timer->GetElapsedTime();
    return ok;
  }
  if (!this->PreparePyramid(vol, all, inputUpdated))
  {
    return false;
  }
  vtkSplineWaveletPyramid* pyr = I.Pyramid;
  // A process owning no slice splats nothing and only joins the reductions.
  const bool empty = all.Active() && I.Slab.Empty();
  int levels = all.Min(empty ? INT_MAX : pyr->GetNumberOfOutputLevels());
  if (all.Active())
  {
    levels = std::min(levels, this->ParallelCoarsestLevel + 1);
  }

  // Level-0 lattice of the piece in data coordinates, and in world coordinates (the prop's matrix applied).
  wsplat::LevelView view0;
  wsplat::VolumeGeometry dataGeom, geom;
  if (!empty && !wsplat::LevelFromImage(pyr->GetLevelImage(0), view0, dataGeom))
  {
    vtkErrorMacro("Unexpected pyramid output.");
    return false;
  }
  geom = wsplat::TransformGeometry(dataGeom, vol->GetMatrix());

  // Screen from the camera.
  wsplat::Screen screen;
  if (!I.MakeScreen(this, ren, vol, all, screen))
  {
    return false;
  }

  // Scale from the interaction state, the footprint and the error budgets.
  vtkRenderWindow* win = ren->GetRenderWindow();
  const double desired = win ? win->GetDesiredUpdateRate() : 0.0;
  const bool interactive = desired >= this->InteractiveUpdateRate;
  double chosenStep = -1.0;
  const int level = I.ChooseLevel(this, vol, all, levels, empty, geom, screen, interactive, desired, chosenStep);

  // The coefficients this process splats: all of them in serial, its owned slices in parallel.
  wsplat::LevelView view;
  wsplat::VolumeGeometry ownedGeom;
  if (!empty)
  {
    wsplat::LevelView pieceView;
    wsplat::VolumeGeometry unused;
    wsplat::LevelFromImage(pyr->GetLevelImage(level), pieceView, unused);
    ownedGeom = dataGeom;
    view = wsplat::OwnedSlices(pieceView, I.Slab, ownedGeom);
    ownedGeom = wsplat::TransformGeometry(ownedGeom, vol->GetMatrix());
  }
  wsplat::RenderOptions opt = I.Options(this, vol, interactive);
  if (chosenStep > 0)
  {
    opt.Step = chosenStep;
  }
  wsplat::RenderOptions::SkipScene scene;
  I.SetSkip(this, pyr, all, level, empty, view, opt, scene);
  opt.Parallel = wsplat::SMPParallelFor();
  const std::vector<double> key =
    FrameKey(level, screen, opt, this->Method, pyr->GetOutputDataObject(0)->GetMTime(), geom);
  wsplat::RenderResult r;
  bool reused = false;
  if (all.All(key == I.LastKey))
  {
    reused = true;
    r = I.LastResult;
    r.TablesSeconds = r.SplatSeconds = r.FiltersSeconds = 0.0;
    r.TableReused = true;
  }
  else
  {
    if (!this->SplatFrame(view, level, ownedGeom, screen, opt, empty, all, r))
    {
      I.LastKey.clear();
      return false;
    }
    I.LastKey = key;
    I.LastResult = r;
  }
  this->LastFrameReused = reused;
  if (!reused)
  {
    I.UpdateCostModel(r, view.Size[0] * view.Size[1] * view.Size[2]);
  }

  if (all.Active() && this->HasDeliveredWholeExtent())
  {
    // The whole volume's bounds, agreed (a process without samples knows no origin or spacing).
    // Grown by the reach of the level's splats: half the support of the basis function, 2^j
    // voxels per coefficient, and of the grid's spline of step h_j.
    const double reach =
      0.5 * (this->SplineDegree + 1 + (opt.GridDegree + 1) * opt.Step) * std::ldexp(1.0, level) + 1.0;
    I.AgreeOnBounds(all, vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0)), this->DeliveredWholeExtent, reach);
  }
  this->SetStageTimes(reused || r.TableReused ? 0.0 : r.TablesSeconds, reused ? 0.0 : r.SplatSeconds,
    reused ? 0.0 : r.FiltersSeconds, 0.0);
  if (!this->FinishScreens(ren, view, level, ownedGeom, geom, view0.Size, screen, opt, all.Active() || empty, r))
  {
    return false;
  }
  I.KeepProjection(r, screen);
  I.FramePending = true;
  I.FramePrepared = true;

  timer->StopTimer();
  I.FramePrepareSeconds = timer->GetElapsedTime();
  this->TimeToDraw = I.FramePrepareSeconds;
  this->RecordFrame(level, opt, r, interactive, empty, all, screen, geom, levels);
  return true;
}

bool vtkWaveletSplatVolumeMapper::SplatFrame(const wsplat::LevelView& view, int level,
  const wsplat::VolumeGeometry& geom, const wsplat::Screen& screen, const wsplat::RenderOptions& opt, bool empty,
  const Collective& all, wsplat::RenderResult& r)
{
  // This process's coefficients (none: a zero image), then the sum over the processes.
  bool ok = true;
  if (!empty && view.Size[2] > 0)
  {
    try
    {
      r = this->Internal->Engine.Render(view, level, geom, screen, opt);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro("Splatting failed: " << e.what());
      ok = false;
    }
  }
  else
  {
    r.Width = screen.Width;
    r.Height = screen.Height;
    r.Image.assign(static_cast<std::size_t>(screen.Width) * screen.Height, 0.0f);
    r.Level = level;
    r.Step = opt.Step;
    r.GridDegree = opt.Method == wsplat::SplatMethod::FullResolution ? 0 : opt.GridDegree;
  }
  if (!all.All(ok))
  {
    if (ok)
    {
      vtkErrorMacro("Another process failed to splat its piece (see its error); frame skipped.");
    }
    return false;
  }
  if (all.Active())
  {
    this->Internal->SumOverProcesses(all, r);
  }
  return true;
}

void vtkWaveletSplatVolumeMapper::RecordFrame(int level, const wsplat::RenderOptions& opt,
  const wsplat::RenderResult& r, bool interactive, bool empty, const Collective& all, const wsplat::Screen& screen,
  const wsplat::VolumeGeometry& geom, int levels)
{
  Internals& I = *this->Internal;
  vtkSplineWaveletPyramid* pyr = I.Pyramid;
  this->LastLevel = level;
  this->LastStep = this->Method == FULL_RESOLUTION ? 0.0 : opt.Step;
  this->LastGridDegree = r.GridDegree;
  this->LastSplatError = r.PredictedError;
  this->LastPredictedError = empty ? 0.0
    : this->Method == FULL_RESOLUTION  ? pyr->GetTruncationError(level)
                                       : pyr->PredictError(level, r.PredictedError);
  if (all.Active())
  {
    // The serial formulas with the energies of the whole volume, summed over the owned slices.
    this->LastPredictedError =
      wsplat::ErrorFromEnergies(I.LevelEnergies(pyr, all, level), r.PredictedError, this->Method == FULL_RESOLUTION);
  }
  const int budgetMet = I.BudgetChoiceUsed ? (I.Choice.BudgetMet ? 1 : 0) : -1;
  I.Prediction.Pending = false;
  if (I.BudgetChoiceUsed && I.Choice.Level == level)
  {
    // The error model's e(j, h) of the budget decision: the one predicted error (wsplatErrorModel.h).
    this->LastPredictedError = I.Choice.PredictedError;
  }
  else if (this->Method == LEAST_SQUARES)
  {
    // The error model's e(j, h) of this frame (wsplatErrorModel.h), as `wsplat render` reports it:
    // when GetLastPredictedError asks; in a parallel render now, with the others (collective).
    I.Prediction.Pending = true;
    I.Prediction.Level = level;
    I.Prediction.Step = opt.Step;
    I.Prediction.GridDegree = opt.GridDegree;
    I.Prediction.Screen = screen;
    I.Prediction.Geometry = geom;
    I.Prediction.Levels = std::min(levels, std::max(4, level + 1));
    I.Prediction.Degree = this->SplineDegree;
    if (all.Active())
    {
      I.EnsureModel(pyr, I.Prediction.Levels, geom, this->SplineDegree, all, empty);
      const double e = I.PredictFrame(I.Prediction, all, empty);
      this->LastPredictedError = e >= 0 ? e : this->LastPredictedError;
      I.Prediction.Pending = false;
    }
  }
  if (budgetMet == 0 && this->LastBudgetMet != 0)
  {
    vtkWarningMacro("No level and grid step meets the error budget; rendering the most accurate one (level "
      << level << ", h " << opt.Step << ", predicted error " << this->LastPredictedError << ").");
  }
  this->LastBudgetMet = budgetMet;
  this->LastInteractive = interactive;
  this->LastSkipErrorBound = r.SkipErrorBound();
  this->LastSkipThreshold = r.SkipThreshold;
  this->LastSkipL2Bound = r.SkipL2Bound;
  this->LastFrameSeconds = this->TimeToDraw;
}

double vtkWaveletSplatVolumeMapper::GetLastPredictedError()
{
  Internals& I = *this->Internal;
  if (I.Prediction.Pending)
  {
    // Serial only (a parallel render predicts with the frame): build the model once, then predict.
    I.Prediction.Pending = false;
    const Collective none{ nullptr };
    try
    {
      I.EnsureModel(I.Pyramid, I.Prediction.Levels, I.Prediction.Geometry, I.Prediction.Degree, none, false);
      const double e = I.PredictFrame(I.Prediction, none, false);
      if (e >= 0)
      {
        this->LastPredictedError = e;
      }
    }
    catch (const std::exception& e)
    {
      vtkWarningMacro("No error model for this pyramid (" << e.what() << "); the per-level estimate is reported.");
    }
  }
  return this->LastPredictedError;
}

void vtkWaveletSplatVolumeMapper::SetStageTimes(double setup, double splat, double filters, double display)
{
  this->LastSetupSeconds = setup;
  this->LastSplatSeconds = splat;
  this->LastFiltersSeconds = filters;
  this->LastDisplaySeconds = display;
}

void vtkWaveletSplatVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "RequestedLevel: " << this->RequestedLevel << "\n";
  os << indent << "CostModel: " << this->CostModel[0] << " s per coefficient, " << this->CostModel[1]
     << " s per frame (FixedCostModel " << this->FixedCostModel << ")\n";
  os << indent << "Step: " << this->Step << "\n";
  os << indent << "GridDegree: " << this->GridDegree << "\n";
  os << indent << "SplineDegree: " << this->SplineDegree << "\n";
  os << indent << "Method: " << (this->Method == FULL_RESOLUTION ? "FullResolution" : "LeastSquares") << "\n";
  os << indent << "Oversampling: " << this->Oversampling << "\n";
  os << indent << "Kernel: " << (this->Kernel == KERNEL_TABLE ? "KernelTable" : "SliceStencils") << "\n";
  os << indent << "InteractiveUpdateRate: " << this->InteractiveUpdateRate << "\n";
  os << indent << "InteractiveAdjustLevel: " << this->InteractiveAdjustLevel << "\n";
  os << indent << "InteractiveLevel: " << this->InteractiveLevel << "\n";
  os << indent << "SkipBelow: " << this->SkipBelow << "\n";
  os << indent << "SkipFraction: " << this->SkipFraction << "\n";
  os << indent << "ErrorBudget: " << this->ErrorBudget << "\n";
  os << indent << "InteractiveErrorBudget: " << this->InteractiveErrorBudget << "\n";
  os << indent << "FootprintLevel: " << this->FootprintLevel << "\n";
  os << indent << "PreClassify: " << this->PreClassify << "\n";
  os << indent << "HounsfieldInput: " << this->HounsfieldInput << " MuWater: " << this->MuWater << "\n";
  os << indent << "ExactPerspective: " << this->ExactPerspective << "\n";
  os << indent << "AutomaticWindowLevel: " << this->AutomaticWindowLevel << "\n";
  os << indent << "Window: " << this->Window << " Level: " << this->Level << "\n";
  os << indent << "DisplayProcess: " << this->DisplayProcess << "\n";
  os << indent << "BoundsIncludeSplatReach: " << this->BoundsIncludeSplatReach << "\n";
  os << indent << "DeliveredWholeExtent:";
  for (int k = 0; k < 6; ++k)
  {
    os << " " << this->DeliveredWholeExtent[k];
  }
  os << "\n";
  // The stored value: printing does not build the error model (GetLastPredictedError does).
  os << indent << "LastLevel: " << this->LastLevel << " LastPredictedError: " << this->LastPredictedError
     << (this->Internal->Prediction.Pending ? " (the model's not computed yet)" : "")
     << " LastFrameSeconds: " << this->LastFrameSeconds << "\n";
}
