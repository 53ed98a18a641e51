// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSlabs.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

namespace wsplat
{
int SlabGhostSlices(int coarsestLevel)
{
  if (coarsestLevel < 0 || coarsestLevel > 20)
  {
    throw std::invalid_argument("SlabGhostSlices: level must be in [0, 20]");
  }
  return 24 + 26 * (1 << coarsestLevel);
}

SlabPiece SlabForRank(int slices, int rank, int ranks, int coarsestLevel)
{
  if (slices < 1 || ranks < 1 || rank < 0 || rank >= ranks)
  {
    throw std::invalid_argument("SlabForRank: need slices >= 1, ranks >= 1 and 0 <= rank < ranks");
  }
  const int ghost = SlabGhostSlices(coarsestLevel);
  const long long align = 1LL << coarsestLevel;
  // Owned boundaries: an even split rounded down to the alignment; the last one is `slices`.
  auto split = [&](int r) {
    return r >= ranks ? slices : static_cast<int>((static_cast<long long>(slices) * r / ranks) / align * align);
  };
  SlabPiece p;
  p.OwnedBegin = split(rank);
  p.OwnedEnd = split(rank + 1);
  p.Last = rank == ranks - 1;
  if (p.Empty())
  {
    return p;
  }
  p.ReadBegin = static_cast<int>(std::max(0LL, static_cast<long long>(p.OwnedBegin - ghost)) / align * align);
  p.ReadEnd = p.Last ? slices - 1 : std::min(slices - 1, p.OwnedEnd - 1 + ghost);
  return p;
}

void OwnedSliceRange(const SlabPiece& piece, int log2StepZ, long long latticeFirst, int pieceSlices, int& first, int& end)
{
  first = end = 0;
  if (piece.Empty())
  {
    return;
  }
  const long long stepZ = 1LL << log2StepZ;
  // Global lattice index of the piece's coefficient i: ReadBegin / step + latticeFirst + i.
  const long long origin = piece.ReadBegin / stepZ + latticeFirst;
  auto clamp = [&](long long i) { return static_cast<int>(std::max(0LL, std::min<long long>(pieceSlices, i))); };
  first = piece.OwnedBegin == 0 ? 0 : clamp((piece.OwnedBegin + stepZ - 1) / stepZ - origin);
  end = piece.Last ? pieceSlices : clamp((piece.OwnedEnd + stepZ - 1) / stepZ - origin);
  end = std::max(first, end);
}

LevelView OwnedSlices(const LevelView& pieceLevel, const SlabPiece& piece, VolumeGeometry& geometry)
{
  LevelView owned = pieceLevel;
  owned.Lines = nullptr;
  if (piece.Empty())
  {
    owned.Size[2] = 0;
    return owned;
  }
  int kFirst = 0, kEnd = 0;
  OwnedSliceRange(piece, pieceLevel.Log2Step[2], pieceLevel.First[2], static_cast<int>(pieceLevel.Size[2]), kFirst, kEnd);
  owned.Size[2] = static_cast<std::size_t>(kEnd - kFirst);
  const std::size_t offset = static_cast<std::size_t>(std::max(0, kFirst)) * pieceLevel.Size[0] * pieceLevel.Size[1];
  if (owned.Float)
  {
    owned.Float += offset;
  }
  else if (owned.Double)
  {
    owned.Double += offset;
  }
  if (owned.Fraction[2])
  {
    owned.Fraction[2] += std::max(0, kFirst);
  }
  owned.First[2] += kFirst; // the geometry stays the level-0 lattice's: First places the block
  (void)geometry;
  return owned;
}

RenderOptions::SkipScene SkipSceneOfSlabs(const LevelView& owned, const SlabPiece& piece, const Reduction& sum,
  const Reduction& min, const ParallelFor& pf)
{
  const bool any = !piece.Empty() && owned.Size[0] * owned.Size[1] * owned.Size[2] > 0;
  MagnitudeHistogram h;
  if (any)
  {
    h = owned.Lines ? owned.Lines->Histogram : SummarizeLines(owned, pf).Histogram;
  }
  std::vector<double> flat = h.Flat();
  sum(flat);
  RenderOptions::SkipScene scene;
  scene.Histogram = MagnitudeHistogram::FromFlat(flat.data());
  // The box in global lattice indices (the piece starts at slice ReadBegin = 2^J x an integer).
  const double inf = std::numeric_limits<double>::infinity();
  const double shift = any ? static_cast<double>(piece.ReadBegin >> owned.Log2Step[2]) : 0.0;
  std::vector<double> box(6, inf);
  if (any)
  {
    for (int a = 0; a < 3; ++a)
    {
      const double first = static_cast<double>(owned.First[a]) + (a == 2 ? shift : 0.0);
      box[a] = first;
      box[3 + a] = -(first + static_cast<double>(owned.Size[a]) - 1.0);
    }
  }
  min(box);
  for (int a = 0; a < 3; ++a)
  {
    scene.LatticeMin[a] = box[a] - (a == 2 ? shift : 0.0);
    scene.LatticeMax[a] = -box[3 + a] - (a == 2 ? shift : 0.0);
  }
  if (!(box[0] < inf))
  {
    scene.LatticeMin = glm::dvec3(0.0);
    scene.LatticeMax = glm::dvec3(-1.0);
  }
  return scene;
}
} // namespace wsplat
