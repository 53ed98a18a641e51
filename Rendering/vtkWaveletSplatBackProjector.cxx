// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatBackProjector.h"

#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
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
#include <vector>

vtkStandardNewMacro(vtkWaveletSplatBackProjector);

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
  int dims[3];
  input->GetDimensions(dims);
  if (dims[0] != this->Size || dims[1] != this->Size || dims[2] != 1 || y->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("The input must be a " << this->Size << " x " << this->Size << " x 1 image of one component (the "
                                         << "projector's Size), not " << dims[0] << " x " << dims[1] << " x " << dims[2]
                                         << " with " << y->GetNumberOfComponents() << ".");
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
  const std::string bad = wsplat::ProjectorParameterError(this);
  if (!bad.empty())
  {
    vtkErrorMacro(<< bad);
    return 0;
  }
  const wsplat::pyramid::Dims size{ { static_cast<std::size_t>(this->VolumeDimensions[0]),
    static_cast<std::size_t>(this->VolumeDimensions[1]), static_cast<std::size_t>(this->VolumeDimensions[2]) } };
  std::vector<double> image(static_cast<std::size_t>(this->Size) * this->Size);
  for (std::size_t i = 0; i < image.size(); ++i)
  {
    image[i] = y->GetComponent(static_cast<vtkIdType>(i), 0);
    if (!std::isfinite(image[i]))
    {
      vtkErrorMacro("The input image holds NaN or Inf.");
      return 0;
    }
  }
  std::vector<double> samples;
  try
  {
    // The level's lattice (the pyramid's, without building it) and the volume's geometry.
    const wsplat::pyramid::Level<double> shape = wsplat::pyramid::LevelShape(size, this->SplineDegree, this->Level);
    wsplat::LevelView view;
    for (int a = 0; a < 3; ++a)
    {
      view.Size[a] = shape.Size[a];
      view.First[a] = shape.First[a];
      view.Log2Step[a] = shape.Log2Step[a];
      view.Fraction[a] = shape.Fraction[a].data();
    }
    wsplat::VolumeGeometry geom;
    geom.Origin = glm::dvec3(this->VolumeOrigin[0], this->VolumeOrigin[1], this->VolumeOrigin[2]);
    geom.Spacing = glm::dvec3(this->VolumeSpacing[0], this->VolumeSpacing[1], this->VolumeSpacing[2]);
    const wsplat::Screen screen = wsplat::ProjectorScreen(this, geom, size);
    wsplat::RenderOptions opt = wsplat::ProjectorOptions(this);
    opt.SkipFraction = 0.0;
    this->UpdateProgress(0.1);
    wsplat::SplatRenderer renderer;
    const std::vector<double> w = renderer.Adjoint(view, this->Level, geom, screen, opt, image.data());
    this->UpdateProgress(0.6);
    samples = wsplat::pyramid::LevelAdjoint(w, size, this->SplineDegree, this->Level, opt.Parallel);
  }
  catch (const std::bad_alloc&)
  {
    vtkErrorMacro("Out of memory computing the adjoint.");
    return 0;
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("Adjoint failed: " << e.what());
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
}
