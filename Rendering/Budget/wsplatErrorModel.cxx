// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatErrorModel.h"
#include "wsplatErrorModelSpectra.h"

#include "wsplatBSpline.h"
#include "wsplatApproximationError.h"
#include "wsplatPerspective.h"
#include "wsplatSliceGrid.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>

namespace wsplat
{
using namespace budget;
namespace
{

/// A 2D spline on a lattice: values[u + Nu v] at lattice index (Fu + u, Fv + v).
struct Plane
{
  std::vector<double> Values;
  long long Nu = 0, Nv = 0, Fu = 0, Fv = 0;
};

/**
 * The coefficients of `v` summed along each axis a (domain shares included), in one pass: the
 * X-rays along the axes up to the factor of the basis function's length. Plane a spans the axes
 * (U, V) = (1, 2), (0, 2), (0, 1). With `modulated`, also the sums weighted by cos and sin of
 * delta[a] k_a (k_a the lattice index along a): modulated[2 a] and [2 a + 1], whose 2D spectra
 * add to the 3D spectrum at nu_a = +-delta[a] (PlaneBackground). Blocks of rows run in parallel;
 * the sums along y are added block by block in a fixed order, so the result does not depend on
 * the thread count.
 */
std::array<Plane, 3> ProjectAlongAxes(const LevelView& v, const ParallelFor& pf,
  const std::array<double, 3>& delta = { { 0, 0, 0 } }, std::array<Plane, 6>* modulated = nullptr)
{
  const std::size_t nx = v.Size[0], ny = v.Size[1], nz = v.Size[2];
  std::array<Plane, 3> p;
  for (int a = 0; a < 3; ++a)
  {
    const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
    p[a].Nu = static_cast<long long>(v.Size[U]);
    p[a].Nv = static_cast<long long>(v.Size[V]);
    p[a].Fu = v.First[U];
    p[a].Fv = v.First[V];
    p[a].Values.assign(v.Size[U] * v.Size[V], 0.0);
    if (modulated)
    {
      (*modulated)[2 * a] = p[a];
      (*modulated)[2 * a + 1] = p[a];
    }
  }
  // cos and sin of delta[a] k along each axis (the global lattice index: a distributed piece's
  // phases agree with the whole volume's).
  std::array<std::vector<double>, 3> cosine, sine;
  for (int a = 0; modulated && a < 3; ++a)
  {
    cosine[a].resize(v.Size[a]);
    sine[a].resize(v.Size[a]);
    for (std::size_t k = 0; k < v.Size[a]; ++k)
    {
      const double t = delta[a] * static_cast<double>(v.First[a] + static_cast<long long>(k));
      cosine[a][k] = std::cos(t);
      sine[a][k] = std::sin(t);
    }
  }
  // Blocks of rows y (fixed, whatever the thread count): each writes its own rows of the sums
  // along z (p[2]) and along x (p[0]) and its own copy of the sums along y (p[1], x by z), added
  // block by block in order. Within a block, slice by slice: the block's rows of the z sums stay
  // in cache.
  const std::size_t blocks = std::min<std::size_t>(ny, 8);
  const std::size_t copies = modulated ? 3 : 1;
  std::vector<std::vector<double>> alongY(blocks * copies);
  RunParallel(pf, blocks, [&](std::size_t b0, std::size_t b1) {
    std::vector<double> row(nx);
    for (std::size_t b = b0; b < b1; ++b)
    {
      for (std::size_t c = 0; c < copies; ++c)
        alongY[copies * b + c].assign(nx * nz, 0.0);
      const std::size_t y0 = ny * b / blocks, y1 = ny * (b + 1) / blocks;
      for (std::size_t z = 0; z < nz; ++z)
      {
        const double sz = v.Fraction[2] ? v.Fraction[2][z] : 1.0;
        double* xz = alongY[copies * b].data() + nx * z;
        for (std::size_t y = y0; y < y1; ++y)
        {
          const double syz = sz * (v.Fraction[1] ? v.Fraction[1][y] : 1.0);
          const std::size_t i = nx * (y + ny * z);
          if (v.Float)
            for (std::size_t x = 0; x < nx; ++x)
              row[x] = static_cast<double>(v.Float[i + x]) * syz;
          else
            for (std::size_t x = 0; x < nx; ++x)
              row[x] = v.Double[i + x] * syz;
          if (v.Fraction[0])
            for (std::size_t x = 0; x < nx; ++x)
              row[x] *= v.Fraction[0][x];
          double sum = 0;
          double* xyRow = p[2].Values.data() + nx * y;
          for (std::size_t x = 0; x < nx; ++x)
          {
            sum += row[x];
            xz[x] += row[x];
            xyRow[x] += row[x];
          }
          p[0].Values[y + ny * z] = sum;
          if (!modulated)
            continue;
          // The modulated sums: along x with the row's own phases, along y and z with one weight
          // per row.
          double sc = 0, ss = 0;
          const double* cx = cosine[0].data();
          const double* sx = sine[0].data();
          for (std::size_t x = 0; x < nx; ++x)
          {
            sc += row[x] * cx[x];
            ss += row[x] * sx[x];
          }
          (*modulated)[0].Values[y + ny * z] = sc;
          (*modulated)[1].Values[y + ny * z] = ss;
          const double cy = cosine[1][y], sy = sine[1][y], cz = cosine[2][z], sZ = sine[2][z];
          double* xzCos = alongY[copies * b + 1].data() + nx * z;
          double* xzSin = alongY[copies * b + 2].data() + nx * z;
          double* cRow = (*modulated)[4].Values.data() + nx * y;
          double* sRow = (*modulated)[5].Values.data() + nx * y;
          for (std::size_t x = 0; x < nx; ++x)
          {
            xzCos[x] += row[x] * cy;
            xzSin[x] += row[x] * sy;
            cRow[x] += row[x] * cz;
            sRow[x] += row[x] * sZ;
          }
        }
      }
    }
  });
  for (std::size_t b = 0; b < blocks; ++b)
  {
    for (std::size_t k = 0; k < nx * nz; ++k)
      p[1].Values[k] += alongY[copies * b][k];
    if (modulated)
      for (std::size_t k = 0; k < nx * nz; ++k)
      {
        (*modulated)[2].Values[k] += alongY[copies * b + 1][k];
        (*modulated)[3].Values[k] += alongY[copies * b + 2][k];
      }
  }
  return p;
}

/**
 * Every level's ProjectAlongAxes with its modulated sums at delta_a = 2 pi / N_a, N_a the whole
 * level's extent along a (distributed, `min` set: agreed over the processes).
 */
void ProjectLevels(const std::vector<LevelView>& levels, const std::function<void(std::vector<double>&)>* min,
  const ParallelFor& pf, std::vector<std::array<Plane, 3>>& planes, std::vector<std::array<Plane, 6>>& modulated)
{
  const int L = static_cast<int>(levels.size());
  // The whole levels' extents along each axis (a distributed piece holds a part of them): the
  // planes' background is the 3D spectrum at nu_a = 2 pi / N_a, the first zero of the box's
  // transform, where a structure that runs through the box along a has none (PlaneBackground).
  std::vector<double> extent(static_cast<std::size_t>(6 * L));
  for (int j = 0; j < L; ++j)
  {
    const bool none = levels[j].Size[0] * levels[j].Size[1] * levels[j].Size[2] == 0;
    for (int a = 0; a < 3; ++a)
    {
      extent[6 * j + 2 * a] = none ? 1e300 : static_cast<double>(levels[j].First[a]);
      extent[6 * j + 2 * a + 1] = none ? 1e300 : -static_cast<double>(levels[j].First[a] + static_cast<long long>(levels[j].Size[a]));
    }
  }
  if (min)
    (*min)(extent);
  planes.assign(L, {});
  modulated.assign(L, {});
  for (int j = 0; j < L; ++j)
  {
    std::array<double, 3> delta{ { 0, 0, 0 } };
    for (int a = 0; a < 3; ++a)
    {
      const double n = -extent[6 * j + 2 * a + 1] - extent[6 * j + 2 * a];
      delta[a] = n > 0 && n < 1e299 ? 2 * Pi / n : 0.0;
    }
    planes[j] = ProjectAlongAxes(levels[j], pf, delta, &modulated[j]);
  }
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

/// ||sum q_k beta^n(x - k)||^2 on the unit lattice: q^T (G x G) q with the Gram sequence
/// b^{2n+1}, applied along u and then along v.
double Energy(const Plane& p, int n)
{
  const std::vector<double> g = bspline::SampledKernel(2 * n + 1); // b^{2n+1}(k), k = -n..n
  const long long Nu = p.Nu, Nv = p.Nv;
  std::vector<double> alongU(p.Values.size(), 0.0);
  for (long long v = 0; v < Nv; ++v)
  {
    const double* row = p.Values.data() + Nu * v;
    double* out = alongU.data() + Nu * v;
    for (long long u = 0; u < Nu; ++u)
    {
      double s = 0;
      for (long long uu = std::max(0LL, u - n); uu <= std::min(Nu - 1, u + n); ++uu)
        s += g[static_cast<std::size_t>(uu - u + n)] * row[uu];
      out[u] = s;
    }
  }
  double e = 0;
  for (long long v = 0; v < Nv; ++v)
  {
    const double* row = p.Values.data() + Nu * v;
    for (long long u = 0; u < Nu; ++u)
    {
      if (row[u] == 0)
        continue;
      double s = 0;
      for (long long vv = std::max(0LL, v - n); vv <= std::min(Nv - 1, v + n); ++vv)
        s += g[static_cast<std::size_t>(vv - v + n)] * alongU[static_cast<std::size_t>(u + Nu * vv)];
      e += row[u] * s;
    }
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


/// Add the power spectrum of a plane's coefficients to radial bins of |xi| in [0, pi sqrt 2].
void AddSpectrum(const Plane& p, std::vector<double>& power, std::vector<double>& count, int zoneU, int zoneV,
  const ParallelFor& pf, std::vector<float>* table, std::array<int, 2>* bins)
{
  // Zero padding to twice a plane below 256 for a finer spectral sampling; never cropped (a
  // larger plane has more frequencies than the radial bins need: a 512^2 CT slice gives 2700 a bin).
  const std::size_t N = static_cast<std::size_t>(std::max(p.Nu, p.Nv));
  std::size_t P = 16;
  while (P < N || (P < 2 * N && P < 256))
    P <<= 1;
  const std::size_t Nu = static_cast<std::size_t>(p.Nu), Nv = static_cast<std::size_t>(p.Nv);
  std::vector<double> x(P * P, 0.0);
  // Tapered next to the faces (FaceTaper): the data's jumps there are the face sheets'
  // (ErrorModel::FaceSpectrum), which lie on the planes and lines of frequency normal to the faces.
  for (std::size_t v = 0; v < Nv; ++v)
    for (std::size_t u = 0; u < Nu; ++u)
      x[u + P * v] = p.Values[u + static_cast<std::size_t>(p.Nu) * v] *
        FaceTaper(static_cast<long long>(u), p.Nu, zoneU) * FaceTaper(static_cast<long long>(v), p.Nv, zoneV);
  const std::size_t n[3] = { P, P, 1 };
  const std::vector<float> g = PowerOfReal(x, n, pf);
  if (table)
  {
    const std::size_t B = std::min<std::size_t>(P, 64), k = P / B;
    table->assign(B * B, 0.0f);
    for (std::size_t v = 0; v < P; ++v)
      for (std::size_t u = 0; u < P; ++u)
        (*table)[((u + k / 2) % P) / k + B * (((v + k / 2) % P) / k)] += static_cast<float>(g[u + P * v] / double(k * k));
    (*bins)[0] = (*bins)[1] = static_cast<int>(B);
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
      power[b] += g[u + P * v];
      count[b] += 1;
    }
}

/**
 * The share of the incoherent grid error (eq. (11)'s phase average) left where the slices line up:
 * a view along a lattice axis sees every slice's splats as one 2D spline of the splats' degree on
 * the slice lattice, which a grid of that degree and step 1 / M lattice steps (P = 1) holds exactly,
 * so its grid error vanishes. A slight tilt spreads the slices' offsets over s = N_S |Shear mod 1|
 * grid steps; the error grows linearly in s (measured: smoothed noise 96^3 along (0.002, 0.001, 1),
 * s = 0.21, gives 0.36 of the incoherent value; 1.0 at s = 1): min(1, 2 s). 1 otherwise.
 */
double SliceCoherence(const SliceGrid& g, std::size_t slices, int gridDegree, int splatDegree)
{
  if (gridDegree != splatDegree || g.Steps[0].P != 1 || g.Steps[1].P != 1)
    return 1.0;
  double spread = 0;
  for (int i = 0; i < 2; ++i)
    spread = std::max(spread, std::fabs(g.Shear[i]) * static_cast<double>(slices));
  for (int i = 0; i < 2; ++i)
    spread = std::max(spread, std::fabs(g.Origin[i] - std::round(g.Origin[i]))); // off the grid's nodes
  return std::min(1.0, 2 * spread);
}

/// Eq. (11) in tensor form for a 2D grid: 1 - prod_a (1 - E(xi_a)), E the 1D kernel of eq. (11).
double GridKernel(int ng, double x0, double x1)
{
  return 1.0 - (1.0 - error::Kernel(ng, x0)) * (1.0 - error::Kernel(ng, x1));
}



/**
 * Where the X-ray's energy lies (level 0's axis projections, squared): its centre and spread per
 * lattice axis, each axis from the two planes that hold it (the middle of the level and its half
 * size where the planes have no energy).
 */
void EnergyCentreAndSpread(const std::array<Plane, 3>& planes0, const std::array<std::size_t, 3>& size0,
  glm::dvec3& energyCentre, glm::dvec3& energySpread)
{
  glm::dvec3 mean(0.0), second(0.0), weight(0.0);
  for (int a = 0; a < 3; ++a)
  {
    const Plane& p = planes0[a];
    const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
    for (long long j = 0; j < p.Nv; ++j)
      for (long long i = 0; i < p.Nu; ++i)
      {
        const double v = p.Values[static_cast<std::size_t>(i + p.Nu * j)], w = v * v;
        const double u = static_cast<double>(p.Fu + i), t = static_cast<double>(p.Fv + j);
        mean[U] += w * u;
        second[U] += w * u * u;
        weight[U] += w;
        mean[V] += w * t;
        second[V] += w * t * t;
        weight[V] += w;
      }
  }
  for (int i = 0; i < 3; ++i)
  {
    const double centre = 0.5 * (static_cast<double>(size0[i]) - 1.0);
    energyCentre[i] = weight[i] > 0 ? mean[i] / weight[i] : centre;
    energySpread[i] = weight[i] > 0 ? std::sqrt(std::max(0.0, second[i] / weight[i] - energyCentre[i] * energyCentre[i])) : centre;
  }
}

/**
 * Distributed Build: agree on each plane's lattice window (first index min, end max), widen every
 * process's plane to it and sum, giving the planes of the whole volume, and the whole levels'
 * steps and sizes. Empty pieces join with empty windows.
 */
void WholeVolumePlanes(const std::vector<LevelView>& levels, std::vector<std::array<Plane, 3>>& planes,
  std::vector<std::array<Plane, 6>>& modulated, const std::function<void(std::vector<double>&)>& sum,
  const std::function<void(std::vector<double>&)>& min, std::vector<std::array<int, 3>>& log2Step,
  std::vector<std::array<std::size_t, 3>>& sizes)
{
  const int L = static_cast<int>(levels.size());
  const double big = 1e18;
  std::vector<double> window(static_cast<std::size_t>(15 * L));
  for (int j = 0; j < L; ++j)
  {
    const bool none = levels[j].Size[0] * levels[j].Size[1] * levels[j].Size[2] == 0;
    for (int a = 0; a < 3; ++a)
      window[12 * L + 3 * j + a] = none ? big : -double(levels[j].Log2Step[a]); // steps: max
  }
  for (int j = 0; j < L; ++j)
    for (int a = 0; a < 3; ++a)
    {
      const Plane& p = planes[j][a];
      const bool empty = p.Nu * p.Nv == 0;
      double* w = window.data() + 12 * j + 4 * a;
      w[0] = empty ? big : double(p.Fu);
      w[1] = empty ? big : double(p.Fv);
      w[2] = empty ? big : -double(p.Fu + p.Nu);
      w[3] = empty ? big : -double(p.Fv + p.Nv);
    }
  min(window);
  for (int j = 0; j < L; ++j)
  {
    for (int a = 0; a < 3; ++a)
      log2Step[j][a] = static_cast<int>(-window[12 * L + 3 * j + a]);
    for (int a = 0; a < 3; ++a)
    {
      const double* w = window.data() + 12 * j + 4 * a;
      auto widen = [&](Plane& p) {
        Plane g;
        g.Fu = static_cast<long long>(w[0]);
        g.Fv = static_cast<long long>(w[1]);
        g.Nu = static_cast<long long>(-w[2]) - g.Fu;
        g.Nv = static_cast<long long>(-w[3]) - g.Fv;
        g.Values.assign(static_cast<std::size_t>(g.Nu * g.Nv), 0.0);
        for (long long v = 0; v < p.Nv; ++v)
          for (long long u = 0; u < p.Nu; ++u)
            g.Values[static_cast<std::size_t>((p.Fu - g.Fu + u) + g.Nu * (p.Fv - g.Fv + v))] =
              p.Values[static_cast<std::size_t>(u + p.Nu * v)];
        sum(g.Values);
        p = std::move(g);
      };
      // The modulated sums first: they share the plain plane's window (p is widened last).
      widen(modulated[j][2 * a]);
      widen(modulated[j][2 * a + 1]);
      widen(planes[j][a]);
    }
    // The whole level's size: x and z from the plane along y, y from the plane along x.
    sizes[j] = { { static_cast<std::size_t>(planes[j][1].Nu), static_cast<std::size_t>(planes[j][0].Nu),
      static_cast<std::size_t>(planes[j][0].Nv) } };
  }
}
} // namespace

namespace budget
{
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
} // namespace budget

void ErrorModel::Build(const std::vector<LevelView>& levels, const VolumeGeometry& geometry, int splatDegree,
  const ParallelFor& pf)
{
  this->Build(levels, geometry, splatDegree, pf, nullptr, nullptr);
}

void ErrorModel::Build(const std::vector<LevelView>& levels, const VolumeGeometry& geometry, int splatDegree,
  const ParallelFor& pf, const std::function<void(std::vector<double>&)>& sum,
  const std::function<void(std::vector<double>&)>& min)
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
  this->DetailCells = { { 0, 0, 0 } };
  this->CellArea = { { 0, 0, 0 } };
  this->Radial.assign(L, std::vector<double>(Bins, 0.0));
  this->Log2Step.resize(L);
  this->Sizes.resize(L);
  const bool distributed = static_cast<bool>(sum);
  std::vector<std::array<Plane, 3>> planes;
  std::vector<std::array<Plane, 6>> modulated;
  ProjectLevels(levels, distributed ? &min : nullptr, pf, planes, modulated);
  this->Firsts.resize(L);
  for (int j = 0; j < L; ++j)
  {
    this->Log2Step[j] = levels[j].Log2Step;
    this->Sizes[j] = levels[j].Size;
    this->Firsts[j] = levels[j].First;
  }
  if (distributed)
  {
    WholeVolumePlanes(levels, planes, modulated, sum, min, this->Log2Step, this->Sizes);
    // The whole level's first slice (a process that owns none counts as far beyond it).
    std::vector<double> first(L);
    for (int j = 0; j < L; ++j)
      first[j] = levels[j].Size[2] > 0 ? static_cast<double>(levels[j].First[2]) : 1e300;
    min(first);
    for (int j = 0; j < L; ++j)
      this->Firsts[j][2] = first[j] < 1e299 ? static_cast<long long>(first[j]) : 0;
  }
  // Where the X-ray's energy lies (PerspectiveError).
  EnergyCentreAndSpread(planes[0], this->Sizes[0], this->EnergyCentre, this->EnergySpread);
  // ||P_a f_0||^2 once per axis (every level's Energy0), then the levels' differences.
  std::array<double, 3> energy0{ { 0, 0, 0 } };
  RunParallel(pf, 3, [&](std::size_t b, std::size_t e) {
    for (std::size_t a = b; a < e; ++a)
    {
      const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
      const double sa = std::ldexp(geometry.Spacing[a], this->Log2Step[0][a]);
      energy0[a] = geometry.Spacing[U] * geometry.Spacing[V] * sa * sa * Energy(planes[0][a], splatDegree);
    }
  });
  for (int j = 0; j < L; ++j)
    this->Axis[j].Energy0 = energy0;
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
        x *= std::ldexp(sa, this->Log2Step[j][a]);
      for (int k = 0; k < this->Log2Step[j][U]; ++k)
        r = Refine(r, 0, splatDegree);
      for (int k = 0; k < this->Log2Step[j][V]; ++k)
        r = Refine(r, 1, splatDegree);
      if (j == 0)
        continue;
      Plane p0 = planes[0][a];
      for (double& x : p0.Values)
        x *= std::ldexp(sa, this->Log2Step[0][a]);
      const Plane d = Difference(p0, r);
      this->Axis[j].EnergyDiff[a] = area * Energy(d, splatDegree);
      if (j == 1)
      {
        // Where the details lie: the participation ratio (sum d^2)^2 / sum d^4 of level 1's
        // residual, in level-0 cells of this axis view (SamplingMargin).
        double s2 = 0, s4 = 0;
        for (double x : d.Values)
        {
          s2 += x * x;
          s4 += x * x * x * x;
        }
        this->DetailCells[a] = s4 > 0 ? s2 * s2 / s4 : 0.0;
        this->CellArea[a] = area;
      }
    }
  });
  // The face sheets of every level (the planes' spectra below are tapered next to the faces).
  std::vector<long long> zOffsets(L, 0);
  for (int j = 0; j < L && distributed; ++j)
    zOffsets[j] = levels[j].First[2] - planes[j][0].Fv; // this process's first slice in the whole level
  this->BuildFaceSheets(levels, zOffsets, distributed ? &sum : nullptr, pf);
  this->AxisProfile.assign(L, {});
  for (int j = 0; j < L; ++j)
    AxisProfiles(levels[j], this->Sizes[j], zOffsets[j], distributed ? &sum : nullptr, pf, this->AxisProfile[j]);
  this->PlanePower.assign(L, {});
  this->PlaneBackground.assign(L, {});
  this->PlaneBins.assign(L, {});
  for (int j = 0; j < L; ++j)
  {
    // Level 0's planes outweigh the others' together: the FFTs' lines are the parallel work.
    std::vector<double> power(Bins, 0.0), count(Bins, 0.0);
    for (int a = 0; a < 3; ++a)
    {
      const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
      AddSpectrum(planes[j][a], power, count, this->Faces[j].Zone[U], this->Faces[j].Zone[V], pf, &this->PlanePower[j][a],
        &this->PlaneBins[j][a]);
      // The background: the two modulated planes' powers added (the mean of nu_a = +-delta).
      std::vector<double> unusedPower(Bins, 0.0), unusedCount(Bins, 0.0);
      std::vector<float> cosine, sine;
      std::array<int, 2> bins{ { 0, 0 } };
      AddSpectrum(modulated[j][2 * a], unusedPower, unusedCount, this->Faces[j].Zone[U], this->Faces[j].Zone[V], pf,
        &cosine, &bins);
      AddSpectrum(modulated[j][2 * a + 1], unusedPower, unusedCount, this->Faces[j].Zone[U], this->Faces[j].Zone[V], pf,
        &sine, &bins);
      for (std::size_t k = 0; k < cosine.size() && k < sine.size(); ++k)
        cosine[k] += sine[k];
      this->PlaneBackground[j][a] = std::move(cosine);
    }
    double last = 0;
    for (int k = 0; k < Bins; ++k)
    {
      last = count[k] > 0 ? power[k] / count[k] : last;
      this->Radial[j][k] = last;
    }
  }
  this->BuildBands(levels, zOffsets, distributed ? &sum : nullptr, pf);
}

double ErrorModel::AxisTruncation(int j, int a) const
{
  const PerAxis& p = this->Axis.at(j);
  return p.Energy0[a] > 0 ? std::sqrt(std::max(0.0, p.EnergyDiff[a] / p.Energy0[a])) : 0.0;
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
  const glm::dmat3 A = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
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

std::vector<std::array<double, 3>> ErrorModel::PlanePoints(int j, const ScreenFrame& frame) const
{
  const PlaneNodes plane(LatticeMatrix(this->Geometry, this->Log2Step.at(j)), frame);
  std::vector<std::array<double, 3>> points;
  points.reserve(plane.Nodes.size() * plane.Nodes.size());
  for (const auto& nv : plane.Nodes)
  {
    for (const auto& nu_ : plane.Nodes)
    {
      glm::dvec3 nu;
      const double f = nu_.second * nv.second * this->PlaneDensity(j, plane.Axes, nu_.first, nv.first, nu_.second, nv.second, nu);
      if (f > 1e-300)
        points.push_back({ { nu_.first, nv.first, f } });
    }
  }
  return points;
}

std::vector<double> ErrorModel::GridErrors(int j, const ScreenFrame& frame, int ng, const std::vector<double>& steps,
  bool sliceGrid, bool phaseAverage) const
{
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  const std::vector<std::array<double, 3>> points = this->PlanePoints(j, frame);
  double den = 0;
  for (const auto& p : points)
    den += p[2];
  std::vector<double> out;
  for (double step : steps)
  {
    const double Hw = step * std::ldexp(1.0, j) * sMin;
    glm::dmat2 B(Hw, 0.0, 0.0, Hw); // grid basis: screen offsets of one grid step per grid axis
    double coherence = 1;
    if (sliceGrid)
    {
      SliceGrid g;
      if (MakeSliceGrid(A, glm::dvec3(0.0), frame, GridTargets(this->Geometry, this->Log2Step.at(j), j, step), g))
      {
        B = g.Basis;
        coherence = phaseAverage ? 1.0 : SliceCoherence(g, this->Sizes.at(j)[g.SliceAxis], ng, this->Degree);
      }
    }
    double num = 0;
    for (const auto& p : points)
    {
      const double x0 = B[0][0] * p[0] + B[0][1] * p[1], x1 = B[1][0] * p[0] + B[1][1] * p[1]; // B^T w
      num += GridKernel(ng, x0, x1) * p[2];
    }
    out.push_back(den > 0 ? coherence * std::sqrt(num / den) : 0.0);
  }
  return out;
}

double ErrorModel::GridError(int j, const ScreenFrame& frame, int ng, double step, bool sliceGrid, bool phaseAverage) const
{
  return this->GridErrors(j, frame, ng, { step }, sliceGrid, phaseAverage)[0];
}

double ErrorModel::Predict(int j, const ScreenFrame& frame, int ng, double step, bool sliceGrid) const
{
  const double t = this->Truncation(j, frame), g = this->GridError(j, frame, ng, step, sliceGrid);
  return std::sqrt(t * t + g * g + RoundingFloor * RoundingFloor);
}

double ErrorModel::SamplingMargin(const Screen& screen) const
{
  const glm::dvec3 w = this->LatticeDirection(screen.Frame.Direction);
  double cells = 0, area = 0, weight = 0;
  for (int a = 0; a < 3; ++a)
  {
    if (!(this->DetailCells[a] > 0))
      continue;
    cells += w[a] * w[a] * this->DetailCells[a];
    area += w[a] * w[a] * this->CellArea[a];
    weight += w[a] * w[a];
  }
  if (!(weight > 0) || !(screen.Pixel > 0))
  {
    return 1.0; // one level (no residual) or no details: no margin
  }
  cells /= weight;
  area /= weight;
  // A cone beam's pixels, where its energy lies, cover Pixel / m of the object (a rectangular
  // pixel: its area's side).
  const double side = std::sqrt(screen.Pixel * PixelHeight(screen));
  const double pixel = screen.Perspective ? side / this->EnergyMagnification(screen) : side;
  const double samples = cells * std::min(1.0, area / (pixel * pixel));
  const double spread = std::sqrt(2.0 / std::max(samples, 0.5)); // of the sampled error energy
  return std::min(2.0, std::sqrt(1.0 + 2.0 * spread));
}
} // namespace wsplat
