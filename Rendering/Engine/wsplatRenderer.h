// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatRenderer.h
 * @brief The splatting engine: one pyramid level + one parallel view -> float X-ray image (no VTK types).
 *
 * A frame is the paper's pipeline in four stages, each a unit of its own:
 *  1. view set-up (what depends on the view, not on the coefficients; cached per view): the slice
 *     grid of the view and its exact stencils (wsplatSliceGrid.h), or a kernel table
 *     (wsplatKernelTable.h), and the predicted error of eq. (10);
 *  2. splat: every coefficient of level j adds its least-squares kernel (eq. (12)) to the dual
 *     grid (wsplatSliceSplat.h: one dense correlation per lattice slice; wsplatTableSplat.h:
 *     table stencils at interpolated phases);
 *  3. dual -> spline: the Gram filter (b^{2n_g+1} x b^{2n_g+1})^{-1} (DualToSpline);
 *  4. cardinal at screen resolution: the grid spline evaluated at the pixel centres
 *     (SplineToScreenAffine on a slice grid, SplineToScreen on a screen-aligned one).
 *
 * Method 2 (least squares, the paper's proposal) puts the grid on the projected lattice of the
 * level (grid step h_j = 2^j h along the lattice axes of a slice, snapped to a ratio P / M of
 * lattice steps) and splats exact stencils; Kernel = Table keeps the screen-aligned grid of step
 * H_j = 2^j h s (s: the smallest voxel spacing) with tabulated kernels. Method 1
 * (Gross et al.) adds samples of the exact splat chi at every pixel (a table of chi).
 *
 * Output: image(i, j) = line integral (scalar x world length) of the level-j
 * spline model sum_k c_j(k) phi_{j,k} along Frame.Direction through the pixel
 * centre Center + (i - (W-1)/2) P X + (j - (H-1)/2) P Y; row-major, i fastest. A perspective
 * screen integrates along the ray from Screen::Camera through that point instead: on the
 * perspective slice grid (wsplatPerspectiveSlices.h: every slice's homothety onto a base plane,
 * resampled and correlated, the rays' directions on the grid), or with Kernel = Table (and where
 * no slice axis qualifies) every coefficient at its exact projected centre with its local affine
 * splat (wsplatPerspective.h) on a screen-aligned grid with a kernel table.
 *
 * Determinism: the work is split into pieces that depend only on the data and the grid, and
 * partial sums are added in a fixed order: the image is bit-identical for every thread count.
 *
 * Caching: the view set-up is kept for the last view and rebuilt only when it changes; the slice
 * grid is anchored at the world origin, so panning and zooming re-use it.
 *
 * Thread safety: one renderer per thread (it owns its caches); Render runs its
 * work through options.Parallel.
 */
#ifndef wsplatRenderer_h
#define wsplatRenderer_h

#include "wsplatKernelTable.h"
#include "wsplatLevelView.h"
#include "wsplatParallel.h"
#include "wsplatPyramid.h"
#include "wsplatScreen.h"
#include "wsplatSplat.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <array>
#include <limits>
#include <memory>
#include <vector>

namespace wsplat
{
enum class SplatMethod
{
  LeastSquares,  ///< Method 2
  FullResolution ///< Method 1
};

/// How Method 2 forms its least-squares kernels.
enum class SplatKernel
{
  SliceStencils, ///< exact stencils on the slice grid of the view (default)
  Table          ///< a kernel table on a screen-aligned grid, bilinear in the phase (Oversampling)
};

struct RenderOptions
{
  int SplatDegree = 3;     ///< degree of the volume B-splines (the pyramid's)
  double Step = 1.0;       ///< h: grid step of level 0 in units of the smallest voxel spacing
  int GridDegree = 3;      ///< n_g in {0, 1, 3, 5}
  SplatMethod Method = SplatMethod::LeastSquares;
  /// Method 2's kernels. Slice stencils need a grid step within [1/16, 4] lattice steps along the
  /// slice axes; otherwise the table is used.
  SplatKernel Kernel = SplatKernel::SliceStencils;
  int Oversampling = 32;   ///< kernel-table points per grid step (Method 1: per pixel; table kernels)
  /// Table kernels: 2D eq. (10) at the view (else the tensor 1D model). Slice stencils always
  /// evaluate eq. (10) exactly on their grid.
  bool AccurateError = true;
  std::size_t MaxGridBytes = std::size_t(1) << 30; ///< refuse grids larger than this
  bool FloatAccumulation = false; ///< table kernels: accumulate in float (for comparison only)
  /// Cone-beam slice stencils: correlate a stencil as separable terms (a row and a column pass)
  /// where at most two terms reach this relative residual and cost less (the central ray along a
  /// lattice axis: one exact term). Default 1e-5 (the image moves by ~1e-7 relative, far below
  /// level 0's own error); 0: always the 2D stencil.
  double SeparableTolerance = 1e-5;
  /**
   * Clipping half-spaces (n, d): the part of the volume with n . x + d >= 0 (world) is kept. A
   * basis function cut by a plane is splatted with the fraction of its mass on the kept side
   * (exact for planes normal to a lattice axis, the normal law of the sum of 12 uniform steps
   * otherwise); one wholly outside is skipped. Accurate away from the planes; within about two
   * voxels of a plane the cut is smoothed over the basis function's support.
   */
  std::vector<glm::dvec4> ClipPlanes;
  /// Skip coefficients with |c s| <= SkipBelow (s: the domain share; default 0: only exact zeros).
  /// The skipped ones bound the image error: |error|_1 <= sum_skipped |c s| |det A|
  /// (RenderResult::SkippedMass).
  double SkipBelow = 0.0;
  /**
   * Automatic skip (wsplatSkip.h): also skip the smallest coefficients whose splats together
   * cannot change the X-ray by more than SkipFraction x the skip budget, in L2 relative to the
   * whole projection (a bound, eq. (*) of wsplatSkip.h, not an estimate). Default 0 (off; the
   * mapper and the CLI use 0.1); range [0, 1). Off with clipping planes. Needs the level's mass by
   * binary exponent: from the blocks' Lines, else one pass over the coefficients per render.
   */
  double SkipFraction = 0.0;
  /// The budget of SkipFraction (relative L2). <= 0 (default): the frame's predicted error,
  /// sqrt(LevelError^2 + (DetailRatio PredictedError)^2) (vtkSplineWaveletPyramid::PredictError).
  double SkipBudget = 0.0;
  /// For the default skip budget: the relative L2 error of the level against level 0
  /// (vtkSplineWaveletPyramid::GetTruncationError; default 0) and the ratio by which the
  /// volume's spectrum scales the per-splat error of eq. (10) (GetDetailRatio; default 1).
  double LevelError = 0.0;
  double DetailRatio = 1.0;
  /// When the blocks are one piece of a larger level (parallel renders): the whole level's mass by
  /// exponent and lattice box (index bounds, First included), so that every piece skips alike.
  struct SkipScene
  {
    MagnitudeHistogram Histogram;
    glm::dvec3 LatticeMin{ 0.0 }, LatticeMax{ -1.0 };
    /// Perspective screens: the camera-space depth range and the largest ray obliquity over the
    /// corners of every block of the level (SplatRenderer::PerspectiveRanges, reduced over the
    /// pieces), which set the skip's magnification; DepthMin > DepthMax: from the blocks given.
    double DepthMin = 1.0, DepthMax = 0.0, Obliquity = 1.0;
  };
  const SkipScene* Scene = nullptr;
  ParallelFor Parallel;
};

struct RenderResult
{
  std::vector<float> Image;
  int Width = 0, Height = 0;
  int Level = 0;
  double Step = 1.0;        ///< h (slice grid: the snapped step along its first axis, in units of s)
  double GridStep = 1.0;    ///< H_j in world units (slice grid: the square root of its cell area)
  bool SliceGrid = false;   ///< the grid was the view's slice grid (else screen-aligned)
  int SliceAxis = -1;       ///< slice grid: the lattice axis cut into slices
  std::array<double, 2> GridSteps{ { 0.0, 0.0 } }; ///< slice grid: lattice steps per grid step, per axis
  int GridDegree = 3;
  double PredictedError = 0.0; ///< eq. (10): relative L2 error of one splat on the grid (worst case)
  double TablesSeconds = 0, SplatSeconds = 0, FiltersSeconds = 0, TotalSeconds = 0;
  std::size_t Splats = 0;   ///< coefficients splatted
  std::size_t Skipped = 0;  ///< zero, small (SkipBelow) or off-screen coefficients skipped
  double SkippedMass = 0;   ///< sum of |c| |det A| over coefficients skipped for being small
  double TotalMass = 0;     ///< sum of |c| |det A| over all coefficients
  double SkipThreshold = 0; ///< the |c s| at or below which coefficients were skipped (SkipBelow or automatic)
  double SkipBudget = 0;    ///< the budget the automatic skip used (0: no automatic skip)
  /// Bound (*) of wsplatSkip.h on the L2 change of the image from the skipped small coefficients,
  /// relative to the L2 norm of the whole projection.
  double SkipL2Bound = 0;
  /// Integral of the rendered 2D function (sum of the grid's spline coefficients x cell area): the
  /// projected mass, whatever the pixels sample of it (Method 2; Method 1: sum of the image x P^2).
  double GridMass = 0;
  /// Slice grid: the scale the final mass correction applied (1: none; wsplatSliceSplat.h), what
  /// separates the stencils' mass from the float rounding of the accumulation.
  double MassScale = 1.0;
  /// Bound on the relative L1 image error from skipping: SkippedMass / TotalMass (exact bound for
  /// nonnegative data and a screen covering the projection).
  double SkipErrorBound() const { return this->TotalMass > 0 ? this->SkippedMass / this->TotalMass : 0.0; }
  int GridNu = 0, GridNv = 0;
  std::size_t StencilNodes = 0; ///< grid-node updates of the splat step (splats x stencil size)
  bool TableReused = false;
  /// Perspective screens: the range of the magnification D / z over the coefficients' box corners.
  bool Perspective = false;
  double MagnificationMin = 1.0, MagnificationMax = 1.0;
};

class SplatRenderer
{
public:
  SplatRenderer();
  ~SplatRenderer();
  SplatRenderer(const SplatRenderer&) = delete;
  SplatRenderer& operator=(const SplatRenderer&) = delete;

  /// Render level `levelIndex` (its coefficients in `level`) of a volume placed by `geometry`.
  RenderResult Render(const LevelView& level, int levelIndex, const VolumeGeometry& geometry,
    const Screen& screen, const RenderOptions& options);

  /**
   * Render the blocks of one level together: one grid, one set-up, one filter pass, as if they
   * were one volume whose coefficients outside the blocks are zero (sparse volumes, bricks).
   */
  RenderResult Render(const std::vector<LevelBlock>& blocks, int levelIndex, const VolumeGeometry& geometry,
    const Screen& screen, const RenderOptions& options);

  /**
   * The adjoint (transpose) of Render's linear map from the coefficients of `level` to the image,
   * for the same arguments: out(k) = sum_pixels image(p) d image(p) / d c(k), every coefficient of
   * the level (its lattice, x fastest; the view's values are not read). It is the exact
   * transpose, to rounding, of the map Render computes with no skipping (SkipFraction and
   * SkipBelow 0), no clipping planes, Method 2 on the slice grid or the kernel table's
   * screen-aligned grid (parallel) or the perspective slice grid (cone beam); cone beams on the
   * kernel table are refused (std::invalid_argument). Two parts of Render are not linear and
   * are left out: the slice splat's final mass correction (a scale within about 1e-9 of 1 for
   * data of one sign, taken only within 1e-6 of 1) and the limit of eq. (H)'s ray correction to
   * 40 nodes around the splatted ones (taken here on the whole grid window; the terms beyond are
   * below 1e-9 of the peak).
   */
  std::vector<double> Adjoint(const LevelView& level, int levelIndex, const VolumeGeometry& geometry,
    const Screen& screen, const RenderOptions& options, const double* image);

  /// The kernel table of the last render that used one (valid until the next Render).
  const KernelTable* LastTable() const;

  /// The cone beam of `screen` (its centre, frame and size kept): the camera at the centre minus
  /// distance t, the pixel 2 distance tan(viewAngle / 2) / height (viewAngle in degrees).
  static Screen ConeBeam(Screen screen, double distance, double viewAngleDegrees);

  /// Whether a screen can render a level: true for parallel screens; for a perspective one, when
  /// every basis function of the level lies in front of the camera (rays start there; a coarse
  /// level's wide supports may reach behind a close camera that its finer levels clear).
  static bool InFrontOfCamera(const LevelView& level, const VolumeGeometry& g, const Screen& screen, int splatDegree);

  /// Perspective screen: {depth min, depth max, largest obliquity} in camera space over the
  /// corners of the blocks (a piece's share of SkipScene's ranges; {inf, -inf, 1} for no block or
  /// a parallel screen).
  static std::array<double, 3> PerspectiveRanges(
    const std::vector<LevelBlock>& blocks, const VolumeGeometry& g, const Screen& screen);

  /// A screen that shows the whole volume: centred on its world bounding box, pixel so that it fits.
  static Screen FitScreen(const VolumeGeometry& g, const pyramid::Dims& size, const ScreenFrame& frame,
    int width, int height, double margin = 1.05);

private:
  struct Cache;
  struct Frame;
  std::unique_ptr<Cache> State;
  std::vector<LevelBlock> BeginFrame(const std::vector<LevelBlock>& input, int levelIndex,
    const VolumeGeometry& geometry, const Screen& screen, const RenderOptions& options, Frame& f);
  // The grid window of a slice grid (false: nothing on screen) and its pixels' grid coordinates.
  bool SliceWindow(const std::vector<LevelBlock>& blocks, const Frame& f, std::array<long long, 2>& lo,
    std::array<long long, 2>& hi, bool& whole) const;
  void SlicePixels(const Frame& f, double z00[2], double dzdi[2], double dzdj[2]) const;
  // The same for the perspective slice grid (the pixels' projective map).
  bool PerspectiveWindow(const std::vector<LevelBlock>& blocks, const Frame& f, std::array<long long, 2>& lo,
    std::array<long long, 2>& hi) const;
  void PerspectivePixels(const Frame& f, double num[2][3], double den[3], double ray[3][3]) const;
  // The screen-aligned grid of a kernel-table view (f.Grid's origin, step and size; false:
  // nothing on screen) and the coefficient centres' screen offsets u(k) = (cu0 + k . du, cv0 + k . dv).
  bool TableGrid(const std::vector<LevelBlock>& blocks, Frame& f, double& cu0, double& cv0, glm::dvec3& du,
    glm::dvec3& dv) const;
  void PrepareCamera(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  void SetUpView(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  void ChooseSkip(std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  void KeepAboveThreshold(std::vector<LevelBlock>& blocks, Frame& f);
  bool SplatOntoGrid(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  void ShowAtPixels(Frame& f, RenderResult& res);
  // Perspective screens on the perspective slice grid (wsplatPerspectiveSlices.h).
  bool SetUpPerspectiveSlices(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  bool SplatPerspectiveGrid(const std::vector<LevelBlock>& blocks, Frame& f, RenderResult& res);
  void ShowPerspectivePixels(Frame& f, RenderResult& res);
};
} // namespace wsplat
#endif
