// SPDX-License-Identifier: BSD-3-Clause
// The error model's transforms (wsplatErrorModelSpectra.h) against the DFT summed term by term:
// the radix-2 FFT, the 3D FFT and the power spectrum of real arrays by Hermitian symmetry, on
// arrays whose zero padding the fast paths skip.
#include "wsplatErrorModelSpectra.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
/// sum_x g(x) exp(-2 pi i k.x / n), the definition, for every k.
std::vector<std::complex<double>> BruteDFT(const std::vector<std::complex<double>>& g, const std::size_t n[3])
{
  std::vector<std::complex<double>> out(g.size());
  for (std::size_t kz = 0; kz < n[2]; ++kz)
    for (std::size_t ky = 0; ky < n[1]; ++ky)
      for (std::size_t kx = 0; kx < n[0]; ++kx)
      {
        std::complex<double> s = 0;
        for (std::size_t z = 0; z < n[2]; ++z)
          for (std::size_t y = 0; y < n[1]; ++y)
            for (std::size_t x = 0; x < n[0]; ++x)
            {
              const double phase = -2 * Pi *
                (double(kx * x % n[0]) / n[0] + double(ky * y % n[1]) / n[1] + double(kz * z % n[2]) / n[2]);
              s += g[x + n[0] * (y + n[1] * z)] * std::polar(1.0, phase);
            }
        out[kx + n[0] * (ky + n[1] * kz)] = s;
      }
  return out;
}

/// A real array of size n whose samples are random inside `extent` and zero (padding) beyond.
std::vector<double> Padded(const std::size_t n[3], const std::size_t extent[3], unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(n[0] * n[1] * n[2], 0.0);
  for (std::size_t z = 0; z < extent[2]; ++z)
    for (std::size_t y = 0; y < extent[1]; ++y)
      for (std::size_t i = 0; i < extent[0]; ++i)
        x[i + n[0] * (y + n[1] * z)] = u(rng);
  return x;
}
} // namespace

TEST(Spectra, FFT3DIsTheDFT)
{
  const std::size_t n[3] = { 8, 4, 16 }, extent[3] = { 8, 4, 16 };
  const std::vector<double> x = Padded(n, extent, 3);
  std::vector<std::complex<double>> g(x.begin(), x.end());
  for (std::size_t k = 0; k < g.size(); ++k)
    g[k] += std::complex<double>(0.0, 0.5 * x[(k * 7) % x.size()]); // a complex input
  const std::vector<std::complex<double>> ref = BruteDFT(g, n);
  budget::FFT3D(g, n, test::Threads(3));
  double worst = 0, scale = 0;
  for (std::size_t k = 0; k < g.size(); ++k)
  {
    worst = std::max(worst, std::abs(g[k] - ref[k]));
    scale = std::max(scale, std::abs(ref[k]));
  }
  std::printf("FFT3D against the DFT: %.2e of the largest coefficient\n", worst / scale);
  EXPECT_LT(worst, 1e-12 * scale);
}

TEST(Spectra, PowerOfRealIsTheDFTPowerWithPaddingSkipped)
{
  // 3D with padding on every axis, a 2D plane (n[2] = 1), a single x line (no partner), and a line
  // length of 2 (the Hermitian split at k = n / 2 = 1).
  const std::size_t cases[4][6] = { { 16, 8, 4, 11, 5, 3 }, { 32, 16, 1, 20, 9, 1 }, { 16, 1, 1, 10, 1, 1 },
    { 2, 4, 2, 2, 3, 1 } };
  for (const auto& c : cases)
  {
    const std::size_t n[3] = { c[0], c[1], c[2] }, extent[3] = { c[3], c[4], c[5] };
    const std::vector<double> x = Padded(n, extent, static_cast<unsigned>(c[0] + c[1]));
    const std::vector<std::complex<double>> ref = BruteDFT(std::vector<std::complex<double>>(x.begin(), x.end()), n);
    const std::vector<float> power = budget::PowerOfReal(x, n, test::Threads(3));
    ASSERT_EQ(power.size(), ref.size());
    double worst = 0, scale = 0;
    for (std::size_t k = 0; k < ref.size(); ++k)
    {
      worst = std::max(worst, std::fabs(power[k] - std::norm(ref[k])));
      scale = std::max(scale, std::norm(ref[k]));
    }
    std::printf("%zu x %zu x %zu (data %zu x %zu x %zu): %.2e of the largest power\n", n[0], n[1], n[2], extent[0],
      extent[1], extent[2], worst / scale);
    EXPECT_LT(worst, 1e-6 * scale); // float tables: 6e-8 rounding
  }
}
