// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWaveletSplatVolumeMapper
 * @brief   X-ray volume mapper with least-squares wavelet splats, coarse while interacting
 *
 * A drop-in vtkVolumeMapper: connect any vtkImageData producer with
 * SetInputConnection, put it in a vtkVolume, and it renders the X-ray (line
 * integral, scalar x world length) of the volume's cubic-spline model. It
 * builds the spline wavelet pyramid with vtkSplineWaveletPyramid and keeps it
 * until the input or SplineDegree changes; every frame it splats the
 * coefficients of one level j with their exact least-squares kernels onto a 2D
 * B-spline grid of step h_j = 2^j h laid on the projected lattice (one stencil
 * per lattice slice, wsplatSliceGrid.h; Method 2 of Horbelt, Vetterli and Unser's
 * least-squares wavelet splatting), converts dual -> spline and evaluates the
 * spline at the pixels. A per-view kernel table on a screen-aligned grid
 * (SetKernel) and Method 1 (full-resolution point splats, as Gross et al.) are
 * selectable.
 *
 * Scale follows interaction as in vtkSmartVolumeMapper: when the render
 * window's desired update rate is at least InteractiveUpdateRate the mapper
 * renders the finest level whose measured cost fits the volume's allocated
 * render time (or 1 / desired rate), otherwise it renders RequestedLevel.
 * vtkRenderWindowInteractor raises the rate while the user drags and drops
 * it when the user lets go, so an application gets coarse-while-dragging,
 * refined-when-still without any code of its own.
 *
 * Geometry: the vtkVolume's matrix and the image's origin, spacing and
 * direction matrix are honoured for parallel and perspective cameras. A
 * perspective camera renders the cone-beam X-ray on the perspective slice
 * grid (every lattice slice mapped to a base plane by its exact homothety and
 * splatted as one dense correlation, the rays' directions to fourth order;
 * wsplatPerspectiveSlices.h) at 1.4-1.9x the cost of a parallel view; a camera
 * inside the volume's box is refused with an error and the frame skipped. The
 * camera's WindowCenter and UseHorizontalViewAngle are honoured; ViewShear,
 * UseOffAxisProjection and an explicit projection transform matrix are not
 * (the X-ray's rays are normal to a focal plane of rectangular pixels): each
 * is warned about once and the frame drawn without it.
 *
 * Display: the float image of the last render (GetLastProjection) is mapped
 * through the volume property's gray or RGB transfer function after a
 * window/level (automatic: [0, max]) and composited at the volume centre's
 * depth through vtkRayCastImageDisplayHelper, with alpha equal to the
 * normalised line integral, pixel for pixel (a texture of 2N + 1 texels per axis; the helper
 * stretches N texels over N pixels by N / (N - 1), docs/mapper.md). With PreClassify on, samples are replaced by
 * opacity(s) * s before the pyramid.
 *
 * Blend modes: the composite mode (VTK's default) names the display above, the project's
 * quantitative X-ray. SetBlendModeToAdditive() and SetBlendModeToAverageIntensity() draw the
 * screens vtkGPUVolumeRayCastMapper draws for the same vtkVolumeProperty, from line integrals of
 * the emission e = opacity(s) (s - r0) / (r1 - r0) ([r0, r1] the scalars' range; the opacity
 * function in data units): Additive the gray clamp(integral e / ScalarOpacityUnitDistance, 0, 1),
 * AverageIntensity clamp(integral e / chord, 0, 1), the chord being the ray's length in the
 * (clipped) box of the samples; both opaque over the box, the colour function unused, as VTK's
 * (wsplatTransferFunction.h, wsplatBlendScreens.h). The samples are classified before the spline,
 * where VTK classifies after trilinear interpolation: the screens differ where the opacity turns
 * within a voxel. A pyramid input, image blocks and parallel renders draw the X-ray in those
 * modes, with one warning; AverageIPScalarRange is not applied (one warning when set).
 * MaximumIntensity, MinimumIntensity and IsoSurface get one warning each, naming the mode and what
 * is drawn instead. Two volumes in one renderer are drawn one over the other (alpha-blended), not
 * added.
 *
 * Scalars: the point array SelectScalarArray and ScalarMode name (VTK's rules; the active scalars
 * by default), one component of it (VectorMode COMPONENT, VectorComponent; default component 0) or
 * its magnitude (MAGNITUDE). Cell scalars are refused with an error.
 *
 * Opaque geometry: with visible opaque actors in the renderer, every ray stops at the depth
 * buffer, as in VTK's mappers (the X-ray up to each pixel's depth, from cumulative frames clipped
 * at planes through the geometry's depths inside the volume; wsplatBlendScreens.h), and the frame
 * is drawn in front of the geometry. Serial renders only; without such actors nothing is read.
 *
 * Clipping planes (SetClippingPlanes, world coordinates) and the sub-volume cropping mode
 * (SetCropping, VTK_CROP_SUBVOLUME) are honoured: a basis function cut by a plane is splatted
 * with the fraction of its mass on the kept side, exact away from the planes and smoothed over
 * about two voxels next to them; other cropping modes are ignored with a warning.
 *
 * Pyramid input: the output of a vtkSplineWaveletPyramid upstream, or a pyramid written as .vtm
 * and read back (vtkSplineWaveletPyramid::IsPyramid), is rendered as it is (no rebuild): the
 * frames equal those of the image it was built from. Its degree must be SplineDegree; PreClassify
 * (which needs the samples) and parallel pipelines refuse it with an error.
 *
 * Sparse input: a vtkPartitionedDataSet or vtkMultiBlockDataSet of vtkImageData blocks that are
 * windows of one lattice (vtkOpenVDBSparseReader's output; background 0 outside the blocks) is
 * rendered without a dense copy: level-0 coefficients are built in bricks around the samples
 * (wsplatBricks.h; coefficients farther than the ghost width from every sample, below 7e-10 of
 * the neighbouring ones for cubic, are never formed) and all bricks are splatted onto one grid.
 * Coarser levels are the bricks' L2 REDUCE on the unbounded lattice (ReduceBricks), built from
 * level 0 when a frame first needs them and kept with the input. Levels follow the dense rules:
 * RequestedLevel (at most 6) when still, raised by FootprintLevel; while interacting
 * InteractiveLevel, or (-1) the finest of levels 0-3 whose measured cost fits the frame time (a
 * level-0 interactive frame of blocks also skips |c| <= 1e-4 max|c|). With ErrorBudget (or
 * InteractiveErrorBudget while dragging) the coarsest of levels 0-3 whose truncation error
 * (Pythagoras on the bricks' energies) meets it; the grid's error is not modelled for bricks. The blocks render in one process (in a parallel
 * pipeline the lowest process holding blocks renders them all, the others add zero images).
 *
 * Parallel pipelines (pvbatch/pvserver style): with a controller of more than one process
 * (SetController; default the global controller), every process renders collectively. The mapper
 * asks its producer for a slab of the input's whole extent along the third axis, with ghost
 * slices (wsplatSlabs.h: 24 + 26 2^L for levels up to ParallelCoarsestLevel = L, aligned to 2^L),
 * builds the pyramid of that piece, splats the coefficients it owns, and the float images are
 * summed in double on every process (vtkMultiProcessController::AllReduce), so each process
 * displays the whole X-ray. The sum equals the single-process image to float rounding plus the
 * ghost truncation (1e-7 relative). Level choice, frame re-use and failures are agreed by all
 * processes, so a process that cannot read its piece makes every process skip the frame with an
 * error instead of hanging. Every process must render every frame with the same camera.
 *
 * Engines that render only on some processes (ParaView's IceT compositing skips a process whose
 * piece is empty or off screen) call PrepareFrame on every process before the render: it holds
 * every collective step, and the Render that follows shows the prepared frame without
 * communication. There the pipeline, not the mapper, delivers each process's slab
 * (ComputePieceExtent gives the extent to request; SetDeliveredWholeExtent says that it did), and
 * DisplayProcess names the one process that draws the summed image for the compositor.
 *
 * Limits: within a process the work runs on vtkSMPTools threads, with output independent of the
 * thread count; parallel renders use levels 0..ParallelCoarsestLevel only.
 *
 * @sa vtkSplineWaveletPyramid vtkSmartVolumeMapper vtkFixedPointVolumeRayCastMapper vtkMultiProcessController
 */
#ifndef vtkWaveletSplatVolumeMapper_h
#define vtkWaveletSplatVolumeMapper_h

#include "WaveletSplatModule.h" // for export macro
#include "vtkVolumeMapper.h"

#include <array>   // for std::array
#include <vector>  // for std::vector

class vtkCompositeDataSet;
namespace wsplat
{
struct LevelView;
struct RenderOptions;
struct RenderResult;
struct Screen;
struct VolumeGeometry;
struct Collective;
}
class vtkImageData;
class vtkMultiProcessController;
class vtkSplineWaveletPyramid;

class WAVELETSPLAT_EXPORT vtkWaveletSplatVolumeMapper : public vtkVolumeMapper
{
public:
  static vtkWaveletSplatVolumeMapper* New();
  vtkTypeMacro(vtkWaveletSplatVolumeMapper, vtkVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  void Render(vtkRenderer* ren, vtkVolume* vol) override;
  void ReleaseGraphicsResources(vtkWindow*) override;

  /**
   * The collective part of Render: updates the input and the pyramid, chooses the level, splats
   * and (in a parallel pipeline) sums the X-ray of this renderer's camera on every process. The
   * next Render shows this frame without any communication, so a parallel engine calls it on
   * every process first and may then render on any subset of them. Returns false when the frame
   * is skipped (the error says why; in parallel every process returns false). With a
   * DisplayProcess set in a parallel pipeline, Render never communicates: it shows the frame the
   * last PrepareFrame made (again, if a render pass draws volumes twice; nothing if it failed).
   */
  bool PrepareFrame(vtkRenderer* ren, vtkVolume* vol);

  enum
  {
    LEAST_SQUARES = 0, ///< Method 2 (default)
    FULL_RESOLUTION = 1 ///< Method 1
  };

  ///@{
  /**
   * Pyramid level rendered when still (0 = finest, default). Clamped to the
   * levels the volume has.
   */
  vtkSetClampMacro(RequestedLevel, int, 0, 64);
  vtkGetMacro(RequestedLevel, int);
  ///@}

  ///@{
  /**
   * Grid step h of level 0 in units of the smallest voxel spacing (default 1,
   * range [1/64, 64]); level j uses 2^j h. Across voxels longer than the smallest
   * (a CT's slices) the slice grid's step widens with them, to at most twice that
   * (wsplat::GridTargets).
   */
  vtkSetClampMacro(Step, double, 1.0 / 64, 64.0);
  vtkGetMacro(Step, double);
  ///@}

  ///@{
  /**
   * Degree of the grid B-splines: 0, 1, 3 (default) or 5.
   */
  vtkSetClampMacro(GridDegree, int, 0, 5);
  vtkGetMacro(GridDegree, int);
  ///@}

  ///@{
  /**
   * Degree of the volume spline: 1, 3 (default) or 5.
   */
  vtkSetClampMacro(SplineDegree, int, 1, 5);
  vtkGetMacro(SplineDegree, int);
  ///@}

  ///@{
  /**
   * Splatting method: LEAST_SQUARES (default) or FULL_RESOLUTION.
   */
  vtkSetClampMacro(Method, int, LEAST_SQUARES, FULL_RESOLUTION);
  vtkGetMacro(Method, int);
  void SetMethodToLeastSquares() { this->SetMethod(LEAST_SQUARES); }
  void SetMethodToFullResolution() { this->SetMethod(FULL_RESOLUTION); }
  ///@}

  enum KernelType
  {
    SLICE_STENCILS = 0, ///< exact stencils on the slice grid of the view (default)
    KERNEL_TABLE = 1    ///< a kernel table on a screen-aligned grid (the paper's tables)
  };
  ///@{
  /**
   * Least-squares kernels of Method 2: SLICE_STENCILS (default; the grid follows the projected
   * lattice, one exact stencil per slice) or KERNEL_TABLE (Oversampling points per grid step,
   * bilinear in the phase).
   */
  vtkSetClampMacro(Kernel, int, SLICE_STENCILS, KERNEL_TABLE);
  vtkGetMacro(Kernel, int);
  ///@}
  ///@{
  /**
   * Kernel-table points per grid step (default 32, range [2, 256]; KERNEL_TABLE and Method 1).
   */
  vtkSetClampMacro(Oversampling, int, 2, 256);
  vtkGetMacro(Oversampling, int);
  ///@}

  ///@{
  /**
   * Desired update rate (frames/s) at or above which a render counts as
   * interactive (default 1.0, as vtkSmartVolumeMapper).
   */
  vtkSetClampMacro(InteractiveUpdateRate, double, 1.0e-10, 1.0e10);
  vtkGetMacro(InteractiveUpdateRate, double);
  ///@}

  ///@{
  /**
   * Let interactive renders pick a coarser level to meet the frame time (default on).
   */
  vtkSetMacro(InteractiveAdjustLevel, vtkTypeBool);
  vtkGetMacro(InteractiveAdjustLevel, vtkTypeBool);
  vtkBooleanMacro(InteractiveAdjustLevel, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Level of interactive renders: -1 (default) picks the finest level whose
   * measured cost fits the frame time (never one with fewer than 8
   * coefficients along its longest axis); 0 or more forces that level.
   */
  vtkSetClampMacro(InteractiveLevel, int, -1, 64);
  vtkGetMacro(InteractiveLevel, int);
  ///@}

  ///@{
  /**
   * The cost model of that time rule: a frame of n coefficients is predicted to take
   * fixed + n x per-coefficient seconds. By default (FixedCostModel off) both are measured from
   * the frames rendered (an average, starting from 2e-7 s and 0.01 s). With FixedCostModel on,
   * CostModel = (per-coefficient seconds, fixed seconds) (default 2e-7, 0.01; both >= 0) is used
   * as it is: the interactive level then depends on the scene, not on the machine's speed (tests,
   * recordings, a level picked the same on every machine).
   */
  vtkSetVector2Macro(CostModel, double);
  vtkGetVector2Macro(CostModel, double);
  vtkSetMacro(FixedCostModel, vtkTypeBool);
  vtkGetMacro(FixedCostModel, vtkTypeBool);
  vtkBooleanMacro(FixedCostModel, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Skip coefficients with |c| <= SkipBelow x max|c| of the level (default 0: only exact zeros,
   * range [0, 1)). Sparse scenes (air around an object) then splat only what shows; the relative
   * L1 error this adds is at most GetLastSkipErrorBound() (sum of skipped |c| / sum |c|).
   */
  vtkSetClampMacro(SkipBelow, double, 0.0, 0.999);
  vtkGetMacro(SkipBelow, double);
  vtkGetMacro(LastSkipErrorBound, double);
  ///@}

  ///@{
  /**
   * Skip, without being asked, the smallest coefficients whose splats together cannot change the
   * image by more than SkipFraction x the frame's predicted error (GetLastPredictedError), in L2
   * relative to the whole projection (default 0.1, range [0, 0.999]; 0 turns it off). The bound
   * is eq. (*) of wsplatSkip.h: sum of skipped |c| x ||splat||_2 against |sum c| |det A| /
   * sqrt(projected area), so it holds for any data; on objects in air (zero background) it drops
   * the prefilter's tails and the frame costs what the object occupies. The mass by exponent
   * comes from line summaries kept per level (one pass over a level's coefficients, once).
   * GetLastSkipThreshold: the |c| at or below which the last frame skipped; GetLastSkipL2Bound:
   * the bound for what it skipped. Not applied with clipping planes or cropping.
   */
  vtkSetClampMacro(SkipFraction, double, 0.0, 0.999);
  vtkGetMacro(SkipFraction, double);
  vtkGetMacro(LastSkipThreshold, double);
  vtkGetMacro(LastSkipL2Bound, double);
  ///@}

  ///@{
  /**
   * Error budgets (relative L2 against the level-0 X-ray; default 0: off). With ErrorBudget > 0 a
   * still render uses the cheapest level (0-3) and grid step h (1/4 to 2, replacing
   * RequestedLevel and Step) whose modelled error meets it (wsplatErrorModel.h: exact truncation on
   * the axes carried to the view, eq. (10) with the data's spectrum, a frame cost model);
   * InteractiveErrorBudget > 0 does the same for interactive renders instead of the time rule.
   * This is the one decision of wsplat::ChooseFrame, shared with the CLI: levels from 0 (the
   * footprint rule never overrides a budget; coarse levels win where they meet it), and when no
   * configuration meets the budget the most accurate one, a warning, and GetLastBudgetMet() 0.
   * GetLastPredictedError() is then the model's e(j, h).
   * The model is built once per pyramid and volume placement (about 0.25 s for 197x233x189); a
   * choice (about 40 ms) is re-used while the view direction stays within 2 degrees and the pixel
   * size within 5 %. In a parallel render the model of the whole volume is built collectively
   * from the owned slices, and every process makes the single-process choice.
   */
  vtkSetClampMacro(ErrorBudget, double, 0.0, 1.0);
  vtkGetMacro(ErrorBudget, double);
  vtkSetClampMacro(InteractiveErrorBudget, double, 0.0, 1.0);
  vtkGetMacro(InteractiveErrorBudget, double);
  ///@}

  ///@{
  /**
   * Never render a level finer than the screen resolves: with this on (default), a still render
   * uses at least level floor(log2(pixel / voxel)), so zooming out gets faster. With an error
   * budget the budget decides alone (its cost model makes the coarse levels win where they meet it).
   */
  vtkSetMacro(FootprintLevel, vtkTypeBool);
  vtkGetMacro(FootprintLevel, vtkTypeBool);
  vtkBooleanMacro(FootprintLevel, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Perspective cameras: with this on (default) the cone-beam X-ray along every pixel's ray (the
   * perspective slice grid; within 3.1e-6 of the closed form at level 0 for a volume 1.6 widths
   * away in a 30-degree view, 1.4-1.9x a parallel frame). Off: the parallel projection through the
   * volume centre with the pixel size at its depth, a faster approximation (1-2 % off at that
   * distance).
   */
  vtkSetMacro(ExactPerspective, vtkTypeBool);
  vtkGetMacro(ExactPerspective, vtkTypeBool);
  vtkBooleanMacro(ExactPerspective, vtkTypeBool);
  ///@}

  enum VectorModeType
  {
    COMPONENT = 0, ///< one component of a multi-component array (VectorComponent; default)
    MAGNITUDE = 1  ///< the Euclidean norm of the tuple
  };
  ///@{
  /**
   * What a multi-component array renders (vtkSmartVolumeMapper's names): COMPONENT (default) the
   * component VectorComponent (default 0, range [0, 3], clamped to the array's last), or
   * MAGNITUDE. A one-component array renders as it is.
   */
  vtkSetClampMacro(VectorMode, int, COMPONENT, MAGNITUDE);
  vtkGetMacro(VectorMode, int);
  void SetVectorModeToComponent() { this->SetVectorMode(COMPONENT); }
  void SetVectorModeToMagnitude() { this->SetVectorMode(MAGNITUDE); }
  vtkSetClampMacro(VectorComponent, int, 0, 3);
  vtkGetMacro(VectorComponent, int);
  ///@}

  ///@{
  /**
   * Replace every sample s by opacity(s) * s, with the scalar opacity function of
   * the volume property, before the pyramid, in the composite display. Default off:
   * the projection is the plain line integral of the scalars. The Additive and
   * AverageIntensity modes classify the samples their own way (see the class notes).
   */
  vtkSetMacro(PreClassify, vtkTypeBool);
  vtkGetMacro(PreClassify, vtkTypeBool);
  vtkBooleanMacro(PreClassify, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Hounsfield input (default off), as `wsplat render --hu`: the input is a CT in Hounsfield units
   * and the mapper renders the line integrals of the attenuation mu = MuWater (1 + HU / 1000),
   * clamped at 0 (wsplatHounsfield.h; the image equals the CLI's). MuWater: the attenuation of water
   * per world unit of the input's spacing (default 0.0193, per mm). With PreClassify a sample s
   * becomes opacity(s) mu(s) (the opacity function stays in Hounsfield units); the Additive and
   * AverageIntensity modes classify the data's own values, as VTK's mappers do. Off, an input whose
   * smallest value looks like air in Hounsfield units (-3100 to -900) gets one warning: its
   * negative air subtracts from every line integral. A pyramid input holds coefficients: refused.
   */
  vtkSetMacro(HounsfieldInput, vtkTypeBool);
  vtkGetMacro(HounsfieldInput, vtkTypeBool);
  vtkBooleanMacro(HounsfieldInput, vtkTypeBool);
  vtkSetClampMacro(MuWater, double, 1e-30, VTK_DOUBLE_MAX);
  vtkGetMacro(MuWater, double);
  ///@}

  ///@{
  /**
   * Window/level of the display mapping of line integrals. With
   * AutomaticWindowLevel on (default) the window is [0, max of the image].
   */
  vtkSetMacro(AutomaticWindowLevel, vtkTypeBool);
  vtkGetMacro(AutomaticWindowLevel, vtkTypeBool);
  vtkBooleanMacro(AutomaticWindowLevel, vtkTypeBool);
  vtkSetMacro(Window, double);
  vtkGetMacro(Window, double);
  vtkSetMacro(Level, double);
  vtkGetMacro(Level, double);
  ///@}

  ///@{
  /**
   * What the last render did: level, grid step h, grid degree, predicted relative L2 error
   * against the level-0 X-ray, whether it was interactive, and its time in seconds (also in
   * TimeToDraw). The predicted error of Method 2 (LEAST_SQUARES) is the error model's e(j, h)
   * (wsplatErrorModel.h: the dropped details as the view sees them and eq. (10) with the data's
   * spectrum), as `wsplat render` reports it: with an error budget the decision's own, else
   * computed when first asked for (the model is built once per pyramid and volume placement; a
   * prediction costs a few to tens of milliseconds, so frames that nobody asks about pay nothing);
   * in a parallel render every process computes it with the frame (collective). FULL_RESOLUTION:
   * the dropped details only (vtkSplineWaveletPyramid::GetTruncationError); the sparse blocks'
   * path: the per-level estimate of vtkSplineWaveletPyramid::PredictError.
   */
  vtkGetMacro(LastLevel, int);
  vtkGetMacro(LastStep, double);
  vtkGetMacro(LastGridDegree, int);
  virtual double GetLastPredictedError();
  /// 1 when the last render's error budget was met, 0 when no configuration met it, -1 without a budget.
  vtkGetMacro(LastBudgetMet, int);
  vtkGetMacro(LastSplatError, double);
  vtkGetMacro(LastInteractive, bool);
  vtkGetMacro(LastFrameSeconds, double);
  /// True when the last render re-used the previous float image (nothing it depends on changed).
  vtkGetMacro(LastFrameReused, bool);
  /**
   * Stages of the last frame, in seconds: the per-view set-up (what depends on the view and not on
   * the coefficients: stencils or kernel table, predicted error; 0 when re-used), the splatting,
   * the grid filters with the evaluation at the pixels, and the display (transfer function and
   * texture). They add up to LastFrameSeconds minus the pipeline bookkeeping.
   */
  vtkGetMacro(LastSetupSeconds, double);
  vtkGetMacro(LastSplatSeconds, double);
  vtkGetMacro(LastFiltersSeconds, double);
  vtkGetMacro(LastDisplaySeconds, double);
  ///@}

  ///@{
  /**
   * Controller of a parallel pipeline. Default: vtkMultiProcessController::GetGlobalController()
   * at construction (nullptr in serial programs). With one process, or nullptr, the mapper renders
   * its whole input alone.
   */
  virtual void SetController(vtkMultiProcessController*);
  vtkGetObjectMacro(Controller, vtkMultiProcessController);
  ///@}

  ///@{
  /**
   * Coarsest level a parallel render may use (default 2, range [0, 6]). Slabs are aligned to 2^L
   * slices and read 24 + 26 2^L ghost slices on each side; coarser requested levels are clamped.
   */
  vtkSetClampMacro(ParallelCoarsestLevel, int, 0, 6);
  vtkGetMacro(ParallelCoarsestLevel, int);
  ///@}

  ///@{
  /**
   * The process that draws the summed X-ray of a parallel render (default -1: every process
   * draws it; range [-1, 1023]). A compositor that blends the processes' images (IceT in
   * ParaView) needs exactly one; the others then draw nothing.
   */
  vtkSetClampMacro(DisplayProcess, int, -1, 1023);
  vtkGetMacro(DisplayProcess, int);
  ///@}

  ///@{
  /**
   * Whether GetBounds of a parallel render (delivered pieces or image blocks) includes the reach
   * of the last frame's splats past the samples (half the basis function's and the grid spline's
   * support, 2^j voxels per coefficient). Default off: the samples' box, for camera resets. A
   * compositor that crops each process's image to its bounds (IceT) needs it on while it draws;
   * vtkWaveletSplatRepresentation turns it on in REQUEST_RENDER and off in REQUEST_UPDATE.
   */
  vtkSetMacro(BoundsIncludeSplatReach, bool);
  vtkGetMacro(BoundsIncludeSplatReach, bool);
  ///@}

  ///@{
  /**
   * For pipelines that deliver the pieces themselves (ParaView's representation): the whole
   * extent of the distributed image. Unset (default, an empty extent): in a parallel pipeline the
   * mapper asks its producer for its slab. Set: the producer already holds this process's piece,
   * requested with ComputePieceExtent; a producer that could only give the whole image to one
   * process (a reader without piece support) makes that process render the whole volume alone.
   */
  vtkSetVector6Macro(DeliveredWholeExtent, int);
  vtkGetVector6Macro(DeliveredWholeExtent, int);
  ///@}

  /**
   * The extent this process renders from in a parallel pipeline (its slab with ghost slices,
   * wsplatSlabs.h) of an image whose whole extent is `whole`; empty (0, -1, ...) when it owns no
   * slice; `whole` itself with one process.
   */
  void ComputePieceExtent(const int whole[6], int piece[6]);

  /**
   * Extent of the input this process rendered from in the last render (ghost slices included;
   * the whole extent in serial; empty when the process owned no slice).
   */
  vtkGetVector6Macro(LastPieceExtent, int);

  /// In a parallel pipeline these update only this process's slab of the input.
  void Update(int port) override;
  void Update() override;

  /**
   * The input image; for image-block input its first block with point scalars (so that props
   * which check a volume mapper's input before drawing, as ParaView's vtkPVLODVolume does, draw
   * the blocks), nullptr when none has samples.
   */
  vtkDataSet* GetInput() override;
  using vtkVolumeMapper::GetInput;

  /// Bounds of the whole input (in a parallel pipeline: of the whole extent, not the piece).
  double* GetBounds() VTK_SIZEHINT(6) override;
  void GetBounds(double bounds[6]) override { this->vtkAbstractMapper3D::GetBounds(bounds); }

  /**
   * The float image of the last render: line integrals in world units, one
   * pixel per viewport pixel, spacing = world pixel size. Empty before the first render.
   */
  vtkImageData* GetLastProjection();

  /// The pyramid filter the mapper runs (for its settings and truncation errors).
  vtkSplineWaveletPyramid* GetPyramidFilter();

  /// Number of pyramid levels of the current input (updates the pyramid; image blocks: 7, the
  /// levels 0-6 the bricks reduce to).
  int GetNumberOfLevels();

protected:
  vtkWaveletSplatVolumeMapper();
  ~vtkWaveletSplatVolumeMapper() override;
  int FillInputPortInformation(int port, vtkInformation* info) override;

  int RequestedLevel = 0;
  double Step = 1.0;
  int GridDegree = 3;
  int SplineDegree = 3;
  int Method = LEAST_SQUARES;
  int Oversampling = 32;
  int Kernel = SLICE_STENCILS;
  double InteractiveUpdateRate = 1.0;
  vtkTypeBool InteractiveAdjustLevel = 1;
  int InteractiveLevel = -1;
  double CostModel[2] = { 2e-7, 0.01 };
  vtkTypeBool FixedCostModel = 0;
  double SkipBelow = 0.0;
  double LastSkipErrorBound = 0.0;
  double SkipFraction = 0.1;
  double ErrorBudget = 0.0;
  double InteractiveErrorBudget = 0.0;
  double LastSkipThreshold = 0.0;
  double LastSkipL2Bound = 0.0;
  vtkTypeBool FootprintLevel = 1;
  vtkTypeBool PreClassify = 0;
  int VectorMode = COMPONENT;
  int VectorComponent = 0;
  vtkTypeBool HounsfieldInput = 0;
  double MuWater = 0.0193;
  vtkTypeBool ExactPerspective = 1;
  vtkTypeBool AutomaticWindowLevel = 1;
  double Window = 1.0;
  double Level = 0.5;

  int LastLevel = -1;
  double LastStep = 0;
  int LastGridDegree = 0;
  double LastPredictedError = 0;
  int LastBudgetMet = -1;
  double LastSplatError = 0;
  bool LastInteractive = false;
  double LastFrameSeconds = 0;
  bool LastFrameReused = false;
  double LastSetupSeconds = 0, LastSplatSeconds = 0, LastFiltersSeconds = 0, LastDisplaySeconds = 0;
  vtkMultiProcessController* Controller = nullptr;
  int ParallelCoarsestLevel = 2;
  int LastPieceExtent[6] = { 0, -1, 0, -1, 0, -1 };
  int DisplayProcess = -1;
  bool BoundsIncludeSplatReach = false;
  int DeliveredWholeExtent[6] = { 0, -1, 0, -1, 0, -1 };

private:
  vtkWaveletSplatVolumeMapper(const vtkWaveletSplatVolumeMapper&) = delete;
  void operator=(const vtkWaveletSplatVolumeMapper&) = delete;
  bool UpdatePyramid(vtkVolume* vol, bool inputUpdated = false);
  /// The frame's screens: `r` limited by the depth buffer (opaque actors, serial renders) and the
  /// emission modes' chords; the frame kept in Internals for Render.
  bool FinishScreens(vtkRenderer* ren, const wsplat::LevelView& view, int level, const wsplat::VolumeGeometry& splatGeom,
    const wsplat::VolumeGeometry& geom, const std::array<std::size_t, 3>& size, const wsplat::Screen& screen,
    const wsplat::RenderOptions& opt, bool collectiveOrEmpty, wsplat::RenderResult& r);
  /// `r` (the whole X-ray) made the X-ray up to each pixel's eye depth `depth` (the depth buffer):
  /// cumulative frames in front of planes through the depths that fall inside the volume.
  bool DepthLimitFrame(const wsplat::LevelView& view, int level, const wsplat::VolumeGeometry& geom,
    const std::array<std::size_t, 3>& size, const wsplat::Screen& screen, const wsplat::RenderOptions& opt,
    const std::vector<float>& depth, wsplat::RenderResult& r);
  bool PrepareBlocks(vtkRenderer* ren, vtkVolume* vol, vtkCompositeDataSet* blocks);
  bool PrepareBlocksInParallel(
    vtkRenderer* ren, vtkVolume* vol, vtkCompositeDataSet* blocks, const wsplat::Collective& all);
  vtkCompositeDataSet* UpdateBlocksInParallel();
  bool PreparePyramid(vtkVolume* vol, const wsplat::Collective& all, bool inputUpdated);
  bool SplatFrame(const wsplat::LevelView& view, int level, const wsplat::VolumeGeometry& geom,
    const wsplat::Screen& screen, const wsplat::RenderOptions& opt, bool empty, const wsplat::Collective& all,
    wsplat::RenderResult& r);
  void RecordFrame(int level, const wsplat::RenderOptions& opt, const wsplat::RenderResult& r, bool interactive,
    bool empty, const wsplat::Collective& all, const wsplat::Screen& screen, const wsplat::VolumeGeometry& geom,
    int levels);
  bool UpdateInput();
  bool UpdateDeliveredInput(vtkAlgorithm* producer, int port);
  bool HasDeliveredWholeExtent() const;
  bool IsParallel() const;
  void SetStageTimes(double setup, double splat, double filters, double display);
  struct Internals;
  Internals* Internal;
};

#endif
