// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatLevelView.h
 * @brief Read-only views of one pyramid level's coefficients, whole or in blocks (no VTK types).
 *
 * Thread safety: plain value types that point at coefficients owned elsewhere.
 */
#ifndef wsplatLevelView_h
#define wsplatLevelView_h

#include "wsplatParallel.h"
#include "wsplatPyramid.h"

#include <array>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

namespace wsplat
{
/// Sum of |c s| of a level's coefficients by binary exponent, and the signed sum of c s.
struct MagnitudeHistogram
{
  /// Bin b >= 1 holds |c s| in [2^(e-1), 2^e), e = b + MinExponent; bin 0 everything below
  /// 2^MinExponent (zeros included); the last bin everything from 2^(MaxExponent - 1) up.
  static constexpr int MinExponent = -160;
  static constexpr int MaxExponent = 160;
  static constexpr int Bins = MaxExponent - MinExponent + 1;
  std::array<double, Bins> Mass{};
  double SignedMass = 0.0;

  static int BinOf(double magnitude);
  void Add(double weighted)
  {
    this->Mass[static_cast<std::size_t>(BinOf(weighted))] += weighted < 0 ? -weighted : weighted;
    this->SignedMass += weighted;
  }
  MagnitudeHistogram& operator+=(const MagnitudeHistogram& other);
  double AbsMass() const;
  /// Upper bound on the mass of the |c s| <= t: every bin whose lower edge is at most t (exact when t
  /// is a Threshold, a power of two less one ulp).
  double MassAtOrBelow(double t) const;
  /**
   * The largest t = 2^e less one ulp (or 0) such that the mass of every |c s| <= t is at most
   * `allowed` (whole bins only, so the skipped mass is at most `allowed`).
   */
  double Threshold(double allowed) const;
  /// Bins then SignedMass, for reductions across processes (Bins + 1 values).
  std::vector<double> Flat() const;
  static MagnitudeHistogram FromFlat(const double* values);
};

/// Per x-line summaries of a level (Size[1] x Size[2] lines, y fastest): max |c s| (rounded up
/// to float) and sum |c s| (s: the domain share), and the level's mass by binary exponent. With
/// them, lines that a skip threshold would drop are not read at all, and the renderer's automatic
/// threshold (wsplatSkip.h) costs no pass over the coefficients.
struct LineSummary
{
  std::vector<float> MaxAbs;
  std::vector<double> SumAbs;
  MagnitudeHistogram Histogram;
  /// Per histogram bin: the box of the coefficients in that bin (indices of the view: x0, y0, z0,
  /// x1, y1, z1 inclusive; x0 > x1 when the bin is empty). Coefficients above a threshold lie in
  /// the union of the boxes of the bins above it (KeptBox).
  std::vector<std::array<std::int32_t, 6>> Boxes;
  /// The box of every coefficient with |c s| > threshold; false when there is none.
  bool KeptBox(double threshold, std::array<long long, 3>& lo, std::array<long long, 3>& hi) const;
};

/// Read-only view of one level's coefficients (float or double).
struct LevelView
{
  const float* Float = nullptr;
  const double* Double = nullptr;
  pyramid::Dims Size{ { 0, 0, 0 } };
  std::array<int, 3> Log2Step{ { 0, 0, 0 } };
  /// Optional line summaries (SummarizeLines); must describe these coefficients.
  const LineSummary* Lines = nullptr;
  /**
   * Optional, per axis: the share of each basis function's mass inside the object's domain (the
   * coarse levels of wsplatPyramid.h; nullptr = 1 everywhere). Coefficient (x, y, z) is splatted
   * as c Fraction[0][x] Fraction[1][y] Fraction[2][z], so that the level renders the mass of its
   * spline on the domain. Must have Size[a] entries.
   */
  std::array<const double*, 3> Fraction{ { nullptr, nullptr, nullptr } };
  /// Lattice index of coefficient 0 per axis: coefficient i sits at index First + i of the level's
  /// lattice (the coarse levels of wsplatPyramid.h start before the volume's first sample).
  std::array<long long, 3> First{ { 0, 0, 0 } };
  double At(std::size_t i) const { return this->Float ? static_cast<double>(this->Float[i]) : this->Double[i]; }
};

/// `share` (n entries) as a LevelView::Fraction: nullptr where every entry is exactly 1 (level 0
/// and the interior-only axes), so that the splatters take their unscaled paths.
inline const double* DomainShare(const double* share, std::size_t n)
{
  if (!share)
    return nullptr;
  for (std::size_t i = 0; i < n; ++i)
    if (share[i] != 1.0)
      return share;
  return nullptr;
}

/// The view of a pyramid level (its lattice origin First and its domain shares included).
template <class T>
LevelView ViewOf(const pyramid::Level<T>& level);

/// A block of one level's coefficients whose first coefficient is lattice index Offset (+ the
/// view's First) of the level (blocks of one render share its geometry and must not overlap).
struct LevelBlock
{
  LevelView View;
  std::array<long long, 3> Offset{ { 0, 0, 0 } };
  /// Optional summaries of the block (max |c| rounded up, sum |c|): when max |c| is at most the
  /// skip threshold the block is passed over unread. Negative SumAbs: unknown.
  double MaxAbs = std::numeric_limits<double>::infinity();
  double SumAbs = -1.0;
  /// Set by the renderer from the summaries' boxes: when Restricted, every coefficient outside the
  /// block indices [KeptLo, KeptHi] is below the skip threshold (KeptLo > KeptHi: all of them).
  bool Restricted = false;
  std::array<long long, 3> KeptLo{ { 0, 0, 0 } }, KeptHi{ { -1, -1, -1 } };
};

/// Summaries of every x line of a level, for LevelView::Lines (one pass over the coefficients).
LineSummary SummarizeLines(const LevelView& level, const ParallelFor& pf = ParallelFor());

template <class T>
LevelView ViewOf(const pyramid::Level<T>& level)
{
  LevelView v;
  if constexpr (std::is_same<T, float>::value)
  {
    v.Float = level.Approximation.data();
  }
  else
  {
    v.Double = level.Approximation.data();
  }
  v.Size = level.Size;
  v.Log2Step = level.Log2Step;
  v.First = level.First;
  for (int a = 0; a < 3; ++a)
  {
    v.Fraction[a] = level.Fraction[a].size() == level.Size[a] ? DomainShare(level.Fraction[a].data(), level.Size[a]) : nullptr;
  }
  return v;
}
} // namespace wsplat
#endif
