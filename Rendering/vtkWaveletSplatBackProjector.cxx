// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatBackProjector.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "vtkWaveletSplatProjectorView.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkWaveletSplatBackProjector);

struct vtkWaveletSplatBackProjector::ViewList
{
  std::vector<wsplat::ProjectorView> List;
};

vtkWaveletSplatBackProjector::vtkWaveletSplatBackProjector()
  : Views(new ViewList)
{
}

vtkWaveletSplatBackProjector::~vtkWaveletSplatBackProjector()
{
  delete this->Views;
}

int vtkWaveletSplatBackProjector::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkWaveletSplatBackProjector::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkInformation* out = outputVector->GetInformationObject(0);
  const int ext[6] = { 0, std::max(1, this->VolumeDimensions[0]) - 1, 0, std::max(1, this->VolumeDimensions[1]) - 1, 0,
    std::max(1, this->VolumeDimensions[2]) - 1 };
  out->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), ext, 6);
  out->Set(vtkDataObject::SPACING(), this->VolumeSpacing, 3);
  out->Set(vtkDataObject::ORIGIN(), this->VolumeOrigin, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(out, VTK_DOUBLE, 1);
  return 1;
}

void vtkWaveletSplatBackProjector::AddView(
  const double direction[3], const double viewUp[3], double cameraDistance, double viewAngle, double pixelSize)
{
  wsplat::ProjectorView v = wsplat::ProjectorOwnView(this);
  std::copy(direction, direction + 3, v.Direction);
  std::copy(viewUp, viewUp + 3, v.ViewUp);
  v.CameraDistance = cameraDistance;
  v.ViewAngle = viewAngle;
  v.PixelSpacing[0] = v.PixelSpacing[1] = pixelSize;
  v.SourceToDetectorDistance = 0;
  v.UseIsocenter = v.UsePrincipalPoint = v.UseProjectionMatrix = false;
  this->Views->List.push_back(v);
  this->Modified();
}

void vtkWaveletSplatBackProjector::AddCurrentView()
{
  this->Views->List.push_back(wsplat::ProjectorOwnView(this));
  this->Modified();
}

void vtkWaveletSplatBackProjector::RemoveAllViews()
{
  if (!this->Views->List.empty())
  {
    this->Views->List.clear();
    this->Modified();
  }
}

int vtkWaveletSplatBackProjector::GetNumberOfViews()
{
  return static_cast<int>(this->Views->List.size());
}

namespace
{
/// The views to backproject: the added ones (on the current detector size), or the inherited one
/// when none was added.
std::vector<wsplat::ProjectorView> ListViews(vtkWaveletSplatProjector* self, std::vector<wsplat::ProjectorView> views)
{
  if (views.empty())
  {
    views.push_back(wsplat::ProjectorOwnView(self));
  }
  for (wsplat::ProjectorView& v : views)
  {
    self->GetDetectorSize(v.Size);
  }
  return views;
}

/// The array's values as doubles (direct reads for float and double arrays); false on NaN or Inf.
bool CopyFiniteValues(vtkDataArray* y, std::vector<double>& out)
{
  bool finite = true;
  if (auto* d = vtkDoubleArray::FastDownCast(y))
  {
    const double* p = d->GetPointer(0);
    std::copy(p, p + out.size(), out.begin());
  }
  else if (auto* f = vtkFloatArray::FastDownCast(y))
  {
    const float* p = f->GetPointer(0);
    std::copy(p, p + out.size(), out.begin());
  }
  else
  {
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = y->GetComponent(static_cast<vtkIdType>(i), 0);
  }
  for (double v : out)
    finite = finite && std::isfinite(v);
  return finite;
}

/// Why a view cannot be used (empty when it can): the projector's clamps, stated.
std::string ViewError(const wsplat::ProjectorView& v)
{
  std::vector<double> values = { v.Direction[0], v.Direction[1], v.Direction[2], v.ViewUp[0], v.ViewUp[1],
    v.ViewUp[2], v.CameraDistance, v.ViewAngle, v.PixelSpacing[0], v.PixelSpacing[1], v.SourceToDetectorDistance,
    v.Isocenter[0], v.Isocenter[1], v.Isocenter[2], v.PrincipalPoint[0], v.PrincipalPoint[1] };
  values.insert(values.end(), v.Matrix.begin(), v.Matrix.end());
  for (double x : values)
  {
    if (!std::isfinite(x))
    {
      return "its parameters hold NaN or Inf";
    }
  }
  if (v.CameraDistance < 0 || v.PixelSpacing[0] < 0 || v.PixelSpacing[1] < 0)
  {
    return "the camera distance and the pixel size must be >= 0";
  }
  if (!(v.ViewAngle > 0 && v.ViewAngle < 170))
  {
    return "the view angle must lie in (0, 170) degrees";
  }
  return std::string();
}
} // namespace

int vtkWaveletSplatBackProjector::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  this->LastLevel = -1;
  vtkDataArray* y = input ? input->GetPointData()->GetScalars() : nullptr;
  if (!y)
  {
    vtkErrorMacro("No input image (scalars).");
    return 0;
  }
  const std::vector<wsplat::ProjectorView> views = ListViews(this, this->Views->List);
  const int K = static_cast<int>(views.size());
  int dims[3];
  input->GetDimensions(dims);
  if (dims[0] != this->DetectorSize[0] || dims[1] != this->DetectorSize[1] || dims[2] != K ||
    y->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The input must be a " << this->DetectorSize[0] << " x " << this->DetectorSize[1] << " x " << K
                                         << " image of one component (the projector's DetectorSize, one slice per view), not "
                                         << dims[0] << " x " << dims[1] << " x " << dims[2] << " with "
                                         << y->GetNumberOfComponents() << ".");
    return 0;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (this->VolumeDimensions[a] < 1 || !(this->VolumeSpacing[a] > 0) || !std::isfinite(this->VolumeSpacing[a]) ||
      !std::isfinite(this->VolumeOrigin[a]))
    {
      vtkErrorMacro("VolumeDimensions must be >= 1 and VolumeSpacing positive and finite.");
      return 0;
    }
  }
  for (int k = 0; k < K; ++k)
  {
    std::string bad = ViewError(views[k]);
    if (bad.empty())
    {
      bad = wsplat::ProjectorParameterError(this, views[k]);
    }
    if (!bad.empty())
    {
      vtkErrorMacro(<< (K > 1 ? "View " + std::to_string(k) + ": " : std::string()) << bad);
      return 0;
    }
  }
  const wsplat::pyramid::Dims size{ { static_cast<std::size_t>(this->VolumeDimensions[0]),
    static_cast<std::size_t>(this->VolumeDimensions[1]), static_cast<std::size_t>(this->VolumeDimensions[2]) } };
  const std::size_t pixels = static_cast<std::size_t>(this->DetectorSize[0]) * this->DetectorSize[1];
  std::vector<double> image(pixels * K);
  if (!CopyFiniteValues(y, image))
  {
    vtkErrorMacro("The input image holds NaN or Inf.");
    return 0;
  }
  std::vector<double> samples;
  int view = 0;
  try
  {
    // The level's lattice (the pyramid's, without building it) and the volume's geometry.
    const wsplat::pyramid::Level<double> shape = wsplat::pyramid::LevelShape(size, this->SplineDegree, this->Level);
    wsplat::LevelView level;
    for (int a = 0; a < 3; ++a)
    {
      level.Size[a] = shape.Size[a];
      level.First[a] = shape.First[a];
      level.Log2Step[a] = shape.Log2Step[a];
      level.Fraction[a] = wsplat::DomainShare(shape.Fraction[a].data(), shape.Fraction[a].size());
    }
    wsplat::VolumeGeometry geom;
    geom.Origin = glm::dvec3(this->VolumeOrigin[0], this->VolumeOrigin[1], this->VolumeOrigin[2]);
    geom.Spacing = glm::dvec3(this->VolumeSpacing[0], this->VolumeSpacing[1], this->VolumeSpacing[2]);
    wsplat::RenderOptions opt = wsplat::ProjectorOptions(this);
    opt.SkipFraction = 0.0;
    this->UpdateProgress(0.05);
    wsplat::SplatRenderer renderer;
    // sum_k A_k^T y_k = L^T sum_k S_k^T y_k: the views' splat transposes S_k^T summed on the
    // level's coefficients, the level's transpose L^T (REDUCE and prefilter) once.
    std::vector<double> w;
    for (view = 0; view < K; ++view)
    {
      const wsplat::Screen screen = wsplat::ProjectorScreen(views[view], geom, size);
      const std::vector<double> wk = renderer.Adjoint(level, this->Level, geom, screen, opt, image.data() + pixels * view);
      if (w.empty())
      {
        w = wk;
      }
      else
      {
        for (std::size_t i = 0; i < w.size(); ++i)
          w[i] += wk[i];
      }
      this->UpdateProgress(0.05 + 0.6 * (view + 1) / K);
    }
    view = -1;
    samples = wsplat::pyramid::LevelAdjoint(w, size, this->SplineDegree, this->Level, opt.Parallel);
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorMacro("Out of memory computing the adjoint.");
    return 0;
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("Adjoint failed" << (K > 1 && view >= 0 ? " (view " + std::to_string(view) + ")" : std::string())
                                   << ": " << e.what());
    return 0;
  }
  output->SetExtent(0, this->VolumeDimensions[0] - 1, 0, this->VolumeDimensions[1] - 1, 0, this->VolumeDimensions[2] - 1);
  output->SetSpacing(this->VolumeSpacing);
  output->SetOrigin(this->VolumeOrigin);
  vtkNew<vtkDoubleArray> a;
  a->SetName("Adjoint");
  a->SetNumberOfTuples(static_cast<vtkIdType>(samples.size()));
  std::copy(samples.begin(), samples.end(), a->GetPointer(0));
  output->GetPointData()->SetScalars(a);
  this->LastLevel = this->Level;
  this->UpdateProgress(1.0);
  return 1;
}

void vtkWaveletSplatBackProjector::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "VolumeDimensions: " << this->VolumeDimensions[0] << ", " << this->VolumeDimensions[1] << ", "
     << this->VolumeDimensions[2] << "\n";
  os << indent << "VolumeSpacing: " << this->VolumeSpacing[0] << ", " << this->VolumeSpacing[1] << ", "
     << this->VolumeSpacing[2] << "\n";
  os << indent << "VolumeOrigin: " << this->VolumeOrigin[0] << ", " << this->VolumeOrigin[1] << ", "
     << this->VolumeOrigin[2] << "\n";
  os << indent << "NumberOfViews: " << this->GetNumberOfViews() << "\n";
}
