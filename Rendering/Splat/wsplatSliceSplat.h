// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSliceSplat.h
 * @brief The splat step of Method 2 on a slice grid: every lattice slice a dense 2D correlation (no VTK types).
 *
 * Contract. For blocks of one level's coefficients and the stencils of a view (wsplatSliceGrid.h),
 * adds to every node l of the grid window [Lo, Lo + N) (grid indices; Lo[a] a multiple of M_a)
 *
 *   g(l) = sum_k c'(k) MassFactor xi(l - z(k)),
 *
 * c'(k) = c(k) x (the kept fraction of the clipping planes), over the coefficients with
 * |c'(k)| > SkipBelow whose stencil reaches the window. Grid values are row-major (axis 0 fastest).
 *
 * How: the coefficients of one slice and class are copied, as float, into a zero-padded image (rows
 * along grid axis 0), and each output class is one dense correlation of that image with the
 * float sub-stencil, accumulated in float over the stencil's taps (at most a few hundred terms)
 * and added to the double grid once per slice, so rounding stays at float level per slice and
 * double level across slices. With `conserveMass` (every stencil lies wholly in the window) the
 * grid is then scaled so that its sum is exactly MassFactor x the sum of the splatted c' (the
 * float rounding leaves ~1e-9 of it; the scale changes no node by more than that), unless that
 * sum nearly cancels (|sum c'| < 1e-6 sum |c'|) or the scale would differ from 1 by more than
 * 1e-6 (signed data whose sum nearly cancels: the scale would depend on the data's rounding). Output rows are shared out in bands, every band adds the slices in
 * the same order: the grid is bit-identical for every thread count. Rows of zero coefficients
 * are passed over; lines whose summary is below the threshold are not read; a block whose
 * summary is below it is passed over unread.
 *
 * Thread safety: reentrant; the work runs through the given ParallelFor.
 */
#ifndef wsplatSliceSplat_h
#define wsplatSliceSplat_h

#include "wsplatClip.h"
#include "wsplatLevelView.h"
#include "wsplatParallel.h"
#include "wsplatSliceGrid.h"

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

namespace wsplat
{
/// What one splat step did (the same meaning as RenderResult's fields).
struct SplatTally
{
  std::size_t Splats = 0, Skipped = 0, StencilNodes = 0;
  double SkippedMass = 0, TotalMass = 0; ///< sums of |c'| (not yet times |det A|)
  double SplattedSum = 0;                ///< sum of the splatted c' (signed)
  /// The scale the mass correction applied to the grid (1: none): the float rounding of the
  /// per-slice accumulation, about 1e-9 for data of one sign (not summed by Add).
  double MassScale = 1.0;
  void Add(const SplatTally& o)
  {
    this->SplattedSum += o.SplattedSum;
    this->Splats += o.Splats;
    this->Skipped += o.Skipped;
    this->StencilNodes += o.StencilNodes;
    this->SkippedMass += o.SkippedMass;
    this->TotalMass += o.TotalMass;
  }
};

/// One slice (local index along the slice axis) of one block: the unit of work of the slice splats.
struct SliceUnit
{
  std::size_t Block;
  long long Slice;
};

/**
 * The slices of `blocks` along `sliceAxis` (in-plane axes `axes`) that a slice splat reads: every
 * block's slices within its kept box (when Restricted and without clipping); a block whose summary
 * is at or below skipBelow is passed over unread. blockTallies[b] receives what block b leaves
 * unread (sized by the call). Throws std::invalid_argument when a block reaches beyond
 * [firstSlice, lastSlice].
 */
std::vector<SliceUnit> ListSliceUnits(const std::vector<LevelBlock>& blocks, int sliceAxis, const std::array<int, 2>& axes,
  long long firstSlice, long long lastSlice, double skipBelow, const ClipSet& clip, std::vector<SplatTally>& blockTallies);

namespace detail
{
/// What a slice splatter reads (SplatSlices, SplatPerspectiveSlices): the blocks, the stencils and
/// their grid, the window [Lo, Lo + Count) of grid nodes, the skip threshold and the clipping.
template <class StencilsType, class GridType>
struct SplatterInputs
{
  const std::vector<LevelBlock>& Blocks;
  const StencilsType& Stencils;
  const GridType& Grid;
  std::array<long long, 2> Lo;
  std::array<int, 2> Count;
  double Skip;
  const ClipSet& Clip;
};
} // namespace detail

/// Buffers that SplatSlices keeps between calls (one per renderer; not shared by concurrent calls).
struct SliceWorkspace;
using SliceWorkspacePtr = std::unique_ptr<SliceWorkspace, void (*)(SliceWorkspace*)>;
SliceWorkspacePtr MakeSliceWorkspace();

/**
 * Splat `blocks` with `stencils` onto the window of nodes [lo[a], lo[a] + count[a]) and return
 * the grid values (count[0] x count[1], double). Every block's slices must lie in the stencils'
 * slice range.
 */
std::vector<double> SplatSlices(const std::vector<LevelBlock>& blocks, const SliceStencils& stencils,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, double skipBelow, const ClipSet& clip,
  const ParallelFor& pf, SliceWorkspace& workspace, SplatTally& tally, bool conserveMass = false);

/**
 * The transpose of SplatSlices (no skip, no clipping) for one block: out(k) = share(k) sum_l
 * grid(l) g_k(l) over the window [lo, lo + count), g_k the float stencil of k's slice and class
 * (SliceStencils::At) and share(k) the block's domain shares, for every coefficient of the block
 * (out: its lattice, x fastest; the view's values are not read). Slices run through pf.
 */
void SplatSlicesAdjoint(const LevelBlock& block, const SliceStencils& stencils, const std::array<long long, 2>& lo,
  const std::array<int, 2>& count, const double* grid, double* out, const ParallelFor& pf);
} // namespace wsplat
#endif
