// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatLevelView.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace wsplat
{
int MagnitudeHistogram::BinOf(double magnitude)
{
  std::uint64_t bits;
  std::memcpy(&bits, &magnitude, sizeof bits);
  // frexp's exponent of a normal double (|x| in [2^(e-1), 2^e)); zeros and subnormals go to bin 0.
  const int e = static_cast<int>((bits >> 52) & 0x7ff) - 1022;
  return std::min(Bins - 1, std::max(0, e - MinExponent));
}

MagnitudeHistogram& MagnitudeHistogram::operator+=(const MagnitudeHistogram& other)
{
  for (int b = 0; b < Bins; ++b)
  {
    this->Mass[b] += other.Mass[b];
  }
  this->SignedMass += other.SignedMass;
  return *this;
}

double MagnitudeHistogram::AbsMass() const
{
  double s = 0.0;
  for (double m : this->Mass)
  {
    s += m;
  }
  return s;
}

double MagnitudeHistogram::MassAtOrBelow(double t) const
{
  double s = this->Mass[0];
  for (int b = 1; b < Bins && std::ldexp(1.0, b - 1 + MinExponent) <= t; ++b)
  {
    s += this->Mass[b];
  }
  return s;
}

double MagnitudeHistogram::Threshold(double allowed) const
{
  if (!(allowed > 0))
  {
    return 0.0;
  }
  double cumulative = 0.0;
  int b = 0;
  for (; b < Bins - 1; ++b)
  {
    if (cumulative + this->Mass[b] > allowed)
    {
      break;
    }
    cumulative += this->Mass[b];
  }
  if (b == 0)
  {
    return 0.0;
  }
  // Bins 0..b-1 hold every |c s| < 2^(b - 1 + MinExponent).
  return std::nextafter(std::ldexp(1.0, b - 1 + MinExponent), 0.0);
}

std::vector<double> MagnitudeHistogram::Flat() const
{
  std::vector<double> v(this->Mass.begin(), this->Mass.end());
  v.push_back(this->SignedMass);
  return v;
}

MagnitudeHistogram MagnitudeHistogram::FromFlat(const double* values)
{
  MagnitudeHistogram h;
  std::copy(values, values + Bins, h.Mass.begin());
  h.SignedMass = values[Bins];
  return h;
}

LineSummary SummarizeLines(const LevelView& level, const ParallelFor& pf)
{
  const std::size_t nx = level.Size[0], ny = level.Size[1], lines = level.Size[1] * level.Size[2];
  LineSummary out;
  out.MaxAbs.assign(lines, 0.0f);
  out.SumAbs.assign(lines, 0.0);
  // At most 64 chunks of lines (fixed by the size), histograms added in chunk order: the same sums
  // for any thread count.
  const std::size_t chunk = std::max<std::size_t>(256, (lines + 63) / 64), chunks = (lines + chunk - 1) / chunk;
  std::vector<MagnitudeHistogram> parts(chunks);
  using Box = std::array<std::int32_t, 6>;
  const Box none{ { INT32_MAX, INT32_MAX, INT32_MAX, INT32_MIN, INT32_MIN, INT32_MIN } };
  std::vector<std::vector<Box>> boxes(chunks);
  RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c)
    {
      MagnitudeHistogram& h = parts[c];
      std::vector<Box>& bx = boxes[c];
      bx.assign(MagnitudeHistogram::Bins, none);
      std::array<std::int32_t, MagnitudeHistogram::Bins> first, last;
      first.fill(INT32_MAX);
      std::vector<int> touched;
      for (std::size_t l = c * chunk; l < std::min(lines, (c + 1) * chunk); ++l)
      {
        const double lineShare = (level.Fraction[1] ? level.Fraction[1][l % ny] : 1.0) *
          (level.Fraction[2] ? level.Fraction[2][l / ny] : 1.0);
        double v = 0, sum = 0;
        for (std::size_t x = 0; x < nx; ++x)
        {
          const double c = level.At(l * nx + x) * lineShare * (level.Fraction[0] ? level.Fraction[0][x] : 1.0);
          const double mag = std::fabs(c);
          v = std::max(v, mag);
          sum += mag;
          const int b = MagnitudeHistogram::BinOf(mag);
          h.Mass[b] += mag;
          h.SignedMass += c;
          if (first[b] == INT32_MAX)
          {
            first[b] = static_cast<std::int32_t>(x);
            touched.push_back(b);
          }
          last[b] = static_cast<std::int32_t>(x);
        }
        const std::int32_t y = static_cast<std::int32_t>(l % ny), z = static_cast<std::int32_t>(l / ny);
        for (int b : touched)
        {
          Box& q = bx[b];
          q = { { std::min(q[0], first[b]), std::min(q[1], y), std::min(q[2], z), std::max(q[3], last[b]),
            std::max(q[4], y), std::max(q[5], z) } };
          first[b] = INT32_MAX;
        }
        touched.clear();
        // Rounded up, so that a line is passed over only when every |c s| is at most the threshold.
        float m = static_cast<float>(v);
        if (static_cast<double>(m) < v)
        {
          m = std::nextafter(m, std::numeric_limits<float>::infinity());
        }
        out.MaxAbs[l] = m;
        out.SumAbs[l] = sum;
      }
    }
  });
  out.Boxes.assign(MagnitudeHistogram::Bins, none);
  for (std::size_t c = 0; c < chunks; ++c)
  {
    out.Histogram += parts[c];
    for (int b = 0; b < MagnitudeHistogram::Bins; ++b)
    {
      Box& q = out.Boxes[b];
      const Box& r = boxes[c][b];
      q = { { std::min(q[0], r[0]), std::min(q[1], r[1]), std::min(q[2], r[2]), std::max(q[3], r[3]),
        std::max(q[4], r[4]), std::max(q[5], r[5]) } };
    }
  }
  return out;
}

bool LineSummary::KeptBox(double threshold, std::array<long long, 3>& lo, std::array<long long, 3>& hi) const
{
  lo = { { LLONG_MAX, LLONG_MAX, LLONG_MAX } };
  hi = { { LLONG_MIN, LLONG_MIN, LLONG_MIN } };
  bool any = false;
  for (int b = 0; b < static_cast<int>(this->Boxes.size()); ++b)
  {
    // Bin b holds |c s| < 2^(b + MinExponent) (the last bin: anything larger).
    const bool above = b == MagnitudeHistogram::Bins - 1 || std::ldexp(1.0, b + MagnitudeHistogram::MinExponent) > threshold;
    const std::array<std::int32_t, 6>& q = this->Boxes[b];
    if (!above || q[0] > q[3])
    {
      continue;
    }
    any = true;
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min<long long>(lo[a], q[a]);
      hi[a] = std::max<long long>(hi[a], q[3 + a]);
    }
  }
  return any;
}
} // namespace wsplat
