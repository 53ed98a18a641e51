// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatRenderer.h
 * @brief The splatting engine: one pyramid level + one parallel view -> float X-ray image (no VTK types).
 *
 * Method 2 (least-squares, the paper's proposal): every nonzero coefficient of
 * level j adds the stencil of the per-view kernel table xi (eq. (12)) to a 2D
 * grid of step H_j = 2^j h s (s: the smallest voxel spacing), the grid is
 * converted dual -> spline (DualToSpline) and the spline is evaluated at the
 * pixel centres (SplineToScreen, the B-spline interpolation to screen
 * resolution followed by spline -> cardinal). Method 1 (Gross et al.) adds
 * samples of the exact splat chi at every pixel instead.
 *
 * Output: image(i, j) = line integral (scalar x world length) of the level-j
 * spline model sum_k c_j(k) phi_{j,k} along Frame.Direction through the pixel
 * centre Center + (i - (W-1)/2) P X + (j - (H-1)/2) P Y; row-major, i fastest.
 *
 * Determinism: coefficients are split into a number of chunks that depends
 * only on the data and the grid size, each chunk accumulates in double into a
 * private grid, and the grids are summed in chunk order: the image is
 * bit-identical for every thread count.
 *
 * Caching: the kernel table and the predicted error are kept for the last
 * (direction, lattice, step, degree, oversampling) and rebuilt only when one
 * of these changes, so pan and zoom that keep the grid step re-use them.
 *
 * Thread safety: one renderer per thread (it owns its caches); Render runs its
 * work through options.Parallel.
 */
#ifndef wsplatRenderer_h
#define wsplatRenderer_h

#include "wsplatKernelTable.h"
#include "wsplatParallel.h"
#include "wsplatPyramid.h"
#include "wsplatSplat.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <array>
#include <limits>
#include <memory>
#include <vector>

namespace wsplat
{
/// World placement of the level-0 lattice: x(k) = Origin + Direction (Spacing * k).
struct VolumeGeometry
{
  glm::dvec3 Origin{ 0.0 };
  glm::dvec3 Spacing{ 1.0 };
  glm::dmat3 Direction{ 1.0 };
};

/// Per x-line summaries of a level (Size[1] x Size[2] lines, y fastest): max |c| (rounded up to
/// float) and sum |c|. With them, lines that a skip threshold would drop are not read at all.
struct LineSummary
{
  std::vector<float> MaxAbs;
  std::vector<double> SumAbs;
};

/// Read-only view of one level's coefficients (float or double).
struct LevelView
{
  const float* Float = nullptr;
  const double* Double = nullptr;
  pyramid::Dims Size{ { 0, 0, 0 } };
  std::array<int, 3> Log2Step{ { 0, 0, 0 } };
  /// Optional line summaries (SummarizeLines); must describe these coefficients.
  const LineSummary* Lines = nullptr;
};

/// A block of one level's coefficients whose first coefficient is lattice index Offset of the
/// level (blocks of one render share its geometry and must not overlap).
struct LevelBlock
{
  LevelView View;
  std::array<long long, 3> Offset{ { 0, 0, 0 } };
  /// Optional summaries of the block (max |c| rounded up, sum |c|): when max |c| is at most the
  /// skip threshold the block is passed over unread. Negative SumAbs: unknown.
  double MaxAbs = std::numeric_limits<double>::infinity();
  double SumAbs = -1.0;
};

/// Summaries of every x line of a level, for LevelView::Lines (one pass over the coefficients).
LineSummary SummarizeLines(const LevelView& level);

/// A parallel-projection screen.
struct Screen
{
  ScreenFrame Frame;
  glm::dvec3 Center{ 0.0 };
  int Width = 512, Height = 512;
  double Pixel = 1.0; ///< world size of a pixel
};

enum class SplatMethod
{
  LeastSquares,  ///< Method 2
  FullResolution ///< Method 1
};

struct RenderOptions
{
  int SplatDegree = 3;     ///< degree of the volume B-splines (the pyramid's)
  double Step = 1.0;       ///< h: grid step of level 0 in units of the smallest voxel spacing
  int GridDegree = 3;      ///< n_g in {0, 1, 3, 5}
  SplatMethod Method = SplatMethod::LeastSquares;
  int Oversampling = 32;   ///< kernel-table points per grid step (Method 1: per pixel)
  bool AccurateError = true; ///< 2D eq. (10) at the view; else the tensor 1D model
  std::size_t MaxGridBytes = std::size_t(1) << 30; ///< refuse grids larger than this
  bool FloatAccumulation = false; ///< accumulate in float (for comparison only; default double)
  /**
   * Clipping half-spaces (n, d): the part of the volume with n . x + d >= 0 (world) is kept. A
   * basis function cut by a plane is splatted with the fraction of its mass on the kept side
   * (exact for planes normal to a lattice axis, the normal law of the sum of 12 uniform steps
   * otherwise); one wholly outside is skipped. Accurate away from the planes; within about two
   * voxels of a plane the cut is smoothed over the basis function's support.
   */
  std::vector<glm::dvec4> ClipPlanes;
  /// Skip coefficients with |c| <= SkipBelow (default 0: only exact zeros). The skipped ones bound
  /// the image error: |error|_1 <= sum_skipped |c| |det A| (RenderResult::SkippedMass).
  double SkipBelow = 0.0;
  ParallelFor Parallel;
};

struct RenderResult
{
  std::vector<float> Image;
  int Width = 0, Height = 0;
  int Level = 0;
  double Step = 1.0;        ///< h
  double GridStep = 1.0;    ///< H_j in world units
  int GridDegree = 3;
  double PredictedError = 0.0; ///< eq. (10): relative L2 error of one splat on the grid (worst case)
  double TablesSeconds = 0, SplatSeconds = 0, FiltersSeconds = 0, TotalSeconds = 0;
  std::size_t Splats = 0;   ///< coefficients splatted
  std::size_t Skipped = 0;  ///< zero, small (SkipBelow) or off-screen coefficients skipped
  double SkippedMass = 0;   ///< sum of |c| |det A| over coefficients skipped for being small
  double TotalMass = 0;     ///< sum of |c| |det A| over all coefficients
  /// Bound on the relative L1 image error from skipping: SkippedMass / TotalMass (exact bound for
  /// nonnegative data and a screen covering the projection).
  double SkipErrorBound() const { return this->TotalMass > 0 ? this->SkippedMass / this->TotalMass : 0.0; }
  int GridNu = 0, GridNv = 0;
  std::size_t StencilNodes = 0; ///< grid-node updates of the splat step (splats x stencil size)
  bool TableReused = false;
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
   * Render the blocks of one level together: one grid, one table, one filter pass, as if they
   * were one volume whose coefficients outside the blocks are zero (sparse volumes, bricks).
   */
  RenderResult Render(const std::vector<LevelBlock>& blocks, int levelIndex, const VolumeGeometry& geometry,
    const Screen& screen, const RenderOptions& options);

  /// The kernel table of the last render (valid until the next Render).
  const KernelTable* LastTable() const;

  /// Lattice-to-world matrix A of a level: Direction diag(Spacing 2^Log2Step).
  static glm::dmat3 LatticeMatrix(const VolumeGeometry& g, const std::array<int, 3>& log2Step);

  /// A screen that shows the whole volume: centred on its world bounding box, pixel so that it fits.
  static Screen FitScreen(const VolumeGeometry& g, const pyramid::Dims& size, const ScreenFrame& frame,
    int width, int height, double margin = 1.05);

private:
  struct Cache;
  std::unique_ptr<Cache> State;
};
} // namespace wsplat
#endif
