// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatRendererFrame.h
 * @brief Internal to SplatRenderer (not installed): its per-view caches, the state one render
 * passes from stage to stage, and the helpers its stage files share (wsplatRenderer.cxx: set-up,
 * splat and pixels; wsplatRendererSkip.cxx: the automatic skip; wsplatRendererPerspective.cxx:
 * the camera of a perspective screen).
 */
#ifndef wsplatRendererFrame_h
#define wsplatRendererFrame_h

#include "wsplatGridFilters.h"
#include "wsplatPerspective.h"
#include "wsplatPerspectiveSlices.h"
#include "wsplatRenderer.h"
#include "wsplatSliceGrid.h"
#include "wsplatSliceSplat.h"

#include <map>
#include <memory>
#include <tuple>
#include <vector>

namespace wsplat
{
namespace detail
{
/// f(k) for the lattice index k of every corner of every non-empty block (of its kept box when
/// `kept` and the block is Restricted).
template <class F>
inline void ForEachCorner(const std::vector<LevelBlock>& blocks, F f, bool kept = true)
{
  for (const LevelBlock& b : blocks)
  {
    if (b.View.Size[0] * b.View.Size[1] * b.View.Size[2] == 0)
      continue;
    const bool restricted = kept && b.Restricted;
    if (restricted && b.KeptLo[0] > b.KeptHi[0])
      continue;
    for (int corner = 0; corner < 8; ++corner)
    {
      glm::dvec3 k;
      for (int a = 0; a < 3; ++a)
      {
        const double lo = restricted ? static_cast<double>(b.KeptLo[a]) : 0.0;
        const double hi = restricted ? static_cast<double>(b.KeptHi[a]) : b.View.Size[a] - 1.0;
        k[a] = static_cast<double>(b.Offset[a]) + (((corner >> a) & 1) ? hi : lo);
      }
      f(k);
    }
  }
}

/// The splat step's tallies into a render's result (masses times the lattice cell's volume).
inline void StoreTallies(const SplatTally& t, const glm::dmat3& A, int gridNu, int gridNv, RenderResult& res)
{
  res.GridNu = gridNu;
  res.GridNv = gridNv;
  const double cell = std::fabs(glm::determinant(A));
  res.Splats = t.Splats;
  res.Skipped = t.Skipped;
  res.StencilNodes = t.StencilNodes;
  res.SkippedMass = t.SkippedMass * cell;
  res.TotalMass = t.TotalMass * cell;
  res.MassScale = t.MassScale;
}

/// Grid nodes beyond the support that the dual -> spline filter needs (boundary error < 1e-9).
inline int FilterMargin(int ng)
{
  return DualToSplineMargin(ng) + ng + 2;
}
} // namespace detail

/// The per-view set-ups of the last renders.
struct SplatRenderer::Cache
{
  // Slice grid: stencils and the eq. (10) error of its grid.
  std::vector<double> SliceKey;
  SliceStencils Stencils;
  double SliceError = 0;
  SliceWorkspacePtr Workspace = MakeSliceWorkspace();
  // Screen-aligned grid: the kernel table and its predicted error.
  std::vector<double> TableKey;
  std::unique_ptr<BoxSplineSplat> Splat;
  KernelTable Table;
  bool TableValid = false;
  std::vector<double> ErrorKey;
  double Error = 0;
  std::map<std::tuple<int, int, double>, double> Error1D;
  // Perspective slice grid: stencils and resampling polynomials of the last perspective view.
  std::vector<double> PerspectiveKey;
  PerspectiveSliceStencils PerspectiveStencils;
  PerspectiveWorkspacePtr PerspectiveBuffers = MakePerspectiveWorkspace();
};

/// One render's inputs and the state passed from stage to stage.
struct SplatRenderer::Frame
{
  int Level = 0;
  const VolumeGeometry* Geometry = nullptr;
  const Screen* View = nullptr;
  const RenderOptions* Opt = nullptr;
  glm::dmat3 A{ 1.0 };
  double SMin = 1;
  bool Lsq = true;
  int Ng = 3;
  bool UseSlices = false;
  SliceGrid Slices;
  std::array<long long, 2> Lo{ { 0, 0 } }; // slice grid: node index of the grid's first node
  double H = 1; // screen-aligned grid: step in world units
  int Q = 2;
  double Su0 = 0, Sv0 = 0; // offset of the first pixel from the screen centre
  std::unique_ptr<PerspectiveSplats> Splats; // perspective screens: the local affine splats
  bool UsePerspectiveSlices = false; // perspective screens on the perspective slice grid
  PerspectiveSliceGrid PerspectiveGrid;
  double Obliquity = 1; // perspective: the largest 1 / cos of a ray's angle to the axis over the box
  double Skip = 0; // |c s| at or below which coefficients are skipped
  double SplatNorm = 0, SupportArea = 0, SignedMass = 0; // the terms of bound (*) of wsplatSkip.h
  std::vector<LineSummary> OwnLines; // summaries the renderer made for blocks that had none
  MagnitudeHistogram Local; // the blocks' mass by exponent (automatic skip)
  bool MassFromHistogram = false; // kept boxes: the skipped mass is the histogram's
  bool SkipAtBinEdge = false; // the automatic threshold decides (a power of two less one ulp)
  Grid2D Grid;
};
} // namespace wsplat
#endif
