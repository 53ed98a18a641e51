// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatPyramid.h"

#include "wsplatBSpline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace pyramid
{

namespace
{
/// Apply an operator on AxisStep::Lanes interleaved lines (in[k * Lanes + w] -> out[i * Lanes + w])
/// along `axis`: in has dims `din`, out (allocated) dims din with din[axis] = nOut; each result v
/// goes into its element e by store(e, v). The lines of a tile are neighbours across x (across y
/// for lines along x), so every gather and scatter reads and writes runs of neighbouring addresses.
template <class T, class Op, class Store>
void AlongAxisInto(const T* in, const Dims& din, int axis, std::size_t nOut, Op op,
  const ParallelFor& pf, T* out, Store store)
{
  constexpr std::size_t lanes = AxisStep::Lanes;
  Dims dout = din;
  dout[axis] = nOut;
  const std::size_t sin[3] = { 1, din[0], din[0] * din[1] };
  const std::size_t sout[3] = { 1, dout[0], dout[0] * dout[1] };
  const int across = axis == 0 ? 1 : 0, other = axis == 2 ? 1 : 2;
  const std::size_t nIn = din[axis], width = din[across], tiles = (width + lanes - 1) / lanes;
  RunParallel(pf, tiles * din[other], [&](std::size_t t0, std::size_t t1) {
    std::vector<double> a(lanes * nIn, 0.0), b(lanes * nOut);
    for (std::size_t tile = t0; tile < t1; ++tile)
    {
      const std::size_t w0 = (tile % tiles) * lanes, W = std::min(lanes, width - w0), i2 = tile / tiles;
      const T* p = in + w0 * sin[across] + i2 * sin[other];
      T* q = out + w0 * sout[across] + i2 * sout[other];
      if (W < lanes)
        std::fill(a.begin(), a.end(), 0.0);
      if (axis == 0)
      {
        for (std::size_t w = 0; w < W; ++w)
          for (std::size_t k = 0; k < nIn; ++k)
            a[k * lanes + w] = static_cast<double>(p[w * sin[across] + k]);
      }
      else
      {
        for (std::size_t k = 0; k < nIn; ++k)
          for (std::size_t w = 0; w < W; ++w)
            a[k * lanes + w] = static_cast<double>(p[k * sin[axis] + w]);
      }
      op(a.data(), b.data());
      if (axis == 0)
      {
        for (std::size_t w = 0; w < W; ++w)
          for (std::size_t k = 0; k < nOut; ++k)
            store(q[w * sout[across] + k], b[k * lanes + w]);
      }
      else
      {
        for (std::size_t k = 0; k < nOut; ++k)
          for (std::size_t w = 0; w < W; ++w)
            store(q[k * sout[axis] + w], b[k * lanes + w]);
      }
    }
  });
}

/// Apply a line operator along `axis`: in has dims `din`, out gets dims din with din[axis] = nOut.
template <class T, class Op>
std::vector<T> AlongAxis(const std::vector<T>& in, const Dims& din, int axis, std::size_t nOut, Op op,
  const ParallelFor& pf)
{
  Dims dout = din;
  dout[axis] = nOut;
  std::vector<T> out(dout[0] * dout[1] * dout[2]);
  AlongAxisInto(in.data(), din, axis, nOut, op, pf, out.data(), [](T& e, double v) { e = static_cast<T>(v); });
  return out;
}
} // namespace

namespace
{
/// c on lattice `from` copied into the larger lattice `to` (zero elsewhere).
template <class T>
std::vector<T> Embed(const std::vector<T>& c, const std::array<AxisLattice, 3>& from, const std::array<AxisLattice, 3>& to)
{
  std::vector<T> out(to[0].Count * to[1].Count * to[2].Count, T(0));
  const long long o0 = from[0].First - to[0].First, o1 = from[1].First - to[1].First, o2 = from[2].First - to[2].First;
  if (o0 < 0 || o1 < 0 || o2 < 0)
  {
    throw std::invalid_argument("Embed: the target lattice must contain the source");
  }
  for (std::size_t z = 0; z < from[2].Count; ++z)
    for (std::size_t y = 0; y < from[1].Count; ++y)
      for (std::size_t x = 0; x < from[0].Count; ++x)
        out[(x + o0) + to[0].Count * ((y + o1) + to[1].Count * (z + o2))] =
          c[x + from[0].Count * (y + from[1].Count * z)];
  return out;
}
} // namespace

template <class T>
void Reduce3D(const Level<T>& fine, const std::array<bool, 3>& reduce, const Domain& domain, int degree,
  Level<T>& coarse, const ParallelFor& pf)
{
  const Filters f(degree);
  std::vector<T> cur; // the first pass reads the fine level itself (no copy of it)
  const std::vector<T>* src = &fine.Approximation;
  Dims d = fine.Size;
  coarse.First = fine.First;
  coarse.Log2Step = fine.Log2Step;
  coarse.Fraction = fine.Fraction;
  for (int axis = 0; axis < 3; ++axis)
  {
    if (!reduce[axis])
    {
      continue;
    }
    const AxisStep step(f, fine.Axis(axis), domain.Lo[axis], domain.Hi[axis]);
    const std::size_t L = step.Coarse().Count;
    cur = AlongAxis(*src, d, axis, L, [&](const double* a, double* b) { step.ReduceLanes(a, b); }, pf);
    src = &cur;
    d[axis] = L;
    coarse.First[axis] = step.Coarse().First;
    coarse.Log2Step[axis] = step.Coarse().Log2Step;
    coarse.Fraction[axis] = step.CoarseFraction();
  }
  coarse.Size = d;
  coarse.Approximation = src == &cur ? std::move(cur) : *src;
}

namespace
{
/**
 * detail -= EXPAND(coarse) onto `target` when z is expanded, by slabs of fine z-slices: each slab
 * expands in x and y only the coarse slices its z pass reads, so the temporaries are a few slices
 * (not half the volume). Every element gets the operations and roundings of the whole-volume
 * passes, so the result is the same to the last bit.
 */
template <class T>
void SubtractExpandedBySlabs(const Level<T>& coarse, const std::array<AxisLattice, 3>& target, const Filters& f,
  const ParallelFor& pf, std::vector<T>& detail)
{
  const long long R = static_cast<long long>(f.TwoScale.size() / 2);
  const AxisLattice cz = coarse.Axis(2), tz = target[2];
  const std::size_t slab = 32, plane = coarse.Size[0] * coarse.Size[1];
  const std::size_t fineSlice = target[0].Count * target[1].Count;
  auto floorDiv2 = [](long long a) { return a >= 0 ? a / 2 : -((-a + 1) / 2); };
  for (std::size_t k0 = 0; k0 < tz.Count; k0 += slab)
  {
    const std::size_t k1 = std::min(tz.Count, k0 + slab);
    const long long kFirst = tz.First + static_cast<long long>(k0), kLast = tz.First + static_cast<long long>(k1) - 1;
    // The coarse slices that meet fine slices [kFirst, kLast] (ExpandLanes's l range).
    const long long l0 = std::max(cz.First, floorDiv2(kFirst - R + 1));
    const long long l1 = std::min(cz.First + static_cast<long long>(cz.Count) - 1, floorDiv2(kLast + R));
    const AxisLattice fineZ{ kFirst, k1 - k0, tz.Log2Step };
    T* out = detail.data() + k0 * fineSlice;
    if (l1 < l0)
      continue; // no coarse slice reaches these fine slices: EXPAND is 0 there
    const AxisLattice coarseZ{ l0, static_cast<std::size_t>(l1 - l0 + 1), cz.Log2Step };
    Level<T> part;
    part.First = coarse.First;
    part.Log2Step = coarse.Log2Step;
    part.Size = coarse.Size;
    part.Size[2] = coarseZ.Count;
    part.First[2] = l0;
    const std::size_t off = static_cast<std::size_t>(l0 - cz.First) * plane;
    std::vector<T> cur(coarse.Approximation.begin() + static_cast<std::ptrdiff_t>(off),
      coarse.Approximation.begin() + static_cast<std::ptrdiff_t>(off + coarseZ.Count * plane));
    Dims d = part.Size;
    for (int axis = 0; axis < 2; ++axis)
    {
      const AxisLattice from = part.Axis(axis), to = target[axis];
      if (from.Log2Step == to.Log2Step)
        continue;
      cur = AlongAxis(cur, d, axis, to.Count, [&](const double* a, double* b) { ExpandLanes(from, a, to, b, f); }, pf);
      d[axis] = to.Count;
    }
    AlongAxisInto(cur.data(), d, 2, fineZ.Count,
      [&](const double* a, double* b) { ExpandLanes(coarseZ, a, fineZ, b, f); }, pf, out,
      [](T& e, double v) { e -= static_cast<T>(v); });
  }
}

/// EXPAND of `coarse` onto `target`; with `subtractFrom` set, the result is subtracted from it in
/// the last pass (element by element, rounded to T first, as a separate subtraction would) instead
/// of being returned, so that no full-size array is allocated for it.
template <class T>
std::vector<T> ExpandOrSubtract(const Level<T>& coarse, const std::array<AxisLattice, 3>& target, int degree,
  const ParallelFor& pf, std::vector<T>* subtractFrom)
{
  const Filters f(degree);
  int last = -1;
  for (int axis = 0; axis < 3; ++axis)
  {
    const AxisLattice from = coarse.Axis(axis), to = target[axis];
    if (from.Log2Step == to.Log2Step)
    {
      if (from.First != to.First || from.Count != to.Count)
      {
        throw std::invalid_argument("Expand3D: an axis of the same step must have the same lattice");
      }
      continue;
    }
    if (to.Log2Step + 1 != from.Log2Step)
    {
      throw std::invalid_argument("Expand3D: the target lattice must be one step finer");
    }
    last = axis;
  }
  if (subtractFrom && last == 2)
  {
    SubtractExpandedBySlabs(coarse, target, f, pf, *subtractFrom);
    return {};
  }
  std::vector<T> cur = coarse.Approximation;
  Dims d = coarse.Size;
  for (int axis = 0; axis <= last; ++axis)
  {
    const AxisLattice from = coarse.Axis(axis), to = target[axis];
    if (from.Log2Step == to.Log2Step)
      continue;
    auto op = [&](const double* a, double* b) { ExpandLanes(from, a, to, b, f); };
    if (axis == last && subtractFrom)
    {
      AlongAxisInto(cur.data(), d, axis, to.Count, op, pf, subtractFrom->data(),
        [](T& e, double v) { e -= static_cast<T>(v); });
      return {};
    }
    cur = AlongAxis(cur, d, axis, to.Count, op, pf);
    d[axis] = to.Count;
  }
  if (subtractFrom)
  {
    for (std::size_t i = 0; i < cur.size(); ++i)
      (*subtractFrom)[i] -= cur[i];
    return {};
  }
  return cur;
}
} // namespace

template <class T>
std::vector<T> Expand3D(const Level<T>& coarse, const std::array<AxisLattice, 3>& target, int degree,
  const ParallelFor& pf)
{
  return ExpandOrSubtract<T>(coarse, target, degree, pf, nullptr);
}

int MaximumLevels(const Dims& size)
{
  int levels = 0;
  Dims d = size;
  while (d[0] >= 3 || d[1] >= 3 || d[2] >= 3)
  {
    for (auto& n : d)
    {
      n = ReducedLength(n);
    }
    ++levels;
  }
  return levels;
}

namespace
{
/// The REDUCE steps of Build along every axis up to `level`: steps[a][j] (empty where axis a is not
/// reduced at step j), and the level's lattices and shares.
struct LevelChain
{
  std::array<std::vector<std::unique_ptr<AxisStep>>, 3> Steps;
  Level<double> Shape;
  LevelChain(const Dims& size, int degree, int level)
  {
    if (level < 0 || level > MaximumLevels(size))
    {
      throw std::invalid_argument("level " + std::to_string(level) + " does not exist: this volume has levels 0.." +
        std::to_string(MaximumLevels(size)));
    }
    const Filters f(degree);
    const Domain domain = Domain::Of(size, degree);
    Level<double>& l = this->Shape;
    l.Size = size;
    for (int a = 0; a < 3; ++a)
      l.Fraction[a].assign(size[a], 1.0);
    Dims nominal = size;
    for (int j = 0; j < level; ++j)
    {
      for (int a = 0; a < 3; ++a)
      {
        const bool reduce = nominal[a] >= 3;
        nominal[a] = ReducedLength(nominal[a]);
        if (!reduce)
        {
          this->Steps[a].emplace_back();
          continue;
        }
        this->Steps[a].emplace_back(new AxisStep(f, l.Axis(a), domain.Lo[a], domain.Hi[a]));
        const AxisStep& st = *this->Steps[a].back();
        l.Size[a] = st.Coarse().Count;
        l.First[a] = st.Coarse().First;
        l.Log2Step[a] = st.Coarse().Log2Step;
        l.Fraction[a] = st.CoarseFraction();
      }
    }
  }
};
} // namespace

Level<double> LevelShape(const Dims& size, int degree, int level)
{
  return LevelChain(size, degree, level).Shape;
}

std::vector<double> LevelAdjoint(const std::vector<double>& w, const Dims& size, int degree, int level, const ParallelFor& pf)
{
  const LevelChain chain(size, degree, level);
  Dims d = chain.Shape.Size;
  if (w.size() != d[0] * d[1] * d[2])
  {
    throw std::invalid_argument("LevelAdjoint: the values do not fill the level's lattice");
  }
  const std::vector<double> poles = bspline::Poles(degree);
  constexpr std::size_t lanes = AxisStep::Lanes;
  if (level == 0)
  {
    // P^T of the whole volume in place: P^T = W P W^-1 per axis (DirectTransformLineTransposed),
    // and the W of the three axes commute: the faces' samples doubled (edges 4x, corners 8x), the
    // forward prefilter, the faces halved.
    std::vector<double> cur = w;
    auto scaleFaces = [&](double f) {
      const std::size_t st[3] = { 1, size[0], size[0] * size[1] };
      for (int a = 0; a < 3; ++a)
      {
        if (size[a] < 2)
          continue;
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        for (std::size_t face : { std::size_t(0), size[a] - 1 })
          for (std::size_t i = 0; i < size[b]; ++i)
            for (std::size_t k = 0; k < size[c]; ++k)
              cur[face * st[a] + i * st[b] + k * st[c]] *= f;
      }
    };
    scaleFaces(2.0);
    bspline::DirectTransform3DPoles(cur.data(), size, poles, pf);
    scaleFaces(0.5);
    return cur;
  }
  std::vector<double> cur = w;
  for (int a = 0; a < 3; ++a)
  {
    // M_a = R_J ... R_1 P along axis a, so M_a^T = P^T R_1^T ... R_J^T: the coarsest step first,
    // all in one pass over the lines of axis a.
    const std::size_t n = size[a];
    cur = AlongAxis(cur, d, a, n, [&](const double* in, double* out) {
      thread_local std::vector<double> buffer[2];
      const double* src = in;
      int turn = 0; // the buffers alternate: each step reads the other's output
      for (int j = level; j-- > 0;)
      {
        if (!chain.Steps[a][j])
          continue;
        const AxisStep& st = *chain.Steps[a][j];
        std::vector<double>& dst = buffer[turn++ % 2];
        dst.resize(st.Fine().Count * lanes);
        st.ReduceTransposedLanes(src, dst.data());
        src = dst.data();
      }
      // P^T on every lane: the ends doubled, DirectTransformLines, the ends halved.
      std::copy(src, src + n * lanes, out);
      if (n < 2 || poles.empty())
        return;
      for (std::size_t l = 0; l < lanes; ++l)
      {
        out[l] *= 2.0;
        out[(n - 1) * lanes + l] *= 2.0;
      }
      bspline::DirectTransformLines(out, n, lanes, poles);
      for (std::size_t l = 0; l < lanes; ++l)
      {
        out[l] *= 0.5;
        out[(n - 1) * lanes + l] *= 0.5;
      }
    }, pf);
    d[a] = n;
  }
  return cur;
}

template <class T, class S>
std::vector<Level<T>> Build(const S* samples, const Dims& size, const BuildOptions& options)
{
  const Filters f(options.Degree);
  const std::size_t count = size[0] * size[1] * size[2];
  if (count == 0)
  {
    throw std::invalid_argument("pyramid input is empty");
  }
  const int maxLevels = MaximumLevels(size);
  const int levels = options.Levels < 0 ? maxLevels : std::min(options.Levels, maxLevels);
  auto progress = [&](double p) {
    if (options.Progress && !options.Progress(p))
    {
      throw Aborted();
    }
  };
  const Domain domain = Domain::Of(size, options.Degree);
  std::vector<Level<T>> out(levels + 1);
  out[0].Size = size;
  out[0].Approximation.resize(count);
  for (int a = 0; a < 3; ++a)
  {
    out[0].Fraction[a].assign(size[a], 1.0);
  }
  for (std::size_t i = 0; i < count; ++i)
  {
    out[0].Approximation[i] = static_cast<T>(samples[i]);
  }
  bspline::DirectTransform3D(out[0].Approximation.data(), size, options.Degree, options.Parallel);
  progress(0.5 / (levels + 1));
  Dims nominal = size;
  for (int j = 0; j < levels; ++j)
  {
    Level<T>& fine = out[j];
    Level<T>& coarse = out[j + 1];
    std::array<bool, 3> reduce;
    for (int a = 0; a < 3; ++a)
    {
      reduce[a] = nominal[a] >= 3;
      nominal[a] = ReducedLength(nominal[a]);
    }
    Reduce3D(fine, reduce, domain, options.Degree, coarse, options.Parallel);
    // The residual lives on every fine basis function that meets the domain (on level 0 also the
    // ones next to the samples, where c_0 = 0), so that EXPAND is exact there.
    std::array<AxisLattice, 3> detail = fine.Lattice();
    for (int a = 0; a < 3; ++a)
    {
      if (reduce[a])
      {
        detail[a] = LatticeOnDomain(options.Degree, fine.Log2Step[a], domain.Lo[a], domain.Hi[a]);
      }
      fine.DetailFirst[a] = detail[a].First;
      fine.DetailSize[a] = detail[a].Count;
    }
    if (options.ComputeDetails)
    {
      fine.Detail = Embed(fine.Approximation, fine.Lattice(), detail);
      ExpandOrSubtract<T>(coarse, detail, options.Degree, options.Parallel, &fine.Detail);
    }
    progress((j + 1.5) / (levels + 1));
  }
  progress(1.0);
  return out;
}

template <class T>
double SplineEnergy(const std::vector<T>& c, const std::array<AxisLattice, 3>& lattice, const Domain& domain,
  int degree, const ParallelFor& pf)
{
  // c^T (G_z (x) G_y (x) G_x) c with the Gram matrices of the lattice restricted to D, streamed by
  // slices: sum_k sum_d G_z(k, k + d) <T_k, c_{k+d}>, T_k = (G_y (x) G_x) c_k, so that no copy of
  // the volume is made (one slice of doubles per thread) and every pass reads along x.
  const Dims size{ { lattice[0].Count, lattice[1].Count, lattice[2].Count } };
  if (c.size() != size[0] * size[1] * size[2])
  {
    throw std::invalid_argument("SplineEnergy: coefficient count does not match the lattice");
  }
  const AxisGram gx(degree, lattice[0], domain.Lo[0], domain.Hi[0]);
  const AxisGram gy(degree, lattice[1], domain.Lo[1], domain.Hi[1]);
  const AxisGram gz(degree, lattice[2], domain.Lo[2], domain.Hi[2]);
  const std::size_t nx = size[0], ny = size[1], nz = size[2], slice = nx * ny;
  const int n = gx.HalfWidth();
  std::vector<double> perSlice(nz, 0.0);
  RunParallel(pf, nz, [&](std::size_t k0, std::size_t k1) {
    std::vector<double> rows(slice), t(slice), u(slice), in(nx);
    for (std::size_t k = k0; k < k1; ++k)
    {
      const T* ck = c.data() + k * slice;
      for (std::size_t y = 0; y < ny; ++y)
      {
        for (std::size_t x = 0; x < nx; ++x)
          in[x] = static_cast<double>(ck[x + nx * y]);
        gx.Apply(in.data(), rows.data() + nx * y);
      }
      for (std::size_t y = 0; y < ny; ++y)
      {
        double* ty = t.data() + nx * y;
        std::fill(ty, ty + nx, 0.0);
        for (int d = -n; d <= n; ++d)
        {
          const double g = gy.At(y, d);
          if (g == 0.0)
            continue;
          const double* r = rows.data() + nx * static_cast<std::size_t>(static_cast<long long>(y) + d);
          for (std::size_t x = 0; x < nx; ++x)
            ty[x] += g * r[x];
        }
      }
      // <T_k, sum_d G_z(k, k + d) c_{k+d}>, the sum over the slice in Partials interleaved partial
      // sums (a fixed order: the same result for any number of threads).
      std::fill(u.begin(), u.end(), 0.0);
      for (int d = -n; d <= n; ++d)
      {
        const double g = gz.At(k, d);
        if (g == 0.0)
          continue;
        const T* ckd = c.data() + static_cast<std::size_t>(static_cast<long long>(k) + d) * slice;
        for (std::size_t i = 0; i < slice; ++i)
          u[i] += g * static_cast<double>(ckd[i]);
      }
      constexpr std::size_t Partials = 8;
      double part[Partials] = {};
      std::size_t i = 0;
      for (; i + Partials <= slice; i += Partials)
        for (std::size_t p = 0; p < Partials; ++p)
          part[p] += t[i + p] * u[i + p];
      for (; i < slice; ++i)
        part[0] += t[i] * u[i];
      double e = 0;
      for (double v : part)
        e += v;
      perSlice[k] = e;
    }
  });
  double e = 0;
  for (double v : perSlice)
  {
    e += v; // in slice order: the same sum for any number of threads
  }
  return e;
}

template <class T>
std::vector<T> Reconstruct(const Level<T>& fine, const Level<T>& coarse, int degree)
{
  std::vector<T> e = Expand3D(coarse, fine.DetailLattice(), degree);
  for (std::size_t i = 0; i < e.size() && i < fine.Detail.size(); ++i)
  {
    e[i] += fine.Detail[i];
  }
  return e;
}

#define WSPLAT_INSTANTIATE_T(T)                                                                    \
  template void Reduce3D<T>(                                                                       \
    const Level<T>&, const std::array<bool, 3>&, const Domain&, int, Level<T>&, const ParallelFor&); \
  template std::vector<T> Expand3D<T>(const Level<T>&, const std::array<AxisLattice, 3>&, int, const ParallelFor&); \
  template std::vector<T> Reconstruct<T>(const Level<T>&, const Level<T>&, int);                  \
  template double SplineEnergy<T>(                                                                 \
    const std::vector<T>&, const std::array<AxisLattice, 3>&, const Domain&, int, const ParallelFor&);
WSPLAT_INSTANTIATE_T(float)
WSPLAT_INSTANTIATE_T(double)

#define WSPLAT_INSTANTIATE_TS(T, S)                                                                \
  template std::vector<Level<T>> Build<T, S>(const S*, const Dims&, const BuildOptions&);
#define WSPLAT_INSTANTIATE_S(S)                                                                    \
  WSPLAT_INSTANTIATE_TS(float, S)                                                                  \
  WSPLAT_INSTANTIATE_TS(double, S)
WSPLAT_INSTANTIATE_S(float)
WSPLAT_INSTANTIATE_S(double)
WSPLAT_INSTANTIATE_S(signed char)
WSPLAT_INSTANTIATE_S(char)
WSPLAT_INSTANTIATE_S(unsigned char)
WSPLAT_INSTANTIATE_S(short)
WSPLAT_INSTANTIATE_S(unsigned short)
WSPLAT_INSTANTIATE_S(int)
WSPLAT_INSTANTIATE_S(unsigned int)
WSPLAT_INSTANTIATE_S(long)
WSPLAT_INSTANTIATE_S(unsigned long)
WSPLAT_INSTANTIATE_S(long long)
WSPLAT_INSTANTIATE_S(unsigned long long)

} // namespace pyramid
} // namespace wsplat

