// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatProjector.h"

#include "vtkDataObject.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSplineWaveletPyramid.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "vtkWaveletSplatProjectorView.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatHounsfield.h"
#include "wsplatRenderer.h"
#include "wsplatVTKBridge.h"
#include "wsplatViewGeometry.h"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

vtkStandardNewMacro(vtkWaveletSplatProjector);

namespace wsplat
{
ProjectorView ProjectorOwnView(vtkWaveletSplatProjector* p)
{
  ProjectorView v;
  p->GetDirection(v.Direction);
  p->GetViewUp(v.ViewUp);
  p->GetDetectorSize(v.Size);
  p->GetPixelSpacing(v.PixelSpacing);
  v.CameraDistance = p->GetCameraDistance();
  v.ViewAngle = p->GetViewAngle();
  v.SourceToDetectorDistance = p->GetSourceToDetectorDistance();
  v.UseIsocenter = p->GetUseIsocenter() != 0;
  p->GetIsocenter(v.Isocenter);
  v.UsePrincipalPoint = p->GetUsePrincipalPoint() != 0;
  p->GetPrincipalPoint(v.PrincipalPoint);
  v.UseProjectionMatrix = p->GetUseProjectionMatrix() != 0;
  p->GetProjectionMatrix(v.Matrix.data());
  return v;
}

DeviceView DeviceViewOf(const ProjectorView& v)
{
  DeviceView d;
  d.Width = v.Size[0];
  d.Height = v.Size[1];
  d.HasProjectionMatrix = v.UseProjectionMatrix;
  d.Matrix = v.Matrix;
  if (!v.UseProjectionMatrix)
  {
    const double* t = v.Direction;
    const double* u = v.ViewUp;
    d.Frame = FrameFromDirectionUp(glm::dvec3(t[0], t[1], t[2]), glm::dvec3(u[0], u[1], u[2]));
  }
  d.PixelU = v.PixelSpacing[0];
  d.PixelV = v.PixelSpacing[1];
  d.SourceToIsocenter = v.CameraDistance;
  d.SourceToDetector = v.SourceToDetectorDistance;
  d.ViewAngle = v.ViewAngle;
  d.HasIsocenter = v.UseIsocenter;
  d.Isocenter = glm::dvec3(v.Isocenter[0], v.Isocenter[1], v.Isocenter[2]);
  d.HasPrincipalPoint = v.UsePrincipalPoint;
  d.PrincipalPoint = glm::dvec2(v.PrincipalPoint[0], v.PrincipalPoint[1]);
  return d;
}

Screen ProjectorScreen(const ProjectorView& v, const VolumeGeometry& geom, const pyramid::Dims& size)
{
  return DeviceScreen(DeviceViewOf(v), geom, size);
}

std::array<double, 2> ProjectorDetectorPixel(const ProjectorView& v, const Screen& s)
{
  return DetectorPixel(DeviceViewOf(v), s);
}

Screen ProjectorScreen(vtkWaveletSplatProjector* p, const VolumeGeometry& geom, const pyramid::Dims& size)
{
  return ProjectorScreen(ProjectorOwnView(p), geom, size);
}

std::string ProjectorParameterError(vtkWaveletSplatProjector* p, const ProjectorView& v)
{
  const int ng = p->GetGridDegree();
  if (ng != 0 && ng != 1 && ng != 3 && ng != 5)
  {
    return "GridDegree must be 0, 1, 3 or 5, not " + std::to_string(ng) + ".";
  }
  if (v.UseProjectionMatrix)
  {
    return std::string(); // the matrix gives the whole view; DeviceScreen checks it
  }
  const bool pixels = v.PixelSpacing[0] != 0 || v.PixelSpacing[1] != 0;
  if (pixels && !(v.PixelSpacing[0] > 0 && v.PixelSpacing[1] > 0))
  {
    return "PixelSpacing must be positive (or 0, 0: fit the volume).";
  }
  if (v.CameraDistance > 0 && pixels && !(v.SourceToDetectorDistance > 0))
  {
    return "PixelSize applies to parallel rays (or, with SourceToDetectorDistance, to the detector); the view angle "
           "sets the pixel of a cone beam.";
  }
  if (v.SourceToDetectorDistance > 0 && !(v.CameraDistance > 0))
  {
    return "SourceToDetectorDistance needs a cone beam (CameraDistance > 0).";
  }
  if (v.SourceToDetectorDistance > 0 && !pixels)
  {
    return "SourceToDetectorDistance needs the detector's PixelSpacing.";
  }
  return std::string();
}

std::string ProjectorParameterError(vtkWaveletSplatProjector* p)
{
  return ProjectorParameterError(p, ProjectorOwnView(p));
}

RenderOptions ProjectorOptions(vtkWaveletSplatProjector* p)
{
  RenderOptions opt;
  opt.Step = p->GetStep();
  opt.GridDegree = p->GetGridDegree();
  opt.Method = SplatMethod::LeastSquares;
  opt.SplatDegree = p->GetSplineDegree();
  opt.Kernel = SplatKernel::SliceStencils;
  opt.SkipFraction = p->GetSkipFraction();
  opt.Parallel = SMPParallelFor();
  return opt;
}
} // namespace wsplat

struct vtkWaveletSplatProjector::Internals
{
  vtkNew<vtkSplineWaveletPyramid> Pyramid;
  // Line summaries of the levels of the pyramid output of time LinesTime (one pass each).
  std::map<int, wsplat::LineSummary> Lines;
  vtkMTimeType LinesTime = 0;
  // The error model of that pyramid (LastPredictedError), and what it was built for.
  wsplat::ErrorModel Model;
  std::vector<double> ModelKey;
  /// The model of pyramid `p` (output time `built`) in the lattice `geom`, with at least levels + 1
  /// levels: rebuilt only when one of them changes.
  const wsplat::ErrorModel& ModelFor(vtkSplineWaveletPyramid* p, vtkMTimeType built, const wsplat::VolumeGeometry& geom,
    int degree, int level)
  {
    std::vector<double> key = { static_cast<double>(built), static_cast<double>(degree) };
    for (int c = 0; c < 3; ++c)
    {
      key.push_back(geom.Spacing[c]);
      for (int r = 0; r < 3; ++r)
        key.push_back(geom.Direction[c][r]);
    }
    if (key != this->ModelKey || this->Model.Levels() <= level)
    {
      this->Model.Build(wsplat::ErrorModelLevels(p, level + 1), geom, degree, wsplat::SMPParallelFor());
      this->ModelKey = key;
    }
    return this->Model;
  }
};

vtkWaveletSplatProjector::vtkWaveletSplatProjector()
  : Internal(new Internals)
{
  // The pyramid build reports progress as this filter's own.
  wsplat::RelayProgress(this->Internal->Pyramid, this);
}

vtkWaveletSplatProjector::~vtkWaveletSplatProjector()
{
  delete this->Internal;
}

void vtkWaveletSplatProjector::SetSize(int n)
{
  n = std::max(1, std::min(16384, n));
  this->SetDetectorSize(n, n);
}

void vtkWaveletSplatProjector::SetPixelSize(double p)
{
  p = std::max(0.0, p);
  this->SetPixelSpacing(p, p);
}

vtkSplineWaveletPyramid* vtkWaveletSplatProjector::GetPyramidFilter()
{
  return this->Internal->Pyramid;
}

int vtkWaveletSplatProjector::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkMultiBlockDataSet");
  return 1;
}

int vtkWaveletSplatProjector::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* out = outputVector->GetInformationObject(0);
  const int ext[6] = { 0, this->DetectorSize[0] - 1, 0, this->DetectorSize[1] - 1, 0, 0 };
  out->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), ext, 6);
  vtkDataObject::SetPointDataActiveScalarInfo(out, VTK_FLOAT, 1);
  return 1;
}

int vtkWaveletSplatProjector::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector*)
{
  vtkInformation* in = inputVector[0]->GetInformationObject(0);
  if (in && in->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
      in->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()), 6);
  }
  return 1;
}

int vtkWaveletSplatProjector::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  vtkDataObject* input = vtkDataObject::GetData(inputVector[0]);
  this->LastLevel = -1;
  if (!input)
  {
    vtkErrorMacro("No input.");
    return 0;
  }
  const std::string bad = wsplat::ProjectorParameterError(this);
  if (!bad.empty())
  {
    vtkErrorMacro(<< bad);
    return 0;
  }
  // The pyramid: built from an image (every level, so that a new level needs no rebuild), or a
  // pyramid input passed through; the pipeline re-executes it only when the input changes.
  vtkSplineWaveletPyramid* p = this->Internal->Pyramid;
  if (p->GetInputDataObject(0, 0) != input)
  {
    p->SetInputData(input);
  }
  p->SetSplineDegree(this->SplineDegree);
  p->SetHounsfieldInput(this->HounsfieldInput);
  p->SetMuWater(this->MuWater);
  const vtkMTimeType before = p->GetOutputDataObject(0) ? p->GetOutputDataObject(0)->GetMTime() : 0;
  p->Update();
  if (p->GetNumberOfOutputLevels() == 0)
  {
    vtkErrorMacro("The spline pyramid of the input could not be built (see the error above).");
    return 0;
  }
  if (!this->HounsfieldInput && !this->HounsfieldWarned && wsplat::LooksLikeHounsfield(p->GetInputMinimum()))
  {
    this->HounsfieldWarned = true;
    vtkWarningMacro("The input reaches " << p->GetInputMinimum()
                                         << ", which looks like air in Hounsfield units: its negative values subtract "
                                            "from the line integrals. HounsfieldInputOn() integrates the attenuation "
                                            "mu = MuWater (1 + HU / 1000), as wsplat render --hu.");
  }
  const vtkMTimeType built = p->GetOutputDataObject(0)->GetMTime();
  this->LastPyramidSeconds = built != before ? p->GetLastBuildSeconds() : 0.0;
  const int levels = p->GetNumberOfOutputLevels();
  if (this->Level >= levels)
  {
    vtkErrorMacro("Level " << this->Level << " does not exist: this volume has levels 0.." << levels - 1 << ".");
    return 0;
  }
  wsplat::LevelView view0, view;
  wsplat::VolumeGeometry geom, unused;
  if (!wsplat::LevelFromImage(p->GetLevelImage(0), view0, geom) ||
    !wsplat::LevelFromImage(p->GetLevelImage(this->Level), view, unused))
  {
    vtkErrorMacro("Unexpected pyramid output.");
    return 0;
  }
  // The screen and options of `wsplat render` (RequestScreen and RenderDensePose at a fixed level).
  wsplat::Screen screen;
  try
  {
    screen = wsplat::ProjectorScreen(this, geom, view0.Size);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("Bad view: " << e.what());
    return 0;
  }
  wsplat::RenderOptions opt = wsplat::ProjectorOptions(this);
  if (opt.SkipFraction > 0)
  {
    Internals& I = *this->Internal;
    if (I.LinesTime != built)
    {
      I.Lines.clear();
      I.LinesTime = built;
    }
    auto it = I.Lines.find(this->Level);
    if (it == I.Lines.end())
    {
      it = I.Lines.emplace(this->Level, wsplat::SummarizeLines(view, opt.Parallel)).first;
    }
    view.Lines = &it->second;
  }
  // The predicted error: the error model's e(j, h) (wsplatErrorModel.h), also the automatic skip's
  // budget, as `wsplat render --level J` reports and uses it.
  double modelled = -1;
  try
  {
    modelled = this->Internal->ModelFor(p, built, geom, this->SplineDegree, this->Level)
                 .Predict(this->Level, screen, opt.GridDegree, opt.Step, opt.Parallel);
  }
  catch (const std::exception& e)
  {
    vtkWarningMacro("No error model for this pyramid (" << e.what() << "); LastPredictedError is the per-level estimate.");
  }
  opt.SkipBudget = modelled > 0 ? modelled : 0.0; // 0: the renderer's own estimate
  opt.LevelError = p->GetTruncationError(this->Level);
  opt.DetailRatio = p->GetDetailRatio(this->Level);
  wsplat::RenderResult r;
  try
  {
    wsplat::SplatRenderer renderer;
    r = renderer.Render(view, this->Level, geom, screen, opt);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("Render failed: " << e.what());
    return 0;
  }
  const std::array<double, 2> du = wsplat::ProjectorDetectorPixel(wsplat::ProjectorOwnView(this), screen);
  output->SetExtent(0, r.Width - 1, 0, r.Height - 1, 0, 0);
  output->SetSpacing(du[0], du[1], 1);
  output->SetOrigin(-0.5 * (r.Width - 1) * du[0], -0.5 * (r.Height - 1) * du[1], 0);
  vtkNew<vtkFloatArray> a;
  a->SetName("LineIntegral");
  a->SetNumberOfTuples(static_cast<vtkIdType>(r.Image.size()));
  std::copy(r.Image.begin(), r.Image.end(), a->GetPointer(0));
  output->GetPointData()->SetScalars(a);
  this->LastLevel = this->Level;
  this->LastPredictedError = modelled >= 0 ? modelled : p->PredictError(this->Level, r.PredictedError);
  this->LastFrameSeconds = r.TablesSeconds + r.SplatSeconds + r.FiltersSeconds;
  return 1;
}

void vtkWaveletSplatProjector::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Direction: " << this->Direction[0] << ", " << this->Direction[1] << ", " << this->Direction[2] << "\n";
  os << indent << "ViewUp: " << this->ViewUp[0] << ", " << this->ViewUp[1] << ", " << this->ViewUp[2] << "\n";
  os << indent << "DetectorSize: " << this->DetectorSize[0] << ", " << this->DetectorSize[1] << "\n";
  os << indent << "PixelSpacing: " << this->PixelSpacing[0] << ", " << this->PixelSpacing[1] << "\n";
  os << indent << "CameraDistance: " << this->CameraDistance << "\n";
  os << indent << "ViewAngle: " << this->ViewAngle << "\n";
  os << indent << "SourceToDetectorDistance: " << this->SourceToDetectorDistance << "\n";
  os << indent << "UseIsocenter: " << this->UseIsocenter << " (" << this->Isocenter[0] << ", " << this->Isocenter[1]
     << ", " << this->Isocenter[2] << ")\n";
  os << indent << "UsePrincipalPoint: " << this->UsePrincipalPoint << " (" << this->PrincipalPoint[0] << ", "
     << this->PrincipalPoint[1] << ")\n";
  os << indent << "UseProjectionMatrix: " << this->UseProjectionMatrix << "\n";
  os << indent << "Level: " << this->Level << "\n";
  os << indent << "Step: " << this->Step << "\n";
  os << indent << "GridDegree: " << this->GridDegree << "\n";
  os << indent << "SplineDegree: " << this->SplineDegree << "\n";
  os << indent << "SkipFraction: " << this->SkipFraction << "\n";
  os << indent << "HounsfieldInput: " << this->HounsfieldInput << " MuWater: " << this->MuWater << "\n";
}
