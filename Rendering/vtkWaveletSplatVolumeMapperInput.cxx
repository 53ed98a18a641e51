// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatVolumeMapper: its input. The serial input, the slab a parallel render asks its
// producer for, the pieces an engine delivers (ParaView), image blocks, and the bounds of each.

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

using wsplat::Collective;
using wsplat::detail::FrameKey;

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

void vtkWaveletSplatVolumeMapper::Internals::FinishBrickLevel(BrickLevel& level, int degree)
{
  // Line summaries: the threshold of SkipBelow, and empty lines passed over unread.
  level.Lines = wsplat::SummarizeBricks(level.Bricks, wsplat::SMPParallelFor());
  level.Views = wsplat::BrickBlocks(level.Bricks, &level.Lines);
  level.MaxAbs = 0;
  level.Coefficients = 0;
  for (const auto& l : level.Lines)
    for (float m : l.MaxAbs)
      level.MaxAbs = std::max(level.MaxAbs, static_cast<double>(m));
  for (const auto& b : level.Bricks)
    level.Coefficients += b.Coefficients.size();
  level.Energy = level.Bricks.empty()
    ? 0.0
    : std::ldexp(wsplat::BrickEnergy(level.Bricks, degree, wsplat::SMPParallelFor()), 3 * level.Bricks[0].Log2Step);
}

bool vtkWaveletSplatVolumeMapper::Internals::UpdateBrickLevel0(vtkWaveletSplatVolumeMapper* self, vtkCompositeDataSet* blocks)
{
  if (this->BricksInput == blocks && this->BricksTime == blocks->GetMTime() && this->BricksDegree == self->SplineDegree)
  {
    return true;
  }
  // Level-0 coefficients near the blocks' samples, in bricks (wsplatBricks.h), once per input.
  this->BrickLevels.clear();
  this->BricksInput = nullptr;
  std::string error;
  if (!this->BlockSamples.Set(blocks, error))
  {
    vtkErrorWithObjectMacro(self, "Cannot render the image blocks: " << error << ".");
    return false;
  }
  wsplat::BrickOptions bo;
  bo.Degree = self->SplineDegree;
  bo.Parallel = wsplat::SMPParallelFor();
  BrickLevel level0;
  try
  {
    level0.Bricks = wsplat::BuildBricks(this->BlockSamples.Samples(), bo, &this->BrickInfo);
  }
  catch (const std::exception& e)
  {
    vtkErrorWithObjectMacro(self, "Cannot build the coefficient bricks: " << e.what());
    return false;
  }
  FinishBrickLevel(level0, self->SplineDegree);
  this->BrickLevels.push_back(std::move(level0));
  this->BricksInput = blocks;
  this->BricksTime = blocks->GetMTime();
  this->BricksDegree = self->SplineDegree;
  this->LastKey.clear();
  return true;
}

bool vtkWaveletSplatVolumeMapper::Internals::BuildBrickLevels(vtkWaveletSplatVolumeMapper* self, int level)
{
  // Levels are reduced from the finer ones when a frame first needs them.
  while (static_cast<int>(this->BrickLevels.size()) <= level)
  {
    wsplat::BrickOptions bo;
    bo.Degree = self->SplineDegree;
    bo.Parallel = wsplat::SMPParallelFor();
    BrickLevel coarse;
    try
    {
      coarse.Bricks = wsplat::ReduceBricks(this->BrickLevels.back().Bricks, bo);
    }
    catch (const std::exception& e)
    {
      vtkErrorWithObjectMacro(
        self, "Cannot reduce the coefficient bricks to level " << this->BrickLevels.size() << ": " << e.what());
      return false;
    }
    FinishBrickLevel(coarse, self->SplineDegree);
    this->BrickLevels.push_back(std::move(coarse));
  }
  return true;
}

double vtkWaveletSplatVolumeMapper::Internals::BrickTruncation(int level) const
{
  // Pythagoras: each level is the orthogonal projection of the finer one.
  const double e0 = this->BrickLevels[0].Energy;
  return level > 0 && e0 > 0 ? std::sqrt(std::max(0.0, 1.0 - this->BrickLevels[level].Energy / e0)) : 0.0;
}

int vtkWaveletSplatVolumeMapper::Internals::ChooseBlocksLevel(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol,
  const wsplat::Screen& screen, const wsplat::VolumeGeometry& geom, bool interactive, double desired)
{
  // The level, by the dense path's rules (ChooseLevel), with the truncation error for a budget;
  // the levels it needs are built. -1 when one fails.
  const int finest = 6, coarsestInteractive = 3;
  int level = std::min(self->RequestedLevel, finest);
  if (self->FootprintLevel)
  {
    const int footprint = wsplat::FootprintLevel(geom, screen.Pixel);
    level = std::max(level, std::min(footprint, coarsestInteractive));
  }
  if (interactive && self->InteractiveAdjustLevel && self->InteractiveLevel >= 0)
  {
    level = std::min(self->InteractiveLevel, finest);
  }
  else if (interactive && self->InteractiveAdjustLevel && !(self->InteractiveErrorBudget > 0))
  {
    double budget = vol->GetAllocatedRenderTime();
    if (!(budget > 0) || budget > 1e9)
    {
      budget = 1.0 / desired;
    }
    // Levels not built yet: the coefficients of level 0 over 8 per REDUCE.
    int chosen = std::max(level, coarsestInteractive);
    for (int j = level; j <= coarsestInteractive; ++j)
    {
      const double count = j < static_cast<int>(this->BrickLevels.size())
        ? static_cast<double>(this->BrickLevels[j].Coefficients)
        : static_cast<double>(this->BrickLevels[0].Coefficients) / std::ldexp(1.0, 3 * j);
      if (this->PredictedSeconds(self, count) <= budget)
      {
        chosen = j;
        break;
      }
    }
    level = chosen;
  }
  // An error budget (still or interactive): the coarsest of levels 0-3 whose truncation error
  // meets it (the grid's error is not modelled for bricks).
  const double errorBudget = interactive && self->InteractiveAdjustLevel ? self->InteractiveErrorBudget : self->ErrorBudget;
  if (errorBudget > 0)
  {
    level = 0;
    for (int j = 1; j <= coarsestInteractive; ++j)
    {
      if (!this->BuildBrickLevels(self, j))
      {
        return -1;
      }
      if (this->BrickTruncation(j) > errorBudget)
      {
        break;
      }
      level = j;
    }
  }
  return this->BuildBrickLevels(self, level) ? level : -1;
}

bool vtkWaveletSplatVolumeMapper::PrepareBlocks(vtkRenderer* ren, vtkVolume* vol, vtkCompositeDataSet* blocks)
{
  Internals& I = *this->Internal;
  if (this->PreClassify)
  {
    vtkWarningMacro("PreClassify is not applied to image-block input; rendering the plain line integral.");
  }
  if (!I.UpdateBrickLevel0(this, blocks))
  {
    return false;
  }
  if (I.BrickLevels.empty() || I.BrickLevels[0].Views.empty())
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
  const double desired = win ? win->GetDesiredUpdateRate() : 0.0;
  const bool interactive = desired >= this->InteractiveUpdateRate;
  const int level = I.ChooseBlocksLevel(this, vol, screen, geom, interactive, desired);
  if (level < 0)
  {
    return false;
  }
  const Internals::BrickLevel& bricks = I.BrickLevels[level];
  if (bricks.Views.empty())
  {
    return false;
  }
  wsplat::RenderOptions opt = I.Options(this, vol, interactive);
  // A level-0 interactive frame also skips |c| <= 1e-4 max|c| (its bound on the relative L1 error
  // is reported in LastSkipErrorBound).
  const double skip =
    interactive && this->InteractiveAdjustLevel && level == 0 ? std::max(this->SkipBelow, 1e-4) : this->SkipBelow;
  opt.SkipBelow = skip * bricks.MaxAbs;
  opt.SkipFraction = this->SkipFraction;
  // The level's relative L2 error against level 0 (Pythagoras on the bricks' energies), which the
  // automatic skip's budget and the predicted error include, as on the dense path.
  const double truncation = I.BrickTruncation(level);
  opt.LevelError = truncation;
  const std::vector<double> key = FrameKey(level, screen, opt, this->Method, blocks->GetMTime(), geom);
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
      r = I.Engine.Render(bricks.Views, level, geom, screen, opt);
    }
    catch (const std::exception& e)
    {
      vtkErrorMacro("Splatting failed: " << e.what());
      return false;
    }
    I.LastKey = key;
    I.LastResult = r;
    I.UpdateCostModel(r, bricks.Coefficients);
  }
  this->SetStageTimes(this->LastFrameReused || r.TableReused ? 0.0 : r.TablesSeconds,
    this->LastFrameReused ? 0.0 : r.SplatSeconds, this->LastFrameReused ? 0.0 : r.FiltersSeconds, 0.0);
  I.Frame = r;
  I.FrameScreen = screen;
  I.KeepProjection(r, screen);
  this->LastLevel = level;
  this->LastStep = this->Method == FULL_RESOLUTION ? 0.0 : opt.Step;
  this->LastGridDegree = r.GridDegree;
  this->LastSplatError = r.PredictedError;
  this->LastPredictedError = this->Method == FULL_RESOLUTION
    ? truncation
    : std::sqrt(truncation * truncation + r.PredictedError * r.PredictedError);
  I.Prediction.Pending = false; // the blocks' estimate, not a dense frame's model prediction
  this->LastInteractive = interactive;
  this->LastSkipErrorBound = r.SkipErrorBound();
  this->LastSkipThreshold = r.SkipThreshold;
  this->LastSkipL2Bound = r.SkipL2Bound;
  return true;
}

vtkCompositeDataSet* vtkWaveletSplatVolumeMapper::UpdateBlocksInParallel()
{
  // Image blocks in a parallel pipeline that delivers no slabs: updated here, rendered by
  // PrepareBlocksInParallel.
  int port = 0;
  vtkAlgorithm* producer = this->GetNumberOfInputConnections(0) ? this->GetInputAlgorithm(0, 0, port) : nullptr;
  auto* data = vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
  if (this->HasDeliveredWholeExtent() || !producer || !data || vtkSplineWaveletPyramid::IsPyramid(data))
  {
    return nullptr;
  }
  producer->Update(port);
  return vtkCompositeDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
}

bool vtkWaveletSplatVolumeMapper::PreparePyramid(vtkVolume* vol, const Collective& all, bool inputUpdated)
{
  // The input (this process's slab in parallel, agreed when the pipeline delivered it) and its
  // pyramid; false on every process when one of them fails.
  Internals& I = *this->Internal;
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
