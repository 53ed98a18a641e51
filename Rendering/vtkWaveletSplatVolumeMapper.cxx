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
#include "wsplatBudget.h"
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

using wsplat::detail::Collective;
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

double* vtkWaveletSplatVolumeMapper::GetBounds()
{
  if (!this->IsParallel() && this->GetNumberOfInputConnections(0) > 0)
  {
    this->UpdateInput();
    vtkDataObject* in = this->GetInputDataObject(0, 0);
    if (vtkSplineWaveletPyramid::IsPyramid(in))
    {
      // A pyramid input: the bounds of its samples (level 0's lattice).
      this->UpdatePyramid(nullptr, true);
      if (vtkImageData* a0 = this->Internal->Pyramid->GetLevelImage(0))
      {
        a0->GetBounds(this->Bounds);
        return this->Bounds;
      }
    }
    else if (auto* blocks = vtkCompositeDataSet::SafeDownCast(in))
    {
      blocks->GetBounds(this->Bounds);
      return this->Bounds;
    }
  }
  if (!this->IsParallel())
  {
    return this->Superclass::GetBounds();
  }
  Internals& I = *this->Internal;
  const bool blocks = vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0)) != nullptr;
  if (I.AgreedBoundsValid && (this->HasDeliveredWholeExtent() || blocks))
  {
    // Delivered pieces or image blocks: the whole volume, as the last PrepareFrame agreed it over
    // the processes (with the splats' reach when asked: IceT crops the drawing process's image).
    const double* b = this->BoundsIncludeSplatReach ? I.ReachBounds : I.Bounds;
    std::copy(b, b + 6, this->Bounds);
    return this->Bounds;
  }
  if (this->HasDeliveredWholeExtent())
  {
    // Before the first frame: the local guess.
    vtkNew<vtkImageData> frame;
    if (auto* in = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0)))
    {
      frame->CopyStructure(in);
    }
    frame->SetExtent(this->DeliveredWholeExtent);
    frame->GetBounds(this->Bounds);
    return this->Bounds;
  }
  // The whole extent placed by the pipeline's origin, spacing and direction.
  vtkMath::UninitializeBounds(I.Bounds);
  vtkAlgorithm* producer = this->GetInputAlgorithm();
  vtkInformation* info = this->GetInputInformation();
  if (producer && info)
  {
    producer->UpdateInformation();
    if (info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
    {
      vtkNew<vtkImageData> frame;
      frame->SetExtent(info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()));
      if (info->Has(vtkDataObject::ORIGIN()))
        frame->SetOrigin(info->Get(vtkDataObject::ORIGIN()));
      if (info->Has(vtkDataObject::SPACING()))
        frame->SetSpacing(info->Get(vtkDataObject::SPACING()));
      if (info->Has(vtkDataObject::DIRECTION()))
        frame->SetDirectionMatrix(info->Get(vtkDataObject::DIRECTION()));
      frame->GetBounds(I.Bounds);
    }
  }
  std::copy(I.Bounds, I.Bounds + 6, this->Bounds);
  return this->Bounds;
}

bool vtkWaveletSplatVolumeMapper::UpdateInput()
{
  Internals& I = *this->Internal;
  int algPort = 0;
  vtkAlgorithm* producer = this->GetNumberOfInputConnections(0) ? this->GetInputAlgorithm(0, 0, algPort) : nullptr;
  if (!this->IsParallel())
  {
    if (producer)
    {
      producer->Update(algPort);
    }
    if (vtkSplineWaveletPyramid::IsPyramid(this->GetInputDataObject(0, 0)))
    {
      // A pyramid (reader -> vtkSplineWaveletPyramid -> mapper), rendered by UpdatePyramid's pass
      // through: this process owns every slice of its level-0 lattice.
      auto* mb = vtkMultiBlockDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
      int slices = 0;
      for (unsigned int b = 0; b < mb->GetNumberOfBlocks(); ++b)
      {
        vtkInformation* md = mb->HasMetaData(b) ? mb->GetMetaData(b) : nullptr;
        auto* img = vtkImageData::SafeDownCast(mb->GetBlock(b));
        if (img && md && md->Has(vtkCompositeDataSet::NAME()) && std::string("approx_0") == md->Get(vtkCompositeDataSet::NAME()))
        {
          slices = img->GetDimensions()[2];
          img->GetExtent(I.PieceExtent);
          img->GetExtent(I.WholeExtent);
        }
      }
      I.Slab = wsplat::SlabPiece();
      I.Slab.OwnedEnd = slices;
      I.Slab.ReadEnd = slices - 1;
      I.Slab.Last = true;
      std::copy(I.PieceExtent, I.PieceExtent + 6, this->LastPieceExtent);
      return slices > 0;
    }
    if (vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0)))
    {
      return true; // image blocks: rendered by RenderBlocks
    }
    vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
    if (input)
    {
      input->GetExtent(I.PieceExtent);
      input->GetExtent(I.WholeExtent);
      I.Slab = wsplat::SlabPiece();
      I.Slab.OwnedEnd = std::max(0, I.PieceExtent[5] - I.PieceExtent[4] + 1);
      I.Slab.ReadEnd = I.Slab.OwnedEnd - 1;
      I.Slab.Last = true;
    }
    std::copy(I.PieceExtent, I.PieceExtent + 6, this->LastPieceExtent);
    return input != nullptr;
  }
  if (this->HasDeliveredWholeExtent())
  {
    return this->UpdateDeliveredInput(producer, algPort);
  }
  // Parallel: request this process's slab (owned slices plus ghosts) of the whole extent.
  vtkInformation* info = this->GetInputInformation();
  if (!producer || !info)
  {
    return false;
  }
  producer->UpdateInformation();
  if (vtkSplineWaveletPyramid::IsPyramid(this->GetInputDataObject(0, 0)))
  {
    vtkErrorMacro("A pyramid input is rendered by one process only; use a vtkImageData producer in a "
                  "parallel pipeline.");
    return false;
  }
  if (vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0)))
  {
    producer->Update(algPort); // image blocks: PrepareFrame renders them on one process
    return true;
  }
  if (!info->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    vtkErrorMacro("The input has no whole extent: a parallel render needs an image producer.");
    return false;
  }
  info->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), I.WholeExtent);
  const int* w = I.WholeExtent;
  if (w[1] < w[0] || w[3] < w[2] || w[5] < w[4])
  {
    vtkErrorMacro("The input's whole extent is empty.");
    return false;
  }
  I.Slab = wsplat::SlabForRank(w[5] - w[4] + 1, this->Controller->GetLocalProcessId(),
    this->Controller->GetNumberOfProcesses(), this->ParallelCoarsestLevel);
  int ext[6] = { 0, -1, 0, -1, 0, -1 };
  if (!I.Slab.Empty())
  {
    const int e[6] = { w[0], w[1], w[2], w[3], w[4] + I.Slab.ReadBegin, w[4] + I.Slab.ReadEnd };
    std::copy(e, e + 6, ext);
  }
  vtkNew<vtkInformationVector> requests;
  requests->SetNumberOfInformationObjects(algPort + 1);
  requests->GetInformationObject(algPort)->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), ext, 6);
  producer->Update(algPort, requests);
  std::copy(ext, ext + 6, I.PieceExtent);
  std::copy(ext, ext + 6, this->LastPieceExtent);
  if (I.Slab.Empty())
  {
    return true;
  }
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!input)
  {
    return false;
  }
  // A producer may give more than asked (a trivial producer gives everything): use what came,
  // provided it covers the slab and keeps the alignment.
  int got[6];
  input->GetExtent(got);
  if (got[0] != w[0] || got[1] != w[1] || got[2] != w[2] || got[3] != w[3] || got[4] > ext[4] || got[5] < ext[5] ||
    (got[4] - w[4]) % (1 << this->ParallelCoarsestLevel) != 0)
  {
    vtkErrorMacro("The producer returned extent [" << got[0] << ", " << got[1] << ", " << got[2] << ", " << got[3]
                                                   << ", " << got[4] << ", " << got[5] << "] for the request ["
                                                   << ext[0] << ", " << ext[1] << ", " << ext[2] << ", " << ext[3]
                                                   << ", " << ext[4] << ", " << ext[5] << "].");
    return false;
  }
  I.Slab.ReadBegin = got[4] - w[4];
  I.Slab.ReadEnd = got[5] - w[4];
  std::copy(got, got + 6, I.PieceExtent);
  std::copy(got, got + 6, this->LastPieceExtent);
  return true;
}

vtkDataSet* vtkWaveletSplatVolumeMapper::GetInput()
{
  vtkDataObject* in = this->GetNumberOfInputConnections(0) ? this->GetInputDataObject(0, 0) : nullptr;
  auto* blocks = vtkCompositeDataSet::SafeDownCast(in);
  if (!blocks || vtkSplineWaveletPyramid::IsPyramid(blocks))
  {
    return vtkDataSet::SafeDownCast(in);
  }
  // Image blocks: the first block with samples (ParaView's vtkPVLODVolume draws a volume only
  // when its mapper's input has scalars).
  auto iter = vtk::TakeSmartPointer(blocks->NewIterator());
  for (iter->InitTraversal(); !iter->IsDoneWithTraversal(); iter->GoToNextItem())
  {
    auto* block = vtkDataSet::SafeDownCast(iter->GetCurrentDataObject());
    if (block && block->GetNumberOfPoints() > 0 && block->GetPointData()->GetScalars())
    {
      return block;
    }
  }
  return nullptr;
}

bool vtkWaveletSplatVolumeMapper::HasDeliveredWholeExtent() const
{
  const int* w = this->DeliveredWholeExtent;
  return w[0] <= w[1] && w[2] <= w[3] && w[4] <= w[5];
}

void vtkWaveletSplatVolumeMapper::ComputePieceExtent(const int whole[6], int piece[6])
{
  const int empty[6] = { 0, -1, 0, -1, 0, -1 };
  std::copy(empty, empty + 6, piece);
  if (whole[1] < whole[0] || whole[3] < whole[2] || whole[5] < whole[4])
  {
    return;
  }
  if (!this->IsParallel())
  {
    std::copy(whole, whole + 6, piece);
    return;
  }
  const wsplat::SlabPiece slab = wsplat::SlabForRank(whole[5] - whole[4] + 1, this->Controller->GetLocalProcessId(),
    this->Controller->GetNumberOfProcesses(), this->ParallelCoarsestLevel);
  if (!slab.Empty())
  {
    const int e[6] = { whole[0], whole[1], whole[2], whole[3], whole[4] + slab.ReadBegin, whole[4] + slab.ReadEnd };
    std::copy(e, e + 6, piece);
  }
}

bool vtkWaveletSplatVolumeMapper::UpdateDeliveredInput(vtkAlgorithm* producer, int port)
{
  // The pipeline has delivered this process's piece (ComputePieceExtent): use it as it came,
  // provided it covers the slab and keeps the alignment; AgreeOnDeliveredSlabs settles the rest.
  Internals& I = *this->Internal;
  if (producer)
  {
    producer->Update(port);
  }
  std::copy(this->DeliveredWholeExtent, this->DeliveredWholeExtent + 6, I.WholeExtent);
  const int* w = I.WholeExtent;
  I.Slab = wsplat::SlabForRank(w[5] - w[4] + 1, this->Controller->GetLocalProcessId(),
    this->Controller->GetNumberOfProcesses(), this->ParallelCoarsestLevel);
  I.HoldsWhole = false;
  I.AgreedBoundsValid = false;
  I.DeliveryProblem.clear();
  const int none[6] = { 0, -1, 0, -1, 0, -1 };
  std::copy(none, none + 6, I.PieceExtent);
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  int got[6] = { 0, -1, 0, -1, 0, -1 };
  if (input && input->GetNumberOfPoints() > 0 && input->GetPointData()->GetScalars())
  {
    input->GetExtent(got);
    std::copy(got, got + 6, I.PieceExtent);
    I.HoldsWhole = std::equal(got, got + 6, w);
  }
  std::copy(I.PieceExtent, I.PieceExtent + 6, this->LastPieceExtent);
  if (I.Slab.Empty())
  {
    return true;
  }
  const int readBegin = w[4] + I.Slab.ReadBegin, readEnd = w[4] + I.Slab.ReadEnd;
  if (got[0] != w[0] || got[1] != w[1] || got[2] != w[2] || got[3] != w[3] || got[4] > readBegin || got[5] < readEnd ||
    (got[4] - w[4]) % (1 << this->ParallelCoarsestLevel) != 0)
  {
    std::ostringstream why;
    why << "the pipeline delivered extent [" << got[0] << ", " << got[1] << ", " << got[2] << ", " << got[3] << ", "
        << got[4] << ", " << got[5] << "] to this process, which needs slices " << readBegin << " to " << readEnd
        << " of the whole extent";
    I.DeliveryProblem = why.str();
    return false;
  }
  I.Slab.ReadBegin = got[4] - w[4];
  I.Slab.ReadEnd = got[5] - w[4];
  return true;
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
    return 1; // image blocks: level 0 only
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
  auto run = [&](vtkDataObject* source, const char* failure) {
    if (p->GetInputDataObject(0, 0) != source)
    {
      p->SetInputData(source);
    }
    p->SetSplineDegree(this->SplineDegree);
    p->Update();
    if (p->GetNumberOfOutputLevels() == 0)
    {
      vtkErrorMacro(<< failure << " (see the error above).");
      return false;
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
    return run(in, "The input pyramid could not be used");
  }
  vtkImageData* input = vtkImageData::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!input || input->GetNumberOfPoints() == 0 || !input->GetPointData()->GetScalars())
  {
    vtkErrorMacro("No input image with point scalars to render.");
    return false;
  }
  vtkImageData* source = input;
  if (this->PreClassify && vol && vol->GetProperty())
  {
    vtkPiecewiseFunction* opacity = vol->GetProperty()->GetScalarOpacity();
    Internals& I = *this->Internal;
    if (I.ClassifiedInput != input || I.ClassifiedInputTime != input->GetMTime() ||
      I.ClassifiedTFTime != opacity->GetMTime())
    {
      vtkDataArray* s = input->GetPointData()->GetScalars();
      I.Classified->CopyStructure(input);
      vtkNew<vtkFloatArray> out;
      out->SetName("ClassifiedScalars");
      out->SetNumberOfTuples(s->GetNumberOfTuples());
      for (vtkIdType i = 0; i < s->GetNumberOfTuples(); ++i)
      {
        const double v = s->GetComponent(i, 0);
        out->SetValue(i, static_cast<float>(opacity->GetValue(v) * v));
      }
      I.Classified->GetPointData()->SetScalars(out);
      I.ClassifiedInput = input;
      I.ClassifiedInputTime = input->GetMTime();
      I.ClassifiedTFTime = opacity->GetMTime();
    }
    source = I.Classified;
  }
  return run(source, "The spline pyramid of the input could not be built");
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
  if (all.Active() && !this->HasDeliveredWholeExtent())
  {
    int port = 0;
    vtkAlgorithm* producer = this->GetNumberOfInputConnections(0) ? this->GetInputAlgorithm(0, 0, port) : nullptr;
    auto* data = vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
    if (producer && data && !vtkSplineWaveletPyramid::IsPyramid(data))
    {
      producer->Update(port);
      if (auto* blocks = vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0)))
      {
        const bool ok = this->PrepareBlocksInParallel(ren, vol, blocks, all);
        timer->StopTimer();
        I.FramePrepareSeconds = timer->GetElapsedTime();
        return ok;
      }
    }
  }
  bool built = false;
  if (all.Active())
  {
    bool got = this->UpdateInput();
    if (this->HasDeliveredWholeExtent())
    {
      got = I.AgreeOnDeliveredSlabs(this, all, got);
    }
    built = got && this->UpdatePyramid(vol, true);
    if (!got)
    {
      vtkErrorMacro("No input image with point scalars to render.");
    }
  }
  else
  {
    built = this->UpdatePyramid(vol, inputUpdated);
  }
  if (!all.All(built))
  {
    if (built)
    {
      vtkErrorMacro("Another process could not prepare its piece (see its error); frame skipped.");
    }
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
    bool ok = true;
    if (!empty && view.Size[2] > 0)
    {
      try
      {
        r = I.Engine.Render(view, level, ownedGeom, screen, opt);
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
      I.LastKey.clear();
      return false;
    }
    if (all.Active())
    {
      I.SumOverProcesses(all, r);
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
  I.Frame = r;
  I.FrameScreen = screen;
  I.KeepProjection(r, screen);
  I.FramePending = true;
  I.FramePrepared = true;

  timer->StopTimer();
  I.FramePrepareSeconds = timer->GetElapsedTime();
  this->TimeToDraw = I.FramePrepareSeconds;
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
  if (I.BudgetChoiceUsed && I.Choice.Level == level)
  {
    // The error model's e(j, h) of the budget decision: the one predicted error (wsplatBudget.h).
    this->LastPredictedError = I.Choice.PredictedError;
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
  return true;
}

bool vtkWaveletSplatVolumeMapper::PrepareBlocks(vtkRenderer* ren, vtkVolume* vol, vtkCompositeDataSet* blocks)
{
  Internals& I = *this->Internal;
  if (this->PreClassify)
  {
    vtkWarningMacro("PreClassify is not applied to image-block input; rendering the plain line integral.");
  }
  if (I.BricksInput != blocks || I.BricksTime != blocks->GetMTime() || I.BricksDegree != this->SplineDegree)
  {
    // Level-0 coefficients near the blocks' samples, in bricks (wsplatBricks.h), once per input.
    I.Bricks.clear();
    I.BrickViews.clear();
    I.BrickLines.clear();
    I.BricksInput = nullptr;
    std::string error;
    if (!I.BlockSamples.Set(blocks, error))
    {
      vtkErrorMacro("Cannot render the image blocks: " << error << ".");
      return false;
    }
    wsplat::BrickOptions bo;
    bo.Degree = this->SplineDegree;
    bo.Parallel = wsplat::SMPParallelFor();
    try
    {
      I.Bricks = wsplat::BuildBricks(I.BlockSamples.Samples(), bo, &I.BrickInfo);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro("Cannot build the coefficient bricks: " << e.what());
      return false;
    }
    // Line summaries: the threshold of SkipBelow, and empty lines passed over unread.
    I.BrickLines = wsplat::SummarizeBricks(I.Bricks, bo.Parallel);
    I.BrickViews = wsplat::BrickBlocks(I.Bricks, &I.BrickLines);
    I.BricksMaxAbs = 0;
    for (const auto& l : I.BrickLines)
      for (float m : l.MaxAbs)
        I.BricksMaxAbs = std::max(I.BricksMaxAbs, static_cast<double>(m));
    I.BricksInput = blocks;
    I.BricksTime = blocks->GetMTime();
    I.BricksDegree = this->SplineDegree;
    I.LastKey.clear();
  }
  if (I.BrickViews.empty())
  {
    return false; // nothing near any sample: an empty picture
  }
  wsplat::Screen screen;
  if (!I.MakeScreen(this, ren, vol, Collective(), screen))
  {
    return false;
  }
  const wsplat::VolumeGeometry geom = wsplat::TransformGeometry(I.BlockSamples.GetGeometry(), vol->GetMatrix());
  vtkRenderWindow* win = ren->GetRenderWindow();
  const bool interactive = (win ? win->GetDesiredUpdateRate() : 0.0) >= this->InteractiveUpdateRate;
  wsplat::RenderOptions opt = I.Options(this, vol, interactive);
  // No coarse levels here: while the user drags, skip more instead (|c| <= 1e-4 max|c|, whose
  // bound on the relative L1 error is reported in LastSkipErrorBound).
  const double skip = interactive && this->InteractiveAdjustLevel ? std::max(this->SkipBelow, 1e-4) : this->SkipBelow;
  opt.SkipBelow = skip * I.BricksMaxAbs;
  opt.SkipFraction = this->SkipFraction; // level 0 only: the budget is the grid's predicted error
  const std::vector<double> key = FrameKey(0, screen, opt, this->Method, blocks->GetMTime(), geom);
  wsplat::RenderResult r;
  this->LastFrameReused = key == I.LastKey;
  if (this->LastFrameReused)
  {
    r = I.LastResult;
  }
  else
  {
    try
    {
      r = I.Engine.Render(I.BrickViews, 0, geom, screen, opt);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro("Splatting failed: " << e.what());
      return false;
    }
    I.LastKey = key;
    I.LastResult = r;
  }
  this->SetStageTimes(this->LastFrameReused || r.TableReused ? 0.0 : r.TablesSeconds,
    this->LastFrameReused ? 0.0 : r.SplatSeconds, this->LastFrameReused ? 0.0 : r.FiltersSeconds, 0.0);
  I.Frame = r;
  I.FrameScreen = screen;
  I.KeepProjection(r, screen);
  this->LastLevel = 0;
  this->LastStep = this->Method == FULL_RESOLUTION ? 0.0 : opt.Step;
  this->LastGridDegree = r.GridDegree;
  this->LastSplatError = r.PredictedError;
  this->LastPredictedError = this->Method == FULL_RESOLUTION ? 0.0 : r.PredictedError;
  this->LastInteractive = interactive;
  this->LastSkipErrorBound = r.SkipErrorBound();
  this->LastSkipThreshold = r.SkipThreshold;
  this->LastSkipL2Bound = r.SkipL2Bound;
  return true;
}

bool vtkWaveletSplatVolumeMapper::PrepareBlocksInParallel(
  vtkRenderer* ren, vtkVolume* vol, vtkCompositeDataSet* blocks, const Collective& all)
{
  // Image blocks in a parallel pipeline: a reader of blocks gives them to one process (piece 0)
  // and nothing to the others, so the lowest process holding blocks renders them all and the
  // others add zero images to the sum.
  Internals& I = *this->Internal;
  I.AgreedBoundsValid = false;
  const int rank = this->Controller->GetLocalProcessId();
  const int alone = all.Min(blocks->GetNumberOfPoints() > 0 ? rank : INT_MAX);
  if (alone == INT_MAX)
  {
    return false; // no process holds a sample: nothing to draw
  }
  bool ok = true;
  double box[6] = { 1, -1, 1, -1, 1, -1 };
  if (rank == alone)
  {
    ok = this->PrepareBlocks(ren, vol, blocks);
    blocks->GetBounds(box);
  }
  else
  {
    ok = I.MakeScreen(this, ren, vol, Collective(), I.FrameScreen);
    I.Frame = wsplat::RenderResult();
    I.Frame.Width = I.FrameScreen.Width;
    I.Frame.Height = I.FrameScreen.Height;
    I.Frame.Image.assign(static_cast<std::size_t>(I.Frame.Width) * I.Frame.Height, 0.0f);
  }
  if (!all.All(ok))
  {
    if (ok)
    {
      vtkErrorMacro("Another process could not render its image blocks (see its error); frame skipped.");
    }
    return false;
  }
  I.SumOverProcesses(all, I.Frame);
  // The blocks' box grown by the reach of level-0 splats (the basis function's and the grid's).
  double spacing = 0;
  if (rank == alone)
  {
    const glm::dvec3 s = I.BlockSamples.GetGeometry().Spacing;
    spacing = std::max({ std::fabs(s.x), std::fabs(s.y), std::fabs(s.z) });
  }
  I.AgreeOnBox(all, box, (0.5 * (this->SplineDegree + this->GridDegree + 2) * this->Step + 1.0) * spacing);
  I.KeepProjection(I.Frame, I.FrameScreen);
  I.FramePending = true;
  I.FramePrepared = true;
  return true;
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
  os << indent << "LastLevel: " << this->LastLevel << " LastPredictedError: " << this->LastPredictedError
     << " LastFrameSeconds: " << this->LastFrameSeconds << "\n";
}
