// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatImageBlocks.h
 * @brief Image blocks of one lattice (a vtkPartitionedDataSet or vtkMultiBlockDataSet of
 * vtkImageData, e.g. vtkOpenVDBSparseReader's output) as wsplat::SparseSamples.
 *
 * Every block is a window (its extent) of one lattice: same origin (the world position of index
 * (0, 0, 0)), spacing and direction. Samples outside every block are 0. Float scalars are read in
 * place; other types are converted to a float copy once. The blocks must outlive this object and
 * stay unchanged while it is used. Fill and Occupied are safe to call from several threads.
 */
#ifndef wsplatImageBlocks_h
#define wsplatImageBlocks_h

#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"

#include "wsplatBricks.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

namespace wsplat
{
class ImageBlockSamples
{
public:
  /// Take the image blocks of `data`; false (and why) when there are none or they do not share a lattice.
  bool Set(vtkDataObject* data, std::string& error)
  {
    this->Blocks.clear();
    this->Cells.clear();
    auto* composite = vtkCompositeDataSet::SafeDownCast(data);
    if (!composite)
    {
      error = "the input is not a composite dataset of image blocks";
      return false;
    }
    vtkSmartPointer<vtkCompositeDataIterator> it;
    it.TakeReference(composite->NewIterator());
    bool first = true;
    for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
    {
      auto* img = vtkImageData::SafeDownCast(it->GetCurrentDataObject());
      if (!img)
      {
        error = "a block of the input is not a vtkImageData";
        return false;
      }
      vtkDataArray* s = img->GetPointData()->GetScalars();
      if (img->GetNumberOfPoints() == 0 || !s)
      {
        continue;
      }
      if (s->GetNumberOfComponents() != 1)
      {
        error = "image blocks must have one scalar component";
        return false;
      }
      double o[3], sp[3];
      img->GetOrigin(o);
      img->GetSpacing(sp);
      VolumeGeometry g;
      for (int r = 0; r < 3; ++r)
      {
        g.Origin[r] = o[r];
        g.Spacing[r] = sp[r];
        for (int c = 0; c < 3; ++c)
        {
          g.Direction[c][r] = img->GetDirectionMatrix()->GetElement(r, c);
        }
      }
      if (first)
      {
        this->Geometry = g;
        first = false;
      }
      else if (!SameLattice(g, this->Geometry))
      {
        error = "image blocks do not share one lattice (origin of index 0, spacing and direction must agree)";
        return false;
      }
      Block b;
      int e[6];
      img->GetExtent(e);
      for (int a = 0; a < 3; ++a)
      {
        b.Lo[a] = e[2 * a];
        b.Hi[a] = static_cast<long long>(e[2 * a + 1]) + 1;
      }
      if (s->GetDataType() == VTK_FLOAT)
      {
        b.Array = s; // read in place
      }
      else
      {
        auto copy = vtkSmartPointer<vtkFloatArray>::New();
        copy->SetNumberOfTuples(s->GetNumberOfTuples());
        for (vtkIdType i = 0; i < s->GetNumberOfTuples(); ++i)
        {
          copy->SetValue(i, static_cast<float>(s->GetComponent(i, 0)));
        }
        b.Array = copy;
      }
      b.Values = static_cast<const float*>(b.Array->GetVoidPointer(0));
      // Finite values only; the box of the nonzero ones (tighter than the block).
      vtkIdType i = 0;
      for (long long z = b.Lo[2]; z < b.Hi[2]; ++z)
        for (long long y = b.Lo[1]; y < b.Hi[1]; ++y)
          for (long long x = b.Lo[0]; x < b.Hi[0]; ++x, ++i)
          {
            const float v = b.Values[i];
            if (!std::isfinite(v))
            {
              error = "image block values must be finite (NaN or Inf found)";
              return false;
            }
            if (v != 0.0f)
            {
              const Index3 q{ { x, y, z } };
              for (int k = 0; k < 3; ++k)
              {
                b.NonzeroLo[k] = b.AllZero ? q[k] : std::min(b.NonzeroLo[k], q[k]);
                b.NonzeroHi[k] = b.AllZero ? q[k] + 1 : std::max(b.NonzeroHi[k], q[k] + 1);
              }
              b.AllZero = false;
            }
          }
      this->Blocks.push_back(b);
    }
    if (this->Blocks.empty())
    {
      error = "the input holds no image blocks with scalars";
      return false;
    }
    // Uniform cells (edge = the largest block edge) index the blocks for box queries.
    this->Cell = 1;
    for (const Block& b : this->Blocks)
      for (int a = 0; a < 3; ++a)
        this->Cell = std::max(this->Cell, b.Hi[a] - b.Lo[a]);
    // Begin/End: the box of the nonzero samples.
    bool anyNonzero = false;
    for (std::size_t i = 0; i < this->Blocks.size(); ++i)
    {
      const Block& b = this->Blocks[i];
      if (!b.AllZero)
      {
        for (int a = 0; a < 3; ++a)
        {
          this->Begin[a] = anyNonzero ? std::min(this->Begin[a], b.NonzeroLo[a]) : b.NonzeroLo[a];
          this->End[a] = anyNonzero ? std::max(this->End[a], b.NonzeroHi[a]) : b.NonzeroHi[a];
        }
        anyNonzero = true;
      }
      this->ForCells(b.Lo, b.Hi, [&](long long key) { this->Cells[key].push_back(static_cast<int>(i)); });
    }
    if (!anyNonzero)
    {
      error = "every sample of the image blocks is 0";
      return false;
    }
    return true;
  }

  /// The blocks as a sparse source (valid while this object lives); Begin/End bound the nonzero samples.
  SparseSamples Samples() const
  {
    SparseSamples s;
    s.Begin = this->Begin;
    s.End = this->End;
    s.Occupied = [this](const Index3& lo, const Index3& hi) {
      bool any = false;
      this->ForBlocks(lo, hi, [&](const Block& b) { any = any || !b.AllZero; });
      return any;
    };
    s.Fill = [this](const Index3& lo, const Index3& hi, float* out) {
      const long long nx = hi[0] - lo[0], ny = hi[1] - lo[1], nz = hi[2] - lo[2];
      std::fill(out, out + nx * ny * nz, 0.0f);
      this->ForBlocks(lo, hi, [&](const Block& b) {
        Index3 a, e;
        for (int k = 0; k < 3; ++k)
        {
          a[k] = std::max(lo[k], b.Lo[k]);
          e[k] = std::min(hi[k], b.Hi[k]);
        }
        const long long bx = b.Hi[0] - b.Lo[0], by = b.Hi[1] - b.Lo[1];
        for (long long z = a[2]; z < e[2]; ++z)
          for (long long y = a[1]; y < e[1]; ++y)
          {
            const float* src = b.Values + ((z - b.Lo[2]) * by + (y - b.Lo[1])) * bx + (a[0] - b.Lo[0]);
            std::copy(src, src + (e[0] - a[0]), out + ((z - lo[2]) * ny + (y - lo[1])) * nx + (a[0] - lo[0]));
          }
      });
    };
    return s;
  }

  /// World placement of lattice index (0, 0, 0) and its axes.
  const VolumeGeometry& GetGeometry() const { return this->Geometry; }
  std::size_t GetNumberOfBlocks() const { return this->Blocks.size(); }
  std::size_t GetNumberOfSamples() const
  {
    std::size_t n = 0;
    for (const Block& b : this->Blocks)
      n += static_cast<std::size_t>((b.Hi[0] - b.Lo[0]) * (b.Hi[1] - b.Lo[1]) * (b.Hi[2] - b.Lo[2]));
    return n;
  }

private:
  struct Block
  {
    Index3 Lo{ { 0, 0, 0 } }, Hi{ { 0, 0, 0 } };
    vtkSmartPointer<vtkDataArray> Array;
    const float* Values = nullptr;
    bool AllZero = true;
    Index3 NonzeroLo{ { 0, 0, 0 } }, NonzeroHi{ { 0, 0, 0 } }; ///< box of the nonzero samples
  };
  static bool SameLattice(const VolumeGeometry& a, const VolumeGeometry& b)
  {
    const double scale = std::max({ 1.0, glm::length(a.Origin), glm::length(b.Origin) });
    if (glm::length(a.Origin - b.Origin) > 1e-9 * scale)
      return false;
    for (int k = 0; k < 3; ++k)
    {
      if (std::fabs(a.Spacing[k] - b.Spacing[k]) > 1e-9 * std::fabs(a.Spacing[k]) ||
        glm::length(a.Direction[k] - b.Direction[k]) > 1e-9)
        return false;
    }
    return true;
  }
  long long CellIndex(long long v) const { return v >= 0 ? v / this->Cell : -((-v + this->Cell - 1) / this->Cell); }
  template <class F>
  void ForCells(const Index3& lo, const Index3& hi, F f) const
  {
    for (long long z = CellIndex(lo[2]); z <= CellIndex(hi[2] - 1); ++z)
      for (long long y = CellIndex(lo[1]); y <= CellIndex(hi[1] - 1); ++y)
        for (long long x = CellIndex(lo[0]); x <= CellIndex(hi[0] - 1); ++x)
          f(((z & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (x & 0x1FFFFF));
  }
  /// Each block that meets the box [lo, hi), once.
  template <class F>
  void ForBlocks(const Index3& lo, const Index3& hi, F f) const
  {
    std::vector<int> ids;
    this->ForCells(lo, hi, [&](long long key) {
      auto it = this->Cells.find(key);
      if (it != this->Cells.end())
        ids.insert(ids.end(), it->second.begin(), it->second.end());
    });
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    for (int i : ids)
    {
      const Block& b = this->Blocks[i];
      bool meets = true;
      for (int k = 0; k < 3; ++k)
        meets = meets && b.Lo[k] < hi[k] && lo[k] < b.Hi[k];
      if (meets)
        f(b);
    }
  }
  std::vector<Block> Blocks;
  std::unordered_map<long long, std::vector<int>> Cells;
  long long Cell = 1;
  Index3 Begin{ { 0, 0, 0 } }, End{ { 0, 0, 0 } };
  VolumeGeometry Geometry;
};
} // namespace wsplat
#endif
