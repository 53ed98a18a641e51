// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatPyramid.h"

#include "wsplatBSpline.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace pyramid
{

namespace
{
/// Apply a line operator along `axis`: in has dims `din`, out (allocated) dims din with din[axis]
/// = nOut; each result v goes into its element e by store(e, v).
template <class T, class Op, class Store>
void AlongAxisInto(const std::vector<T>& in, const Dims& din, int axis, std::size_t nOut, Op op,
  const ParallelFor& pf, std::vector<T>& out, Store store)
{
  Dims dout = din;
  dout[axis] = nOut;
  const std::size_t sin[3] = { 1, din[0], din[0] * din[1] };
  const std::size_t sout[3] = { 1, dout[0], dout[0] * dout[1] };
  // Neighbouring lines start at neighbouring addresses (x fastest unless the lines run along x), so
  // the lines of a chunk share their cache lines.
  const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
  const std::size_t lines = din[a1] * din[a2];
  const std::size_t chunk = 64, chunks = (lines + chunk - 1) / chunk;
  const std::size_t nIn = din[axis];
  if (axis != 0)
  {
    // Lines across x: tiles of 16 neighbouring lines gathered and scattered together, so that every
    // read and write is a run along x (the operator still runs one line at a time).
    const std::size_t lanes = 16, nx = din[0], tilesX = (nx + lanes - 1) / lanes;
    RunParallel(pf, tilesX * din[a2], [&](std::size_t t0, std::size_t t1) {
      std::vector<double> a(lanes * nIn), b(lanes * nOut);
      for (std::size_t tile = t0; tile < t1; ++tile)
      {
        const std::size_t x0 = (tile % tilesX) * lanes, W = std::min(lanes, nx - x0), i2 = tile / tilesX;
        const T* p = in.data() + x0 + i2 * sin[a2];
        T* q = out.data() + x0 + i2 * sout[a2];
        for (std::size_t k = 0; k < nIn; ++k)
          for (std::size_t w = 0; w < W; ++w)
            a[w * nIn + k] = static_cast<double>(p[k * sin[axis] + w]);
        for (std::size_t w = 0; w < W; ++w)
          op(a.data() + w * nIn, b.data() + w * nOut);
        for (std::size_t k = 0; k < nOut; ++k)
          for (std::size_t w = 0; w < W; ++w)
            store(q[k * sout[axis] + w], b[w * nOut + k]);
      }
    });
    return;
  }
  RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
    std::vector<double> a(nIn), b(nOut);
    for (std::size_t line = c0 * chunk; line < std::min(lines, c1 * chunk); ++line)
    {
      const std::size_t i1 = line % din[a1], i2 = line / din[a1];
      const T* p = in.data() + i1 * sin[a1] + i2 * sin[a2];
      T* q = out.data() + i1 * sout[a1] + i2 * sout[a2];
      for (std::size_t k = 0; k < nIn; ++k)
      {
        a[k] = static_cast<double>(p[k * sin[axis]]);
      }
      op(a.data(), b.data());
      for (std::size_t k = 0; k < nOut; ++k)
      {
        store(q[k * sout[axis]], b[k]);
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
  AlongAxisInto(in, din, axis, nOut, op, pf, out, [](T& e, double v) { e = static_cast<T>(v); });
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
  std::vector<T> cur = fine.Approximation;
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
    cur = AlongAxis(cur, d, axis, L, [&](const double* a, double* b) { step.Reduce(a, b); }, pf);
    d[axis] = L;
    coarse.First[axis] = step.Coarse().First;
    coarse.Log2Step[axis] = step.Coarse().Log2Step;
    coarse.Fraction[axis] = step.CoarseFraction();
  }
  coarse.Size = d;
  coarse.Approximation = std::move(cur);
}

namespace
{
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
  std::vector<T> cur = coarse.Approximation;
  Dims d = coarse.Size;
  for (int axis = 0; axis <= last; ++axis)
  {
    const AxisLattice from = coarse.Axis(axis), to = target[axis];
    if (from.Log2Step == to.Log2Step)
      continue;
    auto op = [&](const double* a, double* b) { ExpandLine(from, a, to, b, f); };
    if (axis == last && subtractFrom)
    {
      AlongAxisInto(cur, d, axis, to.Count, op, pf, *subtractFrom, [](T& e, double v) { e -= static_cast<T>(v); });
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
    std::vector<double> rows(slice), t(slice), in(nx), out(nx);
    for (std::size_t k = k0; k < k1; ++k)
    {
      const T* ck = c.data() + k * slice;
      for (std::size_t y = 0; y < ny; ++y)
      {
        for (std::size_t x = 0; x < nx; ++x)
          in[x] = static_cast<double>(ck[x + nx * y]);
        gx.Apply(in.data(), out.data());
        std::copy(out.begin(), out.end(), rows.begin() + static_cast<std::ptrdiff_t>(nx * y));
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
      double e = 0;
      for (int d = -n; d <= n; ++d)
      {
        const double g = gz.At(k, d);
        if (g == 0.0)
          continue;
        const T* ckd = c.data() + static_cast<std::size_t>(static_cast<long long>(k) + d) * slice;
        double dot = 0;
        for (std::size_t i = 0; i < slice; ++i)
          dot += t[i] * static_cast<double>(ckd[i]);
        e += g * dot;
      }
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

