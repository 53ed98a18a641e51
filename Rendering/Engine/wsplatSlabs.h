// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatSlabs.h
 * @brief Slab decomposition of a volume over processes for distributed splatting (no VTK types).
 *
 * X-ray projection is linear, so a volume split into slabs along its third lattice axis projects
 * to the sum of the slabs' projections, provided every process splats exactly the coefficients
 * of the global pyramid that it owns. Each process therefore reads its owned slices plus ghost
 * slices on both sides and builds the pyramid of that piece:
 *
 * - ghost width: 24 + 26 2^L slices for levels up to L. The interpolation prefilter's pole
 *   |z| = 0.268 (cubic) decays to 2e-14 over 24 samples; each REDUCE applies a recursive filter
 *   whose poles have |z| <= 0.54 per coarse sample, 26 coarse samples (26 2^j fine) take it to
 *   1e-7. Owned coefficients of the piece's pyramid then equal the global ones to about 1e-7
 *   relative (measured: TestSlabs, Testing/mpi).
 * - alignment: piece starts are multiples of 2^L slices, so that coefficient i of level j of the
 *   piece is global coefficient i + ReadBegin / 2^j and the piece's coarse lattices coincide with
 *   the global ones.
 * - ownership: level-j coefficient k belongs to the rank whose owned slices contain 2^j k; the
 *   first rank also owns every coefficient before slice 0 and the last rank every one past the
 *   last slice (the basis functions of coarse levels that overlap the domain's faces).
 *
 * Thread safety: plain functions of their arguments.
 */
#ifndef wsplatSlabs_h
#define wsplatSlabs_h

#include "wsplatRenderer.h"

#include <functional>
#include <vector>

namespace wsplat
{
/// One process's slab: owned slices [OwnedBegin, OwnedEnd), read slices [ReadBegin, ReadEnd].
struct SlabPiece
{
  int OwnedBegin = 0, OwnedEnd = 0;
  int ReadBegin = 0, ReadEnd = -1; ///< inclusive; ReadEnd < ReadBegin when nothing is read
  bool Last = false;               ///< the last rank (owns the tail of every level)
  bool Empty() const { return this->OwnedEnd <= this->OwnedBegin; }
};

/// Ghost slices on each side for levels 0..coarsestLevel: 24 + 26 2^coarsestLevel.
int SlabGhostSlices(int coarsestLevel);

/// The slab of `rank` among `ranks` for a volume of `slices` slices, for levels 0..coarsestLevel.
/// Throws std::invalid_argument for slices < 1, ranks < 1, rank outside [0, ranks) or a negative level.
SlabPiece SlabForRank(int slices, int rank, int ranks, int coarsestLevel);

/**
 * The owned slices [first, end) of a level of the piece's pyramid, in the piece's coefficient
 * indices: `log2StepZ` is the level's step along the third axis, `latticeFirst` the lattice index
 * of its coefficient 0 (wsplatPyramid.h), `pieceSlices` its number of coefficient slices (the
 * first rank owns those before slice 0, the last rank those to the end).
 */
void OwnedSliceRange(const SlabPiece& piece, int log2StepZ, long long latticeFirst, int pieceSlices, int& first, int& end);

/**
 * The owned coefficients of one level of a piece's pyramid. `pieceLevel` views the level built
 * from the piece's slices [ReadBegin, ReadEnd]; `geometry` is the piece's level-0 geometry
 * (origin at slice ReadBegin) and is moved to the first owned coefficient's slice. The result
 * may have Size[2] = 0 (nothing owned at this level). Line summaries are dropped. `geometry` is
 * the piece's level-0 geometry (origin at slice ReadBegin) and stays so: the owned view's First
 * (lattice index of its coefficient 0, wsplatPyramid.h) places it.
 */
LevelView OwnedSlices(const LevelView& pieceLevel, const SlabPiece& piece, VolumeGeometry& geometry);

/// In-place reduction of a vector across processes (every process calls it with the same length).
using Reduction = std::function<void(std::vector<double>&)>;

/**
 * The automatic skip of a parallel render (RenderOptions::Scene): the whole level's mass by
 * exponent (the owned coefficients' histograms summed) and lattice box, in the piece's lattice
 * coordinates, so that every process computes the single-process threshold. `owned` as
 * OwnedSlices returns it (summarised here when it has no Lines; Size[2] = 0 when nothing is
 * owned). Every process must call it: two reductions, `sum` then `min`.
 */
RenderOptions::SkipScene SkipSceneOfSlabs(const LevelView& owned, const SlabPiece& piece, const Reduction& sum,
  const Reduction& min, const ParallelFor& pf = ParallelFor());
} // namespace wsplat
#endif
