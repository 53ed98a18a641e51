// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file vtkWaveletSplatVolumeMapperInternals.h
 * @brief Private state and helpers of vtkWaveletSplatVolumeMapper (not installed): the frame key, and the Internals of the mapper (caches of the
 * pyramid, line summaries, error model and the last frame; screen, skip, budget and display).
 */
#ifndef vtkWaveletSplatVolumeMapperInternals_h
#define vtkWaveletSplatVolumeMapperInternals_h

#include "vtkWaveletSplatVolumeMapper.h"

#include "vtkImageData.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkRayCastImageDisplayHelper.h"
#include "vtkSmartPointer.h"

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatBricks.h"
#include "wsplatCollective.h"
#include "wsplatErrorModel.h"
#include "wsplatImageBlocks.h"
#include "wsplatRenderer.h"
#include "wsplatSlabs.h"

#include <algorithm>
#include <array>
#include <map>
#include <string>
#include <vector>

class vtkCamera;
class vtkRenderer;
class vtkVolume;

namespace wsplat
{
namespace detail
{

/// Everything a frame's float image depends on: data, level, screen, geometry and settings.
std::vector<double> FrameKey(int level, const wsplat::Screen& screen, const wsplat::RenderOptions& opt, int method,
  vtkMTimeType dataTime, const wsplat::VolumeGeometry& geom);
} // namespace detail
} // namespace wsplat


struct vtkWaveletSplatVolumeMapper::Internals
{
  vtkNew<vtkSplineWaveletPyramid> Pyramid;
  vtkSmartPointer<vtkRayCastImageDisplayHelper> Display;
  wsplat::SplatRenderer Engine;
  vtkNew<vtkImageData> LastProjection;
  // The error model of the pyramid (ErrorBudget), rebuilt when the pyramid or the volume's
  // placement changes, and the last choice with what it was made for.
  wsplat::ErrorModel Model;
  std::vector<double> ModelKey, ChoiceKey;
  wsplat::FrameChoice Choice;
  bool BudgetChoiceUsed = false; // the last ChooseLevel drew Choice (an error budget)
  glm::dvec3 ChoiceDirection{ 0.0 };
  double ChoicePixel = 0;

  /**
   * The skip settings of a frame: SkipBelow's threshold from the level's cached line summaries
   * (also attached to `view`), and the automatic skip of SkipFraction, whose default budget needs
   * the level's truncation error and detail ratio; in parallel the whole level's histogram and
   * energies (collective), so that every process skips what one process would.
   */
  void SetSkip(vtkWaveletSplatVolumeMapper* self, vtkSplineWaveletPyramid* pyr, const wsplat::Collective& all, int level,
    bool empty, wsplat::LevelView& view, wsplat::RenderOptions& opt, wsplat::RenderOptions::SkipScene& scene);
  /**
   * The cheapest level and grid step within `budget` (wsplatErrorModel.h), never finer than `finest`.
   * A choice costs about 40 ms: it is re-used while the view direction stays within 2 degrees and
   * the pixel within 5 % of the one it was made for (and nothing else changed). Collective in a
   * parallel render (the model of the whole volume from the owned slices; `empty`: none owned).
   */
  wsplat::FrameChoice ChooseWithinBudget(vtkSplineWaveletPyramid* pyr, int levels, const wsplat::VolumeGeometry& geom,
    const wsplat::Screen& screen, int degree, int gridDegree, int finest, double budget,
    const wsplat::Collective& all, bool empty);
  /// Model of the pyramid's levels 0 .. levels - 1 in the lattice `geom`, rebuilt only when the
  /// pyramid, the degree, the levels or the placement change. Collective in a parallel render.
  void EnsureModel(vtkSplineWaveletPyramid* pyr, int levels, const wsplat::VolumeGeometry& geom, int degree,
    const wsplat::Collective& all, bool empty);
  /// A frame whose predicted error is the model's e(j, h), computed when GetLastPredictedError asks.
  struct PendingPrediction
  {
    bool Pending = false;
    int Level = 0, GridDegree = 3, Levels = 1, Degree = 3;
    double Step = 1.0;
    wsplat::Screen Screen;
    wsplat::VolumeGeometry Geometry;
  } Prediction;
  /// Model.Predict of the frame (the processes' maximum in parallel: a process without slices
  /// has no geometry); -1 where the model has no such level. Collective in a parallel render.
  double PredictFrame(const PendingPrediction& frame, const wsplat::Collective& all, bool empty);
  std::vector<unsigned char> RGBA;
  double WholeFrameMax = 0; ///< the automatic window of the last untiled frame (tiles re-use it)
  // The samples the pyramid is built from (vtkWaveletSplatVolumeMapperSamples.cxx).
  /// Whether the frame is a screen of the emission: the Additive and AverageIntensity modes of a
  /// serial render of samples (a pyramid input, image blocks and parallel renders draw the X-ray).
  static bool EmissionBlend(vtkWaveletSplatVolumeMapper* self);
  /// The input, or a copy whose point scalars are the selected array as one component (the
  /// component VectorComponent, or the magnitude); nullptr with an error when there is none.
  vtkImageData* SelectScalars(vtkWaveletSplatVolumeMapper* self, vtkImageData* input);
  /// `source`, or its classified copy: opacity(s) s with PreClassify, the emission opacity(s) t(s)
  /// of the emission blend modes (t over the source's range).
  vtkImageData* Classify(vtkWaveletSplatVolumeMapper* self, vtkImageData* source, vtkVolume* vol);
  vtkNew<vtkImageData> Selected, Classified;
  std::string SelectedKey, ClassifiedKey; ///< what the copies were made from
  /// The frame is an emission screen (Additive, AverageIntensity of classified samples) and
  /// FrameChords holds its rays' chords through the volume's box.
  bool FrameEmission = false;
  std::vector<float> FrameChords;
  /// The frame's rays stop at the depth buffer (opaque geometry in the renderer): it is drawn in
  /// front of everything, as its integrals already end at the geometry.
  bool FrameDepthLimited = false;
  /// Each pixel's eye depth (wsplat::EyeDepth) from the depth buffer, +inf where nothing was
  /// drawn; false (and nothing read) when the renderer shows no opaque actor or the frame does
  /// not cover its viewport pixel for pixel.
  bool GeometryDepth(vtkRenderer* ren, const wsplat::Screen& screen, std::vector<float>& depth);
  /// The gray, opaque-over-the-box RGBA of an emission frame (Show's colours for those modes).
  void EmissionColours(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, const wsplat::RenderResult& r);
  /// The X-ray's RGBA: window/level and the property's colour function over the line integrals.
  void XRayColours(vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren, vtkVolume* vol, const wsplat::RenderResult& r);
  bool HounsfieldWarned = false; // the raw-Hounsfield warning is given once
  // Cost model of a frame: fixed + per-coefficient (seconds), from measured renders.
  // The last frame and what it was made from: an unchanged scene is not splatted again.
  std::vector<double> LastKey;
  // Line summaries of the levels, for skipping empty lines without reading them.
  std::map<int, wsplat::LineSummary> Lines;
  vtkMTimeType LinesTime = 0;
  wsplat::RenderResult LastResult;
  double SecondsPerSplat = 2e-7;
  double FixedSeconds = 0.01;
  bool CostMeasured = false;
  /// The time rule's prediction for a frame of `count` coefficients: the measured model, or the
  /// mapper's CostModel when FixedCostModel is on.
  double PredictedSeconds(const vtkWaveletSplatVolumeMapper* self, double count) const
  {
    return self->FixedCostModel ? std::max(0.0, self->CostModel[1]) + count * std::max(0.0, self->CostModel[0])
                                : this->FixedSeconds + count * this->SecondsPerSplat;
  }
  // This process's slab of a parallel render and the input extent it was read as.
  wsplat::SlabPiece Slab;
  int PieceExtent[6] = { 0, -1, 0, -1, 0, -1 };
  int WholeExtent[6] = { 0, -1, 0, -1, 0, -1 };
  double Bounds[6] = { 0, -1, 0, -1, 0, -1 };
  // A pipeline-delivered piece (SetDeliveredWholeExtent): whether it is the whole image, what was
  // wrong with it, and whether Bounds holds the whole volume's bounds agreed by the processes.
  bool HoldsWhole = false;
  std::string DeliveryProblem;
  bool AgreedBoundsValid = false;
  double ReachBounds[6] = { 0, -1, 0, -1, 0, -1 }; ///< Bounds grown by the splats' reach

  /**
   * Collective: with delivered pieces, every process renders its slab when all received theirs;
   * otherwise the lowest process holding the whole image renders all of it (a reader without
   * piece support gives the whole image to one process) and the others nothing. False on every
   * process when neither holds (each process that lacks its slab says why).
   */
  bool AgreeOnDeliveredSlabs(vtkWaveletSplatVolumeMapper* self, const wsplat::Collective& all, bool got);
  /// Collective: Bounds = the whole extent placed by the origin, spacing and direction of the
  /// processes' inputs (`input` nullptr or empty on a process that holds no samples);
  /// ReachBounds grown by `margin` voxels: the splats of a coarse level reach past the samples.
  void AgreeOnBounds(const wsplat::Collective& all, vtkImageData* input, const int whole[6], double margin);
  /// Collective: Bounds = the union of the processes' boxes (`local`; an empty one adds nothing),
  /// ReachBounds the same with each box grown by `grow` on every side.
  void AgreeOnBox(const wsplat::Collective& all, const double local[6], double grow);

  // The frame PrepareFrame made, shown by the next Render.
  bool FramePending = false;
  bool FramePrepared = false; ///< the last PrepareFrame succeeded (Frame holds its frame)
  wsplat::RenderResult Frame;
  wsplat::Screen FrameScreen;
  double FramePrepareSeconds = 0;
  // Whole-volume energies of a parallel render's error prediction, for one level of one pyramid.
  std::array<double, 5> Energies{ { 0, 0, 0, 0, 0 } };
  vtkMTimeType EnergiesTime = 0;
  int EnergiesLevel = -1;

  // Image-block (sparse) input: its samples and the bricks of its levels (level 0 first, coarser
  // ones reduced when a frame first needs them), and what they were made from.
  struct BrickLevel
  {
    std::vector<wsplat::CoefficientBrick> Bricks;
    std::vector<wsplat::LineSummary> Lines;
    std::vector<wsplat::LevelBlock> Views;
    double MaxAbs = 0;
    std::size_t Coefficients = 0;
    double Energy = 0; ///< BrickEnergy in level-0 units (8^j x the lattice's)
  };
  wsplat::ImageBlockSamples BlockSamples;
  std::vector<BrickLevel> BrickLevels;
  wsplat::BrickStats BrickInfo;
  /// Summaries, views and energy of bricks just built (or reduced) into a level.
  static void FinishBrickLevel(BrickLevel& level, int degree);
  /// Level 0's bricks of the blocks, rebuilt when the input or the degree changed (false: an error
  /// was reported).
  bool UpdateBrickLevel0(vtkWaveletSplatVolumeMapper* self, vtkCompositeDataSet* blocks);
  /// Reduce the bricks up to `level` (false: an error was reported).
  bool BuildBrickLevels(vtkWaveletSplatVolumeMapper* self, int level);
  /// A built level's relative L2 error against level 0 (Pythagoras on the energies).
  double BrickTruncation(int level) const;
  /// The blocks' level for this frame (built), by the dense rules; -1 when building one failed.
  int ChooseBlocksLevel(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, const wsplat::Screen& screen,
    const wsplat::VolumeGeometry& geom, bool interactive, double desired);
  vtkDataObject* BricksInput = nullptr;
  vtkMTimeType BricksTime = 0;
  int BricksDegree = -1;

  /// Parallel renders: the whole volume's energies for level j, summed over the owned slices
  /// (collective; cached per level and pyramid).
  const std::array<double, 5>& LevelEnergies(vtkSplineWaveletPyramid* pyr, const wsplat::Collective& all, int level);
  /// The parallel-projection screen of the camera (false: nothing to draw, or an error).
  // The camera settings the screen cannot honour, each warned about once (CameraWarning bits).
  unsigned CameraWarnings = 0;
  void WarnAboutCamera(vtkWaveletSplatVolumeMapper* self, vtkCamera* cam);
  /// The blend modes the X-ray does not draw (maximum and minimum intensity, isosurface, and the
  /// additive and average modes' transfer-function screens), each warned about once (bits by mode).
  unsigned BlendWarnings = 0;
  void WarnAboutBlendMode(vtkWaveletSplatVolumeMapper* self);
  bool MakeScreen(vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren, vtkVolume* vol, const wsplat::Collective& all,
    wsplat::Screen& screen);
  /// The engine options of the mapper's settings (clipping planes included, no skip threshold).
  wsplat::RenderOptions Options(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, bool interactive)
  {
    wsplat::RenderOptions opt;
    opt.SplatDegree = self->SplineDegree;
    opt.Step = self->Step;
    opt.GridDegree = self->GridDegree == 2 ? 1 : (self->GridDegree == 4 ? 3 : self->GridDegree);
    opt.Method = self->Method == FULL_RESOLUTION ? wsplat::SplatMethod::FullResolution
                                                 : wsplat::SplatMethod::LeastSquares;
    opt.Oversampling = self->Oversampling;
    opt.Kernel = self->Kernel == KERNEL_TABLE ? wsplat::SplatKernel::Table : wsplat::SplatKernel::SliceStencils;
    opt.AccurateError = !interactive;
    opt.Parallel = wsplat::SMPParallelFor();
    this->AddClipPlanes(self, vol, opt);
    return opt;
  }
  /// Clipping planes and the cropping sub-volume as world half-spaces.
  void AddClipPlanes(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, wsplat::RenderOptions& opt);
  /**
   * The level of a frame: the requested one, never finer than the footprint (FootprintLevel),
   * while interacting the interactive level or the coarsest the measured cost model fits in the
   * allocated time, and with an error budget the budget's choice (chosenStep: its h, else -1);
   * the same on every process.
   */
  int ChooseLevel(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, const wsplat::Collective& all, int levels,
    bool empty, const wsplat::VolumeGeometry& geom, const wsplat::Screen& screen, bool interactive, double desired,
    double& chosenStep);
  /// Parallel renders: the partial images and the skip bookkeeping summed in double everywhere.
  void SumOverProcesses(const wsplat::Collective& all, wsplat::RenderResult& r);
  /// The frame cost model (exponential average of measured, not re-used, frames).
  void UpdateCostModel(const wsplat::RenderResult& r, std::size_t count);
  /// Keep the float image of a prepared frame as LastProjection (every process).
  void KeepProjection(const wsplat::RenderResult& r, const wsplat::Screen& screen);
  /// The display helper's viewport and origin that put the image where the projection in use maps it.
  static void PlaceImage(vtkRenderer* ren, const wsplat::RenderResult& r, const wsplat::Screen& screen,
    int viewport[2], int origin[2]);
  /// The texture that vtkRayCastImageDisplayHelper draws pixel for pixel (2N + 1 texels per axis
  /// of N pixels) and the quad's viewport, origin and size for it; false (nothing changed) where
  /// the placement does not allow it.
  static bool PixelExactTexture(int width, int height, const std::vector<unsigned char>& rgba, int viewport[2],
    int origin[2], int memSize[2], std::vector<unsigned char>& texels);
  std::vector<unsigned char> Texels;
  /// Map the float image through the transfer function and draw it.
  void Show(vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren, vtkVolume* vol, const wsplat::RenderResult& r,
    const wsplat::Screen& screen);
};


#endif
