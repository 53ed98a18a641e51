// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatRepresentation.h"

#include "vtkCompositeDataSet.h"
#include "vtkDataSet.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkMultiProcessController.h"
#include "vtkObjectFactory.h"
#include "vtkOutlineSource.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPVLODVolume.h"
#include "vtkPVRenderView.h"
#include "vtkRenderer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkWaveletSplatVolumeMapper.h"
#include "vtkXMLImageDataWriter.h"

#include <algorithm>

vtkStandardNewMacro(vtkWaveletSplatRepresentation);

vtkWaveletSplatRepresentation::vtkWaveletSplatRepresentation()
{
  // ParaView 5.11's image volume representation holds its mapper as a vtkVolumeMapper and only
  // talks to it through that interface (input, scalar array, cropping): ours takes its place.
  this->VolumeMapper = vtkSmartPointer<vtkWaveletSplatVolumeMapper>::New();
}

vtkWaveletSplatRepresentation::~vtkWaveletSplatRepresentation()
{
  this->SetProjectionFileName(nullptr);
}

int vtkWaveletSplatRepresentation::RequestData(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPartitionedDataSet* blocks =
    inputVector[0]->GetNumberOfInformationObjects() == 1 ? vtkPartitionedDataSet::GetData(inputVector[0], 0) : nullptr;
  if (!blocks)
  {
    return this->Superclass::RequestData(request, inputVector, outputVector);
  }
  // What the image volume representation does for an image, for image blocks (it would warn
  // that it cannot render them and leave the mapper without input).
  vtkNew<vtkPartitionedDataSet> cache;
  cache->ShallowCopy(blocks);
  this->Cache = cache.GetPointer();
  this->Actor->SetEnableLOD(0);
  this->VolumeMapper->SetInputDataObject(0, cache);
  vtkMath::UninitializeBounds(this->DataBounds);
  if (cache->GetNumberOfPoints() > 0)
  {
    cache->GetBounds(this->DataBounds);
    this->OutlineSource->SetBounds(this->DataBounds);
    this->OutlineSource->Update();
  }
  this->DataSize = cache->GetActualMemorySize();
  const int none[6] = { 0, -1, 0, -1, 0, -1 };
  std::copy(none, none + 6, this->WholeExtent);
  return this->vtkVolumeRepresentation::RequestData(request, inputVector, outputVector);
}

int vtkWaveletSplatRepresentation::RequestUpdateExtent(
  vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  if (!this->Superclass::RequestUpdateExtent(request, inputVector, outputVector))
  {
    return 0;
  }
  const int none[6] = { 0, -1, 0, -1, 0, -1 };
  std::copy(none, none + 6, this->InputWholeExtent);
  vtkWaveletSplatVolumeMapper* mapper = this->GetSplatMapper();
  vtkMultiProcessController* c = mapper->GetController();
  if (!c || c->GetNumberOfProcesses() < 2 || inputVector[0]->GetNumberOfInformationObjects() != 1)
  {
    return 1;
  }
  vtkInformation* in = inputVector[0]->GetInformationObject(0);
  vtkDataObject* data = in->Get(vtkDataObject::DATA_OBJECT());
  if (!vtkImageData::SafeDownCast(data) || !in->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    return 1; // composite or rectilinear input: ParaView's own pieces
  }
  // Image input: this rank's slab with the mapper's ghost slices, in place of ParaView's piece
  // (whose ghost cells the image volume representation would crop).
  in->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), this->InputWholeExtent);
  int piece[6];
  mapper->ComputePieceExtent(this->InputWholeExtent, piece);
  if (piece[1] < piece[0])
  {
    // A rank that owns no slice renders nothing from its input: one voxel, not an empty extent
    // (which hangs some readers, VTK 9's NIfTI reader among them).
    const int* w = this->InputWholeExtent;
    const int one[6] = { w[0], w[0], w[2], w[2], w[4], w[4] };
    std::copy(one, one + 6, piece);
  }
  // An extent request, not a piece request: the executive would translate a piece number back
  // into ParaView's own split (along any axis, without ghosts).
  in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), piece, 6);
  in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
  in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
  in->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  return 1;
}

int vtkWaveletSplatRepresentation::ProcessViewRequest(
  vtkInformationRequestKey* request_type, vtkInformation* inInfo, vtkInformation* outInfo)
{
  if (!this->Superclass::ProcessViewRequest(request_type, inInfo, outInfo))
  {
    return 0;
  }
  if (request_type == vtkPVView::REQUEST_UPDATE())
  {
    // The view gathers its geometry bounds (camera resets) from the props after this request:
    // the samples' box, not the splats' reach that IceT needs while drawing.
    this->GetSplatMapper()->SetBoundsIncludeSplatReach(false);
  }
  if (request_type != vtkPVView::REQUEST_RENDER())
  {
    return 1;
  }
  // Every rendering rank gets REQUEST_RENDER before the render window renders: the frame's
  // collective steps run here, on all of them (IceT draws only some).
  vtkWaveletSplatVolumeMapper* mapper = this->GetSplatMapper();
  vtkMultiProcessController* c = mapper->GetController();
  const bool parallel = c && c->GetNumberOfProcesses() > 1;
  auto* view = vtkPVRenderView::SafeDownCast(inInfo->Get(vtkPVView::VIEW()));
  if (!view || !this->Actor->GetVisibility() || mapper->GetNumberOfInputConnections(0) == 0)
  {
    return 1;
  }
  if (!parallel)
  {
    // The client of a pvserver holds no data (the server renders and sends the image).
    if (vtkAlgorithm* producer = mapper->GetInputAlgorithm())
    {
      producer->Update();
    }
    vtkDataObject* data = mapper->GetInputDataObject(0, 0);
    auto* image = vtkDataSet::SafeDownCast(data);
    auto* blocks = vtkCompositeDataSet::SafeDownCast(data);
    if (!data || (image && image->GetNumberOfPoints() == 0) || (blocks && blocks->GetNumberOfPoints() == 0))
    {
      return 1;
    }
  }
  // An image: the slabs requested in RequestUpdateExtent; image blocks: as they came.
  const int none[6] = { 0, -1, 0, -1, 0, -1 };
  const bool slabs = parallel && this->InputWholeExtent[0] <= this->InputWholeExtent[1];
  mapper->SetDeliveredWholeExtent(slabs ? this->InputWholeExtent : const_cast<int*>(none));
  // IceT blends the ranks' images: one of them draws the sum.
  mapper->SetDisplayProcess(parallel ? 0 : -1);
  const bool ok = mapper->PrepareFrame(view->GetRenderer(), this->Actor);
  mapper->SetBoundsIncludeSplatReach(parallel);
  if (ok && this->ProjectionFileName && *this->ProjectionFileName && (!parallel || c->GetLocalProcessId() == 0))
  {
    vtkNew<vtkXMLImageDataWriter> writer;
    writer->SetInputData(mapper->GetLastProjection());
    writer->SetFileName(this->ProjectionFileName);
    writer->Write();
  }
  return 1;
}

vtkWaveletSplatVolumeMapper* vtkWaveletSplatRepresentation::GetSplatMapper()
{
  return vtkWaveletSplatVolumeMapper::SafeDownCast(this->VolumeMapper);
}

int vtkWaveletSplatRepresentation::GetLastLevel()
{
  return this->GetSplatMapper()->GetLastLevel();
}

int vtkWaveletSplatRepresentation::GetLastInteractive()
{
  return this->GetSplatMapper()->GetLastInteractive() ? 1 : 0;
}

void vtkWaveletSplatRepresentation::SetSplatLevel(int level)
{
  this->GetSplatMapper()->SetRequestedLevel(level);
}

void vtkWaveletSplatRepresentation::SetSplatStep(double h)
{
  this->GetSplatMapper()->SetStep(h);
}

void vtkWaveletSplatRepresentation::SetGridDegree(int degree)
{
  this->GetSplatMapper()->SetGridDegree(degree);
}

void vtkWaveletSplatRepresentation::SetErrorBudget(double e)
{
  this->GetSplatMapper()->SetErrorBudget(e);
}

void vtkWaveletSplatRepresentation::SetInteractiveErrorBudget(double e)
{
  this->GetSplatMapper()->SetInteractiveErrorBudget(e);
}

void vtkWaveletSplatRepresentation::SetHounsfieldInput(int on)
{
  this->GetSplatMapper()->SetHounsfieldInput(on);
}

void vtkWaveletSplatRepresentation::SetMuWater(double w)
{
  this->GetSplatMapper()->SetMuWater(w);
}

void vtkWaveletSplatRepresentation::SetInteractiveLevel(int level)
{
  this->GetSplatMapper()->SetInteractiveLevel(level);
}

void vtkWaveletSplatRepresentation::SetExactPerspective(int exact)
{
  this->GetSplatMapper()->SetExactPerspective(exact);
}

void vtkWaveletSplatRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SplatMapper: " << this->VolumeMapper << "\n";
  os << indent << "ProjectionFileName: " << (this->ProjectionFileName ? this->ProjectionFileName : "(none)") << "\n";
}
