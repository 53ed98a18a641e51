// SPDX-License-Identifier: BSD-3-Clause
// The L2 REDUCE of bricks on Z^3 (wsplatBricks.h, ReduceBricks): three separable passes over
// tiles of B^3 values, each along whole runs of tiles.
#include "wsplatBricks.h"

#include "wsplatBSpline.h"
#include "wsplatMath.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <tuple>

namespace wsplat
{
namespace
{
/// Values on Z^3 in tiles of B^3 (x fastest) at tile coordinates Keys; 0 outside the tiles.
/// Stored in float, as the dense pyramid stores its passes; each line is computed in double.
struct TileField
{
  std::vector<Index3> Keys;
  std::vector<std::vector<float>> Data;
};

/// Read-only tiles of values of type T (the level's float bricks, or a pass's double tiles).
template <class T>
struct TileView
{
  std::vector<Index3> Keys;
  std::vector<const T*> Data;
};

TileView<float> ViewOf(const TileField& f)
{
  TileView<float> v;
  v.Keys = f.Keys;
  for (const auto& d : f.Data)
    v.Data.push_back(d.data());
  return v;
}

/// What one axis pass needs: the interior REDUCE filter h = u_2^n * b^{2n+1} (radius R) and the
/// poles of b^{2n+1} (the coarse Gram matrix 2 b^{2n+1}).
struct AxisReduce
{
  std::vector<double> H;
  int R = 0;
  std::vector<double> Poles;
  double Gain = 1; ///< lambda / 2: the cascade's gain and the Gram's factor 2
  int Ghost = 0;   ///< coarse samples kept beyond the support of A c (|z_1|^Ghost below tolerance)
};

/**
 * coarse = (2 b^{2n+1})^{-1} y on Z, for y that vanishes outside [ylo, yhi] of the buffer's range:
 * the causal and anti-causal recursions of each pole (Unser's cascade) with zero initial values.
 * The buffer starts at least Ghost before ylo (where the causal state is exactly 0) and ends at
 * least Ghost after yhi (the anti-causal state there is the tail of a decaying causal one, of
 * relative size |z_1|^Ghost).
 */
void InverseGram(double* c, std::size_t n, const AxisReduce& r)
{
  for (std::size_t k = 0; k < n; ++k)
  {
    c[k] *= r.Gain;
  }
  for (double z : r.Poles)
  {
    double prev = 0;
    for (std::size_t k = 0; k < n; ++k)
    {
      prev = c[k] += z * prev;
    }
    double next = 0;
    for (std::size_t k = n; k-- > 0;)
    {
      next = c[k] = z * (next - c[k]);
    }
  }
}

/**
 * One REDUCE along axis `a`: tiles of fine values along a (fine index k) become tiles of coarse
 * values (coarse index l on fine node 2l), the other axes untouched. Tiles of one row (the same
 * two other tile coordinates) are cut into runs whose reaches do not meet; each run is one
 * segment of every line, computed alone (the map is linear, so what two runs reach is summed).
 */
template <class T>
TileField ReduceAlong(const TileView<T>& in, int a, long long B, const AxisReduce& r, const ParallelFor& pf)
{
  const int b = (a + 1) % 3, c = (a + 2) % 3;
  std::vector<std::size_t> order(in.Keys.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  auto rowLess = [&](std::size_t i, std::size_t j) {
    const Index3 &p = in.Keys[i], &q = in.Keys[j];
    if (p[c] != q[c])
      return p[c] < q[c];
    if (p[b] != q[b])
      return p[b] < q[b];
    return p[a] < q[a];
  };
  std::sort(order.begin(), order.end(), rowLess);
  std::vector<std::size_t> rowStart;
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    const Index3& k = in.Keys[order[i]];
    if (i == 0 || k[b] != in.Keys[order[i - 1]][b] || k[c] != in.Keys[order[i - 1]][c])
    {
      rowStart.push_back(i);
    }
  }
  rowStart.push_back(order.size());
  const std::size_t rows = rowStart.size() - 1;
  std::vector<TileField> perRow(rows);
  // Two runs of tiles are computed apart when no coarse value reaches both.
  const long long D = 2;
  const long long reach = D * 2 * r.Ghost + 2LL * r.R + 2 * B;
  const std::size_t strideA = a == 0 ? 1 : (a == 1 ? static_cast<std::size_t>(B) : static_cast<std::size_t>(B * B));
  const std::size_t strideB = b == 0 ? 1 : (b == 1 ? static_cast<std::size_t>(B) : static_cast<std::size_t>(B * B));
  const std::size_t strideC = c == 0 ? 1 : (c == 1 ? static_cast<std::size_t>(B) : static_cast<std::size_t>(B * B));
  RunParallel(pf, rows, [&](std::size_t r0, std::size_t r1) {
    std::vector<double> fine, coarse;
    for (std::size_t row = r0; row < r1; ++row)
    {
      std::map<long long, std::vector<double>> outTiles;
      std::size_t i = rowStart[row];
      const std::size_t rowEnd = rowStart[row + 1];
      while (i < rowEnd)
      {
        std::size_t j = i + 1;
        while (j < rowEnd && (in.Keys[order[j]][a] - in.Keys[order[j - 1]][a] - 1) * B <= reach)
        {
          ++j;
        }
        const long long t0 = in.Keys[order[i]][a], t1 = in.Keys[order[j - 1]][a];
        const long long f0 = t0 * B, f1 = (t1 + 1) * B; // fine samples [f0, f1)
        const long long ylo = -FloorDiv(-(f0 - r.R), D), yhi = FloorDiv(f1 - 1 + r.R, D);
        const long long T0 = FloorDiv(ylo - r.Ghost, B), T1 = FloorDiv(yhi + r.Ghost, B);
        const long long ls = T0 * B, le = (T1 + 1) * B; // coarse samples [ls, le)
        // The fine tiles of the run by position (nullptr in its gaps).
        std::vector<const T*> tiles(static_cast<std::size_t>(t1 - t0 + 1), nullptr);
        for (std::size_t k = i; k < j; ++k)
        {
          tiles[static_cast<std::size_t>(in.Keys[order[k]][a] - t0)] = in.Data[order[k]];
        }
        std::vector<double*> outs;
        for (long long tile = T0; tile <= T1; ++tile)
        {
          auto& values = outTiles[tile];
          if (values.empty())
          {
            values.assign(static_cast<std::size_t>(B * B * B), 0.0);
          }
          outs.push_back(values.data());
        }
        const long long fineFirst = D * ls - r.R; // fine samples read: [D ls - R, D (le - 1) + R]
        fine.assign(static_cast<std::size_t>(D * (le - ls) + 2 * r.R), 0.0);
        coarse.resize(static_cast<std::size_t>(le - ls));
        for (long long q = 0; q < B; ++q)
          for (long long p = 0; p < B; ++p)
          {
            const std::size_t cross = static_cast<std::size_t>(p) * strideB + static_cast<std::size_t>(q) * strideC;
            std::fill(fine.begin(), fine.end(), 0.0);
            for (std::size_t t = 0; t < tiles.size(); ++t)
            {
              if (!tiles[t])
                continue;
              const T* src = tiles[t] + cross;
              double* dst = fine.data() + ((t0 + static_cast<long long>(t)) * B - fineFirst);
              for (long long k = 0; k < B; ++k)
              {
                dst[k] = static_cast<double>(src[static_cast<std::size_t>(k) * strideA]);
              }
            }
            // y(l) = sum_k h(k - 2l) c(k) (eq. (3.9) of the pyramid's paper: A = u * b^{2n+1}).
            std::fill(coarse.begin(), coarse.end(), 0.0);
            for (long long l = std::max(ylo, ls); l <= std::min(yhi, le - 1); ++l)
            {
              const double* f = fine.data() + (D * l - r.R - fineFirst);
              double s = 0;
              for (int k = 0; k <= 2 * r.R; ++k)
              {
                s += r.H[static_cast<std::size_t>(k)] * f[k];
              }
              coarse[static_cast<std::size_t>(l - ls)] = s;
            }
            InverseGram(coarse.data(), coarse.size(), r);
            for (long long tile = T0; tile <= T1; ++tile)
            {
              double* dst = outs[static_cast<std::size_t>(tile - T0)] + cross;
              const double* src = coarse.data() + (tile - T0) * B;
              for (long long k = 0; k < B; ++k)
              {
                dst[static_cast<std::size_t>(k) * strideA] += src[k];
              }
            }
          }
        i = j;
      }
      TileField& out = perRow[row];
      const Index3& key = in.Keys[order[rowStart[row]]];
      for (auto& t : outTiles)
      {
        Index3 k = key;
        k[a] = t.first;
        out.Keys.push_back(k);
        out.Data.emplace_back(t.second.begin(), t.second.end());
      }
    }
  });
  TileField out;
  for (TileField& f : perRow)
  {
    for (std::size_t k = 0; k < f.Keys.size(); ++k)
    {
      out.Keys.push_back(f.Keys[k]);
      out.Data.push_back(std::move(f.Data[k]));
    }
  }
  return out;
}
/// Drops the tiles whose every |value| is at most tolerance x the field's max |value| (the tails
/// of the inverse Gram filter far from the data), keeping the order of the rest.
void DropSmallTiles(TileField& field, double tolerance, const ParallelFor& pf)
{
  std::vector<double> peak(field.Data.size(), 0.0);
  RunParallel(pf, field.Data.size(), [&](std::size_t t0, std::size_t t1) {
    for (std::size_t t = t0; t < t1; ++t)
      for (float v : field.Data[t])
        peak[t] = std::max(peak[t], std::fabs(static_cast<double>(v)));
  });
  if (peak.empty())
  {
    return;
  }
  const double limit = tolerance * *std::max_element(peak.begin(), peak.end());
  std::size_t kept = 0;
  for (std::size_t t = 0; t < field.Data.size(); ++t)
  {
    if (peak[t] > limit)
    {
      if (kept != t) // a vector moved onto itself would be left empty
      {
        field.Keys[kept] = field.Keys[t];
        field.Data[kept] = std::move(field.Data[t]);
      }
      ++kept;
    }
  }
  field.Keys.resize(kept);
  field.Data.resize(kept);
}
/// The tiles of B^3 cut into tiles of Bo^3 (Bo divides B), in the order of the tiles.
TileField SplitTiles(const TileField& in, long long B, long long Bo, const ParallelFor& pf)
{
  const long long k = B / Bo;
  const std::size_t parts = static_cast<std::size_t>(k * k * k);
  TileField out;
  out.Keys.resize(in.Keys.size() * parts);
  out.Data.resize(in.Keys.size() * parts);
  RunParallel(pf, in.Keys.size(), [&](std::size_t t0, std::size_t t1) {
    for (std::size_t t = t0; t < t1; ++t)
      for (long long sz = 0; sz < k; ++sz)
        for (long long sy = 0; sy < k; ++sy)
          for (long long sx = 0; sx < k; ++sx)
          {
            const std::size_t o = t * parts + static_cast<std::size_t>((sz * k + sy) * k + sx);
            out.Keys[o] = { { in.Keys[t][0] * k + sx, in.Keys[t][1] * k + sy, in.Keys[t][2] * k + sz } };
            std::vector<float>& d = out.Data[o];
            d.resize(static_cast<std::size_t>(Bo * Bo * Bo));
            for (long long z = 0; z < Bo; ++z)
              for (long long y = 0; y < Bo; ++y)
              {
                const float* src = in.Data[t].data() + ((sz * Bo + z) * B + (sy * Bo + y)) * B + sx * Bo;
                std::copy(src, src + Bo, d.data() + (z * Bo + y) * Bo);
              }
          }
  });
  return out;
}

std::vector<CoefficientBrick> ReduceLevel(
  const std::vector<CoefficientBrick>& fine, std::vector<CoefficientBrick>* release, const BrickOptions& o, BrickStats* stats);
} // namespace

int ReduceGhostFor(int degree, double tolerance)
{
  return GhostFor(2 * degree + 1, tolerance);
}

std::vector<CoefficientBrick> ReduceBricks(const std::vector<CoefficientBrick>& fine, const BrickOptions& o, BrickStats* stats)
{
  return ReduceLevel(fine, nullptr, o, stats);
}

std::vector<CoefficientBrick> ReduceBricks(std::vector<CoefficientBrick>&& fine, const BrickOptions& o, BrickStats* stats)
{
  std::vector<CoefficientBrick> level = std::move(fine);
  return ReduceLevel(level, &level, o, stats);
}

namespace
{
std::vector<CoefficientBrick> ReduceLevel(
  const std::vector<CoefficientBrick>& fine, std::vector<CoefficientBrick>* release, const BrickOptions& o, BrickStats* stats)
{
  if (o.Degree != 1 && o.Degree != 3 && o.Degree != 5)
  {
    throw std::invalid_argument("ReduceBricks: degree must be 1, 3 or 5");
  }
  if (fine.empty())
  {
    throw std::invalid_argument("ReduceBricks: no bricks to reduce");
  }
  const long long B = static_cast<long long>(fine[0].Size[0]);
  const int log2Step = fine[0].Log2Step;
  if (B < 4)
  {
    throw std::invalid_argument("ReduceBricks: bricks must be at least 4 coefficients wide");
  }
  TileView<float> bricks; // the first pass reads the float bricks in place
  bricks.Keys.reserve(fine.size());
  bricks.Data.reserve(fine.size());
  for (const CoefficientBrick& brick : fine)
  {
    Index3 key;
    for (int a = 0; a < 3; ++a)
    {
      if (static_cast<long long>(brick.Size[a]) != B || FloorDiv(brick.Offset[a], B) * B != brick.Offset[a])
      {
        throw std::invalid_argument("ReduceBricks: bricks must be cubes of one size at multiples of it");
      }
      key[a] = brick.Offset[a] / B;
    }
    if (brick.Log2Step != log2Step || brick.Coefficients.size() != static_cast<std::size_t>(B * B * B))
    {
      throw std::invalid_argument("ReduceBricks: bricks must belong to one level and hold Size coefficients");
    }
    bricks.Keys.push_back(key);
    bricks.Data.push_back(brick.Coefficients.data());
  }
  const pyramid::Filters filters(o.Degree);
  AxisReduce r;
  r.H = filters.Reduce;
  r.R = static_cast<int>(r.H.size() / 2);
  r.Poles = bspline::Poles(2 * o.Degree + 1);
  double lambda = 1.0;
  for (double z : r.Poles)
  {
    lambda *= (1.0 - z) * (1.0 - 1.0 / z);
  }
  r.Gain = 0.5 * lambda;
  const double tolerance = o.ReduceTolerance;
  if (!(tolerance > 0) || !(tolerance < 1e-3))
  {
    throw std::invalid_argument("ReduceBricks: ReduceTolerance must be in (0, 1e-3)");
  }
  r.Ghost = o.Ghost >= 0 ? o.Ghost : ReduceGhostFor(o.Degree, tolerance);
  TileField field = ReduceAlong(bricks, 0, B, r, o.Parallel);
  const std::size_t fineCount = fine.size();
  if (release)
  {
    std::vector<CoefficientBrick>().swap(*release); // the fine level is no longer needed (moved in)
  }
  DropSmallTiles(field, tolerance, o.Parallel);
  for (int a = 1; a < 3; ++a)
  {
    field = ReduceAlong(ViewOf(field), a, B, r, o.Parallel);
    DropSmallTiles(field, tolerance, o.Parallel);
  }
  // Smaller coarse bricks follow the data more closely (the tails are cut by the cube).
  long long Bo = B;
  if (o.CoarseBrickSize > 0 && o.CoarseBrickSize < B)
  {
    Bo = o.CoarseBrickSize;
    if (Bo < 4 || B % Bo != 0)
    {
      throw std::invalid_argument("ReduceBricks: CoarseBrickSize must be >= 4 and divide the bricks' size");
    }
    field = SplitTiles(field, B, Bo, o.Parallel);
    DropSmallTiles(field, tolerance, o.Parallel);
  }
  // Bricks in brick-index order (z, then y, then x), as BuildBricks orders them.
  std::vector<std::size_t> order(field.Keys.size());
  std::iota(order.begin(), order.end(), std::size_t(0));
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) {
    const Index3 &p = field.Keys[i], &q = field.Keys[j];
    return std::make_tuple(p[2], p[1], p[0]) < std::make_tuple(q[2], q[1], q[0]);
  });
  std::vector<CoefficientBrick> out(order.size());
  RunParallel(o.Parallel, order.size(), [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b)
    {
      const std::size_t src = order[b];
      CoefficientBrick& brick = out[b];
      brick.Log2Step = log2Step + 1;
      brick.Size = { { static_cast<std::size_t>(Bo), static_cast<std::size_t>(Bo), static_cast<std::size_t>(Bo) } };
      for (int a = 0; a < 3; ++a)
      {
        brick.Offset[a] = field.Keys[src][a] * Bo;
      }
      brick.Coefficients.resize(field.Data[src].size());
      brick.Min = std::numeric_limits<float>::max();
      brick.Max = std::numeric_limits<float>::lowest();
      for (std::size_t k = 0; k < brick.Coefficients.size(); ++k)
      {
        const float v = field.Data[src][k];
        brick.Coefficients[k] = v;
        brick.Min = std::min(brick.Min, v);
        brick.Max = std::max(brick.Max, v);
        brick.SumAbs += std::fabs(static_cast<double>(v));
        brick.Energy += static_cast<double>(v) * v;
      }
    }
  });
  if (stats)
  {
    stats->Candidates = out.size();
    stats->Built = out.size();
    stats->SamplesRead = fineCount * static_cast<std::size_t>(B * B * B);
    stats->Coefficients = out.size() * static_cast<std::size_t>(Bo * Bo * Bo);
    stats->Ghost = r.Ghost;
  }
  return out;
}

} // namespace

double BrickEnergy(const std::vector<CoefficientBrick>& bricks, int degree, const ParallelFor& pf)
{
  if (bricks.empty())
  {
    return 0.0;
  }
  const long long B = static_cast<long long>(bricks[0].Size[0]);
  std::map<Index3, std::size_t> where;
  for (std::size_t i = 0; i < bricks.size(); ++i)
  {
    const CoefficientBrick& b = bricks[i];
    if (static_cast<long long>(b.Size[0]) != B || static_cast<long long>(b.Size[1]) != B ||
      static_cast<long long>(b.Size[2]) != B || b.Coefficients.size() != static_cast<std::size_t>(B * B * B))
    {
      throw std::invalid_argument("BrickEnergy: bricks must be cubes of one size");
    }
    where[{ { FloorDiv(b.Offset[0], B), FloorDiv(b.Offset[1], B), FloorDiv(b.Offset[2], B) } }] = i;
  }
  // Per brick: c . (G c) with G = b^{2n+1} (x) b^{2n+1} (x) b^{2n+1} (the lattice's Gram matrix in its
  // own units), G c from the brick and R = n coefficients of its neighbours, in double.
  const std::vector<double> g = bspline::SampledKernel(2 * degree + 1);
  const long long R = static_cast<long long>(g.size() / 2), W = B + 2 * R;
  std::vector<double> parts(bricks.size(), 0.0);
  RunParallel(pf, bricks.size(), [&](std::size_t b0, std::size_t b1) {
    std::vector<double> block(static_cast<std::size_t>(W * W * W)), px(static_cast<std::size_t>(B * W * W)),
      py(static_cast<std::size_t>(B * B * W));
    for (std::size_t i = b0; i < b1; ++i)
    {
      const CoefficientBrick& brick = bricks[i];
      const Index3 key{ { FloorDiv(brick.Offset[0], B), FloorDiv(brick.Offset[1], B), FloorDiv(brick.Offset[2], B) } };
      std::fill(block.begin(), block.end(), 0.0);
      for (long long dz = -1; dz <= 1; ++dz)
        for (long long dy = -1; dy <= 1; ++dy)
          for (long long dx = -1; dx <= 1; ++dx)
          {
            const auto it = where.find({ { key[0] + dx, key[1] + dy, key[2] + dz } });
            if (it == where.end())
              continue;
            const std::vector<float>& c = bricks[it->second].Coefficients;
            // Block index w holds brick-relative index w - R; neighbour (dx, dy, dz) holds d B + k.
            const long long d[3] = { dx, dy, dz };
            long long lo[3], hi[3];
            for (int a = 0; a < 3; ++a)
            {
              lo[a] = std::max<long long>(0, d[a] * B + R);
              hi[a] = std::min<long long>(W, d[a] * B + R + B);
            }
            for (long long z = lo[2]; z < hi[2]; ++z)
              for (long long y = lo[1]; y < hi[1]; ++y)
                for (long long x = lo[0]; x < hi[0]; ++x)
                  block[static_cast<std::size_t>((z * W + y) * W + x)] = static_cast<double>(
                    c[static_cast<std::size_t>(((z - R - dz * B) * B + (y - R - dy * B)) * B + (x - R - dx * B))]);
          }
      for (long long z = 0; z < W; ++z)
        for (long long y = 0; y < W; ++y)
          for (long long x = 0; x < B; ++x)
          {
            double v = 0;
            for (long long k = 0; k <= 2 * R; ++k)
              v += g[static_cast<std::size_t>(k)] * block[static_cast<std::size_t>((z * W + y) * W + x + k)];
            px[static_cast<std::size_t>((z * W + y) * B + x)] = v;
          }
      for (long long z = 0; z < W; ++z)
        for (long long y = 0; y < B; ++y)
          for (long long x = 0; x < B; ++x)
          {
            double v = 0;
            for (long long k = 0; k <= 2 * R; ++k)
              v += g[static_cast<std::size_t>(k)] * px[static_cast<std::size_t>((z * W + y + k) * B + x)];
            py[static_cast<std::size_t>((z * B + y) * B + x)] = v;
          }
      double sum = 0;
      for (long long z = 0; z < B; ++z)
        for (long long y = 0; y < B; ++y)
          for (long long x = 0; x < B; ++x)
          {
            double v = 0;
            for (long long k = 0; k <= 2 * R; ++k)
              v += g[static_cast<std::size_t>(k)] * py[static_cast<std::size_t>(((z + k) * B + y) * B + x)];
            sum += static_cast<double>(brick.Coefficients[static_cast<std::size_t>((z * B + y) * B + x)]) * v;
          }
      parts[i] = sum;
    }
  });
  double energy = 0;
  for (double e : parts)
    energy += e;
  return energy;
}

std::vector<CoefficientBrick> PartOfBricks(std::vector<CoefficientBrick> bricks, int part, int parts)
{
  if (parts < 1 || part < 0 || part >= parts)
  {
    throw std::invalid_argument("PartOfBricks: part must be in [0, parts)");
  }
  const std::size_t n = bricks.size(), P = static_cast<std::size_t>(parts), k = static_cast<std::size_t>(part);
  std::vector<CoefficientBrick> out;
  out.reserve(n * (k + 1) / P - n * k / P);
  for (std::size_t i = n * k / P; i < n * (k + 1) / P; ++i)
  {
    out.push_back(std::move(bricks[i]));
  }
  return out;
}
} // namespace wsplat
