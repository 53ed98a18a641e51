// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSlabs.h"

#include <algorithm>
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

void OwnedSliceRange(const SlabPiece& piece, int log2StepZ, int pieceSlices, int& first, int& end)
{
  first = end = 0;
  if (piece.Empty())
  {
    return;
  }
  const int stepZ = 1 << log2StepZ;
  const int origin = piece.ReadBegin / stepZ; // global index of the piece's coefficient 0
  first = std::min(pieceSlices, (piece.OwnedBegin + stepZ - 1) / stepZ - origin);
  end = piece.Last ? pieceSlices : std::min(pieceSlices, (piece.OwnedEnd + stepZ - 1) / stepZ - origin);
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
  const int stepZ = 1 << pieceLevel.Log2Step[2];
  int kFirst = 0, kEnd = 0;
  OwnedSliceRange(piece, pieceLevel.Log2Step[2], static_cast<int>(pieceLevel.Size[2]), kFirst, kEnd);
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
  const glm::dmat3 A0 = SplatRenderer::LatticeMatrix(geometry, { { 0, 0, 0 } });
  geometry.Origin += A0 * glm::dvec3(0.0, 0.0, static_cast<double>(kFirst) * stepZ);
  return owned;
}
} // namespace wsplat
