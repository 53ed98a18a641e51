// SPDX-License-Identifier: BSD-3-Clause
// The error model's spectra: FFTs, the 3D power spectra of the levels, |F0|^2 at any frequency and
// the loss of the L2 projection onto a level as a view's plane sees it (wsplatErrorModel.h).
#include "wsplatErrorModel.h"
#include "wsplatErrorModelSpectra.h"

#include "wsplatBSpline.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

namespace wsplat
{
namespace budget
{
namespace
{
/// Twiddles exp(-2 pi i k / n), k < n / 2, once per length and thread.
const std::vector<double>& Twiddles(std::size_t n, bool sine)
{
  thread_local std::vector<double> cosines, sines;
  thread_local std::size_t tableSize = 0;
  if (tableSize != n)
  {
    cosines.resize(n / 2);
    sines.resize(n / 2);
    for (std::size_t k = 0; k < n / 2; ++k)
    {
      cosines[k] = std::cos(-2 * Pi * static_cast<double>(k) / static_cast<double>(n));
      sines[k] = std::sin(-2 * Pi * static_cast<double>(k) / static_cast<double>(n));
    }
    tableSize = n;
  }
  return sine ? sines : cosines;
}

/// g summed element-wise over the processes (`sum` adds real vectors across them).
void SumOverProcesses(std::vector<std::complex<double>>& g, const std::function<void(std::vector<double>&)>& sum)
{
  std::vector<double> flat(2 * g.size());
  for (std::size_t k = 0; k < g.size(); ++k)
  {
    flat[2 * k] = g[k].real();
    flat[2 * k + 1] = g[k].imag();
  }
  sum(flat);
  for (std::size_t k = 0; k < g.size(); ++k)
    g[k] = std::complex<double>(flat[2 * k], flat[2 * k + 1]);
}

/// Lines transformed together: element k of line j at k Batch + j, so that each butterfly runs
/// over the batch in contiguous (vectorisable) memory.
constexpr std::size_t Batch = 8;

/**
 * The lines along axis a of an array with strides `stride` and extent n[a], through the batched
 * FFT: for every pair (ib, ic) of the other two axes (b the faster, of extent nb, c of extent nc),
 * Batch consecutive ib at a time; batches whose lines are all zero are left as they are.
 */
void TransformAxis(std::vector<std::complex<double>>& g, std::size_t na, std::size_t strideA, std::size_t nb,
  std::size_t strideB, std::size_t nc, std::size_t strideC, const ParallelFor& pf)
{
  if (na < 2)
    return;
  RunParallel(pf, nc, [&](std::size_t c0, std::size_t c1) {
    std::vector<double> re(na * Batch), im(na * Batch);
    for (std::size_t ic = c0; ic < c1; ++ic)
      for (std::size_t ib0 = 0; ib0 < nb; ib0 += Batch)
      {
        const std::size_t m = std::min(Batch, nb - ib0), base = ib0 * strideB + ic * strideC;
        bool zero = true;
        for (std::size_t k = 0; k < na; ++k)
          for (std::size_t j = 0; j < Batch; ++j)
          {
            const std::complex<double> v = j < m ? g[base + j * strideB + k * strideA] : 0.0;
            re[k * Batch + j] = v.real();
            im[k * Batch + j] = v.imag();
            zero = zero && v == 0.0;
          }
        if (zero)
          continue;
        FFTLines(re.data(), im.data(), na, Batch);
        for (std::size_t k = 0; k < na; ++k)
          for (std::size_t j = 0; j < m; ++j)
            g[base + j * strideB + k * strideA] = std::complex<double>(re[k * Batch + j], im[k * Batch + j]);
      }
  });
}
} // namespace

void FFTLines(double* re, double* im, std::size_t n, std::size_t lines)
{
  if (n < 2)
    return;
  const std::size_t B = lines;
  for (std::size_t i = 1, j = 0; i < n; ++i)
  {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1)
      j ^= bit;
    j ^= bit;
    if (i < j)
      for (std::size_t l = 0; l < B; ++l)
      {
        std::swap(re[i * B + l], re[j * B + l]);
        std::swap(im[i * B + l], im[j * B + l]);
      }
  }
  const std::vector<double>& cosines = Twiddles(n, false);
  const std::vector<double>& sines = Twiddles(n, true);
  for (std::size_t len = 2; len <= n; len <<= 1)
  {
    const std::size_t half = len / 2, step = n / len;
    for (std::size_t i = 0; i < n; i += len)
      for (std::size_t k = 0; k < half; ++k)
      {
        const double wr = cosines[k * step], wi = sines[k * step];
        double* ar = re + (i + k) * B;
        double* ai = im + (i + k) * B;
        double* br = re + (i + k + half) * B;
        double* bi = im + (i + k + half) * B;
        for (std::size_t l = 0; l < B; ++l)
        {
          const double tr = br[l] * wr - bi[l] * wi, ti = br[l] * wi + bi[l] * wr;
          br[l] = ar[l] - tr;
          bi[l] = ai[l] - ti;
          ar[l] += tr;
          ai[l] += ti;
        }
      }
  }
}

void FFT3D(std::vector<std::complex<double>>& g, const std::size_t n[3], const ParallelFor& pf)
{
  const std::size_t stride[3] = { 1, n[0], n[0] * n[1] };
  for (int a = 0; a < 3; ++a)
  {
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    TransformAxis(g, n[a], stride[a], n[b], stride[b], n[c], stride[c], pf);
  }
}

std::vector<float> PowerOfReal(const std::vector<double>& x, const std::size_t n[3], const ParallelFor& pf,
  const std::function<void(std::vector<double>&)>* sum)
{
  const std::size_t nx = n[0], ny = n[1], nz = n[2], hx = nx / 2 + 1, lines = ny * nz;
  // The half spectrum along x (frequencies 0..nx/2) of every line: the real lines 2 q and 2 q + 1
  // as the real and imaginary parts of complex line q, Batch complex lines per transform.
  std::vector<std::complex<double>> h(hx * lines, 0.0);
  const std::size_t pairs = (lines + 1) / 2, batches = (pairs + Batch - 1) / Batch;
  RunParallel(pf, batches, [&](std::size_t b0, std::size_t b1) {
    std::vector<double> re(nx * Batch), im(nx * Batch);
    for (std::size_t batch = b0; batch < b1; ++batch)
    {
      const std::size_t q0 = batch * Batch, m = std::min(Batch, pairs - q0);
      bool zero = true;
      for (std::size_t j = 0; j < Batch; ++j)
      {
        const std::size_t l0 = 2 * (q0 + j), l1 = l0 + 1;
        const double* r0 = j < m ? x.data() + nx * l0 : nullptr;
        const double* r1 = j < m && l1 < lines ? x.data() + nx * l1 : nullptr;
        for (std::size_t k = 0; k < nx; ++k)
        {
          re[k * Batch + j] = r0 ? r0[k] : 0.0;
          im[k * Batch + j] = r1 ? r1[k] : 0.0;
          zero = zero && re[k * Batch + j] == 0 && im[k * Batch + j] == 0;
        }
      }
      if (zero)
        continue;
      FFTLines(re.data(), im.data(), nx, Batch);
      // Z = A + i B with A, B the transforms of the real lines: A = (Z_k + conj Z_-k) / 2,
      // B = (Z_k - conj Z_-k) / 2i.
      for (std::size_t j = 0; j < m; ++j)
      {
        const std::size_t l0 = 2 * (q0 + j), l1 = l0 + 1;
        for (std::size_t k = 0; k < hx && k < nx; ++k)
        {
          const std::size_t mk = (nx - k) % nx;
          const std::complex<double> zk(re[k * Batch + j], im[k * Batch + j]);
          const std::complex<double> zm(re[mk * Batch + j], -im[mk * Batch + j]);
          h[k + hx * l0] = 0.5 * (zk + zm);
          if (l1 < lines)
            h[k + hx * l1] = std::complex<double>(0.0, -0.5) * (zk - zm);
        }
      }
    }
  });
  // The y and z passes on the half spectrum.
  TransformAxis(h, ny, hx, hx, 1, nz, hx * ny, pf);
  TransformAxis(h, nz, hx * ny, hx, 1, ny, hx, pf);
  if (sum)
  {
    // The transform is linear: the whole level's is the sum of the processes' zero-filled ones.
    SumOverProcesses(h, *sum);
  }
  // The other half by symmetry: X(k) = conj X(-k).
  std::vector<float> power(nx * ny * nz);
  RunParallel(pf, nz, [&](std::size_t z0, std::size_t z1) {
    for (std::size_t z = z0; z < z1; ++z)
      for (std::size_t y = 0; y < ny; ++y)
      {
        const std::size_t my = (ny - y) % ny, mz = (nz - z) % nz;
        for (std::size_t k = 0; k < nx; ++k)
          power[k + nx * (y + ny * z)] = static_cast<float>(
            k < hx ? std::norm(h[k + hx * (y + ny * z)]) : std::norm(h[(nx - k) + hx * (my + ny * mz)]));
      }
  });
  return power;
}

void AxisProfiles(const LevelView& v, const std::array<std::size_t, 3>& size, long long zOffset,
  const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf, std::array<std::vector<double>, 3>& profile)
{
  const std::size_t nx = v.Size[0], ny = v.Size[1], nz = v.Size[2];
  auto at = [&](std::size_t x, std::size_t y, std::size_t z) {
    const std::size_t i = x + nx * (y + ny * z);
    double c = v.At(i);
    for (int a = 0; a < 3; ++a)
      if (v.Fraction[a])
        c *= v.Fraction[a][a == 0 ? x : a == 1 ? y : z];
    return c;
  };
  for (int a = 0; a < 3; ++a)
  {
    const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
    const std::size_t N = size[a];
    std::size_t P = 16;
    while (P < N)
      P <<= 1;
    profile[a].assign(P / 2 + 1, 0.0);
    if (N < 4 || size[U] < 3 || size[V] < 3)
      continue;
    // Sample lines on a grid of the in-plane lattice indices (global ones along z, so that every
    // process of a distributed volume samples the same lines); interior, for the high-pass.
    const std::size_t su = std::max<std::size_t>(1, (size[U] - 2) / 32), sv = std::max<std::size_t>(1, (size[V] - 2) / 32);
    std::vector<std::array<std::size_t, 2>> samples;
    for (std::size_t iv = 1; iv + 1 < size[V]; iv += sv)
      for (std::size_t iu = 1; iu + 1 < size[U]; iu += su)
        samples.push_back({ { iu, iv } });
    // Filters per sample: a = z: along x and along y; a = x: along y; a = y: along x.
    const std::size_t filters = a == 2 ? 2 : 1;
    const std::size_t lines = samples.size() * filters;
    // The lines' transforms (complex, P each) are needed whole only along z (split over processes).
    const bool split = a == 2 && sum;
    std::vector<std::complex<double>> spectra(split ? lines * P : 0);
    std::vector<double> power(P / 2 + 1, 0.0);
    // The transform of the box [0, N) at the bins, B(t) = sum_{k < N} e^{i t k}, t = -2 pi m / P.
    std::vector<std::complex<double>> box(P / 2 + 1);
    for (std::size_t m = 0; m <= P / 2; ++m)
    {
      const double t = -2 * Pi * static_cast<double>(m) / static_cast<double>(P);
      box[m] = m == 0 ? std::complex<double>(static_cast<double>(N), 0.0)
                      : (1.0 - std::polar(1.0, t * static_cast<double>(N))) / (1.0 - std::polar(1.0, t));
    }
    // A line's power with its mean removed, |C(nu) - C(0) / N B(nu)|^2, added to out (C(m): bin m).
    auto addMeanRemoved = [&](const auto& C, std::vector<double>& out) {
      const double mean = C(0).real() / static_cast<double>(N);
      for (std::size_t m = 0; m <= P / 2; ++m)
        out[m] += std::norm(C(m) - mean * box[m]);
    };
    const std::size_t groups = (lines + Batch - 1) / Batch;
    std::vector<std::vector<double>> partial(groups);
    RunParallel(pf, groups, [&](std::size_t g0, std::size_t g1) {
      std::vector<double> re(P * Batch), im(P * Batch);
      for (std::size_t g = g0; g < g1; ++g)
      {
        std::fill(re.begin(), re.end(), 0.0);
        std::fill(im.begin(), im.end(), 0.0);
        bool any = false;
        for (std::size_t l = 0; l < Batch && g * Batch + l < lines; ++l)
        {
          const std::size_t line = g * Batch + l, s = line / filters, filter = line % filters;
          const std::size_t iu = samples[s][0], iv = samples[s][1];
          // The high-pass's axis within the slice: x or y.
          const int across = a == 2 ? (filter == 0 ? 0 : 1) : (a == 0 ? 1 : 0);
          for (std::size_t k = 0; k < v.Size[a]; ++k)
          {
            std::size_t p[3];
            p[a] = k;
            p[U] = iu;
            p[V] = iv;
            if (a == 2)
            {
              // Along z the sample's in-plane indices are local (x, y); k is this process's slice.
            }
            else if (V == 2)
            {
              // The sample's z is a global index: skip lines whose slice this process lacks.
              const long long z = static_cast<long long>(iv) - zOffset;
              if (z < 0 || z >= static_cast<long long>(nz))
                break;
              p[2] = static_cast<std::size_t>(z);
            }
            if (p[0] >= nx || p[1] >= ny || p[2] >= nz)
              break;
            std::size_t lo[3] = { p[0], p[1], p[2] }, hi[3] = { p[0], p[1], p[2] };
            --lo[across];
            ++hi[across];
            const double c = at(p[0], p[1], p[2]) - 0.5 * (at(lo[0], lo[1], lo[2]) + at(hi[0], hi[1], hi[2]));
            const std::size_t kk = a == 2 ? static_cast<std::size_t>(static_cast<long long>(k) + zOffset) : k;
            if (kk < P)
              re[kk * Batch + l] = c;
            any = any || c != 0.0;
          }
        }
        if (!any && !split)
          continue;
        FFTLines(re.data(), im.data(), P, Batch);
        if (split)
        {
          for (std::size_t l = 0; l < Batch && g * Batch + l < lines; ++l)
            for (std::size_t m = 0; m < P; ++m)
              spectra[(g * Batch + l) * P + m] = std::complex<double>(re[m * Batch + l], im[m * Batch + l]);
          continue;
        }
        std::vector<double>& out = partial[g];
        out.assign(P / 2 + 1, 0.0);
        for (std::size_t l = 0; l < Batch && g * Batch + l < lines; ++l)
          addMeanRemoved([&](std::size_t m) { return std::complex<double>(re[m * Batch + l], im[m * Batch + l]); }, out);
      }
    });
    if (split)
    {
      SumOverProcesses(spectra, *sum);
      for (std::size_t line = 0; line < lines; ++line)
        addMeanRemoved([&](std::size_t m) { return spectra[line * P + m]; }, power);
    }
    else
    {
      for (const auto& out : partial)
        for (std::size_t m = 0; m < out.size(); ++m)
          power[m] += out[m];
      if (sum)
        (*sum)(power);
    }
    profile[a] = std::move(power);
  }
}

std::vector<std::pair<double, double>> Nodes(double W, double near, double fine, double coarse)
{
  std::vector<std::pair<double, double>> v;
  const int nf = std::max(1, static_cast<int>(std::ceil(near / fine)));
  const double f = near / nf;
  const int nc = std::max(1, static_cast<int>(std::ceil((W - near) / coarse)));
  const double c = (W - near) / nc;
  for (int k = nc - 1; k >= 0; --k)
    v.emplace_back(-(near + (k + 0.5) * c), c);
  for (int k = nf - 1; k >= 0; --k)
    v.emplace_back(-(k + 0.5) * f, f);
  for (int k = 0; k < nf; ++k)
    v.emplace_back((k + 0.5) * f, f);
  for (int k = 0; k < nc; ++k)
    v.emplace_back(near + (k + 0.5) * c, c);
  return v;
}

std::vector<std::pair<double, double>> NodesAround(double lo, double hi, double c, double near, double fine,
  double coarse)
{
  std::vector<std::pair<double, double>> v;
  auto segment = [&](double a, double b, double step) {
    if (!(b > a))
      return;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a) / step)));
    const double d = (b - a) / n;
    for (int k = 0; k < n; ++k)
      v.emplace_back(a + (k + 0.5) * d, d);
  };
  const double f0 = std::max(lo, std::min(hi, c - near)), f1 = std::max(lo, std::min(hi, c + near));
  segment(lo, f0, coarse);
  segment(f0, f1, fine);
  segment(f1, hi, coarse);
  return v;
}


void PowerSpectrum3D(const LevelView& v, std::vector<float>& power, std::array<int, 3>& P,
  const std::array<std::size_t, 3>* size, long long zOffset, const std::function<void(std::vector<double>&)>* sum,
  const ParallelFor& pf)
{
  const std::array<std::size_t, 3> whole = size ? *size : v.Size;
  for (int a = 0; a < 3; ++a)
  {
    int n = 16;
    while (n < static_cast<int>(whole[a]))
      n <<= 1;
    if (n < 2 * static_cast<int>(whole[a]) && 2 * n <= 64)
      n <<= 1;
    P[a] = n;
  }
  const std::size_t nx = P[0], ny = P[1], nz = P[2];
  std::vector<double> g(nx * ny * nz, 0.0);
  std::size_t i = 0;
  for (std::size_t z = 0; z < v.Size[2]; ++z)
    for (std::size_t y = 0; y < v.Size[1]; ++y)
    {
      const double syz = (v.Fraction[1] ? v.Fraction[1][y] : 1.0) * (v.Fraction[2] ? v.Fraction[2][z] : 1.0);
      const std::size_t zz = static_cast<std::size_t>(static_cast<long long>(z) + zOffset) % nz;
      for (std::size_t x = 0; x < v.Size[0]; ++x, ++i)
        g[x + nx * (y + ny * zz)] = v.At(i) * syz * (v.Fraction[0] ? v.Fraction[0][x] : 1.0);
    }
  const std::size_t n[3] = { nx, ny, nz };
  power = PowerOfReal(g, n, pf, sum);
}

double Periodic(const std::vector<float>& t, const std::array<int, 3>& P, const glm::dvec3& nu)
{
  int i0[3], i1[3];
  double f[3];
  for (int a = 0; a < 3; ++a)
  {
    double x = nu[a] / (2 * Pi) * P[a];
    x -= P[a] * std::floor(x / P[a]);
    const int k = std::min(P[a] - 1, static_cast<int>(x));
    f[a] = x - k;
    i0[a] = k;
    i1[a] = k + 1 == P[a] ? 0 : k + 1;
  }
  const std::size_t sy = static_cast<std::size_t>(P[0]), sz = sy * static_cast<std::size_t>(P[1]);
  auto at = [&](int x, int y, int z) { return static_cast<double>(t[x + sy * y + sz * z]); };
  const double c00 = at(i0[0], i0[1], i0[2]) * (1 - f[0]) + at(i1[0], i0[1], i0[2]) * f[0];
  const double c10 = at(i0[0], i1[1], i0[2]) * (1 - f[0]) + at(i1[0], i1[1], i0[2]) * f[0];
  const double c01 = at(i0[0], i0[1], i1[2]) * (1 - f[0]) + at(i1[0], i0[1], i1[2]) * f[0];
  const double c11 = at(i0[0], i1[1], i1[2]) * (1 - f[0]) + at(i1[0], i1[1], i1[2]) * f[0];
  return ((c00 * (1 - f[1]) + c10 * f[1]) * (1 - f[2]) + (c01 * (1 - f[1]) + c11 * f[1]) * f[2]);
}

void FaceSheetSpectra(const LevelView& v, const std::array<std::size_t, 3>& size, long long zOffset,
  const std::array<int, 3>& zone, const std::function<void(std::vector<double>&)>* sum,
  std::array<std::vector<float>, 6>& power, std::array<std::array<int, 2>, 3>& P, const ParallelFor& pf)
{
  std::array<std::size_t, 6> base{};
  std::size_t total = 0;
  for (int a = 0; a < 3; ++a)
  {
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    for (int k = 0; k < 2; ++k)
    {
      int n = 16;
      while (n < static_cast<int>(size[k == 0 ? b : c]))
        n <<= 1;
      P[a][k] = n;
    }
    base[2 * a] = total;
    base[2 * a + 1] = total + static_cast<std::size_t>(P[a][0]) * P[a][1];
    total += 2 * static_cast<std::size_t>(P[a][0]) * P[a][1];
  }
  // The weighted means of the zone next to each face, placed at the whole level's indices.
  std::vector<double> g(total, 0.0);
  std::array<double, 3> norm{ { 0, 0, 0 } };
  for (int a = 0; a < 3; ++a)
    for (int x = 0; x < zone[a]; ++x)
      norm[a] += 1.0 - FaceTaper(x, static_cast<long long>(size[a]), zone[a]);
  // Only the shell of zone slices next to the faces contributes: whole slices and rows there,
  // elsewhere the first and last zone[0] coefficients of each row.
  auto inZone = [&](int a, long long k) {
    const long long n = static_cast<long long>(size[a]);
    return std::min(k, n - 1 - k) < zone[a] && norm[a] > 0;
  };
  const std::size_t nx = v.Size[0];
  const std::size_t edge = std::min<std::size_t>(nx, static_cast<std::size_t>(std::max(0, zone[0])));
  for (std::size_t z = 0; z < v.Size[2]; ++z)
    for (std::size_t y = 0; y < v.Size[1]; ++y)
    {
      const double syz = (v.Fraction[1] ? v.Fraction[1][y] : 1.0) * (v.Fraction[2] ? v.Fraction[2][z] : 1.0);
      const long long gz = static_cast<long long>(z) + zOffset;
      const bool wholeRow = inZone(1, static_cast<long long>(y)) || inZone(2, gz) || 2 * edge >= nx;
      for (std::size_t x = 0; x < nx; ++x)
      {
        if (!wholeRow && x == edge)
        {
          x = nx - edge; // the row's interior lies in no zone
          if (x >= nx)
            break;
        }
        const std::size_t i = x + nx * (y + v.Size[1] * z);
        const long long k[3] = { static_cast<long long>(x), static_cast<long long>(y), gz };
        double c = -1;
        for (int a = 0; a < 3; ++a)
        {
          const long long n = static_cast<long long>(size[a]);
          const long long d = std::min(k[a], n - 1 - k[a]);
          if (d >= zone[a] || !(norm[a] > 0))
            continue;
          if (c == -1)
            c = v.At(i) * syz * (v.Fraction[0] ? v.Fraction[0][x] : 1.0);
          const int b = a == 0 ? 1 : 0, cc = a == 2 ? 1 : 2;
          const double w = (1.0 - FaceTaper(k[a], n, zone[a])) / norm[a];
          const std::size_t at = base[2 * a + (k[a] == d ? 0 : 1)] + static_cast<std::size_t>(k[b]) +
            static_cast<std::size_t>(P[a][0]) * static_cast<std::size_t>(k[cc]);
          g[at] += w * c;
        }
      }
    }
  // Linear in the coefficients: distributed, the whole level's transforms are the sums of the
  // processes' (PowerOfReal sums them before the power).
  for (int f = 0; f < 6; ++f)
  {
    const int a = f / 2;
    const std::size_t m = static_cast<std::size_t>(P[a][0]) * P[a][1];
    const std::vector<double> t(g.begin() + base[f], g.begin() + base[f] + m);
    const std::size_t n[3] = { static_cast<std::size_t>(P[a][0]), static_cast<std::size_t>(P[a][1]), 1 };
    power[f] = PowerOfReal(t, n, pf, sum);
  }
}

double Periodic2D(const std::vector<float>& t, const std::array<int, 2>& P, double x, double y)
{
  int i0[2], i1[2];
  double f[2];
  const double nu[2] = { x, y };
  for (int a = 0; a < 2; ++a)
  {
    double u = nu[a] / (2 * Pi) * P[a];
    u -= P[a] * std::floor(u / P[a]);
    const int k = std::min(P[a] - 1, static_cast<int>(u));
    f[a] = u - k;
    i0[a] = k;
    i1[a] = k + 1 == P[a] ? 0 : k + 1;
  }
  const std::size_t sy = static_cast<std::size_t>(P[0]);
  auto at = [&](int u, int v) { return static_cast<double>(t[u + sy * v]); };
  return (at(i0[0], i0[1]) * (1 - f[0]) + at(i1[0], i0[1]) * f[0]) * (1 - f[1]) +
    (at(i0[0], i1[1]) * (1 - f[0]) + at(i1[0], i1[1]) * f[0]) * f[1];
}

PlaneNodes::PlaneNodes(const glm::dmat3& A, const ScreenFrame& frame)
{
  double len[3];
  for (int i = 0; i < 3; ++i)
  {
    this->Axes[i] = glm::dvec2(glm::dot(A[i], frame.X), glm::dot(A[i], frame.Y));
    len[i] = glm::length(this->Axes[i]);
  }
  std::sort(len, len + 3);
  const double amax = len[2];
  this->Second = len[1];
  if (!(this->Second > 1e-3 * amax) || !std::isfinite(amax))
    return; // a degenerate lattice: no nodes (errors 0, never used: the renderer refuses it)
  // The plane's spectrum is a product over the three axes: the two longest projected axes bound
  // the region where every factor is non-negligible (a short one only adds a slow factor).
  const double W = 6 * Pi / this->Second;
  this->Nodes = budget::Nodes(W, 0.4 / amax, 0.02 / amax, 2 * W / 100);
}
} // namespace budget

using namespace budget;

double ErrorModel::Tables::B2(double x) const
{
  x = std::fabs(x);
  if (x >= this->Range)
  {
    const double b = bspline::FourierTransform(this->Degree, x);
    return b * b;
  }
  const double t = x / this->Step;
  const std::size_t k = static_cast<std::size_t>(t);
  return this->Beta2[k] + (t - k) * (this->Beta2[k + 1] - this->Beta2[k]);
}

double ErrorModel::Tables::A(double x) const
{
  // 2 pi periodic and even: fold into [0, pi].
  x = std::fabs(Wrap(x));
  const double t = x / this->Step;
  const std::size_t k = std::min(this->Gram.size() - 2, static_cast<std::size_t>(t));
  return this->Gram[k] + (t - k) * (this->Gram[k + 1] - this->Gram[k]);
}

void ErrorModel::BuildFaceSheets(const std::vector<LevelView>& levels, const std::vector<long long>& zOffsets,
  const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf)
{
  const int L = static_cast<int>(levels.size());
  this->Faces.assign(L, FaceSheets());
  for (int j = 0; j < L; ++j)
  {
    for (int a = 0; a < 3; ++a)
      this->Faces[j].Zone[a] = std::min<int>(FaceZone, static_cast<int>(this->Sizes[j][a] / 4));
  }
  for (int j = 0; j < L; ++j)
  {
    FaceSheets& F = this->Faces[j];
    FaceSheetSpectra(levels[j], this->Sizes[j], zOffsets[j], F.Zone, sum, F.Power, F.P, pf);
    for (int a = 0; a < 3; ++a)
    {
      F.Both[a] = F.Power[2 * a];
      for (std::size_t k = 0; k < F.Both[a].size() && k < F.Power[2 * a + 1].size(); ++k)
        F.Both[a][k] += F.Power[2 * a + 1][k];
      const long long n = static_cast<long long>(this->Sizes[j][a]);
      F.Profile[a].assign(static_cast<std::size_t>(std::max(0, F.Zone[a])), 0.0);
      for (int d = 0; d < F.Zone[a]; ++d)
        for (int x = 0; x + d < F.Zone[a]; ++x)
          F.Profile[a][d] += (1.0 - FaceTaper(x, n, F.Zone[a])) * (1.0 - FaceTaper(x + d, n, F.Zone[a]));
    }
  }
}

void ErrorModel::BuildBands(const std::vector<LevelView>& levels, const std::vector<long long>& zOffsets,
  const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf)
{
  const int L = static_cast<int>(levels.size());
  {
    const int s = std::min(2, L - 1);
    // Distributed: slices are placed at their index in the whole level (z window of the plane
    // along x starts at the whole level's first slice).
    PowerSpectrum3D(levels[s], this->LowBand.Power, this->LowBand.P, sum ? &this->Sizes[s] : nullptr, zOffsets[s], sum, pf);
    this->LowBand.Log2 = this->Log2Step[s];
    // Every frequency exactly when level 0 fits 64^3 (block estimates of larger volumes leak the
    // low-frequency peak of a smooth object into the mid band through their windows, which
    // overstates its loss: the isotropic spectrum is used there instead).
    this->FullBand.Power.clear();
    if (this->Sizes[0][0] <= 64 && this->Sizes[0][1] <= 64 && this->Sizes[0][2] <= 64)
    {
      PowerSpectrum3D(levels[0], this->FullBand.Power, this->FullBand.P, sum ? &this->Sizes[0] : nullptr, zOffsets[0],
        sum, pf);
    }
  }
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  this->AxisLoss.assign(L, { { 0, 0, 0 } });
  RunParallel(pf, static_cast<std::size_t>(3 * L), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
    {
      const int j = static_cast<int>(i / 3), a = static_cast<int>(i % 3);
      if (j > 0)
      {
        const ScreenFrame f =
          FrameFromDirectionUp(glm::normalize(A0[a]), glm::normalize(A0[a == 1 ? 0 : 1]));
        this->AxisLoss[j][a] = this->SpectralLoss(j, f);
      }
    }
  });
}

double ErrorModel::SpectrumAt(const glm::dvec3& nu, const glm::dvec3* spread) const
{
  // |F0(nu)|^2 = |C0^(nu)|^2 |beta^(nu)|^2. Inside the band of the coarse level s (90 % of its
  // Nyquist per axis, nu wrapped to the principal period) |C0^(nu)|^2 ~= prod 4^l_a |C_s^(2^l nu)|^2
  // |beta^(2^l nu)|^2 / |beta^(nu)|^2 (level s reproduces level 0 there); elsewhere the isotropic
  // spectrum of level 0.
  double b0 = 1, r2 = 0;
  glm::dvec3 wrapped;
  bool inBand = !this->LowBand.Power.empty();
  for (int i = 0; i < 3; ++i)
  {
    b0 *= this->Table.B2(nu[i]);
    wrapped[i] = Wrap(nu[i]);
    r2 += wrapped[i] * wrapped[i];
    inBand = inBand && std::fabs(std::ldexp(wrapped[i], this->LowBand.Log2[i])) <= 0.9 * Pi;
  }
  if (inBand)
  {
    glm::dvec3 ns;
    double scale = 1;
    for (int i = 0; i < 3; ++i)
    {
      ns[i] = std::ldexp(wrapped[i], this->LowBand.Log2[i]);
      scale *= std::ldexp(1.0, 2 * this->LowBand.Log2[i]) * this->Table.B2(ns[i]) / this->Table.B2(wrapped[i]);
    }
    return b0 * scale * Periodic(this->LowBand.Power, this->LowBand.P, ns);
  }
  if (!this->FullBand.Power.empty())
  {
    return b0 * Periodic(this->FullBand.Power, this->FullBand.P, wrapped);
  }
  if (spread && !this->PlanePower.empty() && !this->PlanePower[0][0].empty())
  {
    return b0 * this->DirectionalPower(0, wrapped, *spread);
  }
  const std::vector<double>& R = this->Radial.at(0);
  const int bins = static_cast<int>(R.size());
  return b0 * (R[std::min(bins - 1, static_cast<int>(std::sqrt(r2) / (Pi * std::sqrt(2.0)) * bins))] +
                this->FaceSpectrum(0, wrapped));
}

double ErrorModel::FaceSpectrum(int j, const glm::dvec3& nu) const
{
  if (j < 0 || j >= static_cast<int>(this->Faces.size()))
  {
    return 0.0;
  }
  const FaceSheets& F = this->Faces[j];
  double s = 0;
  for (int a = 0; a < 3; ++a)
  {
    if (F.Power[2 * a].empty() || F.Zone[a] <= 0)
      continue;
    // Z(nu_a) = |sum_x (1 - W(x)) e^{-i nu_a x}|^2 over the zone (the other face alike), as the
    // cosine series of the weights' autocorrelation (cos(d nu) by the Chebyshev recurrence).
    const std::vector<double>& r = F.Profile[a];
    const double c1 = std::cos(nu[a]);
    double Z = r[0], cPrev = 1.0, cCur = c1;
    for (std::size_t d = 1; d < r.size(); ++d)
    {
      Z += 2 * r[d] * cCur;
      const double cNext = 2 * c1 * cCur - cPrev;
      cPrev = cCur;
      cCur = cNext;
    }
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    s += Z * Periodic2D(F.Both[a], F.P[a], nu[b], nu[c]);
  }
  return s;
}

double ErrorModel::DirectionalPower(int j, const glm::dvec3& wrapped, const glm::dvec3& spread) const
{
  // The 2D spectra of the coordinate plane nearest to nu (Fourier slice: the axis projection's
  // spectrum is the 3D one on that plane). A CT's in-plane axes are smooth at their voxel scale
  // where its slices are not; the radial average gave both the slices' high band.
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(wrapped[i]) < std::fabs(wrapped[k]))
      k = i;
  const int U = k == 0 ? 1 : 0, V = k == 2 ? 1 : 2;
  const double onPlane = Periodic2D(this->PlanePower[j][k], this->PlaneBins[j][k], wrapped[U], wrapped[V]);
  const double background = this->PlaneBackground[j][k].empty()
    ? onPlane
    : Periodic2D(this->PlaneBackground[j][k], this->PlaneBins[j][k], wrapped[U], wrapped[V]);
  // The sheet (|nu_k| < pi / N_k) averaged over the cell [nu_k - spread_k / 2, nu_k + spread_k / 2].
  const double half = Pi / static_cast<double>(std::max<std::size_t>(1, this->Sizes.at(j)[k]));
  double share = std::fabs(wrapped[k]) < half ? 1.0 : 0.0;
  if (spread[k] > 0)
  {
    const double lo = std::max(-half, wrapped[k] - 0.5 * spread[k]), hi = std::min(half, wrapped[k] + 0.5 * spread[k]);
    share = std::max(0.0, hi - lo) / spread[k];
  }
  return background * this->OffPlaneDecay(j, k, wrapped[k]) + std::max(0.0, onPlane - background) * share +
    this->FaceSpectrum(j, wrapped);
}

double ErrorModel::PlaneDensity(int j, const glm::dvec2* a, double wu, double wv, double du, double dv, glm::dvec3& nu) const
{
  double f = 1, r2 = 0;
  glm::dvec3 wrapped, spread;
  for (int i = 0; i < 3; ++i)
  {
    nu[i] = a[i].x * wu + a[i].y * wv;
    f *= this->Table.B2(nu[i]);
    wrapped[i] = Wrap(nu[i]);
    r2 += wrapped[i] * wrapped[i];
    spread[i] = std::fabs(a[i].x) * du + std::fabs(a[i].y) * dv; // the node's cell in nu_i
  }
  if (!(f > 1e-300))
  {
    return 0.0;
  }
  if (!this->PlanePower.at(j)[0].empty())
  {
    return f * this->DirectionalPower(j, wrapped, spread);
  }
  const std::vector<double>& R = this->Radial.at(j);
  const int bins = static_cast<int>(R.size());
  return f * (R[std::min(bins - 1, static_cast<int>(std::sqrt(r2) / (Pi * std::sqrt(2.0)) * bins))] +
               this->FaceSpectrum(j, wrapped));
}

double ErrorModel::OffPlaneDecay(int j, int a, double nu) const
{
  if (j < 0 || j >= static_cast<int>(this->AxisProfile.size()))
    return 1.0;
  const std::vector<double>& g = this->AxisProfile[j][a];
  if (g.size() < 2)
    return 1.0;
  const double P = 2.0 * static_cast<double>(g.size() - 1);
  const double N = static_cast<double>(this->Sizes.at(j)[a]);
  auto value = [&](double t) {
    t = std::min(t, static_cast<double>(g.size() - 1));
    const std::size_t k = std::min(g.size() - 2, static_cast<std::size_t>(t));
    return g[k] + (t - static_cast<double>(k)) * (g[k + 1] - g[k]);
  };
  const double reference = value(P / N), t = std::fabs(nu) / (2 * Pi) * P;
  if (!(reference > 0) || !(t > P / N))
    return 1.0;
  return value(t) / reference;
}

double ErrorModel::SpectralLoss(int j, const ScreenFrame& frame) const
{
  const glm::dmat3 A = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const std::array<int, 3>& l2 = this->Log2Step.at(j);
  const PlaneNodes plane(A, frame);
  const glm::dvec2* a = plane.Axes;
  if (plane.Nodes.empty())
  {
    return 0.0;
  }
  const Tables& T = this->Table;
  auto rho = [&](double x) { return T.B2(x) / T.A(x); };
  // In-band attenuation and the denominator, on the plane's nodes (fine near the origin).
  double num = 0, den = 0;
  for (const auto& nv : plane.Nodes)
    for (const auto& nu_ : plane.Nodes)
    {
      const double w = nu_.second * nv.second;
      glm::dvec3 nu0, spread;
      double keep = 1;
      for (int i = 0; i < 3; ++i)
      {
        nu0[i] = a[i].x * nu_.first + a[i].y * nv.first;
        spread[i] = std::fabs(a[i].x) * nu_.second + std::fabs(a[i].y) * nv.second;
        keep *= rho(std::ldexp(nu0[i], l2[i]));
      }
      const double s = this->SpectrumAt(nu0, &spread);
      num += (1 - keep) * (1 - keep) * s * w;
      den += s * w;
    }
  // The images of the input frequencies nu0 + p, p_i = 2 pi k_i / 2^l_i: on nodes centred on the
  // plane's point nearest to -p (where a narrow low-frequency peak of the input lands), out to
  // |2^l nu0| = 2.5 pi along the shortest projected axis.
  double amax = 0;
  int lmin = 64;
  glm::dmat2 MtM(0.0);
  for (int i = 0; i < 3; ++i)
  {
    amax = std::max(amax, glm::length(a[i]));
    MtM += glm::outerProduct(a[i], a[i]);
    lmin = std::min(lmin, l2[i]);
  }
  const double W = 2.5 * Pi / (std::ldexp(1.0, lmin) * plane.Second);
  const glm::dmat2 inv = glm::inverse(MtM);
  // k and -k contribute alike (|F0|^2 and every factor are even): half of {-1, 0, 1}^3 \ 0, doubled.
  for (int kz = 0; kz <= 1; ++kz)
    for (int ky = -1; ky <= 1; ++ky)
      for (int kx = -1; kx <= 1; ++kx)
      {
        if (kz == 0 && (ky < 0 || (ky == 0 && kx <= 0)))
          continue;
        const int k[3] = { kx, ky, kz };
        glm::dvec3 p;
        glm::dvec2 mtp(0.0);
        for (int i = 0; i < 3; ++i)
        {
          p[i] = 2 * Pi * k[i] / std::ldexp(1.0, l2[i]);
          mtp += a[i] * p[i];
        }
        glm::dvec2 c = -(inv * mtp);
        c = glm::clamp(c, glm::dvec2(-W), glm::dvec2(W));
        const auto nu_s = NodesAround(-W, W, c.x, 0.3 / amax, 0.03 / amax, 2 * W / 40);
        const auto nv_s = NodesAround(-W, W, c.y, 0.3 / amax, 0.03 / amax, 2 * W / 40);
        for (const auto& nv : nv_s)
          for (const auto& nu_ : nu_s)
          {
            glm::dvec3 nu0, spread;
            double f = 2 * nu_.second * nv.second;
            for (int i = 0; i < 3 && f > 1e-300; ++i)
            {
              nu0[i] = a[i].x * nu_.first + a[i].y * nv.first;
              spread[i] = std::fabs(a[i].x) * nu_.second + std::fabs(a[i].y) * nv.second;
              const double x = std::ldexp(nu0[i], l2[i]), A1 = T.A(x);
              f *= T.B2(x) * T.B2(x + 2 * Pi * k[i]) / (A1 * A1);
            }
            if (f > 1e-300)
              num += f * this->SpectrumAt(nu0 + p, &spread);
          }
      }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}
} // namespace wsplat
