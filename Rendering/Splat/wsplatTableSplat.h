// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatTableSplat.h
 * @brief The splat step on a screen-aligned grid with a per-view kernel table (no VTK types).
 *
 * Contract. Adds to node (i, j) of `grid` (screen offset (OriginU + H i, OriginV + H j)) the table
 * kernel of every coefficient with |c'| > SkipBelow (c' = c x the kept fraction of the clipping
 * planes) at its screen offset u(k) = (cu0 + k . du, cv0 + k . dv) (k: the block's offset plus the
 * local index): the stencils of the four nearest table phases, bilinearly weighted
 * (wsplatKernelTable.h). This is Method 1 (a table of chi samples, the grid being the pixels) and
 * the table variant of Method 2 (eq. (12) tabulated at Q phases per grid step); the default
 * Method 2 splats exact stencils on a slice grid instead (wsplatSliceSplat.h).
 *
 * SplatPerspective is the same step for a perspective camera (wsplatPerspective.h): every centre
 * projected exactly, the table kernel weighted by the local splat's mass, and the weights times
 * m^2 added to a second grid for CorrectSecondMoments.
 *
 * Determinism: lines are split into a number of chunks that depends only on the data and the grid
 * size, each chunk accumulates into a private grid, and the grids are summed in chunk order.
 *
 * Thread safety: reentrant; the work runs through the given ParallelFor.
 */
#ifndef wsplatTableSplat_h
#define wsplatTableSplat_h

#include "wsplatClip.h"
#include "wsplatGridFilters.h"
#include "wsplatKernelTable.h"
#include "wsplatLevelView.h"
#include "wsplatPerspective.h"
#include "wsplatSliceSplat.h"

#include <glm/glm.hpp>

#include <vector>

namespace wsplat
{
/// Fill grid.Values (grid.Nu x grid.Nv, set by the caller) with the table splats of `blocks`.
void SplatWithTable(const std::vector<LevelBlock>& blocks, const KernelTable& table, double cu0, double cv0,
  const glm::dvec3& du, const glm::dvec3& dv, double skipBelow, const ClipSet& clip, bool floatAccumulation,
  std::size_t maxGridBytes, const ParallelFor& pf, Grid2D& grid, SplatTally& tally);

/**
 * The transpose of SplatWithTable for one block with no skip and no clipping, for the X-ray's
 * adjoint: out[k] (the block's coefficients, in its order) = the share of coefficient k times
 * the dot product of its bilinearly weighted table stencil with `grid` (the same placement,
 * phases and culling as the forward). Threaded over the block's lines.
 */
void SplatWithTableAdjoint(const LevelBlock& block, const KernelTable& table, double cu0, double cv0,
  const glm::dvec3& du, const glm::dvec3& dv, const Grid2D& grid, double* out, const ParallelFor& pf);

/**
 * The perspective splat step: grid.Values receives G_0 and `magnified` G_2 (wsplatPerspective.h)
 * of the coefficients of `blocks` on the lattice x(k) = origin + A k; `table` is the parallel
 * splat's kernel table along the camera's direction, on the grid's step.
 */
void SplatPerspective(const std::vector<LevelBlock>& blocks, const KernelTable& table, const glm::dvec3& origin,
  const glm::dmat3& A, const PerspectiveSplats& splats, double skipBelow, const ClipSet& clip,
  std::size_t maxGridBytes, const ParallelFor& pf, Grid2D& grid, std::vector<double>& magnified, SplatTally& tally);
} // namespace wsplat
#endif
