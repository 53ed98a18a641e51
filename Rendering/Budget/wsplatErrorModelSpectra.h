// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatErrorModelSpectra.h
 * @brief Internals of wsplatErrorModel.cxx and wsplatErrorModelSpectrum.cxx (private: not installed): FFTs, 3D
 * power spectra and the quadrature nodes of a view's plane in frequency.
 */
#ifndef wsplatErrorModelSpectra_h
#define wsplatErrorModelSpectra_h

#include "wsplatLevelView.h"
#include "wsplatMath.h"
#include "wsplatViewGeometry.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <functional>
#include <utility>
#include <vector>

namespace wsplat
{
namespace budget
{

/// In-place radix-2 FFTs of `lines` complex lines of length n (a power of two) held interleaved:
/// element k of line l at re/im[k lines + l], so that every butterfly runs over the lines at once.
void FFTLines(double* re, double* im, std::size_t n, std::size_t lines);
/// In-place 3D FFT of an n[0] x n[1] x n[2] array (powers of two), x fastest; the lines of each
/// axis in batches through `pf` (the same result for any thread count), all-zero batches skipped.
void FFT3D(std::vector<std::complex<double>>& g, const std::size_t n[3], const ParallelFor& pf = ParallelFor());
/**
 * |DFT|^2 of a real n[0] x n[1] x n[2] array (powers of two, x fastest), the full periodic table
 * in float (the model's tables), as FFT3D's norm would give it: the x lines transformed two at a time as one complex line (the
 * real and imaginary parts split by Hermitian symmetry), the y and z passes on the n[0]/2 + 1
 * frequencies that symmetry does not give, and every line that is zero (the padding) skipped.
 * Distributed (sum set): the half spectra are summed over the processes before the power is taken.
 */
std::vector<float> PowerOfReal(const std::vector<double>& x, const std::size_t n[3], const ParallelFor& pf = ParallelFor(),
  const std::function<void(std::vector<double>&)>* sum = nullptr);
/**
 * The power of a level's coefficients along each axis a at high in-plane frequencies, as a
 * function of nu_a: sum over sampled lines along a (at most about 1100, on a grid of the other
 * two axes' lattice indices) of |DFT_a|^2 of the line high-passed across it (c - (c_-1 + c_+1) / 2
 * along the in-plane axes within the slice: both for a = z, the other in-slice axis for x and y),
 * its mean removed (a structure that runs through the box along a has no power off nu_a = 0),
 * zero-filled to P_a = a power of two >= the whole level's size N_a. profile[a][m] at
 * nu = 2 pi m / P_a, m <= P_a / 2. Distributed (sum set; slabs along z): this process's slices
 * start at slice zOffset of the whole level; the z lines' transforms and every axis' powers are
 * summed over the processes.
 */
void AxisProfiles(const LevelView& v, const std::array<std::size_t, 3>& size, long long zOffset,
  const std::function<void(std::vector<double>&)>* sum, const ParallelFor& pf, std::array<std::vector<double>, 3>& profile);
/// x wrapped to [-pi, pi).
inline double Wrap(double x)
{
  return x - 2 * Pi * std::floor((x + Pi) / (2 * Pi));
}
/// Midpoint nodes (w, weight) on [-W, W]: steps of `fine` for |w| < near, `coarse` beyond, so that
/// the narrow low-frequency peak of a large object is resolved.
std::vector<std::pair<double, double>> Nodes(double W, double near, double fine, double coarse);
/// Midpoint nodes on [lo, hi]: steps of `fine` within `near` of c, `coarse` elsewhere.
std::vector<std::pair<double, double>> NodesAround(double lo, double hi, double c, double near, double fine,
  double coarse);
/// The 3D power spectrum of a level's coefficients (domain shares included) on a periodic table
/// of P_a = a power of two >= the size (doubled once when below twice the size and 64). Distributed
/// (sum set): the whole level has `size`, this process's slices start at slice `zOffset` of it,
/// and the complex transforms are summed over the processes before the power is taken.
void PowerSpectrum3D(const LevelView& v, std::vector<float>& power, std::array<int, 3>& P,
  const std::array<std::size_t, 3>* size = nullptr, long long zOffset = 0,
  const std::function<void(std::vector<double>&)>* sum = nullptr, const ParallelFor& pf = ParallelFor());
/// The taper of a level's planes and spectra next to the volume's faces: 1 beyond `zone` indices of
/// either end of [0, n), a raised cosine rising from index 0 to `zone`.
inline double FaceTaper(long long x, long long n, int zone)
{
  const long long d = std::min(x, n - 1 - x);
  if (d >= zone)
    return 1.0;
  if (d >= 0 && zone <= 8)
  {
    // Tabled: the model's spectra ask for it once per plane element and quadrature node.
    static const std::array<std::array<double, 8>, 9> table = [] {
      std::array<std::array<double, 8>, 9> t{};
      for (int z = 1; z <= 8; ++z)
        for (int k = 0; k < z; ++k)
          t[z][k] = 0.5 * (1.0 - std::cos(Pi * (k + 0.5) / z));
      return t;
    }();
    return table[zone][d];
  }
  return 0.5 * (1.0 - std::cos(Pi * (static_cast<double>(d) + 0.5) / zone));
}
/// The faces' coefficient means (weights 1 - FaceTaper over the zone) of a level: 2D DFT powers on
/// periodic tables (powers of two >= the face's size), per axis and side (index 2 a + side).
/// Distributed (sum set): the whole level has `size`, this process's slices start at `zOffset`.
void FaceSheetSpectra(const LevelView& v, const std::array<std::size_t, 3>& size, long long zOffset,
  const std::array<int, 3>& zone, const std::function<void(std::vector<double>&)>* sum,
  std::array<std::vector<float>, 6>& power, std::array<std::array<int, 2>, 3>& P, const ParallelFor& pf = ParallelFor());
/// Periodic bilinear interpolation of a P[0] x P[1] table at frequency (x, y) (period 2 pi).
double Periodic2D(const std::vector<float>& t, const std::array<int, 2>& P, double x, double y);
/// Periodic trilinear interpolation of a P[0] x P[1] x P[2] table at frequency nu (period 2 pi).
double Periodic(const std::vector<float>& t, const std::array<int, 3>& P, const glm::dvec3& nu);

/// Quadrature of the view's plane in frequency: nu = A^T w for w = wu X + wv Y, nu_i = a_i . (wu, wv)
/// with a_i the projected lattice axes; midpoint nodes per axis out to where the second longest
/// projected axis reaches 6 pi (every factor of the splat spectrum decays), 0.02 rad of nu up to
/// |nu| = 0.4, where a large object's spectrum peaks narrowly.
/// |C^(nu)|^2 |beta^(nu)|^2 at nu = A^T w (the isotropic spectrum R of a level's coefficients in
/// bins of |nu mod 2 pi| over [0, pi sqrt 2], the B-spline's spectrum exact); nu is returned too.
/// `a`: the lattice axes projected on the view's plane.
double Density(const glm::dvec2* a, double wu, double wv, int degree, const std::vector<double>& R, glm::dvec3& nu);

struct PlaneNodes
{
  glm::dvec2 Axes[3];
  double Second = 0; ///< the second longest projected axis
  std::vector<std::pair<double, double>> Nodes;
  PlaneNodes(const glm::dmat3& A, const ScreenFrame& frame);
};
} // namespace budget
} // namespace wsplat
#endif
