// SPDX-License-Identifier: BSD-3-Clause
// The L2 spline pyramid: coarse-space invariance, Galerkin orthogonality of the
// residual (inner products by exact quadrature of the B-splines, not by the
// pyramid filters), exact reconstruction, odd and size-1 axes.
#include "wsplatBSpline.h"
#include "wsplatPyramid.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace wsplat;

namespace
{
std::vector<double> Random(std::size_t n, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::vector<double> v(n);
  for (auto& x : v)
  {
    x = g(rng);
  }
  return v;
}

// <beta^n(x - k), beta^n(x/2 - m)> by Gauss quadrature on the union of both knot sets.
double CrossProduct(int n, long long k, long long m)
{
  const double h1 = 0.5 * (n + 1);
  const double lo = std::max(k - h1, 2 * (m - h1)), hi = std::min(k + h1, 2 * (m + h1));
  if (lo >= hi)
  {
    return 0;
  }
  std::vector<double> knots;
  for (double x = std::ceil(lo); x < hi; x += 1)
  {
    if (x > lo)
    {
      knots.push_back(x);
    }
  }
  knots.insert(knots.begin(), lo);
  knots.push_back(hi);
  // For odd n all knots of both functions are integers.
  return wsplattest::PiecewiseGauss(
    [&](double x) { return bspline::Value(n, x - k) * bspline::Value(n, 0.5 * x - m); }, knots, n + 2);
}
} // namespace

TEST(Pyramid, Lengths)
{
  EXPECT_EQ(pyramid::ReducedLength(256), 129u);
  EXPECT_EQ(pyramid::ReducedLength(129), 65u);
  EXPECT_EQ(pyramid::ReducedLength(3), 2u);
  EXPECT_EQ(pyramid::ReducedLength(2), 2u);
  EXPECT_EQ(pyramid::ReducedLength(1), 1u);
  EXPECT_EQ(pyramid::MaximumLevels({ { 1, 1, 1 } }), 0);
  EXPECT_EQ(pyramid::MaximumLevels({ { 5, 1, 2 } }), 2); // 5 -> 3 -> 2
  EXPECT_EQ(pyramid::MirrorIndex(-3, 5), 3u);
  EXPECT_EQ(pyramid::MirrorIndex(6, 5), 2u);
  EXPECT_EQ(pyramid::MirrorIndex(9, 5), 1u);
}

TEST(Pyramid, ReduceIsIdentityOnTheCoarseSpace)
{
  for (int n : { 1, 3, 5 })
  {
    const pyramid::Filters f(n);
    for (std::size_t L : { 2u, 3u, 4u, 9u, 33u })
    {
      const auto d = Random(L, 11 + L);
      const std::size_t N = 2 * L - 1;
      std::vector<double> e(N), back(L);
      pyramid::ExpandLine(d.data(), L, e.data(), N, f);
      pyramid::ReduceLine(e.data(), N, back.data(), f);
      for (std::size_t l = 0; l < L; ++l)
      {
        EXPECT_NEAR(back[l], d[l], 1e-12) << "n=" << n << " L=" << L << " l=" << l;
      }
    }
  }
}

TEST(Pyramid, ExpandIsTheTwoScaleRefinement)
{
  // sum_l d(l) beta(x/2 - l) == sum_k e(k) beta(x - k) at arbitrary x (interior).
  for (int n : { 1, 3, 5 })
  {
    const pyramid::Filters f(n);
    const std::size_t L = 12, N = 2 * L - 1;
    const auto d = Random(L, 5);
    std::vector<double> e(N);
    pyramid::ExpandLine(d.data(), L, e.data(), N, f);
    for (double x = 6.0; x < 16.0; x += 0.37)
    {
      double coarse = 0, fine = 0;
      for (long long l = -4; l < static_cast<long long>(L) + 4; ++l)
      {
        coarse += d[pyramid::MirrorIndex(l, L)] * bspline::Value(n, 0.5 * x - l);
      }
      for (long long k = -8; k < static_cast<long long>(N) + 8; ++k)
      {
        fine += e[pyramid::MirrorIndex(k, N)] * bspline::Value(n, x - k);
      }
      EXPECT_NEAR(coarse, fine, 1e-13);
    }
  }
}

TEST(Pyramid, ResidualIsOrthogonalToCoarseSpace)
{
  for (int n : { 1, 3, 5 })
  {
    const pyramid::Filters f(n);
    for (std::size_t N : { 3u, 9u, 10u, 31u, 40u })
    {
      const auto c = Random(N, 100 + N);
      const std::size_t L = pyramid::ReducedLength(N), Np = pyramid::PaddedLength(N);
      std::vector<double> d(L), e(Np), r(Np);
      pyramid::ReduceLine(c.data(), N, d.data(), f);
      pyramid::ExpandLine(d.data(), L, e.data(), Np, f);
      for (std::size_t k = 0; k < Np; ++k)
      {
        r[k] = (k < N ? c[k] : c[N - 2]) - e[k];
      }
      double rnorm = 0;
      for (double v : r)
      {
        rnorm = std::max(rnorm, std::fabs(v));
      }
      EXPECT_GT(rnorm, 1e-3); // a random signal is not in the coarse space
      const long long span = 2 * (n + 1);
      for (long long m = 0; m < static_cast<long long>(L); ++m)
      {
        double g = 0;
        for (long long k = 2 * m - span; k <= 2 * m + span; ++k)
        {
          g += r[pyramid::MirrorIndex(k, Np)] * CrossProduct(n, k, m);
        }
        EXPECT_NEAR(g, 0.0, 1e-13) << "n=" << n << " N=" << N << " m=" << m;
      }
    }
  }
}

TEST(Pyramid, ExactReconstructionOddPrimeAndSingleSliceSizes)
{
  for (const pyramid::Dims& dims : { pyramid::Dims{ { 17, 13, 7 } }, pyramid::Dims{ { 1, 12, 11 } },
         pyramid::Dims{ { 2, 3, 5 } }, pyramid::Dims{ { 1, 1, 1 } }, pyramid::Dims{ { 16, 16, 1 } } })
  {
    for (int n : { 1, 3, 5 })
    {
      const auto s = Random(dims[0] * dims[1] * dims[2], 42);
      pyramid::BuildOptions opt;
      opt.Degree = n;
      const auto levels = pyramid::Build<double>(s.data(), dims, opt);
      ASSERT_EQ(static_cast<int>(levels.size()), pyramid::MaximumLevels(dims) + 1);
      const pyramid::Filters f(n);
      for (std::size_t j = 0; j + 1 < levels.size(); ++j)
      {
        const auto rec = pyramid::Reconstruct(levels[j], levels[j + 1], f);
        ASSERT_EQ(rec.size(), levels[j].Approximation.size());
        for (std::size_t i = 0; i < rec.size(); ++i)
        {
          ASSERT_NEAR(rec[i], levels[j].Approximation[i], 1e-12);
        }
      }
      const auto& last = levels.back();
      for (int a = 0; a < 3; ++a)
      {
        EXPECT_LE(last.Size[a], 2u);
        EXPECT_EQ(last.Size[a] == 1 ? 0 : 1, dims[a] == 1 ? 0 : 1);
      }
    }
  }
}

TEST(Pyramid, ConstantVolumeStaysConstant)
{
  const pyramid::Dims dims{ { 20, 9, 6 } };
  std::vector<float> s(20 * 9 * 6, 3.5f);
  pyramid::BuildOptions opt;
  const auto levels = pyramid::Build<float>(s.data(), dims, opt);
  for (const auto& l : levels)
  {
    for (float v : l.Approximation)
    {
      ASSERT_NEAR(v, 3.5f, 3.5e-6f);
    }
  }
}

TEST(Pyramid, AbortAndBadDegree)
{
  const pyramid::Dims dims{ { 8, 8, 8 } };
  std::vector<float> s(512, 1.f);
  pyramid::BuildOptions opt;
  opt.Progress = [](double p) { return p < 0.3; };
  EXPECT_THROW(pyramid::Build<float>(s.data(), dims, opt), pyramid::Aborted);
  EXPECT_THROW(pyramid::Filters(2), std::invalid_argument);
}

TEST(Pyramid, SplineEnergyAgainstQuadrature)
{
  // 1D in x (other axes of length 1 contribute b^{2n+1}(0) = int beta^2 each).
  for (int n : { 1, 3 })
  {
    for (std::size_t N : { 2u, 5u, 12u })
    {
      const auto c = Random(N, 900 + N);
      std::vector<double> knots;
      for (std::size_t k = 0; k < N; ++k)
      {
        knots.push_back(static_cast<double>(k));
      }
      const double ref1 = wsplattest::PiecewiseGauss(
        [&](double x) {
          double f = 0;
          for (long long k = -4; k < static_cast<long long>(N) + 4; ++k)
          {
            f += c[pyramid::MirrorIndex(k, N)] * bspline::Value(n, x - static_cast<double>(k));
          }
          return f * f;
        },
        knots, 2 * n + 2);
      const double b0 = wsplattest::PiecewiseGauss(
        [&](double x) { return bspline::Value(n, x) * bspline::Value(n, x); }, { -2, -1, 0, 1, 2 }, 8);
      EXPECT_NEAR(pyramid::SplineEnergy(c, { { N, 1, 1 } }, n), ref1 * b0 * b0, 1e-12 * ref1) << n << " " << N;
    }
  }
}

TEST(Pyramid, PythagorasOnOddLevels)
{
  const pyramid::Dims dims{ { 17, 9, 5 } };
  const auto s = Random(17 * 9 * 5, 77);
  pyramid::BuildOptions opt;
  const auto levels = pyramid::Build<double>(s.data(), dims, opt);
  for (std::size_t j = 0; j + 1 < levels.size(); ++j)
  {
    bool odd = true;
    for (int a = 0; a < 3; ++a)
    {
      odd = odd && (levels[j].Size[a] % 2 == 1 || levels[j].Size[a] < 3);
    }
    if (!odd)
    {
      continue;
    }
    // The coarse level seen on the fine grid: its EXPAND, with the energy of the fine grid.
    std::array<bool, 3> reduced{ { levels[j].Size[0] >= 3, levels[j].Size[1] >= 3, levels[j].Size[2] >= 3 } };
    const auto e = pyramid::Expand3D(levels[j + 1].Approximation, levels[j + 1].Size, levels[j].DetailSize,
      reduced, pyramid::Filters(3));
    const double ef = pyramid::SplineEnergy(levels[j].Approximation, levels[j].Size, 3);
    const double ec = pyramid::SplineEnergy(e, levels[j].DetailSize, 3);
    const double ed = pyramid::SplineEnergy(levels[j].Detail, levels[j].DetailSize, 3);
    EXPECT_NEAR(ef, ec + ed, 1e-10 * ef) << "level " << j;
    EXPECT_GT(ed, 1e-3 * ef);
  }
}
