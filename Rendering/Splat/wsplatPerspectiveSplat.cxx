// SPDX-License-Identifier: BSD-3-Clause
// The splat step of the perspective slice grid (wsplatPerspectiveSlices.h): every slice of every
// block resampled onto its unit lattice (the separable cross-Gram) and correlated with its stencil
// into G_0 and mu^2 G_2.
#include "wsplatPerspectiveSlices.h"

#include "wsplatSliceCorrelate.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <type_traits>

namespace wsplat
{
namespace
{
/// One resampled slice as a zero-padded float image: element (i0, i1) is resampled node Node + i;
/// the image holds b / Scale.
struct SliceImage : PaddedImage
{
  std::array<long long, 2> Node{ { 0, 0 } };
  long long Slice = 0;  // global slice index
  double Weight2 = 1.0; // mu^2
};

using Unit = SliceUnit;

/// Per-thread scratch of the gather and resampling.
struct Scratch
{
  std::vector<double> Gathered, Along, Eight, EightOut;
  LineResample TU, TV;
};

/// out[i] = sum_k w[k] in[k][i] for i in [a, b] (K rows; K = 0: zeros).
WSPLAT_TARGET_CLONES
void CombineRows(const double* const* in, const double* w, int K, int a, int b, double* out)
{
  if (K == 0)
  {
    std::fill(out + a, out + b + 1, 0.0);
    return;
  }
  const double* r0 = in[0];
  const double w0 = w[0];
  for (int i = a; i <= b; ++i)
    out[i] = w0 * r0[i];
  for (int k = 1; k < K; ++k)
  {
    const double* r = in[k];
    const double wk = w[k];
    for (int i = a; i <= b; ++i)
      out[i] += wk * r[i];
  }
}

/// The pass along grid axis 0 for 8 rows side by side: out8[m][r] = sum_i W(i, m) a8[i][r] for the
/// outputs m in [mFirst, mLast] and the inputs i in [iFirst, iLast] of the band of each (SIMD over r).
WSPLAT_TARGET_CLONES
void ResampleEight(const double* a8, int iFirst, int iLast, const int* offset, const double* weights, int width,
  int mFirst, int mLast, double* out8)
{
  int ia = iFirst;
  for (int m = mFirst; m <= mLast; ++m)
  {
    while (ia <= iLast && offset[ia] + width - 1 < m)
      ++ia;
    double acc[8] = { 0, 0, 0, 0, 0, 0, 0, 0 };
    for (int i = ia; i <= iLast && offset[i] <= m; ++i)
    {
      const double w = weights[static_cast<std::size_t>(i) * width + (m - offset[i])];
      const double* x = a8 + 8 * static_cast<std::size_t>(i);
      for (int r = 0; r < 8; ++r)
        acc[r] += w * x[r];
    }
    double* o = out8 + 8 * static_cast<std::size_t>(m);
    for (int r = 0; r < 8; ++r)
      o[r] = acc[r];
  }
}

/// Tallies of one gathered row.
struct RowTally
{
  std::size_t Splats = 0;
  double Total = 0, SkippedMass = 0, Signed = 0, Max = 0;
  int First = 1 << 30, Last = -1; // kept elements
};

/// The in-plane box of one slice that a unit visits, its size, and the inputs along each axis whose
/// resampled splat can reach the window ([Reach0, Reach1], local).
struct GatherBox
{
  long long Lo[2], Hi[2];
  int W[2];
  long long Reach0[2], Reach1[2];
};

/// The gathered rows of a slice: which rows hold a kept coefficient, the union of their columns,
/// the largest kept |c|.
struct GatheredRows
{
  std::vector<char> Used;
  int First = 0, Last = -1;
  double Largest = 0.0;
};

/// Stage 2 of PerspectiveSplatter::Fill: the gathered rows resampled along Y into Scratch::Along;
/// the output rows that some input reaches.
std::vector<char> ResampleAlongY(const LineResample& TY, const GatheredRows& rows, int wX, Scratch& s);

class PerspectiveSplatter : detail::SplatterInputs<PerspectiveSliceStencils, PerspectiveSliceGrid>
{
public:
  PerspectiveSplatter(const std::vector<LevelBlock>& blocks, const PerspectiveSliceStencils& st,
    const std::array<long long, 2>& lo, const std::array<int, 2>& count, double skip, const ClipSet& clip)
    : SplatterInputs{ blocks, st, st.GetGrid(), lo, count, skip, clip }
  {
    for (int a = 0; a < 2; ++a)
    {
      this->Pad[a] = st.Width(a) - 1;
    }
  }
  /// `plane`: the slice's coefficients transposed (TransposeSlices), or nullptr to read the view.
  void Fill(const Unit& u, const float* plane, SliceImage& img, Scratch& s, SplatTally& t) const;
  void RunBand(const std::vector<const SliceImage*>& images, int y0, int y1, double* const* g, int moments) const;

private:
  /// The inputs along one axis whose resampled splat can reach the window: [first, last] (local).
  void Reach(const LineResample& T, int a, long long& first, long long& last) const;
  /// Stage 1 of Fill: every row of the box gathered into Scratch::Gathered (shares, clipping, skip).
  GatheredRows GatherRows(const Unit& u, const float* plane, const GatherBox& box, Scratch& s, SplatTally& t) const;
  /// One row of GatherRows where lines or clipping need a look at every coefficient.
  RowTally GatherRowElementwise(const Unit& u, const GatherBox& box, int j, std::ptrdiff_t base, std::ptrdiff_t step,
    double rowShare, const double* share, int a, int b, long long idx[3], double* row, SplatTally& t) const;
  /// Stage 3 of Fill: along X, eight rows at a time, into the slice's float image.
  void ResampleAlongX(const LineResample& TX, const LineResample& TY, const GatheredRows& rows,
    const std::vector<char>& reached, int wX, double mu, Scratch& s, SliceImage& img) const;

  int Pad[2];
};

void PerspectiveSplatter::Reach(const LineResample& T, int a, long long& first, long long& last) const
{
  // Input k reaches the nodes [First + Offset_k + D0, First + Offset_k + Width - 1 + D0 + W - 1].
  const long long d0 = this->Stencils.First(a), w = this->Stencils.Width(a);
  const long long n = static_cast<long long>(T.Offset.size());
  first = 0;
  while (first < n && T.First + T.Offset[first] + T.Width - 1 + d0 + w - 1 < this->Lo[a])
    ++first;
  last = n - 1;
  while (last >= first && T.First + T.Offset[last] + d0 > this->Lo[a] + this->Count[a] - 1)
    --last;
}

/**
 * Copy the elements [a, b) of n coefficients (stride `step`) times their domain shares (rowShare x
 * share[i]; share may be null) into dst, zero where |c'| <= skip; the others, [0, a) and [b, n),
 * are out of the window's reach and only tallied.
 */
template <class T>
RowTally GatherRow(const T* src, std::ptrdiff_t step, int n, int a, int b, double skip, double rowShare, const double* share,
  double* dst)
{
  RowTally t;
  if (std::is_same<T, float>::value)
  {
    // The common case: floats, contiguous or copied so (rows across the lattice's x lines).
    if (step != 1)
    {
      thread_local std::vector<float> contiguous;
      contiguous.resize(static_cast<std::size_t>(n));
      for (int i = 0; i < n; ++i)
        contiguous[static_cast<std::size_t>(i)] = static_cast<float>(src[i * step]);
      return GatherRow(reinterpret_cast<const T*>(contiguous.data()), 1, n, a, b, skip, rowShare, share, dst);
    }
    double in[4], outside[4] = { 0, 0, 0, 0 };
    long long kept = 0, ignored = 0;
    if (b > a)
      GatherKeptFloats(reinterpret_cast<const float*>(src) + a, share ? share + a : nullptr, b - a, skip, rowShare, dst + a,
        in, kept);
    else
      in[0] = in[1] = in[2] = in[3] = 0.0;
    // Out of reach: tallied only.
    for (int i = 0; i < n; ++i)
    {
      if (i == a && b > a)
      {
        i = b - 1;
        continue;
      }
      const double m = std::fabs(static_cast<double>(src[i]) * rowShare * (share ? share[i] : 1.0));
      outside[0] += m;
      outside[1] += m <= skip ? m : 0.0;
      dst[i] = 0.0;
    }
    (void)ignored;
    t.Total = in[0] + outside[0];
    t.SkippedMass = in[1] + outside[1];
    t.Signed = in[2];
    t.Max = in[3];
    t.Splats = static_cast<std::size_t>(kept);
    if (kept > 0)
    {
      int f = a, l = b - 1;
      while (dst[f] == 0.0)
        ++f;
      while (dst[l] == 0.0)
        --l;
      t.First = f;
      t.Last = l;
    }
    return t;
  }
  double total[2] = { 0, 0 }, skipped[2] = { 0, 0 }, keptSum[2] = { 0, 0 }, largest[2] = { 0, 0 };
  for (int i = 0; i < n; ++i)
  {
    const double c = static_cast<double>(src[i * step]) * rowShare * (share ? share[i] : 1.0);
    const double mag = std::fabs(c);
    const bool reached = i >= a && i < b;
    const bool keep = mag > skip && reached;
    total[i & 1] += mag;
    skipped[i & 1] += mag <= skip ? mag : 0.0;
    keptSum[i & 1] += keep ? c : 0.0;
    largest[i & 1] = std::max(largest[i & 1], keep ? mag : 0.0);
    dst[i] = keep ? c : 0.0;
    if (keep)
    {
      t.First = std::min(t.First, i);
      t.Last = i;
      ++t.Splats;
    }
  }
  t.Total = total[0] + total[1];
  t.SkippedMass = skipped[0] + skipped[1];
  t.Signed = keptSum[0] + keptSum[1];
  t.Max = std::max(largest[0], largest[1]);
  return t;
}

void PerspectiveSplatter::Fill(const Unit& u, const float* plane, SliceImage& img, Scratch& s, SplatTally& t) const
{
  const LevelBlock& blk = this->Blocks[u.Block];
  const LevelView& v = blk.View;
  const long long K = blk.Offset[this->Grid.SliceAxis] + u.Slice;
  img.Slice = K;
  img.Empty = true;
  const double mu = this->Grid.Magnification(static_cast<double>(K));
  img.Weight2 = mu * mu;
  // The in-plane box visited (the kept box's, when restricted).
  GatherBox box;
  const bool restricted = blk.Restricted && this->Clip.Empty();
  for (int a = 0; a < 2; ++a)
  {
    const int axis = this->Grid.Axes[a];
    box.Lo[a] = 0;
    box.Hi[a] = static_cast<long long>(v.Size[axis]) - 1;
    if (restricted)
    {
      box.Lo[a] = std::max(box.Lo[a], blk.KeptLo[axis]);
      box.Hi[a] = std::min(box.Hi[a], blk.KeptHi[axis]);
    }
  }
  if (box.Lo[0] > box.Hi[0] || box.Lo[1] > box.Hi[1])
  {
    return;
  }
  // The resampling of both axes: input k of axis a at grid coordinate Position - phase.
  const glm::dvec2 phase = this->Grid.Phase(K);
  LineResample* T[2] = { &s.TU, &s.TV };
  for (int a = 0; a < 2; ++a)
  {
    glm::dvec2 uv(0.0);
    uv[a] = static_cast<double>(blk.Offset[this->Grid.Axes[a]] + box.Lo[a]);
    const double y0 = this->Grid.Position(uv, static_cast<double>(K))[a] - phase[a];
    T[a]->Build(this->Stencils.Gram(K, a), mu / this->Grid.Steps[a], y0, static_cast<int>(box.Hi[a] - box.Lo[a] + 1),
      &this->Stencils.Preconditioner());
    this->Reach(*T[a], a, box.Reach0[a], box.Reach1[a]);
  }
  box.W[0] = static_cast<int>(box.Hi[0] - box.Lo[0] + 1);
  box.W[1] = static_cast<int>(box.Hi[1] - box.Lo[1] + 1);
  // 1. Gather every row j (shares, clipping, skip), its nonzero range.
  const GatheredRows rows = this->GatherRows(u, plane, box, s, t);
  if (rows.Last < rows.First || !(rows.Largest > 0) || !std::isfinite(rows.Largest))
  {
    return;
  }
  // 2. Along Y, then 3. along X into the float image.
  const std::vector<char> reached = ResampleAlongY(s.TV, rows, box.W[0], s);
  this->ResampleAlongX(s.TU, s.TV, rows, reached, box.W[0], mu, s, img);
}

GatheredRows PerspectiveSplatter::GatherRows(
  const Unit& u, const float* plane, const GatherBox& box, Scratch& s, SplatTally& t) const
{
  const LevelBlock& blk = this->Blocks[u.Block];
  const LevelView& v = blk.View;
  // Grid axis 0 (X) runs along the gathered rows (the lattice's contiguous axis where it can),
  // grid axis 1 (Y) across them.
  const int S = this->Grid.SliceAxis, X = this->Grid.Axes[0], Y = this->Grid.Axes[1];
  const std::size_t n0 = v.Size[0], n1 = v.Size[1];
  const std::ptrdiff_t stride[3] = { 1, static_cast<std::ptrdiff_t>(n0), static_cast<std::ptrdiff_t>(n0 * n1) };
  const int wX = box.W[0], wY = box.W[1];
  s.Gathered.resize(static_cast<std::size_t>(wY) * wX);
  GatheredRows out;
  out.Used.assign(static_cast<std::size_t>(wY), 0);
  out.First = wX;
  const double shareS = v.Fraction[S] ? v.Fraction[S][u.Slice] : 1.0;
  const bool rowsAreLines = X == 0;
  // A transposed plane has the skipped lines' elements zeroed: their masses are tallied here once,
  // at the block's first slice (as GatherRowElementwise does).
  const bool plain = this->Clip.Empty() && (plane || !(v.Lines && !rowsAreLines));
  if (plane && v.Lines && u.Slice == 0)
  {
    for (long long kY = box.Lo[1]; kY <= box.Hi[1]; ++kY)
    {
      for (long long kX = box.Lo[0]; kX <= box.Hi[0]; ++kX)
      {
        long long idx[3];
        idx[S] = 0;
        idx[X] = kX;
        idx[Y] = kY;
        const long long line = idx[1] + static_cast<long long>(n1) * idx[2];
        if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
        {
          t.SkippedMass += v.Lines->SumAbs[line];
          t.TotalMass += v.Lines->SumAbs[line];
        }
      }
    }
  }
  const int ia = static_cast<int>(std::max(0LL, box.Reach0[0]));
  const int ib = static_cast<int>(std::min<long long>(wX, box.Reach1[0] + 1));
  for (int j = 0; j < wY; ++j)
  {
    long long idx[3];
    idx[S] = u.Slice;
    idx[Y] = box.Lo[1] + j;
    idx[X] = box.Lo[0];
    if (rowsAreLines && v.Lines)
    {
      const long long line = idx[1] + static_cast<long long>(n1) * idx[2];
      if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
      {
        // The whole x line is below the threshold: not read.
        t.Skipped += static_cast<std::size_t>(wX);
        t.SkippedMass += v.Lines->SumAbs[line];
        t.TotalMass += v.Lines->SumAbs[line];
        continue;
      }
    }
    const double rowShare = (v.Fraction[Y] ? v.Fraction[Y][idx[Y]] : 1.0) * shareS;
    const double* share = v.Fraction[X] ? v.Fraction[X] + box.Lo[0] : nullptr;
    const std::ptrdiff_t base = idx[0] * stride[0] + idx[1] * stride[1] + idx[2] * stride[2];
    const bool rowReached = j >= box.Reach0[1] && j <= box.Reach1[1];
    double* row = s.Gathered.data() + static_cast<std::size_t>(j) * wX;
    const int a = rowReached ? ia : 0, b = rowReached ? ib : 0;
    const RowTally rt = !plain
      ? this->GatherRowElementwise(u, box, j, base, stride[X], rowShare, share, a, b, idx, row, t)
      : plane ? GatherRow(plane + idx[Y] * static_cast<std::ptrdiff_t>(v.Size[X]) + idx[X], 1, wX, a, b, this->Skip, rowShare,
                  share, row)
      : (v.Float ? GatherRow(v.Float + base, stride[X], wX, a, b, this->Skip, rowShare, share, row)
                 : GatherRow(v.Double + base, stride[X], wX, a, b, this->Skip, rowShare, share, row));
    t.TotalMass += rt.Total;
    t.SkippedMass += rt.SkippedMass;
    t.SplattedSum += rt.Signed;
    t.Splats += rt.Splats;
    t.Skipped += static_cast<std::size_t>(wX) - rt.Splats;
    if (rt.Last < rt.First)
      continue;
    out.Used[j] = 1;
    out.First = std::min(out.First, rt.First);
    out.Last = std::max(out.Last, rt.Last);
    out.Largest = std::max(out.Largest, rt.Max);
  }
  return out;
}

RowTally PerspectiveSplatter::GatherRowElementwise(const Unit& u, const GatherBox& box, int j, std::ptrdiff_t base,
  std::ptrdiff_t step, double rowShare, const double* share, int a, int b, long long idx[3], double* row,
  SplatTally& t) const
{
  const LevelBlock& blk = this->Blocks[u.Block];
  const LevelView& v = blk.View;
  const int S = this->Grid.SliceAxis, X = this->Grid.Axes[0], Y = this->Grid.Axes[1];
  const bool rowsAreLines = X == 0;
  const long long n1 = static_cast<long long>(v.Size[1]);
  RowTally rt;
  for (int i = 0; i < box.W[0]; ++i)
  {
    idx[X] = box.Lo[0] + i;
    row[i] = 0.0;
    if (v.Lines && !rowsAreLines)
    {
      const long long line = idx[1] + n1 * idx[2];
      if (static_cast<double>(v.Lines->MaxAbs[line]) <= this->Skip)
      {
        // A skipped line tallies its mass once: at its first element in this box (its elements
        // count as skipped in GatherRows, as every element not splatted).
        if ((S == 0 && u.Slice == 0) || (Y == 0 && j == 0))
        {
          t.SkippedMass += v.Lines->SumAbs[line];
          t.TotalMass += v.Lines->SumAbs[line];
        }
        continue;
      }
    }
    double c = v.At(base + i * step) * rowShare * (share ? share[i] : 1.0);
    if (!this->Clip.Empty() && c != 0.0)
    {
      c *= this->Clip.KeptFraction(idx, blk.Offset);
    }
    const double mag = std::fabs(c);
    rt.Total += mag;
    if (mag <= this->Skip)
    {
      rt.SkippedMass += mag;
      continue;
    }
    if (i < a || i >= b)
    {
      continue;
    }
    row[i] = c;
    rt.Signed += c;
    rt.Max = std::max(rt.Max, mag);
    rt.First = std::min(rt.First, i);
    rt.Last = i;
    ++rt.Splats;
  }
  return rt;
}

std::vector<char> ResampleAlongY(const LineResample& TY, const GatheredRows& rows, int wX, Scratch& s)
{
  // Output row by output row (inputs j with Offset_j <= m < Offset_j + Width), the sums in
  // registers: A(m, i) = sum_j TY(j, m) G(j, i); rows no input reaches are marked.
  const int outY = TY.Outputs;
  const int wY = static_cast<int>(rows.Used.size());
  s.Along.resize(static_cast<std::size_t>(outY) * wX);
  std::vector<char> reached(static_cast<std::size_t>(outY), 0);
  const double* inputs[64];
  double weights[64];
  int ja = 0;
  for (int m = 0; m < outY; ++m)
  {
    while (ja < wY && TY.Offset[ja] + TY.Width - 1 < m)
      ++ja;
    int n = 0;
    for (int j = ja; j < wY && TY.Offset[j] <= m && n < 64; ++j)
    {
      const double w = TY.Weights[static_cast<std::size_t>(j) * TY.Width + (m - TY.Offset[j])];
      if (!rows.Used[j] || w == 0.0)
        continue;
      inputs[n] = s.Gathered.data() + static_cast<std::size_t>(j) * wX;
      weights[n++] = w;
    }
    if (n == 0)
      continue;
    // Rows are zero outside their own ranges: the union of the columns.
    CombineRows(inputs, weights, n, rows.First, rows.Last, s.Along.data() + static_cast<std::size_t>(m) * wX);
    reached[m] = 1;
  }
  return reached;
}

void PerspectiveSplatter::ResampleAlongX(const LineResample& TX, const LineResample& TY, const GatheredRows& rows,
  const std::vector<char>& reached, int wX, double mu, Scratch& s, SliceImage& img) const
{
  // Eight rows at a time side by side, straight into the float image: b / 2^e with 2^e from a
  // bound of |b| (the weights are positive and sum to rho per axis).
  const int outX = TX.Outputs, outY = TY.Outputs;
  const int iFirst = rows.First, iLast = rows.Last;
  const int mFirst = TX.Offset[iFirst], mLast = TX.Offset[iLast] + TX.Width - 1;
  img.N0 = outX;
  img.N1 = outY;
  img.Node = { { TX.First, TY.First } };
  img.Stride = img.N0 + 2 * this->Pad[0] + Lanes;
  img.Data.resize(static_cast<std::size_t>(img.Stride) * (img.N1 + 2 * this->Pad[1]));
  img.RowFirst.assign(static_cast<std::size_t>(outY), outX);
  img.RowLast.assign(static_cast<std::size_t>(outY), -1);
  // |T'| sums to at most rho (|q0| + 2 |q1|) per axis (the cross-Gram is positive).
  const GramPreconditioner& q = this->Stencils.Preconditioner();
  const double spread = std::fabs(q.Q0) + 2 * std::fabs(q.Q1);
  const double bound =
    rows.Largest * (mu / this->Grid.Steps[0]) * (mu / this->Grid.Steps[1]) * spread * spread * (1.0 + 1e-9);
  img.Scale = std::ldexp(1.0, std::ilogb(bound));
  const double inverse = 1.0 / img.Scale;
  float* d = img.Data.data();
  std::fill(d, d + this->Pad[1] * img.Stride, 0.0f);
  std::fill(d + (this->Pad[1] + img.N1) * img.Stride, d + img.Data.size(), 0.0f);
  s.Eight.resize(8 * static_cast<std::size_t>(wX));
  s.EightOut.resize(8 * static_cast<std::size_t>(outX));
  for (int m0 = 0; m0 < outY; m0 += 8)
  {
    const int count = std::min(8, outY - m0);
    bool any = false;
    for (int r = 0; r < count; ++r)
      any = any || reached[m0 + r];
    if (any)
    {
      for (int r = 0; r < 8; ++r)
      {
        const double* src = s.Along.data() + static_cast<std::size_t>(m0 + r) * wX;
        const bool use = r < count && reached[m0 + r];
        for (int i = iFirst; i <= iLast; ++i)
          s.Eight[8 * static_cast<std::size_t>(i) + r] = use ? src[i] : 0.0;
      }
      ResampleEight(s.Eight.data(), iFirst, iLast, TX.Offset.data(), TX.Weights.data(), TX.Width, mFirst, mLast,
        s.EightOut.data());
    }
    for (int r = 0; r < count; ++r)
    {
      const int m = m0 + r;
      float* row = d + (this->Pad[1] + m) * img.Stride;
      if (!reached[m])
      {
        std::fill(row, row + img.Stride, 0.0f);
        continue;
      }
      std::fill(row, row + this->Pad[0] + mFirst, 0.0f);
      std::fill(row + this->Pad[0] + mLast + 1, row + img.Stride, 0.0f);
      const double* o = s.EightOut.data() + r;
      for (int x = mFirst; x <= mLast; ++x)
        row[this->Pad[0] + x] = static_cast<float>(o[8 * static_cast<std::size_t>(x)] * inverse);
      img.RowFirst[m] = mFirst;
      img.RowLast[m] = mLast;
      img.Empty = false;
    }
  }
}

void PerspectiveSplatter::RunBand(const std::vector<const SliceImage*>& images, int y0, int y1, double* const* g, int moments) const
{
  const int planeW = this->Count[0];
  std::vector<float> rowPasses; // CorrelateSeparable's buffer
  for (const SliceImage* ip : images)
  {
    const SliceImage& img = *ip;
    const int sw = this->Stencils.Width(img.Slice, 0), sh = this->Stencils.Width(img.Slice, 1);
    // Output node of image element 0 with stencil offset 0 (window coordinates).
    const long long outX0 = img.Node[0] + this->Stencils.First(img.Slice, 0) - this->Lo[0];
    const long long outY0 = img.Node[1] + this->Stencils.First(img.Slice, 1) - this->Lo[1];
    const float* stencil = this->Stencils.Stencil(img.Slice);
    const long long ya = std::max<long long>(y0 - outY0, 0);
    const long long yb = std::min<long long>(y1 - outY0, img.N1 + sh - 1);
    const long long xLo = std::max<long long>(0, -outX0);
    const long long xHi = std::min<long long>(img.N0 + sw - 1, planeW - outX0);
    const SeparableStencil& terms = this->Stencils.Separable(img.Slice);
    if (terms.Rank > 0)
    {
      const double scale[3] = { img.Scale, img.Scale * img.Weight2, img.Scale * img.Weight2 * img.Weight2 };
      CorrelateSeparable(img, this->Pad[0], this->Pad[1], terms, sw, sh, ya, yb, xLo, xHi, scale, g, moments,
        static_cast<std::ptrdiff_t>(outY0 * planeW + outX0), planeW, rowPasses);
      continue;
    }
    for (long long y = ya; y < yb; ++y)
    {
      long long xa = 0, xb = 0;
      if (!ReachedColumns(img.RowFirst.data(), img.RowLast.data(), img.N0, img.N1, y, sw, sh, xLo, xHi, xa, xb))
      {
        continue;
      }
      const float* origin = img.Data.data() + (y + this->Pad[1]) * img.Stride + this->Pad[0];
      const std::size_t out = static_cast<std::size_t>(outY0 + y) * planeW + static_cast<std::size_t>(outX0);
      // G_0, G_2, G_4: the same splats weighted by 1, mu^2, mu^4.
      const double scale[3] = { img.Scale, img.Scale * img.Weight2, img.Scale * img.Weight2 * img.Weight2 };
      double* rows[3] = { g[0] + out, g[1] + out, moments > 2 ? g[2] + out : nullptr };
      CorrelateRowMoments(origin, img.Stride, stencil, sw, sh, static_cast<int>(xa), static_cast<int>(xb), scale, rows,
        moments);
    }
  }
}
} // namespace

struct PerspectiveWorkspace
{
  std::vector<SliceImage> Images; // kept between renders: no page faults for the same sizes
  std::vector<std::vector<float>> Planes; // TransposeSlices' planes, one per image
};

namespace
{
/**
 * Slices across the lattice's x lines (slice axis 0) read their coefficients a cache line apart:
 * one float of every line per slice. For units [u0, u1) whose views hold floats, copy each slice's
 * plane so that grid axis X runs contiguously (planes[i][kY n_X + kX]), the elements of the lines
 * that skip drops (LineSummary MaxAbs <= skip) set to 0. Runs of consecutive slices of a block are
 * read together, TransposeRun slices per line at a time (a whole cache line, one TLB walk per
 * line instead of one per slice: the pages of an x-slice are n_X n_Y apart). planes[i] is left
 * empty where the view is not float.
 */
constexpr std::size_t TransposeRun = 32;
void TransposeSlices(const std::vector<LevelBlock>& blocks, const std::vector<Unit>& units, std::size_t u0,
  std::size_t u1, const std::array<int, 2>& axes, double skip, const ParallelFor& pf, std::vector<std::vector<float>>& planes)
{
  const int X = axes[0], Y = axes[1];
  std::size_t a = u0;
  while (a < u1)
  {
    const LevelBlock& blk = blocks[units[a].Block];
    std::size_t b = a + 1;
    while (b < u1 && b - a < TransposeRun && units[b].Block == units[a].Block && units[b].Slice == units[b - 1].Slice + 1)
      ++b;
    const LevelView& v = blk.View;
    if (!v.Float)
    {
      for (std::size_t i = a; i < b; ++i)
        planes[i - u0].clear();
      a = b;
      continue;
    }
    const std::size_t nX = v.Size[X], nY = v.Size[Y], n0 = v.Size[0], n1 = v.Size[1];
    const std::ptrdiff_t stride[3] = { 1, static_cast<std::ptrdiff_t>(n0), static_cast<std::ptrdiff_t>(n0 * n1) };
    float* dst[TransposeRun];
    for (std::size_t i = a; i < b; ++i)
    {
      planes[i - u0].resize(nX * nY);
      dst[i - a] = planes[i - u0].data();
    }
    const std::size_t run = b - a;
    const float* first = v.Float + units[a].Slice;
    RunParallel(pf, nY, [&](std::size_t yb, std::size_t ye) {
      constexpr std::size_t Tile = 16;
      float tile[Tile][TransposeRun];
      for (std::size_t kY = yb; kY < ye; ++kY)
      {
        const std::size_t row = kY * nX;
        for (std::size_t x0 = 0; x0 < nX; x0 += Tile)
        {
          const std::size_t n = std::min(Tile, nX - x0);
          for (std::size_t t = 0; t < n; ++t)
          {
            std::size_t idx[3] = { 0, 0, 0 };
            idx[X] = x0 + t;
            idx[Y] = kY;
            const bool dropped = v.Lines && static_cast<double>(v.Lines->MaxAbs[idx[1] + n1 * idx[2]]) <= skip;
            const float* src = first + static_cast<std::ptrdiff_t>(x0 + t) * stride[X] + static_cast<std::ptrdiff_t>(kY) * stride[Y];
            for (std::size_t r = 0; r < run; ++r)
              tile[t][r] = dropped ? 0.0f : src[r];
          }
          for (std::size_t r = 0; r < run; ++r)
          {
            float* d = dst[r] + row + x0;
            for (std::size_t t = 0; t < n; ++t)
              d[t] = tile[t][r];
          }
        }
      }
    });
    a = b;
  }
}
} // namespace

PerspectiveWorkspacePtr MakePerspectiveWorkspace()
{
  return PerspectiveWorkspacePtr(new PerspectiveWorkspace, [](PerspectiveWorkspace* w) { delete w; });
}

void SplatPerspectiveSlices(const std::vector<LevelBlock>& blocks, const PerspectiveSliceStencils& st,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, double skipBelow, const ClipSet& clip,
  const ParallelFor& pf, PerspectiveWorkspace& workspace, std::vector<double>& g0, std::vector<double>& g2,
  std::vector<double>* g4, SplatTally& tally)
{
  const PerspectiveSliceGrid& g = st.GetGrid();
  if (count[0] < 1 || count[1] < 1)
  {
    throw std::invalid_argument("perspective slice splat: empty grid window");
  }
  const std::size_t nodes = static_cast<std::size_t>(count[0]) * count[1];
  g0.assign(nodes, 0.0);
  g2.assign(nodes, 0.0);
  if (g4)
    g4->assign(nodes, 0.0);
  double* grids[3] = { g0.data(), g2.data(), g4 ? g4->data() : nullptr };
  const int moments = g4 ? 3 : 2;
  PerspectiveSplatter sp(blocks, st, lo, count, skipBelow, clip);
  std::vector<SplatTally> blockTallies;
  const std::vector<Unit> units =
    ListSliceUnits(blocks, g.SliceAxis, g.Axes, st.GetFirstSlice(), st.GetLastSlice(), skipBelow, clip, blockTallies);
  std::size_t perUnit = 1;
  // Slices across the x lines read the view through transposed planes (TransposeSlices); clipping
  // reads every element with its lattice index.
  const bool transpose = g.SliceAxis == 0 && clip.Empty();
  for (const LevelBlock& blk : blocks)
  {
    if (blk.View.Size[0] * blk.View.Size[1] * blk.View.Size[2] == 0)
      continue;
    const long long first = blk.Offset[g.SliceAxis];
    const long long last = first + static_cast<long long>(blk.View.Size[g.SliceAxis]) - 1;
    // The largest resampled image of the block (mu at its nearest slice).
    const double mu = std::max(g.Magnification(static_cast<double>(first)), g.Magnification(static_cast<double>(last)));
    std::size_t bytes = sizeof(float);
    for (int a = 0; a < 2; ++a)
    {
      bytes *= static_cast<std::size_t>(blk.View.Size[g.Axes[a]] * mu / g.Steps[a]) + 2 * st.Width(a) + 16 + (a == 0 ? Lanes : 0);
    }
    if (transpose)
      bytes += sizeof(float) * blk.View.Size[g.Axes[0]] * blk.View.Size[g.Axes[1]]; // its plane
    perUnit = std::max(perUnit, bytes);
  }
  for (const SplatTally& t : blockTallies)
  {
    tally.Add(t);
  }
  const std::size_t batch = std::max<std::size_t>(1, (std::size_t(8) << 20) / perUnit);
  std::vector<SplatTally> unitTallies(units.size());
  std::vector<SliceImage>& images = workspace.Images;
  // Bands of output rows (at least 16 rows, about eight per window): each adds the slices in order.
  const int rows = std::max(16, (count[1] + 7) / 8);
  std::vector<std::pair<int, int>> bands;
  for (int y = 0; y < count[1]; y += rows)
    bands.push_back({ y, std::min(count[1], y + rows) });
  std::size_t transposedBegin = 0, transposedEnd = 0; // units whose planes workspace.Planes holds
  for (std::size_t u0 = 0; u0 < units.size(); u0 += batch)
  {
    const std::size_t u1 = std::min(units.size(), u0 + batch);
    if (images.size() < u1 - u0)
      images.resize(u1 - u0);
    if (transpose && u1 > transposedEnd)
    {
      // Planes for [u0, u0 + the larger of the batch and a run): read TransposeRun slices a line.
      transposedBegin = u0;
      transposedEnd = std::min(units.size(), u0 + std::max(u1 - u0, TransposeRun));
      if (workspace.Planes.size() < transposedEnd - transposedBegin)
        workspace.Planes.resize(transposedEnd - transposedBegin);
      TransposeSlices(blocks, units, transposedBegin, transposedEnd, g.Axes, skipBelow, pf, workspace.Planes);
    }
    RunParallel(pf, u1 - u0, [&](std::size_t b, std::size_t e) {
      thread_local Scratch scratch; // kept between calls: no page faults for the same sizes
      for (std::size_t i = b; i < e; ++i)
      {
        const std::vector<float>* plane = transpose ? &workspace.Planes[u0 + i - transposedBegin] : nullptr;
        sp.Fill(units[u0 + i], plane && !plane->empty() ? plane->data() : nullptr, images[i], scratch, unitTallies[u0 + i]);
      }
    });
    std::vector<const SliceImage*> filled;
    for (std::size_t i = 0; i < u1 - u0; ++i)
      if (!images[i].Empty)
        filled.push_back(&images[i]);
    RunParallel(pf, bands.size(), [&](std::size_t b, std::size_t e) {
      const DenormalsOff ftz;
      for (std::size_t i = b; i < e; ++i)
        sp.RunBand(filled, bands[i].first, bands[i].second, grids, moments);
    });
    for (const SliceImage* img : filled)
    {
      std::size_t dense = 0;
      for (int r = 0; r < img->N1; ++r)
        dense += img->RowLast[r] >= img->RowFirst[r] ? static_cast<std::size_t>(img->RowLast[r] - img->RowFirst[r] + 1) : 0;
      unitTallies[u0 + static_cast<std::size_t>(img - images.data())].StencilNodes =
        dense * static_cast<std::size_t>(st.Width(img->Slice, 0)) * st.Width(img->Slice, 1);
    }
  }
  for (const SplatTally& t : unitTallies)
  {
    tally.Add(t);
  }
}
} // namespace wsplat
