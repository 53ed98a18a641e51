// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatSliceSplat.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "wsplatSliceCorrelate.h"

namespace wsplat
{
namespace
{
long long FloorDiv(long long a, long long b)
{
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
long long CeilDiv(long long a, long long b)
{
  return -FloorDiv(-a, b);
}
long long Mod(long long a, long long b)
{
  return a - b * FloorDiv(a, b);
}

/// One slice class as a zero-padded float image: element (i0, i1) = class index Alpha + i.
struct ClassImage
{
  std::vector<float> Data;
  int N0 = 0, N1 = 0;
  std::ptrdiff_t Stride = 0;
  long long Alpha0 = 0, Alpha1 = 0;
  std::size_t Key = 0;
  std::vector<int> RowFirst, RowLast; // nonzero columns of each row (First > Last: none)
  double Scale = 1.0;                 // a power of two: the image holds c / Scale (|c / Scale| < 2)
  bool Empty = true;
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

class SliceSplatter
{
public:
  SliceSplatter(const std::vector<LevelBlock>& blocks, const SliceStencils& st, const std::array<long long, 2>& lo,
    const std::array<int, 2>& count, double skip, const ClipSet& clip)
    : Blocks(blocks)
    , St(st)
    , G(st.GetGrid())
    , Lo(lo)
    , Count(count)
    , Skip(skip)
    , Clip(clip)
  {
    for (int a = 0; a < 2; ++a)
    {
      this->Pad[a] = std::max(0, st.MaxBetaCount(a) - 1);
      this->M[a] = this->G.Steps[a].M;
      this->P[a] = this->G.Steps[a].P;
    }
  }

  /// Fill the class images of one unit and tally its coefficients.
  void Fill(const Unit& u, ClassImage* images, SplatTally& tally) const;

  /// The correlation jobs of the filled images, per output plane (in unit and class order).
  void AddJobs(const ClassImage& img, std::vector<std::vector<Job>>& planes) const;

  /// Run the jobs of one plane on rows [y0, y1).
  void RunBand(const std::vector<Job>& jobs, int y0, int y1, double* plane, int planeW) const;

  int PlaneW(int r0) const { return static_cast<int>((this->Count[0] - r0 + this->M[0] - 1) / this->M[0]); }
  int PlaneH(int r1) const { return static_cast<int>((this->Count[1] - r1 + this->M[1] - 1) / this->M[1]); }

private:
  const std::vector<LevelBlock>& Blocks;
  const SliceStencils& St;
  const SliceGrid& G;
  std::array<long long, 2> Lo;
  std::array<int, 2> Count;
  double Skip;
  const ClipSet& Clip;
  int Pad[2], M[2], P[2];
};

void SliceSplatter::Fill(const Unit& u, ClassImage* images, SplatTally& t) const
{
  const LevelBlock& blk = this->Blocks[u.Block];
  const LevelView& v = blk.View;
  const int S = this->G.SliceAxis, U = this->G.Axes[0], V = this->G.Axes[1];
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  const std::ptrdiff_t stride[3] = { 1, static_cast<std::ptrdiff_t>(n0), static_cast<std::ptrdiff_t>(n0 * n1) };
  const long long K = blk.Offset[S] + u.Slice;
  // The x lines of the slice are rows of the images when U = x: they are skipped by their summary.
  const bool rowsAreLines = U == 0;
  // Double data: the images hold c / 2^e with |c / 2^e| < 2 (e of the slice's largest |c|), so
  // that float neither overflows nor underflows for any double. Float data are copied as they are
  // (rescaled afterwards only if extreme); tiny products are flushed (DenormalsOff).
  double scale = 1.0;
  if (!v.Float)
  {
    double m[4] = { 0, 0, 0, 0 };
    const std::ptrdiff_t base = u.Slice * stride[S];
    for (std::size_t j = 0; j < v.Size[V]; ++j)
    {
      const double* p = v.Double + base + j * stride[V];
      for (std::size_t i = 0; i < v.Size[U]; ++i)
      {
        m[i & 3] = std::max(m[i & 3], std::fabs(p[i * stride[U]]));
      }
    }
    const double cmax = std::max(std::max(m[0], m[1]), std::max(m[2], m[3]));
    scale = cmax > 0 && std::isfinite(cmax) ? std::ldexp(1.0, std::ilogb(cmax)) : 1.0;
  }
  const double inverse = 1.0 / scale;
  // Lines or clipping need a look at every coefficient; otherwise a plain strided copy.
  const bool elementwise = (!rowsAreLines && v.Lines) || !this->Clip.Empty();
  // Elements of one x line that this unit visits (the kept box's, when restricted).
  const std::size_t lineCount = blk.Restricted && this->Clip.Empty()
    ? static_cast<std::size_t>(std::max(0LL, std::min<long long>(blk.KeptHi[0], n0 - 1) - std::max(0LL, blk.KeptLo[0]) + 1))
    : n0;
  for (int s1 = 0; s1 < this->P[1]; ++s1)
  {
    for (int s0 = 0; s0 < this->P[0]; ++s0)
    {
      ClassImage& img = images[s1 * this->P[0] + s0];
      const int sig[2] = { s0, s1 };
      img.Key = this->St.Key(K, s0, s1);
      img.Scale = scale;
      const std::array<long long, 2>& I = this->St.Base(img.Key);
      long long aFirst[2], aLast[2], cFirst[2], cLast[2];
      for (int a = 0; a < 2; ++a)
      {
        const long long off = blk.Offset[this->G.Axes[a]], n = static_cast<long long>(v.Size[this->G.Axes[a]]);
        aFirst[a] = CeilDiv(off - sig[a], this->P[a]);
        aLast[a] = FloorDiv(off + n - 1 - sig[a], this->P[a]);
        if (blk.Restricted && this->Clip.Empty())
        {
          // Outside the kept box every coefficient is below the threshold: not read.
          const int axis = this->G.Axes[a];
          aFirst[a] = std::max(aFirst[a], CeilDiv(off + blk.KeptLo[axis] - sig[a], this->P[a]));
          aLast[a] = std::min(aLast[a], FloorDiv(off + blk.KeptHi[axis] - sig[a], this->P[a]));
        }
        // Class elements whose stencil reaches the window.
        const long long d0 = this->St.First(a), w = this->St.Width(a);
        cFirst[a] = std::max(aFirst[a], CeilDiv(this->Lo[a] - I[a] - d0 - w + 1, this->M[a]));
        cLast[a] = std::min(aLast[a], FloorDiv(this->Lo[a] + this->Count[a] - 1 - I[a] - d0, this->M[a]));
      }
      const bool inside = cFirst[0] <= cLast[0] && cFirst[1] <= cLast[1];
      img.Empty = true;
      img.N0 = inside ? static_cast<int>(cLast[0] - cFirst[0] + 1) : 0;
      img.N1 = inside ? static_cast<int>(cLast[1] - cFirst[1] + 1) : 0;
      img.Alpha0 = cFirst[0];
      img.Alpha1 = cFirst[1];
      img.Stride = img.N0 + 2 * this->Pad[0] + Lanes;
      if (inside)
      {
        // Every element is written below (zero where skipped); only the padding is cleared here.
        img.Data.resize(static_cast<std::size_t>(img.Stride) * (img.N1 + 2 * this->Pad[1]));
        float* d = img.Data.data();
        std::fill(d, d + this->Pad[1] * img.Stride, 0.0f);
        std::fill(d + (this->Pad[1] + img.N1) * img.Stride, d + img.Data.size(), 0.0f);
        for (int r = 0; r < img.N1; ++r)
        {
          float* row = d + (this->Pad[1] + r) * img.Stride;
          std::fill(row, row + this->Pad[0], 0.0f);
          std::fill(row + this->Pad[0] + img.N0, row + img.Stride, 0.0f);
        }
        img.RowFirst.assign(img.N1, img.N0);
        img.RowLast.assign(img.N1, -1);
      }
      const std::ptrdiff_t step = this->P[0] * stride[U];
      float imageMax = 0.0f;
      for (long long a1 = aFirst[1]; a1 <= aLast[1]; ++a1)
      {
        long long idx[3];
        idx[S] = u.Slice;
        idx[V] = this->P[1] * a1 + s1 - blk.Offset[V];
        idx[U] = this->P[0] * aFirst[0] + s0 - blk.Offset[U];
        const bool rowInside = inside && a1 >= cFirst[1] && a1 <= cLast[1];
        if (rowsAreLines && v.Lines)
        {
          const long long line = idx[1] + static_cast<long long>(n1) * idx[2];
          if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
          {
            // The whole x line is below the threshold: not read; the class of its first element tallies it.
            if (rowInside)
            {
              float* r = img.Data.data() + (a1 - cFirst[1] + this->Pad[1]) * img.Stride + this->Pad[0];
              std::fill(r, r + img.N0, 0.0f);
            }
            if (s0 == Mod(blk.Offset[U], this->P[0]))
            {
              t.Skipped += lineCount;
              t.SkippedMass += v.Lines->SumAbs[line];
              t.TotalMass += v.Lines->SumAbs[line];
            }
            continue;
          }
        }
        const std::ptrdiff_t first = idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2];
        float* row = rowInside ? img.Data.data() + (a1 - cFirst[1] + this->Pad[1]) * img.Stride + this->Pad[0] : nullptr;
        const long long in0 = rowInside ? cFirst[0] : aLast[0] + 1, in1 = rowInside ? cLast[0] : aLast[0];
        // Outside the window's reach: counted in the mass, not splatted.
        for (long long a0 = aFirst[0]; a0 <= aLast[0]; ++a0)
        {
          if (a0 == in0)
          {
            a0 = in1;
            continue;
          }
          if (!rowsAreLines && v.Lines)
          {
            idx[U] = this->P[0] * a0 + s0 - blk.Offset[U];
            const long long line = idx[1] + static_cast<long long>(n1) * idx[2];
            if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
            {
              ++t.Skipped;
              if (u.Slice == 0)
              {
                t.SkippedMass += v.Lines->SumAbs[line];
                t.TotalMass += v.Lines->SumAbs[line];
              }
              continue;
            }
          }
          t.TotalMass += std::fabs(v.At(first + (a0 - aFirst[0]) * step));
          ++t.Skipped;
        }
        if (!rowInside)
        {
          continue;
        }
        int nzFirst = img.N0, nzLast = -1;
        RowTally rt;
        float* dst = row + (in0 - cFirst[0]);
        const int n = static_cast<int>(in1 - in0 + 1);
        const std::ptrdiff_t src = first + (in0 - aFirst[0]) * step;
        // Shares of the domain (coarse levels): one factor for the row, one per element.
        const double rowShare = (v.Fraction[V] ? v.Fraction[V][idx[V]] : 1.0) * (v.Fraction[S] ? v.Fraction[S][u.Slice] : 1.0);
        const double* share = v.Fraction[U] ? v.Fraction[U] + (this->P[0] * in0 + s0 - blk.Offset[U]) : nullptr;
        if (!elementwise)
        {
          rt = v.Float ? CopyRow(v.Float + src, step, n, this->Skip, 1.0f, share, this->P[0], rowShare, dst)
                       : CopyRow(v.Double + src, step, n, this->Skip, inverse, share, this->P[0], rowShare, dst);
        }
        else
        {
          for (int i = 0; i < n; ++i)
          {
            const long long a0 = in0 + i;
            idx[U] = this->P[0] * a0 + s0 - blk.Offset[U];
            if (!rowsAreLines && v.Lines)
            {
              const long long line = idx[1] + static_cast<long long>(n1) * idx[2];
              if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
              {
                dst[i] = 0.0f;
                ++rt.Skipped;
                if (u.Slice == 0)
                {
                  rt.SkippedMass += v.Lines->SumAbs[line];
                  rt.Total += v.Lines->SumAbs[line];
                }
                continue;
              }
            }
            double c = v.At(src + i * step) * rowShare * (share ? share[i * this->P[0]] : 1.0);
            if (!this->Clip.Empty() && c != 0.0)
            {
              c *= this->Clip.KeptFraction(idx, blk.Offset);
            }
            const double mag = std::fabs(c);
            rt.Total += mag;
            if (mag <= this->Skip)
            {
              dst[i] = 0.0f;
              rt.SkippedMass += mag;
              ++rt.Skipped;
              continue;
            }
            dst[i] = static_cast<float>(c * inverse);
            rt.Signed += c;
            rt.First = std::min(rt.First, i);
            rt.Last = i;
            rt.Max = std::max(rt.Max, static_cast<float>(std::fabs(c * inverse)));
            ++rt.Splats;
          }
        }
        if (rt.Last >= rt.First)
        {
          nzFirst = static_cast<int>(in0 - cFirst[0]) + rt.First;
          nzLast = static_cast<int>(in0 - cFirst[0]) + rt.Last;
        }
        imageMax = std::max(imageMax, rt.Max);
        t.Splats += rt.Splats;
        t.SplattedSum += rt.Signed;
        t.Skipped += rt.Skipped;
        t.TotalMass += rt.Total;
        t.SkippedMass += rt.SkippedMass;
        img.RowFirst[a1 - cFirst[1]] = nzFirst;
        img.RowLast[a1 - cFirst[1]] = nzLast;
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
  }
}

void SliceSplatter::AddJobs(const ClassImage& img, std::vector<std::vector<Job>>& planes) const
{
  if (img.Empty)
  {
    return;
  }
  const std::array<long long, 2>& I = this->St.Base(img.Key);
  for (int r1 = 0; r1 < this->M[1]; ++r1)
  {
    for (int r0 = 0; r0 < this->M[0]; ++r0)
    {
      const int r[2] = { r0, r1 };
      int delta[2];
      long long out[2];
      for (int a = 0; a < 2; ++a)
      {
        delta[a] = static_cast<int>(Mod(r[a] - I[a], this->M[a]));
        const long long q = (I[a] + delta[a] - r[a]) / this->M[a]; // exact
        out[a] = (a == 0 ? img.Alpha0 : img.Alpha1) + this->St.BetaFirst(a, delta[a]) + q - this->Lo[a] / this->M[a];
      }
      Job j;
      j.Image = &img;
      j.Sw = this->St.BetaCount(0, delta[0]);
      j.Sh = this->St.BetaCount(1, delta[1]);
      if (j.Sw == 0 || j.Sh == 0)
      {
        continue;
      }
      j.Stencil = this->St.SubStencil(img.Key, delta[0], delta[1]);
      j.OutX0 = out[0];
      j.OutY0 = out[1];
      planes[static_cast<std::size_t>(r1) * this->M[0] + r0].push_back(j);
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
    for (long long k = k0; k <= k1; ++k)
    {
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
  if (Mod(lo[0], M0) != 0 || Mod(lo[1], M1) != 0 || count[0] < 1 || count[1] < 1)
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
    }
  }
  return grid;
}

void SplatSlicesAdjoint(const LevelBlock& blk, const SliceStencils& st, const std::array<long long, 2>& lo,
  const std::array<int, 2>& count, const double* grid, double* out, const ParallelFor& pf)
{
  const SliceGrid& g = st.GetGrid();
  const LevelView& v = blk.View;
  const int S = g.SliceAxis, U = g.Axes[0], V = g.Axes[1];
  const std::array<int, 2> P{ { g.Steps[0].P, g.Steps[1].P } }, M{ { g.Steps[0].M, g.Steps[1].M } };
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  const std::size_t stride[3] = { 1, n0, n0 * n1 };
  const int W0 = st.Width(0), W1 = st.Width(1), D0 = st.First(0), D1 = st.First(1);
  const long long Nu = count[0], Nv = count[1];
  // The window inside a stencil's width of zeros on every side: every tap of a coefficient that
  // reaches the window reads inside this buffer, with no test.
  const long long PW = Nu + 2 * W0, PH = Nv + 2 * W1;
  std::vector<double> padded(static_cast<std::size_t>(PW * PH), 0.0);
  for (long long j = 0; j < Nv; ++j)
    std::copy(grid + j * Nu, grid + (j + 1) * Nu, padded.begin() + (j + W1) * PW + W0);
  RunParallel(pf, v.Size[S], [&](std::size_t s0, std::size_t s1) {
    std::vector<double> taps(static_cast<std::size_t>(W0) * W1), acc;
    for (std::size_t is = s0; is < s1; ++is)
    {
      const long long kS = blk.Offset[S] + static_cast<long long>(is);
      for (int c1 = 0; c1 < P[1]; ++c1)
      {
        for (int c0 = 0; c0 < P[0]; ++c0)
        {
          const std::size_t key = st.Key(kS, c0, c1);
          for (int d1 = 0; d1 < W1; ++d1)
            for (int d0 = 0; d0 < W0; ++d0)
              taps[static_cast<std::size_t>(d1) * W0 + d0] = st.At(key, D0 + d0, D1 + d1);
          const std::array<long long, 2>& I = st.Base(key);
          // The block's coefficients of this class: local indices i with Offset + i = P alpha + c;
          // along a row, consecutive ones are consecutive alpha, M nodes apart.
          const long long f0 = Mod(c0 - blk.Offset[U], P[0]), f1 = Mod(c1 - blk.Offset[V], P[1]);
          const long long K = f0 < static_cast<long long>(v.Size[U]) ? (static_cast<long long>(v.Size[U]) - 1 - f0) / P[0] + 1 : 0;
          const long long x0 = M[0] * FloorDiv(blk.Offset[U] + f0 - c0, P[0]) + I[0] + D0 - lo[0]; // window column of tap 0, k = 0
          // The coefficients k whose stencil reaches the window's columns: -W0 < x0 + M k < Nu.
          const long long kLo = std::max<long long>(0, CeilDiv(-W0 + 1 - x0, M[0]));
          const long long kHi = std::min<long long>(K, CeilDiv(Nu - x0, M[0]));
          for (long long iv = f1; iv < static_cast<long long>(v.Size[V]); iv += P[1])
          {
            const long long a1 = FloorDiv(blk.Offset[V] + iv - c1, P[1]);
            const long long y0 = M[1] * a1 + I[1] + D1 - lo[1]; // window row of tap row 0
            const double rowShare = (v.Fraction[V] ? v.Fraction[V][iv] : 1.0) * (v.Fraction[S] ? v.Fraction[S][is] : 1.0);
            std::size_t idx[3];
            idx[S] = is;
            idx[V] = static_cast<std::size_t>(iv);
            const bool rowReaches = y0 > -W1 && y0 < Nv && kLo < kHi;
            acc.assign(static_cast<std::size_t>(rowReaches ? kHi - kLo : 0), 0.0);
            if (rowReaches)
            {
              for (int t1 = 0; t1 < W1; ++t1)
              {
                const double* prow = padded.data() + (y0 + W1 + t1) * PW + W0 + x0 + M[0] * kLo;
                const double* tp = taps.data() + static_cast<std::size_t>(t1) * W0;
                for (int t0 = 0; t0 < W0; ++t0)
                {
                  const double w = tp[t0];
                  if (w == 0.0)
                    continue;
                  const double* p = prow + t0;
                  double* a = acc.data();
                  const long long n = kHi - kLo;
                  if (M[0] == 1)
                  {
                    for (long long k = 0; k < n; ++k)
                      a[k] += w * p[k];
                  }
                  else
                  {
                    for (long long k = 0; k < n; ++k)
                      a[k] += w * p[M[0] * k];
                  }
                }
              }
            }
            for (long long k = 0; k < K; ++k)
            {
              const long long iu = f0 + k * P[0];
              idx[U] = static_cast<std::size_t>(iu);
              const double sum = rowReaches && k >= kLo && k < kHi ? acc[static_cast<std::size_t>(k - kLo)] : 0.0;
              out[idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2]] =
                sum * rowShare * (v.Fraction[U] ? v.Fraction[U][iu] : 1.0);
            }
          }
        }
      }
    }
  });
}
} // namespace wsplat
