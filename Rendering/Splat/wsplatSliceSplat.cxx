// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSliceSplat.h"

#include "wsplatMath.h"
#include "wsplatSliceCorrelate.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace wsplat
{
namespace
{
/// One slice class as a zero-padded float image: element (i0, i1) = class index Alpha + i; the
/// image holds c / Scale (|c / Scale| < 2).
struct ClassImage : PaddedImage
{
  long long Alpha0 = 0, Alpha1 = 0;
  std::size_t Key = 0;
};

/// Tallies of one image row.
struct RowTally
{
  std::size_t Splats = 0, Skipped = 0;
  double Total = 0, SkippedMass = 0, Signed = 0;
  int First = 1 << 30, Last = -1; // kept columns
  float Max = 0.0f;               // largest |value| written
};

/**
 * Copy n coefficients (stride `step`) times their domain shares (rowShare x share[i shareStep];
 * share may be null) into a float row, zero where |c'| <= skip, times `inverse`.
 */
template <class T, class S>
RowTally CopyRow(const T* src, std::ptrdiff_t step, int n, double skip, S inverse, const double* share,
  std::ptrdiff_t shareStep, double rowShare, float* dst)
{
  RowTally t;
  // Four partial sums: the additions are independent chains.
  double total[4] = { 0, 0, 0, 0 }, skipped[4] = { 0, 0, 0, 0 }, kept[4] = { 0, 0, 0, 0 };
  float m[4] = { 0, 0, 0, 0 };
  std::size_t splats = 0;
  const bool scaled = share || rowShare != 1.0;
  for (int i = 0; i < n; ++i)
  {
    const double c = scaled ? static_cast<double>(src[i * step]) * rowShare * (share ? share[i * shareStep] : 1.0)
                            : static_cast<double>(src[i * step]);
    const double mag = std::fabs(c);
    total[i & 3] += mag;
    const bool keep = mag > skip;
    const float value = static_cast<float>(c * inverse);
    dst[i] = keep ? value : 0.0f;
    skipped[i & 3] += keep ? 0.0 : mag;
    kept[i & 3] += keep ? c : 0.0;
    m[i & 3] = std::max(m[i & 3], keep ? std::fabs(value) : 0.0f);
    if (keep)
    {
      t.First = std::min(t.First, i);
      t.Last = i;
      ++splats;
    }
  }
  t.Splats = splats;
  t.Skipped = static_cast<std::size_t>(n) - splats;
  t.Total = (total[0] + total[1]) + (total[2] + total[3]);
  t.SkippedMass = (skipped[0] + skipped[1]) + (skipped[2] + skipped[3]);
  t.Signed = (kept[0] + kept[1]) + (kept[2] + kept[3]);
  t.Max = std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
  return t;
}

using Unit = SliceUnit;

struct Job
{
  const ClassImage* Image;
  const float* Stencil;
  int Sw, Sh;
  long long OutX0, OutY0; // plane node of image element 0 with stencil offset 0
};

class SliceSplatter : detail::SplatterInputs<SliceStencils, SliceGrid>
{
public:
  SliceSplatter(const std::vector<LevelBlock>& blocks, const SliceStencils& st, const std::array<long long, 2>& lo,
    const std::array<int, 2>& count, double skip, const ClipSet& clip)
    : SplatterInputs{ blocks, st, st.GetGrid(), lo, count, skip, clip }
  {
    for (int a = 0; a < 2; ++a)
    {
      this->Pad[a] = std::max(0, st.MaxBetaCount(a) - 1);
      this->NodesPerPeriod[a] = this->Grid.Steps[a].M;
      this->Phases[a] = this->Grid.Steps[a].P;
    }
  }

  /// Fill the class images of one unit and tally its coefficients.
  void Fill(const Unit& u, ClassImage* images, SplatTally& tally) const;

  /// The correlation jobs of the filled images, per output plane (in unit and class order).
  void AddJobs(const ClassImage& img, std::vector<std::vector<Job>>& planes) const;

  /// Run the jobs of one plane on rows [y0, y1).
  void RunBand(const std::vector<Job>& jobs, int y0, int y1, double* plane, int planeW) const;

  int PlaneW(int r0) const { return static_cast<int>((this->Count[0] - r0 + this->NodesPerPeriod[0] - 1) / this->NodesPerPeriod[0]); }
  int PlaneH(int r1) const { return static_cast<int>((this->Count[1] - r1 + this->NodesPerPeriod[1] - 1) / this->NodesPerPeriod[1]); }

private:
  /// What filling needs of one unit: its block, the slice grid's axes, the strides, the slice's scale.
  struct SliceContext
  {
    const SliceUnit& Unit;
    const LevelBlock& Block;
    const LevelView& View;
    int S = 2, U = 0, V = 1; // slice axis, the grid's axes
    std::ptrdiff_t Stride[3] = { 0, 0, 0 };
    bool RowsAreLines = false; // U = x: image rows are the level's x lines
    double Scale = 1.0, Inverse = 1.0;
    bool Elementwise = false;  // lines or clipping: every coefficient looked at
    std::size_t LineCount = 0; // elements of an x line that the unit visits
  };
  /// Class indices of one class image: of the block's coefficients (A) and of those whose stencil
  /// reaches the window (C).
  struct ClassRange
  {
    long long AFirst[2], ALast[2], CFirst[2], CLast[2];
    bool Inside = false;
  };
  SliceContext Context(const Unit& u) const;
  ClassRange PlaceImage(const SliceContext& c, int s0, int s1, ClassImage& img) const;
  void FillImage(const SliceContext& c, int s0, int s1, const ClassRange& r, ClassImage& img, SplatTally& t) const;
  void TallyOutsideWindow(const SliceContext& c, int s0, const ClassRange& r, long long in0, long long in1,
    std::ptrdiff_t first, long long idx[3], SplatTally& t) const;
  RowTally FillRowElementwise(const SliceContext& c, int s0, long long in0, int n, std::ptrdiff_t src,
    std::ptrdiff_t step, double rowShare, const double* share, long long idx[3], float* dst) const;
  bool LineSkipped(const SliceContext& c, const long long idx[3]) const;
  static void CountSkippedLine(const SliceContext& c, const long long idx[3], std::size_t& skipped,
    double& skippedMass, double& totalMass);

  int Pad[2];
  int NodesPerPeriod[2]; ///< grid nodes per period of the class pattern: the M of the step P / M
  int Phases[2];         ///< lattice steps per period: the P of the step P / M, the number of classes
};

void SliceSplatter::Fill(const Unit& u, ClassImage* images, SplatTally& t) const
{
  const SliceContext c = this->Context(u);
  for (int s1 = 0; s1 < this->Phases[1]; ++s1)
  {
    for (int s0 = 0; s0 < this->Phases[0]; ++s0)
    {
      ClassImage& img = images[s1 * this->Phases[0] + s0];
      const ClassRange range = this->PlaceImage(c, s0, s1, img);
      this->FillImage(c, s0, s1, range, img, t);
    }
  }
}

SliceSplatter::SliceContext SliceSplatter::Context(const Unit& u) const
{
  SliceContext c{ u, this->Blocks[u.Block], this->Blocks[u.Block].View };
  const LevelBlock& blk = c.Block;
  const LevelView& v = c.View;
  c.S = this->Grid.SliceAxis;
  c.U = this->Grid.Axes[0];
  c.V = this->Grid.Axes[1];
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  c.Stride[0] = 1;
  c.Stride[1] = static_cast<std::ptrdiff_t>(n0);
  c.Stride[2] = static_cast<std::ptrdiff_t>(n0 * n1);
  // The x lines of the slice are rows of the images when U = x: they are skipped by their summary.
  c.RowsAreLines = c.U == 0;
  // Double data: the images hold c / 2^e with |c / 2^e| < 2 (e of the slice's largest |c|), so
  // that float neither overflows nor underflows for any double. Float data are copied as they are
  // (rescaled afterwards only if extreme); tiny products are flushed (DenormalsOff).
  c.Scale = 1.0;
  if (!v.Float)
  {
    double m[4] = { 0, 0, 0, 0 };
    const std::ptrdiff_t base = u.Slice * c.Stride[c.S];
    for (std::size_t j = 0; j < v.Size[c.V]; ++j)
    {
      const double* p = v.Double + base + j * c.Stride[c.V];
      for (std::size_t i = 0; i < v.Size[c.U]; ++i)
      {
        m[i & 3] = std::max(m[i & 3], std::fabs(p[i * c.Stride[c.U]]));
      }
    }
    const double cmax = std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
    c.Scale = cmax > 0 && std::isfinite(cmax) ? std::ldexp(1.0, std::ilogb(cmax)) : 1.0;
  }
  c.Inverse = 1.0 / c.Scale;
  // Lines or clipping need a look at every coefficient; otherwise a plain strided copy.
  c.Elementwise = (!c.RowsAreLines && v.Lines) || !this->Clip.Empty();
  // Elements of one x line that this unit visits (the kept box's, when restricted).
  c.LineCount = blk.Restricted && this->Clip.Empty()
    ? static_cast<std::size_t>(std::max(0LL, std::min<long long>(blk.KeptHi[0], n0 - 1) - std::max(0LL, blk.KeptLo[0]) + 1))
    : n0;
  return c;
}

SliceSplatter::ClassRange SliceSplatter::PlaceImage(const SliceContext& c, int s0, int s1, ClassImage& img) const
{
  const LevelBlock& blk = c.Block;
  const LevelView& v = c.View;
  const int sig[2] = { s0, s1 };
  img.Key = this->Stencils.Key(blk.Offset[c.S] + c.Unit.Slice, s0, s1);
  img.Scale = c.Scale;
  const std::array<long long, 2>& I = this->Stencils.Base(img.Key);
  ClassRange r;
  for (int a = 0; a < 2; ++a)
  {
    const long long off = blk.Offset[this->Grid.Axes[a]], n = static_cast<long long>(v.Size[this->Grid.Axes[a]]);
    r.AFirst[a] = CeilDiv(off - sig[a], this->Phases[a]);
    r.ALast[a] = FloorDiv(off + n - 1 - sig[a], this->Phases[a]);
    if (blk.Restricted && this->Clip.Empty())
    {
      // Outside the kept box every coefficient is below the threshold: not read.
      const int axis = this->Grid.Axes[a];
      r.AFirst[a] = std::max(r.AFirst[a], CeilDiv(off + blk.KeptLo[axis] - sig[a], this->Phases[a]));
      r.ALast[a] = std::min(r.ALast[a], FloorDiv(off + blk.KeptHi[axis] - sig[a], this->Phases[a]));
    }
    // Class elements whose stencil reaches the window.
    const long long d0 = this->Stencils.First(a), w = this->Stencils.Width(a);
    r.CFirst[a] = std::max(r.AFirst[a], CeilDiv(this->Lo[a] - I[a] - d0 - w + 1, this->NodesPerPeriod[a]));
    r.CLast[a] = std::min(r.ALast[a], FloorDiv(this->Lo[a] + this->Count[a] - 1 - I[a] - d0, this->NodesPerPeriod[a]));
  }
  r.Inside = r.CFirst[0] <= r.CLast[0] && r.CFirst[1] <= r.CLast[1];
  img.Empty = true;
  img.N0 = r.Inside ? static_cast<int>(r.CLast[0] - r.CFirst[0] + 1) : 0;
  img.N1 = r.Inside ? static_cast<int>(r.CLast[1] - r.CFirst[1] + 1) : 0;
  img.Alpha0 = r.CFirst[0];
  img.Alpha1 = r.CFirst[1];
  img.Stride = img.N0 + 2 * this->Pad[0] + Lanes;
  if (r.Inside)
  {
    // Every element is written below (zero where skipped); only the padding is cleared here.
    img.Data.resize(static_cast<std::size_t>(img.Stride) * (img.N1 + 2 * this->Pad[1]));
    float* d = img.Data.data();
    std::fill(d, d + this->Pad[1] * img.Stride, 0.0f);
    std::fill(d + (this->Pad[1] + img.N1) * img.Stride, d + img.Data.size(), 0.0f);
    for (int row = 0; row < img.N1; ++row)
    {
      float* p = d + (this->Pad[1] + row) * img.Stride;
      std::fill(p, p + this->Pad[0], 0.0f);
      std::fill(p + this->Pad[0] + img.N0, p + img.Stride, 0.0f);
    }
    img.RowFirst.assign(img.N1, img.N0);
    img.RowLast.assign(img.N1, -1);
  }
  return r;
}

bool SliceSplatter::LineSkipped(const SliceContext& c, const long long idx[3]) const
{
  const long long line = idx[1] + static_cast<long long>(c.View.Size[1]) * idx[2];
  return static_cast<double>(c.View.Lines->MaxAbs[line]) <= this->Skip;
}

void SliceSplatter::CountSkippedLine(const SliceContext& c, const long long idx[3], std::size_t& skipped,
  double& skippedMass, double& totalMass)
{
  // Every element of a skipped line counts; its mass counts once, in slice 0 of its unit.
  ++skipped;
  if (c.Unit.Slice == 0)
  {
    const long long line = idx[1] + static_cast<long long>(c.View.Size[1]) * idx[2];
    skippedMass += c.View.Lines->SumAbs[line];
    totalMass += c.View.Lines->SumAbs[line];
  }
}

void SliceSplatter::FillImage(
  const SliceContext& c, int s0, int s1, const ClassRange& r, ClassImage& img, SplatTally& t) const
{
  const LevelBlock& blk = c.Block;
  const LevelView& v = c.View;
  const int S = c.S, U = c.U, V = c.V;
  const std::ptrdiff_t step = this->Phases[0] * c.Stride[U];
  float imageMax = 0.0f;
  for (long long a1 = r.AFirst[1]; a1 <= r.ALast[1]; ++a1)
  {
    long long idx[3];
    idx[S] = c.Unit.Slice;
    idx[V] = this->Phases[1] * a1 + s1 - blk.Offset[V];
    idx[U] = this->Phases[0] * r.AFirst[0] + s0 - blk.Offset[U];
    const bool rowInside = r.Inside && a1 >= r.CFirst[1] && a1 <= r.CLast[1];
    if (c.RowsAreLines && v.Lines && this->LineSkipped(c, idx))
    {
      // The whole x line is below the threshold: not read; the class of its first element tallies it.
      if (rowInside)
      {
        float* row = img.Data.data() + (a1 - r.CFirst[1] + this->Pad[1]) * img.Stride + this->Pad[0];
        std::fill(row, row + img.N0, 0.0f);
      }
      if (s0 == FloorMod(blk.Offset[U], this->Phases[0]))
      {
        const long long line = idx[1] + static_cast<long long>(v.Size[1]) * idx[2];
        t.Skipped += c.LineCount;
        t.SkippedMass += v.Lines->SumAbs[line];
        t.TotalMass += v.Lines->SumAbs[line];
      }
      continue;
    }
    const std::ptrdiff_t first = idx[0] * c.Stride[0] + idx[1] * c.Stride[1] + idx[2] * c.Stride[2];
    const long long in0 = rowInside ? r.CFirst[0] : r.ALast[0] + 1, in1 = rowInside ? r.CLast[0] : r.ALast[0];
    this->TallyOutsideWindow(c, s0, r, in0, in1, first, idx, t);
    if (!rowInside)
    {
      continue;
    }
    float* row = img.Data.data() + (a1 - r.CFirst[1] + this->Pad[1]) * img.Stride + this->Pad[0];
    float* dst = row + (in0 - r.CFirst[0]);
    const int n = static_cast<int>(in1 - in0 + 1);
    const std::ptrdiff_t src = first + (in0 - r.AFirst[0]) * step;
    // Shares of the domain (coarse levels): one factor for the row, one per element.
    const double rowShare = (v.Fraction[V] ? v.Fraction[V][idx[V]] : 1.0) * (v.Fraction[S] ? v.Fraction[S][c.Unit.Slice] : 1.0);
    const double* share = v.Fraction[U] ? v.Fraction[U] + (this->Phases[0] * in0 + s0 - blk.Offset[U]) : nullptr;
    const RowTally rt = !c.Elementwise
      ? (v.Float ? CopyRow(v.Float + src, step, n, this->Skip, 1.0f, share, this->Phases[0], rowShare, dst)
                 : CopyRow(v.Double + src, step, n, this->Skip, c.Inverse, share, this->Phases[0], rowShare, dst))
      : this->FillRowElementwise(c, s0, in0, n, src, step, rowShare, share, idx, dst);
    int nzFirst = img.N0, nzLast = -1;
    if (rt.Last >= rt.First)
    {
      nzFirst = static_cast<int>(in0 - r.CFirst[0]) + rt.First;
      nzLast = static_cast<int>(in0 - r.CFirst[0]) + rt.Last;
    }
    imageMax = std::max(imageMax, rt.Max);
    t.Splats += rt.Splats;
    t.SplattedSum += rt.Signed;
    t.Skipped += rt.Skipped;
    t.TotalMass += rt.Total;
    t.SkippedMass += rt.SkippedMass;
    img.RowFirst[a1 - r.CFirst[1]] = nzFirst;
    img.RowLast[a1 - r.CFirst[1]] = nzLast;
    img.Empty = img.Empty && nzLast < nzFirst;
  }
  // Float data far from 1: rescale by a power of two (exact) so that products stay normal.
  if (!img.Empty && (imageMax > 0x1p60f || imageMax < 0x1p-60f))
  {
    const int e = std::ilogb(imageMax);
    const float f = std::ldexp(1.0f, -e);
    for (float& x : img.Data)
    {
      x *= f;
    }
    img.Scale *= std::ldexp(1.0, e);
  }
}

void SliceSplatter::TallyOutsideWindow(const SliceContext& c, int s0, const ClassRange& r, long long in0, long long in1,
  std::ptrdiff_t first, long long idx[3], SplatTally& t) const
{
  // Outside the window's reach: counted in the mass, not splatted.
  const LevelView& v = c.View;
  const std::ptrdiff_t step = this->Phases[0] * c.Stride[c.U];
  for (long long a0 = r.AFirst[0]; a0 <= r.ALast[0]; ++a0)
  {
    if (a0 == in0)
    {
      a0 = in1;
      continue;
    }
    if (!c.RowsAreLines && v.Lines)
    {
      idx[c.U] = this->Phases[0] * a0 + s0 - c.Block.Offset[c.U];
      if (this->LineSkipped(c, idx))
      {
        CountSkippedLine(c, idx, t.Skipped, t.SkippedMass, t.TotalMass);
        continue;
      }
    }
    t.TotalMass += std::fabs(v.At(first + (a0 - r.AFirst[0]) * step));
    ++t.Skipped;
  }
}

RowTally SliceSplatter::FillRowElementwise(const SliceContext& c, int s0, long long in0, int n, std::ptrdiff_t src,
  std::ptrdiff_t step, double rowShare, const double* share, long long idx[3], float* dst) const
{
  const LevelView& v = c.View;
  RowTally rt;
  for (int i = 0; i < n; ++i)
  {
    const long long a0 = in0 + i;
    idx[c.U] = this->Phases[0] * a0 + s0 - c.Block.Offset[c.U];
    if (!c.RowsAreLines && v.Lines && this->LineSkipped(c, idx))
    {
      dst[i] = 0.0f;
      CountSkippedLine(c, idx, rt.Skipped, rt.SkippedMass, rt.Total);
      continue;
    }
    double value = v.At(src + i * step) * rowShare * (share ? share[i * this->Phases[0]] : 1.0);
    if (!this->Clip.Empty() && value != 0.0)
    {
      value *= this->Clip.KeptFraction(idx, c.Block.Offset);
    }
    const double mag = std::fabs(value);
    rt.Total += mag;
    if (mag <= this->Skip)
    {
      dst[i] = 0.0f;
      rt.SkippedMass += mag;
      ++rt.Skipped;
      continue;
    }
    dst[i] = static_cast<float>(value * c.Inverse);
    rt.Signed += value;
    rt.First = std::min(rt.First, i);
    rt.Last = i;
    rt.Max = std::max(rt.Max, static_cast<float>(std::fabs(value * c.Inverse)));
    ++rt.Splats;
  }
  return rt;
}

void SliceSplatter::AddJobs(const ClassImage& img, std::vector<std::vector<Job>>& planes) const
{
  if (img.Empty)
  {
    return;
  }
  const std::array<long long, 2>& I = this->Stencils.Base(img.Key);
  for (int r1 = 0; r1 < this->NodesPerPeriod[1]; ++r1)
  {
    for (int r0 = 0; r0 < this->NodesPerPeriod[0]; ++r0)
    {
      const int r[2] = { r0, r1 };
      int delta[2];
      long long out[2];
      for (int a = 0; a < 2; ++a)
      {
        delta[a] = static_cast<int>(FloorMod(r[a] - I[a], this->NodesPerPeriod[a]));
        const long long q = (I[a] + delta[a] - r[a]) / this->NodesPerPeriod[a]; // exact
        out[a] = (a == 0 ? img.Alpha0 : img.Alpha1) + this->Stencils.BetaFirst(a, delta[a]) + q - this->Lo[a] / this->NodesPerPeriod[a];
      }
      Job j;
      j.Image = &img;
      j.Sw = this->Stencils.BetaCount(0, delta[0]);
      j.Sh = this->Stencils.BetaCount(1, delta[1]);
      if (j.Sw == 0 || j.Sh == 0)
      {
        continue;
      }
      j.Stencil = this->Stencils.SubStencil(img.Key, delta[0], delta[1]);
      j.OutX0 = out[0];
      j.OutY0 = out[1];
      planes[static_cast<std::size_t>(r1) * this->NodesPerPeriod[0] + r0].push_back(j);
    }
  }
}

void SliceSplatter::RunBand(const std::vector<Job>& jobs, int y0, int y1, double* plane, int planeW) const
{
  for (const Job& j : jobs)
  {
    const ClassImage& img = *j.Image;
    // Output rows of the job: Y = OutY0 + y, y in [0, N1 + Sh - 1).
    const long long ya = std::max<long long>(y0 - j.OutY0, 0);
    const long long yb = std::min<long long>(y1 - j.OutY0, img.N1 + j.Sh - 1);
    const long long xLo = std::max<long long>(0, -j.OutX0);
    const long long xHi = std::min<long long>(img.N0 + j.Sw - 1, planeW - j.OutX0);
    for (long long y = ya; y < yb; ++y)
    {
      // Columns reached from the nonzero coefficients of rows y - Sh + 1 .. y.
      long long xa = 0, xb = 0;
      if (!ReachedColumns(img.RowFirst.data(), img.RowLast.data(), img.N0, img.N1, y, j.Sw, j.Sh, xLo, xHi, xa, xb))
      {
        continue;
      }
      const float* origin = img.Data.data() + (y + this->Pad[1]) * img.Stride + this->Pad[0];
      double* out = plane + (j.OutY0 + y) * planeW + j.OutX0;
      CorrelateRow(origin, img.Stride, j.Stencil, j.Sw, j.Sh, static_cast<int>(xa), static_cast<int>(xb), img.Scale, out);
    }
  }
}
} // namespace

struct SliceWorkspace
{
  std::vector<ClassImage> Images; // kept between renders: no page faults for the same sizes
};

SliceWorkspacePtr MakeSliceWorkspace()
{
  return SliceWorkspacePtr(new SliceWorkspace, [](SliceWorkspace* w) { delete w; });
}

std::vector<SliceUnit> ListSliceUnits(const std::vector<LevelBlock>& blocks, int sliceAxis, const std::array<int, 2>& axes,
  long long firstSlice, long long lastSlice, double skipBelow, const ClipSet& clip, std::vector<SplatTally>& blockTallies)
{
  std::vector<SliceUnit> units;
  blockTallies.assign(blocks.size(), SplatTally());
  for (std::size_t b = 0; b < blocks.size(); ++b)
  {
    const LevelBlock& blk = blocks[b];
    const std::size_t n = blk.View.Size[0] * blk.View.Size[1] * blk.View.Size[2];
    if (n == 0)
    {
      continue;
    }
    if (clip.Empty() && blk.MaxAbs <= skipBelow && blk.SumAbs >= 0)
    {
      blockTallies[b].Skipped = n;
      blockTallies[b].SkippedMass = blockTallies[b].TotalMass = blk.SumAbs;
      continue;
    }
    const long long first = blk.Offset[sliceAxis];
    const long long last = first + static_cast<long long>(blk.View.Size[sliceAxis]) - 1;
    if (first < firstSlice || last > lastSlice)
    {
      throw std::invalid_argument("slice splat: a block lies outside the stencils' slice range");
    }
    // Slices outside the kept box hold only coefficients below the threshold: not read.
    long long k0 = 0, k1 = last - first;
    if (blk.Restricted && clip.Empty())
    {
      k0 = std::max(k0, blk.KeptLo[sliceAxis]);
      k1 = std::min(k1, blk.KeptHi[sliceAxis]);
      std::size_t kept = static_cast<std::size_t>(std::max(0LL, k1 - k0 + 1));
      for (int a = 0; a < 2; ++a)
      {
        const int axis = axes[a];
        kept *= static_cast<std::size_t>(std::max(0LL, std::min<long long>(blk.KeptHi[axis], blk.View.Size[axis] - 1) -
          std::max<long long>(blk.KeptLo[axis], 0) + 1));
      }
      blockTallies[b].Skipped = n - kept;
    }
    // Slices wholly outside a clip plane (a depth slab's far side) are not read.
    const std::size_t perSlice = n / blk.View.Size[sliceAxis];
    for (long long k = k0; k <= k1; ++k)
    {
      if (!clip.Empty())
      {
        double lo[3], hi[3];
        for (int a = 0; a < 3; ++a)
        {
          lo[a] = static_cast<double>(blk.Offset[a]);
          hi[a] = static_cast<double>(blk.Offset[a] + static_cast<long long>(blk.View.Size[a]) - 1);
        }
        lo[sliceAxis] = hi[sliceAxis] = static_cast<double>(first + k);
        if (clip.BoxOutside(lo, hi))
        {
          blockTallies[b].Skipped += perSlice;
          continue;
        }
      }
      units.push_back({ b, k });
    }
  }
  return units;
}

std::vector<double> SplatSlices(const std::vector<LevelBlock>& blocks, const SliceStencils& st,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, double skipBelow, const ClipSet& clip,
  const ParallelFor& pf, SliceWorkspace& workspace, SplatTally& tally, bool conserveMass)
{
  const SliceGrid& g = st.GetGrid();
  const int M0 = g.Steps[0].M, M1 = g.Steps[1].M, classes = g.Steps[0].P * g.Steps[1].P;
  if (FloorMod(lo[0], M0) != 0 || FloorMod(lo[1], M1) != 0 || count[0] < 1 || count[1] < 1)
  {
    throw std::invalid_argument("slice splat: the grid window must start on a multiple of M and not be empty");
  }
  const std::size_t nodes = static_cast<std::size_t>(count[0]) * count[1];
  std::vector<double> grid(nodes, 0.0);
  SliceSplatter sp(blocks, st, lo, count, skipBelow, clip);
  // Units: the slices of every block (blocks below the threshold are passed over unread).
  std::vector<SplatTally> blockTallies;
  const std::vector<Unit> units =
    ListSliceUnits(blocks, g.SliceAxis, g.Axes, st.GetFirstSlice(), st.GetLastSlice(), skipBelow, clip, blockTallies);
  for (const SplatTally& t : blockTallies)
  {
    tally.Add(t);
  }
  // Planes of the output residues (the grid itself when M = 1).
  const bool polyphase = M0 * M1 > 1;
  std::vector<std::vector<double>> planes(polyphase ? static_cast<std::size_t>(M0) * M1 : 0);
  for (int r1 = 0; polyphase && r1 < M1; ++r1)
    for (int r0 = 0; r0 < M0; ++r0)
      planes[static_cast<std::size_t>(r1) * M0 + r0].assign(
        static_cast<std::size_t>(sp.PlaneW(r0)) * sp.PlaneH(r1), 0.0);
  // Batches of units, about 32 MiB of images each (the largest block's slice image per unit).
  std::size_t perUnit = 1;
  for (const LevelBlock& blk : blocks)
  {
    const std::size_t w = blk.View.Size[g.Axes[0]] / g.Steps[0].P + 1 + 2 * st.MaxBetaCount(0) + Lanes;
    const std::size_t h = blk.View.Size[g.Axes[1]] / g.Steps[1].P + 1 + 2 * st.MaxBetaCount(1);
    perUnit = std::max(perUnit, static_cast<std::size_t>(classes) * w * h);
  }
  const std::size_t batch = std::max<std::size_t>(1, (std::size_t(8) << 20) / perUnit);
  std::vector<SplatTally> unitTallies(units.size());
  std::vector<ClassImage>& images = workspace.Images;
  for (std::size_t u0 = 0; u0 < units.size(); u0 += batch)
  {
    const std::size_t u1 = std::min(units.size(), u0 + batch);
    if (images.size() < (u1 - u0) * classes)
    {
      images.resize((u1 - u0) * classes);
    }
    RunParallel(pf, u1 - u0, [&](std::size_t b, std::size_t e) {
      const DenormalsOff ftz;
      for (std::size_t i = b; i < e; ++i)
      {
        sp.Fill(units[u0 + i], images.data() + i * classes, unitTallies[u0 + i]);
      }
    });
    std::vector<std::vector<Job>> jobs(static_cast<std::size_t>(M0) * M1);
    for (std::size_t i = 0; i < (u1 - u0) * classes; ++i)
    {
      sp.AddJobs(images[i], jobs);
    }
    // Bands of rows of every plane (eight per plane, at least 16 rows each); each band adds the
    // jobs in order, and runs each job over all its rows at once, so that the job's image is
    // read from memory once per band.
    struct Band
    {
      int Plane, Y0, Y1;
    };
    std::vector<Band> bands;
    for (int r1 = 0; r1 < M1; ++r1)
    {
      const int h = sp.PlaneH(r1), rows = std::max(16, (h + 7) / 8);
      for (int r0 = 0; r0 < M0; ++r0)
        for (int y = 0; y < h; y += rows)
          bands.push_back({ r1 * M0 + r0, y, std::min(h, y + rows) });
    }
    RunParallel(pf, bands.size(), [&](std::size_t b, std::size_t e) {
      const DenormalsOff ftz;
      for (std::size_t i = b; i < e; ++i)
      {
        const Band& band = bands[i];
        const int r0 = band.Plane % M0;
        double* plane = polyphase ? planes[band.Plane].data() : grid.data();
        sp.RunBand(jobs[band.Plane], band.Y0, band.Y1, plane, sp.PlaneW(r0));
      }
    });
  }
  const std::size_t window = static_cast<std::size_t>(st.Width(0)) * st.Width(1);
  SplatTally splatted;
  for (SplatTally& t : unitTallies)
  {
    t.StencilNodes = t.Splats * window; // grid nodes each splat reaches
    splatted.Add(t);
  }
  tally.Add(splatted);
  if (polyphase)
  {
    for (int r1 = 0; r1 < M1; ++r1)
      for (int r0 = 0; r0 < M0; ++r0)
      {
        const std::vector<double>& pl = planes[static_cast<std::size_t>(r1) * M0 + r0];
        const int pw = sp.PlaneW(r0), ph = sp.PlaneH(r1);
        for (int y = 0; y < ph; ++y)
          for (int x = 0; x < pw; ++x)
            grid[static_cast<std::size_t>(r1 + M1 * y) * count[0] + r0 + M0 * x] = pl[static_cast<std::size_t>(y) * pw + x];
      }
  }
  if (conserveMass && std::fabs(splatted.SplattedSum) >= 1e-6 * (splatted.TotalMass - splatted.SkippedMass))
  {
    // Every stencil sums to MassFactor: the grid's sum is MassFactor sum c' but for the float
    // rounding of the per-slice accumulation; one scale restores it.
    double sum = 0.0;
    for (double v : grid)
    {
      sum += v;
    }
    const double exact = g.MassFactor * splatted.SplattedSum;
    // The scale depends on the data: only a scale within 1e-6 of 1 is taken, so that the map stays
    // linear to that level (signed data whose sum nearly cancels leaves the float rounding large
    // against the sum, and the grid as it is).
    if (sum != 0.0 && std::isfinite(exact / sum) && std::fabs(exact / sum - 1.0) <= 1e-6)
    {
      const double f = exact / sum;
      for (double& v : grid)
      {
        v *= f;
      }
      tally.MassScale = f;
    }
  }
  return grid;
}
} // namespace wsplat
