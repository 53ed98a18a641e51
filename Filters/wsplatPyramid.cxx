// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatPyramid.h"

#include "wsplatBSpline.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace pyramid
{
std::size_t PaddedLength(std::size_t n)
{
  return (n < 3 || (n & 1)) ? n : n + 1;
}

std::size_t ReducedLength(std::size_t n)
{
  return n < 3 ? n : (PaddedLength(n) + 1) / 2;
}

std::size_t MirrorIndex(long long i, std::size_t n)
{
  if (n < 2)
  {
    return 0;
  }
  const long long period = 2 * static_cast<long long>(n) - 2;
  long long m = i % period;
  if (m < 0)
  {
    m += period;
  }
  return static_cast<std::size_t>(m < static_cast<long long>(n) ? m : period - m);
}

Filters::Filters(int degree)
  : Degree(degree)
{
  if (degree != 1 && degree != 3 && degree != 5)
  {
    throw std::invalid_argument(
      "pyramid degree must be 1, 3 or 5 (got " + std::to_string(degree) + ")");
  }
  this->TwoScale = bspline::TwoScaleFilter(degree);
  const std::vector<double> gram = bspline::SampledKernel(2 * degree + 1);
  this->GramPoles = bspline::Poles(2 * degree + 1);
  // Reduce = u * b^{2n+1} (full convolution of two centred filters).
  this->Reduce.assign(this->TwoScale.size() + gram.size() - 1, 0.0);
  for (std::size_t i = 0; i < this->TwoScale.size(); ++i)
  {
    for (std::size_t k = 0; k < gram.size(); ++k)
    {
      this->Reduce[i + k] += this->TwoScale[i] * gram[k];
    }
  }
}

void ReduceLine(const double* c, std::size_t n, double* d, const Filters& f)
{
  if (n < 3)
  {
    std::copy(c, c + n, d);
    return;
  }
  const std::size_t np = PaddedLength(n);
  const std::size_t L = (np + 1) / 2;
  const long long R = static_cast<long long>(f.Reduce.size() / 2);
  // The padded signal, mirror-extended by R samples on both sides.
  thread_local std::vector<double> ext;
  ext.resize(np + 2 * R);
  for (long long i = -R; i < static_cast<long long>(np) + R; ++i)
  {
    const std::size_t m = MirrorIndex(i, np);
    ext[i + R] = m < n ? c[m] : c[n - 2];
  }
  const double* h = f.Reduce.data();
  for (std::size_t l = 0; l < L; ++l)
  {
    // y(l) = sum_k h(k) c~(2l - k); h is symmetric.
    const double* x = ext.data() + 2 * l; // x[j] = c~(2l - R + j)
    double s = 0.0;
    for (long long j = 0; j <= 2 * R; ++j)
    {
      s += h[j] * x[j];
    }
    d[l] = 0.5 * s;
  }
  bspline::DirectTransformLine(d, L, f.GramPoles);
}

namespace
{
long long FloorDiv2(long long a)
{
  return a >= 0 ? a / 2 : -((-a + 1) / 2);
}
} // namespace

void ExpandLine(const double* d, std::size_t L, double* e, std::size_t nOut, const Filters& f)
{
  const long long R = static_cast<long long>(f.TwoScale.size() / 2);
  for (std::size_t k = 0; k < nOut; ++k)
  {
    const long long kk = static_cast<long long>(k);
    // l with |k - 2l| <= R
    double s = 0.0;
    for (long long l = FloorDiv2(kk - R); l <= FloorDiv2(kk + R); ++l)
    {
      const long long t = kk - 2 * l;
      if (t < -R || t > R)
      {
        continue;
      }
      s += f.TwoScale[t + R] * d[MirrorIndex(l, L)];
    }
    e[k] = s;
  }
}

namespace
{
/// Apply a line operator along `axis`: in has dims `din`, out gets dims din with din[axis] = nOut.
template <class T, class Op>
std::vector<T> AlongAxis(const std::vector<T>& in, const Dims& din, int axis, std::size_t nOut, Op op,
  const ParallelFor& pf)
{
  Dims dout = din;
  dout[axis] = nOut;
  std::vector<T> out(dout[0] * dout[1] * dout[2]);
  const std::size_t sin[3] = { 1, din[0], din[0] * din[1] };
  const std::size_t sout[3] = { 1, dout[0], dout[0] * dout[1] };
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  const std::size_t lines = din[a1] * din[a2];
  const std::size_t chunk = 64, chunks = (lines + chunk - 1) / chunk;
  const std::size_t nIn = din[axis];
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
        q[k * sout[axis]] = static_cast<T>(b[k]);
      }
    }
  });
  return out;
}

template <class T>
std::vector<T> Pad3D(const std::vector<T>& c, const Dims& size, const Dims& padded)
{
  std::vector<T> out(padded[0] * padded[1] * padded[2]);
  for (std::size_t z = 0; z < padded[2]; ++z)
  {
    const std::size_t zs = z < size[2] ? z : size[2] - 2;
    for (std::size_t y = 0; y < padded[1]; ++y)
    {
      const std::size_t ys = y < size[1] ? y : size[1] - 2;
      for (std::size_t x = 0; x < padded[0]; ++x)
      {
        const std::size_t xs = x < size[0] ? x : size[0] - 2;
        out[x + padded[0] * (y + padded[1] * z)] = c[xs + size[0] * (ys + size[1] * zs)];
      }
    }
  }
  return out;
}
} // namespace

template <class T>
std::vector<T> Reduce3D(
  const std::vector<T>& c, const Dims& size, Dims& coarseSize, const Filters& f, const ParallelFor& pf)
{
  std::vector<T> cur = c;
  Dims d = size;
  for (int axis = 0; axis < 3; ++axis)
  {
    const std::size_t n = d[axis];
    if (n < 3)
    {
      continue;
    }
    const std::size_t L = ReducedLength(n);
    cur = AlongAxis(cur, d, axis, L,
      [&](const double* a, double* b) { ReduceLine(a, n, b, f); }, pf);
    d[axis] = L;
  }
  coarseSize = d;
  return cur;
}

template <class T>
std::vector<T> Expand3D(const std::vector<T>& dcoef, const Dims& coarseSize, const Dims& fineSize,
  const std::array<bool, 3>& reduced, const Filters& f, const ParallelFor& pf)
{
  std::vector<T> cur = dcoef;
  Dims d = coarseSize;
  for (int axis = 0; axis < 3; ++axis)
  {
    if (!reduced[axis])
    {
      continue;
    }
    const std::size_t L = d[axis], nOut = fineSize[axis];
    cur = AlongAxis(cur, d, axis, nOut,
      [&](const double* a, double* b) { ExpandLine(a, L, b, nOut, f); }, pf);
    d[axis] = nOut;
  }
  return cur;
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
  std::vector<Level<T>> out(levels + 1);
  out[0].Size = size;
  out[0].Approximation.resize(count);
  for (std::size_t i = 0; i < count; ++i)
  {
    out[0].Approximation[i] = static_cast<T>(samples[i]);
  }
  bspline::DirectTransform3D(out[0].Approximation.data(), size, options.Degree, options.Parallel);
  progress(0.5 / (levels + 1));
  for (int j = 0; j < levels; ++j)
  {
    Level<T>& fine = out[j];
    Level<T>& coarse = out[j + 1];
    coarse.Approximation = Reduce3D(fine.Approximation, fine.Size, coarse.Size, f, options.Parallel);
    std::array<bool, 3> reduced;
    for (int a = 0; a < 3; ++a)
    {
      reduced[a] = fine.Size[a] >= 3;
      coarse.Log2Step[a] = fine.Log2Step[a] + (reduced[a] ? 1 : 0);
      fine.DetailSize[a] = reduced[a] ? PaddedLength(fine.Size[a]) : fine.Size[a];
    }
    if (options.ComputeDetails)
    {
      fine.Detail = Pad3D(fine.Approximation, fine.Size, fine.DetailSize);
      const std::vector<T> e =
        Expand3D(coarse.Approximation, coarse.Size, fine.DetailSize, reduced, f, options.Parallel);
      for (std::size_t i = 0; i < e.size(); ++i)
      {
        fine.Detail[i] -= e[i];
      }
    }
    progress((j + 1.5) / (levels + 1));
  }
  progress(1.0);
  return out;
}

template <class T>
double SplineEnergy(const std::vector<T>& c, const Dims& size, int degree, const ParallelFor& pf)
{
  // <f, f> with f the mirror-extended spline, over the domain [0, N-1] of every axis of length
  // N >= 2 (half a period: whole-sample symmetry makes the projections orthogonal in exactly this
  // inner product), and over R for axes of length 1. Per axis: (b^{2n+1} * c~)(k) weighted by
  // 1/2 at k = 0 and k = N-1.
  const std::vector<double> b = bspline::SampledKernel(2 * degree + 1);
  const long long K = static_cast<long long>(b.size() / 2);
  std::vector<double> cur(c.begin(), c.end());
  const std::size_t stride[3] = { 1, size[0], size[0] * size[1] };
  for (int axis = 0; axis < 3; ++axis)
  {
    const std::size_t n = size[axis];
    if (n == 1)
    {
      for (double& v : cur)
      {
        v *= b[K];
      }
      continue;
    }
    const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    const std::size_t lines = size[a1] * size[a2], st = stride[axis];
    const std::size_t chunk = 64, chunks = (lines + chunk - 1) / chunk;
    RunParallel(pf, chunks, [&](std::size_t c0, std::size_t c1) {
      std::vector<double> ext(n + 2 * K), out(n);
      for (std::size_t line = c0 * chunk; line < std::min(lines, c1 * chunk); ++line)
      {
        double* p = cur.data() + (line % size[a1]) * stride[a1] + (line / size[a1]) * stride[a2];
        for (long long i = -K; i < static_cast<long long>(n) + K; ++i)
        {
          ext[i + K] = p[MirrorIndex(i, n) * st];
        }
        for (std::size_t k = 0; k < n; ++k)
        {
          double s = 0;
          for (long long t = 0; t <= 2 * K; ++t)
          {
            s += b[t] * ext[k + t];
          }
          out[k] = s;
        }
        out[0] *= 0.5;
        out[n - 1] *= 0.5;
        for (std::size_t k = 0; k < n; ++k)
        {
          p[k * st] = out[k];
        }
      }
    });
  }
  double e = 0;
  for (std::size_t i = 0; i < cur.size(); ++i)
  {
    e += cur[i] * static_cast<double>(c[i]);
  }
  return e;
}

template <class T>
std::vector<T> Reconstruct(const Level<T>& fine, const Level<T>& coarse, const Filters& f)
{
  std::array<bool, 3> reduced;
  for (int a = 0; a < 3; ++a)
  {
    reduced[a] = fine.Size[a] >= 3;
  }
  std::vector<T> e = Expand3D(coarse.Approximation, coarse.Size, fine.DetailSize, reduced, f);
  for (std::size_t i = 0; i < e.size() && i < fine.Detail.size(); ++i)
  {
    e[i] += fine.Detail[i];
  }
  std::vector<T> out(fine.Size[0] * fine.Size[1] * fine.Size[2]);
  const Dims& p = fine.DetailSize;
  for (std::size_t z = 0; z < fine.Size[2]; ++z)
  {
    for (std::size_t y = 0; y < fine.Size[1]; ++y)
    {
      for (std::size_t x = 0; x < fine.Size[0]; ++x)
      {
        out[x + fine.Size[0] * (y + fine.Size[1] * z)] = e[x + p[0] * (y + p[1] * z)];
      }
    }
  }
  return out;
}

#define WSPLAT_INSTANTIATE_T(T)                                                                    \
  template std::vector<T> Reduce3D<T>(                                                             \
    const std::vector<T>&, const Dims&, Dims&, const Filters&, const ParallelFor&);                \
  template std::vector<T> Expand3D<T>(const std::vector<T>&, const Dims&, const Dims&,             \
    const std::array<bool, 3>&, const Filters&, const ParallelFor&);                               \
  template std::vector<T> Reconstruct<T>(const Level<T>&, const Level<T>&, const Filters&);      \
  template double SplineEnergy<T>(const std::vector<T>&, const Dims&, int, const ParallelFor&);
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
