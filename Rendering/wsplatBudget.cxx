// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBudget.h"

#include "wsplatBSpline.h"
#include "wsplatErrorModel.h"
#include "wsplatSliceGrid.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

namespace wsplat
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

/// A 2D spline on a lattice: values[u + Nu v] at lattice index (Fu + u, Fv + v).
struct Plane
{
  std::vector<double> Values;
  long long Nu = 0, Nv = 0, Fu = 0, Fv = 0;
};

/// The coefficients of `v` summed along axis a (domain shares included): the X-ray along that axis
/// up to the factor of the basis function's length.
Plane Project(const LevelView& v, int a)
{
  const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
  Plane p;
  p.Nu = static_cast<long long>(v.Size[U]);
  p.Nv = static_cast<long long>(v.Size[V]);
  p.Fu = v.First[U];
  p.Fv = v.First[V];
  p.Values.assign(static_cast<std::size_t>(p.Nu * p.Nv), 0.0);
  std::size_t i = 0;
  for (std::size_t z = 0; z < v.Size[2]; ++z)
    for (std::size_t y = 0; y < v.Size[1]; ++y)
    {
      const double syz = (v.Fraction[1] ? v.Fraction[1][y] : 1.0) * (v.Fraction[2] ? v.Fraction[2][z] : 1.0);
      for (std::size_t x = 0; x < v.Size[0]; ++x, ++i)
      {
        const double c = v.At(i) * syz * (v.Fraction[0] ? v.Fraction[0][x] : 1.0);
        const std::size_t k[3] = { x, y, z };
        p.Values[k[U] + static_cast<std::size_t>(p.Nu) * k[V]] += c;
      }
    }
  return p;
}

/// One two-scale refinement of a plane along u (axis 0) or v (axis 1): beta(x/2) = sum_k h_k beta(x - k).
Plane Refine(const Plane& in, int axis, int n)
{
  const std::vector<double> h = bspline::TwoScaleFilter(n);
  const int half = static_cast<int>(h.size() / 2);
  Plane out = in;
  const long long N = axis == 0 ? in.Nu : in.Nv, F = axis == 0 ? in.Fu : in.Fv;
  const long long M = 2 * (N - 1) + 2 * half + 1;
  if (axis == 0)
  {
    out.Nu = M;
    out.Fu = 2 * F - half;
  }
  else
  {
    out.Nv = M;
    out.Fv = 2 * F - half;
  }
  out.Values.assign(static_cast<std::size_t>(out.Nu * out.Nv), 0.0);
  for (long long v = 0; v < in.Nv; ++v)
    for (long long u = 0; u < in.Nu; ++u)
    {
      const double a = in.Values[static_cast<std::size_t>(u + in.Nu * v)];
      if (a == 0)
        continue;
      for (int k = 0; k <= 2 * half; ++k)
      {
        const long long uu = axis == 0 ? 2 * u + k : u, vv = axis == 1 ? 2 * v + k : v;
        out.Values[static_cast<std::size_t>(uu + out.Nu * vv)] += h[k] * a;
      }
    }
  return out;
}

/// ||sum q_k beta^n(x - k)||^2 on the unit lattice (Gram sequence b^{2n+1}).
double Energy(const Plane& p, int n)
{
  const std::vector<double> g = bspline::SampledKernel(2 * n + 1); // b^{2n+1}(k), k = -n..n
  double e = 0;
  for (long long v = 0; v < p.Nv; ++v)
    for (long long u = 0; u < p.Nu; ++u)
    {
      const double a = p.Values[static_cast<std::size_t>(u + p.Nu * v)];
      if (a == 0)
        continue;
      double s = 0;
      for (int dv = -n; dv <= n; ++dv)
      {
        const long long vv = v + dv;
        if (vv < 0 || vv >= p.Nv)
          continue;
        for (int du = -n; du <= n; ++du)
        {
          const long long uu = u + du;
          if (uu >= 0 && uu < p.Nu)
            s += g[du + n] * g[dv + n] * p.Values[static_cast<std::size_t>(uu + p.Nu * vv)];
        }
      }
      e += a * s;
    }
  return e;
}

/// a - b on the union of their lattice windows.
Plane Difference(const Plane& a, const Plane& b)
{
  Plane d;
  d.Fu = std::min(a.Fu, b.Fu);
  d.Fv = std::min(a.Fv, b.Fv);
  d.Nu = std::max(a.Fu + a.Nu, b.Fu + b.Nu) - d.Fu;
  d.Nv = std::max(a.Fv + a.Nv, b.Fv + b.Nv) - d.Fv;
  d.Values.assign(static_cast<std::size_t>(d.Nu * d.Nv), 0.0);
  auto add = [&](const Plane& p, double s) {
    for (long long v = 0; v < p.Nv; ++v)
      for (long long u = 0; u < p.Nu; ++u)
        d.Values[static_cast<std::size_t>((p.Fu - d.Fu + u) + d.Nu * (p.Fv - d.Fv + v))] +=
          s * p.Values[static_cast<std::size_t>(u + p.Nu * v)];
  };
  add(a, 1.0);
  add(b, -1.0);
  return d;
}

void FFT(std::vector<std::complex<double>>& x)
{
  const std::size_t n = x.size();
  for (std::size_t i = 1, j = 0; i < n; ++i)
  {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1)
      j ^= bit;
    j ^= bit;
    if (i < j)
      std::swap(x[i], x[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1)
  {
    const std::complex<double> w(std::cos(-2 * Pi / len), std::sin(-2 * Pi / len));
    for (std::size_t i = 0; i < n; i += len)
    {
      std::complex<double> wk(1.0);
      for (std::size_t k = 0; k < len / 2; ++k)
      {
        const std::complex<double> a = x[i + k], b = x[i + k + len / 2] * wk;
        x[i + k] = a + b;
        x[i + k + len / 2] = a - b;
        wk *= w;
      }
    }
  }
}

/// Add the power spectrum of a plane's coefficients to radial bins of |xi| in [0, pi sqrt 2].
void AddSpectrum(const Plane& p, std::vector<double>& power, std::vector<double>& count)
{
  // Zero padding to twice the plane (up to 1024) for a finer spectral sampling; never cropped.
  const std::size_t N = static_cast<std::size_t>(std::max(p.Nu, p.Nv));
  std::size_t P = 16;
  while (P < N || (P < 2 * N && P < 1024))
    P <<= 1;
  const std::size_t Nu = static_cast<std::size_t>(p.Nu), Nv = static_cast<std::size_t>(p.Nv);
  std::vector<std::complex<double>> g(P * P, 0.0), line(P);
  for (std::size_t v = 0; v < Nv; ++v)
    for (std::size_t u = 0; u < Nu; ++u)
      g[u + P * v] = p.Values[u + static_cast<std::size_t>(p.Nu) * v];
  for (std::size_t v = 0; v < P; ++v)
  {
    std::copy(g.begin() + v * P, g.begin() + (v + 1) * P, line.begin());
    FFT(line);
    std::copy(line.begin(), line.end(), g.begin() + v * P);
  }
  for (std::size_t u = 0; u < P; ++u)
  {
    for (std::size_t v = 0; v < P; ++v)
      line[v] = g[u + P * v];
    FFT(line);
    for (std::size_t v = 0; v < P; ++v)
      g[u + P * v] = line[v];
  }
  const double rmax = Pi * std::sqrt(2.0);
  for (std::size_t v = 0; v < P; ++v)
    for (std::size_t u = 0; u < P; ++u)
    {
      const double xu = 2 * Pi * (u < P / 2 ? double(u) : double(u) - P) / P;
      const double xv = 2 * Pi * (v < P / 2 ? double(v) : double(v) - P) / P;
      const double r = std::sqrt(xu * xu + xv * xv);
      // Wedges around the plane's axes left out: the faces of the box (and any plane of the data
      // normal to a lattice axis) put their energy on the frequency axes, which a generic view's
      // plane does not contain.
      if (r > 0 && std::min(std::fabs(xu), std::fabs(xv)) < 0.15 * r)
        continue;
      const int b = std::min(ErrorModel::Bins - 1, static_cast<int>(r / rmax * ErrorModel::Bins));
      power[b] += std::norm(g[u + P * v]);
      count[b] += 1;
    }
}

/// Eq. (11) in tensor form for a 2D grid: 1 - prod_a (1 - E(xi_a)), E the 1D kernel of eq. (11).
double GridKernel(int ng, double x0, double x1)
{
  return 1.0 - (1.0 - error::Kernel(ng, x0)) * (1.0 - error::Kernel(ng, x1));
}

double Wrap(double x)
{
  return x - 2 * Pi * std::floor((x + Pi) / (2 * Pi));
}
/// Midpoint nodes (w, weight) on [-W, W]: steps of `fine` for |w| < near, `coarse` beyond, so that
/// the narrow low-frequency peak of a large object is resolved.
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
/// Quadrature of the view's plane in frequency: nu = A^T w for w = wu X + wv Y, nu_i = a_i . (wu, wv)
/// with a_i the projected lattice axes; midpoint nodes per axis out to where the second longest
/// projected axis reaches 6 pi (every factor of the splat spectrum decays), 0.02 rad of nu up to |nu| = 0.4,
/// where a large object's spectrum peaks narrowly.
struct PlaneNodes
{
  glm::dvec2 Axes[3];
  double Second = 0; ///< the second longest projected axis
  std::vector<std::pair<double, double>> Nodes;
  PlaneNodes(const glm::dmat3& A, const ScreenFrame& frame)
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
    this->Nodes = wsplat::Nodes(W, 0.4 / amax, 0.02 / amax, 2 * W / 100);
  }
};
/// |C^(nu)|^2 |beta^(nu)|^2 at nu = A^T w (the isotropic spectrum R of a level's coefficients in
/// bins of |nu mod 2 pi| over [0, pi sqrt 2], the B-spline's spectrum exact); nu is returned too.
double Density(const glm::dvec2* a, double wu, double wv, int degree, const std::vector<double>& R, glm::dvec3& nu)
{
  double f = 1, r2 = 0;
  for (int i = 0; i < 3; ++i)
  {
    nu[i] = a[i].x * wu + a[i].y * wv;
    const double b = bspline::FourierTransform(degree, nu[i]);
    f *= b * b;
    const double wr = Wrap(nu[i]);
    r2 += wr * wr;
  }
  const int bins = static_cast<int>(R.size());
  return f * R[std::min(bins - 1, static_cast<int>(std::sqrt(r2) / (Pi * std::sqrt(2.0)) * bins))];
}

/// Midpoint nodes on [lo, hi]: steps of `fine` within `near` of c, `coarse` elsewhere.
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

void FFT3D(std::vector<std::complex<double>>& g, const std::size_t n[3]);

/// The 3D power spectrum of a level's coefficients (domain shares included) on a periodic table
/// of P_a = a power of two >= the size (doubled once when below twice the size and 64).
void PowerSpectrum3D(const LevelView& v, std::vector<float>& power, std::array<int, 3>& P)
{
  for (int a = 0; a < 3; ++a)
  {
    int n = 16;
    while (n < static_cast<int>(v.Size[a]))
      n <<= 1;
    if (n < 2 * static_cast<int>(v.Size[a]) && 2 * n <= 64)
      n <<= 1;
    P[a] = n;
  }
  const std::size_t nx = P[0], ny = P[1], nz = P[2];
  std::vector<std::complex<double>> g(nx * ny * nz, 0.0);
  std::size_t i = 0;
  for (std::size_t z = 0; z < v.Size[2]; ++z)
    for (std::size_t y = 0; y < v.Size[1]; ++y)
    {
      const double syz = (v.Fraction[1] ? v.Fraction[1][y] : 1.0) * (v.Fraction[2] ? v.Fraction[2][z] : 1.0);
      for (std::size_t x = 0; x < v.Size[0]; ++x, ++i)
        g[x + nx * (y + ny * z)] = v.At(i) * syz * (v.Fraction[0] ? v.Fraction[0][x] : 1.0);
    }
  const std::size_t n[3] = { nx, ny, nz };
  FFT3D(g, n);
  power.resize(g.size());
  for (std::size_t k = 0; k < g.size(); ++k)
    power[k] = static_cast<float>(std::norm(g[k]));
}

/// In-place 3D FFT of an nx x ny x nz array (powers of two).
void FFT3D(std::vector<std::complex<double>>& g, const std::size_t n[3])
{
  const std::size_t stride[3] = { 1, n[0], n[0] * n[1] };
  for (int a = 0; a < 3; ++a)
  {
    std::vector<std::complex<double>> line(n[a]);
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    for (std::size_t ic = 0; ic < n[c]; ++ic)
      for (std::size_t ib = 0; ib < n[b]; ++ib)
      {
        const std::size_t base = ib * stride[b] + ic * stride[c];
        for (std::size_t k = 0; k < n[a]; ++k)
          line[k] = g[base + k * stride[a]];
        FFT(line);
        for (std::size_t k = 0; k < n[a]; ++k)
          g[base + k * stride[a]] = line[k];
      }
  }
}

/// Periodic trilinear interpolation of a P[0] x P[1] x P[2] table at frequency nu (period 2 pi).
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
} // namespace

void ErrorModel::Build(const std::vector<LevelView>& levels, const VolumeGeometry& geometry, int splatDegree,
  const ParallelFor& pf)
{
  if (levels.empty())
  {
    throw std::invalid_argument("error model: no levels");
  }
  this->Geometry = geometry;
  this->Degree = splatDegree;
  if (this->Table.Degree != splatDegree)
  {
    this->Table.Degree = splatDegree;
    this->Table.Step = 1e-3;
    this->Table.Range = 16 * Pi;
    const std::size_t n = static_cast<std::size_t>(this->Table.Range / this->Table.Step) + 2;
    this->Table.Beta2.resize(n);
    for (std::size_t k = 0; k < n; ++k)
    {
      const double b = bspline::FourierTransform(splatDegree, k * this->Table.Step);
      this->Table.Beta2[k] = b * b;
    }
    const std::size_t m = static_cast<std::size_t>(Pi / this->Table.Step) + 2;
    this->Table.Gram.resize(m);
    for (std::size_t k = 0; k < m; ++k)
      this->Table.Gram[k] = bspline::SampledKernelFourier(2 * splatDegree + 1, k * this->Table.Step);
  }
  const int L = static_cast<int>(levels.size());
  this->Axis.assign(L, PerAxis());
  this->Radial.assign(L, std::vector<double>(Bins, 0.0));
  this->Log2Step.resize(L);
  this->Sizes.resize(L);
  std::vector<std::array<Plane, 3>> planes(L);
  RunParallel(pf, static_cast<std::size_t>(3 * L), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
    {
      planes[i / 3][i % 3] = Project(levels[i / 3], static_cast<int>(i % 3));
    }
  });
  for (int j = 0; j < L; ++j)
  {
    this->Log2Step[j] = levels[j].Log2Step;
    this->Sizes[j] = levels[j].Size;
  }
  RunParallel(pf, static_cast<std::size_t>(3 * L), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i)
    {
      const int j = static_cast<int>(i / 3), a = static_cast<int>(i % 3);
      const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
      // World units: X-ray values scale with the basis function's length along a (2^j s_a), areas
      // of level-0 cells with s_u s_v.
      const double sa = geometry.Spacing[a], area = geometry.Spacing[U] * geometry.Spacing[V];
      Plane r = planes[j][a];
      for (double& x : r.Values)
        x *= std::ldexp(sa, levels[j].Log2Step[a]);
      for (int k = 0; k < levels[j].Log2Step[U]; ++k)
        r = Refine(r, 0, splatDegree);
      for (int k = 0; k < levels[j].Log2Step[V]; ++k)
        r = Refine(r, 1, splatDegree);
      Plane p0 = planes[0][a];
      for (double& x : p0.Values)
        x *= std::ldexp(sa, levels[0].Log2Step[a]);
      this->Axis[j].Energy0[a] = area * Energy(p0, splatDegree);
      this->Axis[j].EnergyDiff[a] = j == 0 ? 0.0 : area * Energy(Difference(p0, r), splatDegree);
    }
  });
  RunParallel(pf, static_cast<std::size_t>(L), [&](std::size_t b, std::size_t e) {
    for (std::size_t j = b; j < e; ++j)
    {
      std::vector<double> power(Bins, 0.0), count(Bins, 0.0);
      for (int a = 0; a < 3; ++a)
        AddSpectrum(planes[j][a], power, count);
      double last = 0;
      for (int k = 0; k < Bins; ++k)
      {
        last = count[k] > 0 ? power[k] / count[k] : last;
        this->Radial[j][k] = last;
      }
    }
  });
  // The low band of the level-0 spectrum in 3D, from the 3D FFT of level 2 (or the coarsest).
  {
    const int s = std::min(2, L - 1);
    PowerSpectrum3D(levels[s], this->LowBand.Power, this->LowBand.P);
    this->LowBand.Log2 = levels[s].Log2Step;
    // Every frequency exactly when level 0 fits 64^3 (block estimates of larger volumes leak the
    // low-frequency peak of a smooth object into the mid band through their windows, which
    // overstates its loss: the isotropic spectrum is used there instead).
    this->FullBand.Power.clear();
    if (levels[0].Size[0] <= 64 && levels[0].Size[1] <= 64 && levels[0].Size[2] <= 64)
    {
      PowerSpectrum3D(levels[0], this->FullBand.Power, this->FullBand.P);
    }
  }
  // The spectral loss of the axis views, the denominator of every view's truncation ratio.
  const glm::dmat3 A0 = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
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

double ErrorModel::AxisTruncation(int j, int a) const
{
  const PerAxis& p = this->Axis.at(j);
  return p.Energy0[a] > 0 ? std::sqrt(std::max(0.0, p.EnergyDiff[a] / p.Energy0[a])) : 0.0;
}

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

double ErrorModel::SpectrumAt(const glm::dvec3& nu) const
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
  const std::vector<double>& R = this->Radial.at(0);
  const int bins = static_cast<int>(R.size());
  return b0 * R[std::min(bins - 1, static_cast<int>(std::sqrt(r2) / (Pi * std::sqrt(2.0)) * bins))];
}

double ErrorModel::SpectralLoss(int j, const ScreenFrame& frame) const
{
  const glm::dmat3 A = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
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
      glm::dvec3 nu0;
      double keep = 1;
      for (int i = 0; i < 3; ++i)
      {
        nu0[i] = a[i].x * nu_.first + a[i].y * nv.first;
        keep *= rho(std::ldexp(nu0[i], l2[i]));
      }
      const double s = this->SpectrumAt(nu0);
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
            glm::dvec3 nu0;
            double f = 2 * nu_.second * nv.second;
            for (int i = 0; i < 3 && f > 1e-300; ++i)
            {
              nu0[i] = a[i].x * nu_.first + a[i].y * nv.first;
              const double x = std::ldexp(nu0[i], l2[i]), A1 = T.A(x);
              f *= T.B2(x) * T.B2(x + 2 * Pi * k[i]) / (A1 * A1);
            }
            if (f > 1e-300)
              num += f * this->SpectrumAt(nu0 + p);
          }
      }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double ErrorModel::Truncation(int j, const ScreenFrame& frame) const
{
  if (j <= 0)
  {
    return 0.0;
  }
  // The exact axis values, carried to the view by the spectral model's ratio of the view to the
  // axes (the direction dependence; the exact values set the scale).
  const double axes = this->Truncation(j, frame.Direction);
  const glm::dvec3 w = this->LatticeDirection(frame.Direction);
  double sum = 0;
  for (int a = 0; a < 3; ++a)
  {
    sum += w[a] * w[a] * this->AxisLoss.at(j)[a];
  }
  const double view = this->SpectralLoss(j, frame);
  return sum > 0 ? std::min(1.0, axes * view / sum) : axes;
}

glm::dvec3 ErrorModel::LatticeDirection(const glm::dvec3& t) const
{
  // The direction in units of the lattice axes: components along the (unit) axes, normalised.
  const glm::dmat3 A = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  glm::dvec3 w = glm::inverse(A) * t;
  for (int a = 0; a < 3; ++a)
    w[a] *= glm::length(A[a]);
  return glm::normalize(w);
}

double ErrorModel::Truncation(int j, const glm::dvec3& t) const
{
  if (j <= 0)
  {
    return 0.0;
  }
  const glm::dvec3 w = this->LatticeDirection(t); // weights t_a^2
  const PerAxis& p = this->Axis.at(j);
  double num = 0, den = 0;
  for (int a = 0; a < 3; ++a)
  {
    num += w[a] * w[a] * p.EnergyDiff[a];
    den += w[a] * w[a] * p.Energy0[a];
  }
  return den > 0 ? std::min(1.0, std::sqrt(num / den)) : 0.0;
}

std::vector<double> ErrorModel::GridErrors(int j, const ScreenFrame& frame, int ng, const std::vector<double>& steps,
  bool sliceGrid) const
{
  const glm::dmat3 A = SplatRenderer::LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  const PlaneNodes plane(A, frame);
  const glm::dvec2* a = plane.Axes;
  const std::vector<std::pair<double, double>>& nodes = plane.Nodes;
  const std::vector<double>& R = this->Radial.at(j);
  struct Point
  {
    double Wu, Wv, F;
  };
  std::vector<Point> points;
  points.reserve(nodes.size() * nodes.size());
  double den = 0;
  for (const auto& nv : nodes)
  {
    for (const auto& nu_ : nodes)
    {
      glm::dvec3 nu;
      const double f = nu_.second * nv.second * Density(a, nu_.first, nv.first, this->Degree, R, nu);
      if (f > 1e-300)
      {
        points.push_back({ nu_.first, nv.first, f });
        den += f;
      }
    }
  }
  std::vector<double> out;
  for (double step : steps)
  {
    const double Hw = step * std::ldexp(1.0, j) * sMin;
    glm::dmat2 B(Hw, 0.0, 0.0, Hw); // grid basis: screen offsets of one grid step per grid axis
    if (sliceGrid)
    {
      std::array<double, 3> targets;
      for (int i = 0; i < 3; ++i)
        targets[i] = Hw / glm::length(A[i]);
      SliceGrid g;
      if (MakeSliceGrid(A, glm::dvec3(0.0), frame, targets, g))
        B = g.Basis;
    }
    double num = 0;
    for (const Point& p : points)
    {
      const double x0 = B[0][0] * p.Wu + B[0][1] * p.Wv, x1 = B[1][0] * p.Wu + B[1][1] * p.Wv; // B^T w
      num += GridKernel(ng, x0, x1) * p.F;
    }
    out.push_back(den > 0 ? std::sqrt(num / den) : 0.0);
  }
  return out;
}

double ErrorModel::GridError(int j, const ScreenFrame& frame, int ng, double step, bool sliceGrid) const
{
  return this->GridErrors(j, frame, ng, { step }, sliceGrid)[0];
}

double ErrorModel::Predict(int j, const ScreenFrame& frame, int ng, double step, bool sliceGrid) const
{
  const double t = this->Truncation(j, frame), g = this->GridError(j, frame, ng, step, sliceGrid);
  return std::sqrt(t * t + g * g + RoundingFloor * RoundingFloor);
}

double ErrorModel::Cost(int j, const Screen& screen, double step) const
{
  const glm::dmat3 A = SplatRenderer::LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  const double Hw = step * std::ldexp(1.0, j) * sMin;
  const std::array<std::size_t, 3>& n = this->Sizes.at(j);
  double eu = 0, ev = 0, slices = 0, best = -1;
  for (int i = 0; i < 3; ++i)
  {
    eu += (n[i] + this->Degree + 1.0) * std::fabs(glm::dot(A[i], screen.Frame.X));
    ev += (n[i] + this->Degree + 1.0) * std::fabs(glm::dot(A[i], screen.Frame.Y));
    const double along = std::fabs(glm::dot(glm::normalize(A[i]), screen.Frame.Direction));
    if (along > best)
    {
      best = along;
      slices = static_cast<double>(n[i]);
    }
  }
  eu = std::min(eu, screen.Width * screen.Pixel);
  ev = std::min(ev, screen.Height * screen.Pixel);
  const double nodes = (eu / Hw + 12) * (ev / Hw + 12);
  // Steps P / M with P > 1 split every slice into P^2 classes of coefficients (wsplatSliceGrid.h).
  RationalStep r;
  const int P = SnapStep(step, r) ? r.P : 1;
  return FrameCost(static_cast<double>(n[0]) * n[1] * n[2], slices, step, nodes,
    static_cast<double>(screen.Width) * screen.Height, P);
}

double FrameCost(double coefficients, double slices, double step, double nodes, double pixels, int classes)
{
  // Measured (docs/budget.md, "Cost"): 4.7 ns a splat at h >= 1, growing like h^-1.1 below and by
  // 1 + 0.1 (P^2 - 1) for steps P / M; 8 us a slice (the same growth); 14 ns a grid node (Gram
  // filter, display); 6.5 ns a pixel; 0.5 ms set-up.
  const double finer = (step < 1 ? std::pow(1.0 / step, 1.1) : 1.0) * (1.0 + 0.1 * (classes * classes - 1));
  return 4.7e-9 * coefficients * finer + 8e-6 * slices * finer + 14e-9 * nodes + 6.5e-9 * pixels + 5e-4 * finer;
}

namespace
{
FrameChoice Choose(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  const std::vector<double>& steps, const ParallelFor& pf)
{
  minLevel = std::max(0, std::min(minLevel, model.Levels() - 1));
  maxLevel = std::max(minLevel, std::min(maxLevel, model.Levels() - 1));
  // Every (level, h) modelled, the levels side by side.
  const std::size_t levels = static_cast<std::size_t>(maxLevel - minLevel + 1);
  std::vector<FrameChoice> all(levels * steps.size());
  RunParallel(pf, levels, [&](std::size_t b, std::size_t e) {
    for (std::size_t l = b; l < e; ++l)
    {
      const int j = minLevel + static_cast<int>(l);
      const double t = model.Truncation(j, screen.Frame);
      const std::vector<double> g = model.GridErrors(j, screen.Frame, ng, steps, true);
      for (std::size_t k = 0; k < steps.size(); ++k)
      {
        FrameChoice& c = all[l * steps.size() + k];
        c.Level = j;
        c.Step = steps[k];
        c.PredictedError = std::sqrt(t * t + g[k] * g[k] + ErrorModel::RoundingFloor * ErrorModel::RoundingFloor);
        c.Cost = model.Cost(j, screen, steps[k]);
      }
    }
  });
  FrameChoice best, accurate;
  best.Cost = std::numeric_limits<double>::infinity();
  accurate.PredictedError = std::numeric_limits<double>::infinity();
  for (const FrameChoice& c : all)
  {
    if (c.PredictedError <= budget && c.Cost < best.Cost)
      best = c;
    if (c.PredictedError < accurate.PredictedError)
      accurate = c;
  }
  if (std::isfinite(best.Cost))
  {
    return best;
  }
  // The budget cannot be met at or above minLevel (a zoomed-out screen): the cheapest frame within
  // sqrt 2 of the most accurate one, not the most accurate at any cost.
  best = accurate;
  for (const FrameChoice& c : all)
  {
    if (c.PredictedError <= std::sqrt(2.0) * accurate.PredictedError && c.Cost < best.Cost)
      best = c;
  }
  return best;
}
} // namespace

FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  const ParallelFor& pf)
{
  // Steps P / M with both P > 1 and M > 1 (2/3, 3/4, 4/3, 3/2) are left out: measured, each is
  // slower than the next finer of 1/2 and 1, which is also more accurate (docs/budget.md).
  return Choose(model, screen, ng, minLevel, maxLevel, budget, { 0.25, 1.0 / 3, 0.5, 1.0, 2.0 }, pf);
}

FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  double step, const ParallelFor& pf)
{
  return Choose(model, screen, ng, minLevel, maxLevel, budget, { step }, pf);
}
} // namespace wsplat
