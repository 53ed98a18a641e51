// SPDX-License-Identifier: BSD-3-Clause
// The L2 spline pyramid on the object's domain: coarse-space invariance, Galerkin orthogonality of
// the residual on the domain and the mass of every level (inner products and integrals by exact
// quadrature of the B-splines in the test, not by the pyramid's matrices), the paper's REDUCE in
// the interior (an IIR implementation on a long line), Pythagoras, EXPAND against the two-scale
// relation of the B-splines (and exact reconstruction), odd, prime and single-slice axes.
#include "wsplatBSpline.h"
#include "wsplatPyramid.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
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

/// The spline sum_i c[i] beta^n(x / 2^j - (first + i)) in level-0 units.
double SplineAt(int n, const std::vector<double>& c, long long first, int j, double x)
{
  const double s = std::ldexp(1.0, j);
  double v = 0;
  for (std::size_t i = 0; i < c.size(); ++i)
  {
    v += c[i] * bspline::Value(n, x / s - static_cast<double>(first + static_cast<long long>(i)));
  }
  return v;
}

/// Integral over [lo, hi] (level-0 units) of f, Gauss on every interval between the knots of the
/// level-0 lattice (every knot of a coarser lattice is one of them for odd n).
double OverDomain(const std::function<double(double)>& f, double lo, double hi, int nodes)
{
  std::vector<double> knots{ lo };
  for (double x = std::floor(lo) + 1; x < hi; x += 1)
    knots.push_back(x);
  knots.push_back(hi);
  return wsplat::test::PiecewiseGauss(f, knots, nodes);
}

/// A 1D pyramid: level j of a line of N random coefficients.
std::vector<pyramid::Level<double>> Line(std::size_t N, int n, unsigned seed)
{
  const auto s = Random(N, seed);
  pyramid::BuildOptions opt;
  opt.Degree = n;
  return pyramid::Build<double>(s.data(), { { N, 1, 1 } }, opt);
}
} // namespace

TEST(Pyramid, Lengths)
{
  EXPECT_EQ(pyramid::ReducedLength(256), 129u);
  EXPECT_EQ(pyramid::ReducedLength(129), 65u);
  EXPECT_EQ(pyramid::ReducedLength(3), 2u);
  EXPECT_EQ(pyramid::ReducedLength(2), 2u);
  EXPECT_EQ(pyramid::ReducedLength(1), 1u);
  EXPECT_EQ(pyramid::MirrorIndex(-3, 5), 3u);
  EXPECT_EQ(pyramid::MirrorIndex(6, 5), 2u);
  EXPECT_EQ(pyramid::MirrorIndex(9, 5), 1u);
  // The coarse lattices hold every basis function that meets the domain (-2, N + 1) (cubic): level 1
  // centres 2l, radius 4: l in (-3, 22.5); level 2 centres 4l, radius 8: l in (-2.5, 12.25).
  const auto L = Line(40, 3, 1);
  EXPECT_EQ(L[1].First[0], -2);
  EXPECT_EQ(L[1].Size[0], 25u);
  EXPECT_EQ(L[2].First[0], -2);
  EXPECT_EQ(L[2].Size[0], 15u);
  // Level 0's residual also holds the basis functions k = -3..-1 and N..N+2 that meet the domain.
  EXPECT_EQ(L[0].DetailFirst[0], -3);
  EXPECT_EQ(L[0].DetailSize[0], 46u);
}

TEST(Pyramid, CoarseSpaceIsInvariant)
{
  // REDUCE of a coarse spline (of the tied coarse space) written in the fine basis gives it back
  // (a projection): on fine lattices that hold every basis function meeting the domain.
  for (int n : { 1, 3, 5 })
  {
    for (std::size_t N : { 7u, 16u, 33u })
    {
      const pyramid::Filters f(n);
      const pyramid::Domain d = pyramid::Domain::Of({ { N, 1, 1 } }, n);
      for (int j = 0; j < 3; ++j)
      {
        const pyramid::AxisLattice fine = pyramid::LatticeOnDomain(n, j, d.Lo[0], d.Hi[0]);
        const pyramid::AxisStep step(f, fine, d.Lo[0], d.Hi[0]);
        const auto r = Random(step.Free(), 11 + static_cast<unsigned>(N) + j);
        std::vector<double> c(step.Coarse().Count, 0.0);
        for (std::size_t i = 0; i < c.size(); ++i)
          for (std::size_t k = 0; k < step.TieWeights(i).size(); ++k)
            c[i] += step.TieWeights(i)[k] * r[step.TieFirst(i) + k];
        std::vector<double> e(fine.Count), back(step.Coarse().Count);
        pyramid::ExpandLine(step.Coarse(), c.data(), fine, e.data(), f);
        step.Reduce(e.data(), back.data());
        for (std::size_t i = 0; i < c.size(); ++i)
        {
          EXPECT_NEAR(back[i], c[i], 1e-11 * (1 + std::fabs(c[i]))) << "n " << n << " N " << N << " level " << j << " i " << i;
        }
      }
    }
  }
}

TEST(Pyramid, ResidualIsOrthogonalToCoarseSpaceOnTheDomain)
{
  // <d_j, g>_D = 0 for every function g of the (tied) coarse space: the functions of its free
  // coefficients, sum_i T(i, p) beta_i.
  for (int n : { 1, 3 })
  {
    for (std::size_t N : { 9u, 20u })
    {
      const auto L = Line(N, n, 300 + static_cast<unsigned>(N));
      const pyramid::Domain d = pyramid::Domain::Of({ { N, 1, 1 } }, n);
      const pyramid::Filters f(n);
      for (std::size_t j = 0; j + 1 < L.size() && j < 3; ++j)
      {
        const pyramid::AxisStep step(f, L[j].Axis(0), d.Lo[0], d.Hi[0]);
        const auto& r = L[j].Detail;
        const double s = std::ldexp(1.0, static_cast<int>(j) + 1);
        for (std::size_t p = 0; p < step.Free(); ++p)
        {
          // The free coefficient p's function: sum_i T(i, p) beta_i.
          auto g = [&](double x) {
            double v = 0;
            for (std::size_t i = 0; i < L[j + 1].Size[0]; ++i)
              for (std::size_t k = 0; k < step.TieWeights(i).size(); ++k)
                if (step.TieFirst(i) + k == p)
                  v += step.TieWeights(i)[k] *
                    bspline::Value(n, x / s - static_cast<double>(L[j + 1].First[0] + static_cast<long long>(i)));
            return v;
          };
          const double ip = OverDomain(
            [&](double x) { return SplineAt(n, r, L[j].DetailFirst[0], static_cast<int>(j), x) * g(x); },
            d.Lo[0], d.Hi[0], n + 2);
          EXPECT_NEAR(ip, 0.0, 1e-11) << "n " << n << " N " << N << " level " << j << " free coefficient " << p;
        }
      }
    }
  }
}

TEST(Pyramid, EveryLevelHasTheMassOfTheObject)
{
  // int_D f_j = sum_k c_0(k): by quadrature in 1D, and by the level's domain shares in 3D.
  for (int n : { 1, 3, 5 })
  {
    for (std::size_t N : { 1u, 2u, 5u, 13u, 40u })
    {
      const auto L = Line(N, n, 500 + static_cast<unsigned>(N));
      const pyramid::Domain d = pyramid::Domain::Of({ { N, 1, 1 } }, n);
      double mass0 = 0;
      for (double c : L[0].Approximation)
        mass0 += c;
      for (std::size_t j = 0; j < L.size(); ++j)
      {
        const int lj = L[j].Log2Step[0];
        const double q = OverDomain([&](double x) { return SplineAt(n, L[j].Approximation, L[j].First[0], lj, x); },
          d.Lo[0], d.Hi[0], n + 2);
        EXPECT_NEAR(q, mass0, 1e-10 * (1 + std::fabs(mass0))) << "n " << n << " N " << N << " level " << j;
      }
    }
  }
  for (const pyramid::Dims& dims : { pyramid::Dims{ { 40, 40, 40 } }, pyramid::Dims{ { 17, 13, 1 } },
         pyramid::Dims{ { 31, 8, 5 } } })
  {
    const auto s = Random(dims[0] * dims[1] * dims[2], 99);
    pyramid::BuildOptions opt;
    const auto levels = pyramid::Build<double>(s.data(), dims, opt);
    double mass0 = 0;
    for (double c : levels[0].Approximation)
      mass0 += c;
    for (const auto& l : levels)
    {
      double m = 0;
      for (std::size_t z = 0; z < l.Size[2]; ++z)
        for (std::size_t y = 0; y < l.Size[1]; ++y)
          for (std::size_t x = 0; x < l.Size[0]; ++x)
            m += l.Approximation[x + l.Size[0] * (y + l.Size[1] * z)] * l.Fraction[0][x] * l.Fraction[1][y] * l.Fraction[2][z];
      m *= std::ldexp(1.0, l.Log2Step[0] + l.Log2Step[1] + l.Log2Step[2]);
      EXPECT_NEAR(m, mass0, 1e-9 * std::fabs(mass0) + 1e-9) << dims[0] << "x" << dims[1] << "x" << dims[2];
    }
  }
}

TEST(Pyramid, InteriorIsThePapersReduce)
{
  // Far from the faces a level is c' = 1/2 (b^{2n+1})^{-1} (u * b^{2n+1} * c) downsampled: here
  // with the recursive filters of the direct transform on a long zero-padded line.
  for (int n : { 1, 3, 5 })
  {
    const std::size_t N = 401;
    const auto L = Line(N, n, 7);
    const pyramid::Filters f(n);
    const long long R = static_cast<long long>(f.Reduce.size() / 2), pad = 600;
    std::vector<double> y((N + 2 * pad) / 2, 0.0);
    for (std::size_t l = 0; l < y.size(); ++l)
    {
      const long long center = 2 * static_cast<long long>(l) - pad; // fine index of coarse node l
      double s = 0;
      for (long long t = -R; t <= R; ++t)
      {
        const long long k = center - t;
        if (k >= 0 && k < static_cast<long long>(N))
          s += f.Reduce[static_cast<std::size_t>(t + R)] * L[0].Approximation[static_cast<std::size_t>(k)];
      }
      y[l] = 0.5 * s;
    }
    bspline::DirectTransformLine(y.data(), y.size(), bspline::Poles(2 * n + 1));
    for (std::size_t i = 0; i < L[1].Size[0]; ++i)
    {
      const long long l = L[1].First[0] + static_cast<long long>(i);
      if (l < 70 || 2 * l > static_cast<long long>(N) - 140)
        continue; // within 70 coarse steps of a face the domain's boundary acts
      EXPECT_NEAR(L[1].Approximation[i], y[static_cast<std::size_t>(l + pad / 2)], 1e-9) << "n " << n << " l " << l;
    }
  }
}

/// The 3D spline sum_k c(k) prod_a beta^n(x_a / 2^log2[a] - (first[a] + k_a)) at x (level-0 units).
double Spline3At(int n, const std::vector<double>& c, const pyramid::Dims& size, const std::array<long long, 3>& first,
  const std::array<int, 3>& log2, const std::array<double, 3>& x)
{
  double v = 0;
  for (std::size_t kz = 0; kz < size[2]; ++kz)
  {
    const double bz = bspline::Value(n, x[2] / std::ldexp(1.0, log2[2]) - static_cast<double>(first[2] + static_cast<long long>(kz)));
    if (bz == 0)
      continue;
    for (std::size_t ky = 0; ky < size[1]; ++ky)
    {
      const double by = bspline::Value(n, x[1] / std::ldexp(1.0, log2[1]) - static_cast<double>(first[1] + static_cast<long long>(ky)));
      if (by == 0)
        continue;
      for (std::size_t kx = 0; kx < size[0]; ++kx)
        v += c[kx + size[0] * (ky + size[1] * kz)] * bz * by *
          bspline::Value(n, x[0] / std::ldexp(1.0, log2[0]) - static_cast<double>(first[0] + static_cast<long long>(kx)));
    }
  }
  return v;
}

// EXPAND against the two-scale relation: with the detail set to 0, Reconstruct gives E(c_{j+1}) on
// level j's residual lattice, whose spline must be the coarse spline itself at every point of the
// domain (evaluated here from the B-splines, not from the pyramid's filters). The reconstruction
// test below then only checks that c_j - E(c_{j+1}) is stored and added back.
TEST(Pyramid, ExpandIsTheCoarseSplineOnTheFineLattice)
{
  std::mt19937 rng(11);
  for (const pyramid::Dims& dims : { pyramid::Dims{ { 17, 13, 7 } }, pyramid::Dims{ { 1, 12, 11 } },
         pyramid::Dims{ { 2, 3, 5 } } })
  {
    for (int n : { 1, 3, 5 })
    {
      const auto s = Random(dims[0] * dims[1] * dims[2], 43);
      pyramid::BuildOptions opt;
      opt.Degree = n;
      const auto levels = pyramid::Build<double>(s.data(), dims, opt);
      for (std::size_t j = 0; j + 1 < levels.size(); ++j)
      {
        pyramid::Level<double> zero = levels[j];
        std::fill(zero.Detail.begin(), zero.Detail.end(), 0.0);
        const std::vector<double> e = pyramid::Reconstruct(zero, levels[j + 1], n);
        const auto& F = levels[j];
        const auto& C = levels[j + 1];
        double scale = 0, worst = 0;
        for (double c : C.Approximation)
          scale = std::max(scale, std::fabs(c));
        for (int p = 0; p < 40; ++p)
        {
          std::array<double, 3> x;
          for (int a = 0; a < 3; ++a)
            x[a] = std::uniform_real_distribution<double>(0.0, static_cast<double>(dims[a] - 1))(rng);
          const double coarse = Spline3At(n, C.Approximation, C.Size, C.First, C.Log2Step, x);
          const double fine = Spline3At(n, e, F.DetailSize, F.DetailFirst, F.Log2Step, x);
          worst = std::max(worst, std::fabs(fine - coarse));
        }
        EXPECT_LT(worst, 1e-12 * std::max(1.0, scale)) << "dims " << dims[0] << "x" << dims[1] << "x" << dims[2]
                                                         << " n " << n << " level " << j;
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
      for (std::size_t j = 0; j + 1 < levels.size(); ++j)
      {
        // On the residual's lattice: the level's coefficients, 0 on the extra basis functions.
        const auto rec = pyramid::Reconstruct(levels[j], levels[j + 1], n);
        const auto& L = levels[j];
        ASSERT_EQ(rec.size(), L.DetailSize[0] * L.DetailSize[1] * L.DetailSize[2]);
        for (std::size_t z = 0; z < L.DetailSize[2]; ++z)
          for (std::size_t y = 0; y < L.DetailSize[1]; ++y)
            for (std::size_t x = 0; x < L.DetailSize[0]; ++x)
            {
              const long long k[3] = { L.DetailFirst[0] + static_cast<long long>(x) - L.First[0],
                L.DetailFirst[1] + static_cast<long long>(y) - L.First[1], L.DetailFirst[2] + static_cast<long long>(z) - L.First[2] };
              bool in = true;
              for (int a = 0; a < 3; ++a)
                in = in && k[a] >= 0 && k[a] < static_cast<long long>(L.Size[a]);
              const double want = in ? L.Approximation[k[0] + L.Size[0] * (k[1] + L.Size[1] * k[2])] : 0.0;
              ASSERT_NEAR(rec[x + L.DetailSize[0] * (y + L.DetailSize[1] * z)], want, 1e-11 * (1 + std::fabs(want)));
            }
      }
      for (int a = 0; a < 3; ++a)
      {
        // Single-slice axes stay single slices; the others are reduced.
        EXPECT_EQ(levels.back().Size[a] == 1, dims[a] == 1) << a;
      }
    }
  }
}

TEST(Pyramid, InterleavedLinesEqualOneLineAtATime)
{
  // ReduceLanes and ExpandLanes (AxisStep::Lanes lines at once) against Reduce and ExpandLine on
  // each line: the same numbers to the last bit, at the faces of the domain too.
  constexpr std::size_t W = pyramid::AxisStep::Lanes;
  for (int n : { 1, 3, 5 })
  {
    const pyramid::Filters f(n);
    for (std::size_t N : { 3, 8, 41 })
    {
      const pyramid::Domain d = pyramid::Domain::Of({ { N, 1, 1 } }, n);
      for (int j = 0; j < 2; ++j)
      {
        const pyramid::AxisLattice fine = pyramid::LatticeOnDomain(n, j, d.Lo[0], d.Hi[0]);
        const pyramid::AxisStep step(f, fine, d.Lo[0], d.Hi[0]);
        const std::size_t nf = fine.Count, nc = step.Coarse().Count;
        const auto in = Random(W * nf, 5 + static_cast<unsigned>(N) + j);
        std::vector<double> lanes(W * nc), line(nf), one(nc);
        step.ReduceLanes(in.data(), lanes.data());
        for (std::size_t w = 0; w < W; ++w)
        {
          for (std::size_t k = 0; k < nf; ++k)
            line[k] = in[k * W + w];
          step.Reduce(line.data(), one.data());
          for (std::size_t i = 0; i < nc; ++i)
            ASSERT_EQ(lanes[i * W + w], one[i]) << "reduce n " << n << " N " << N << " j " << j << " lane " << w << " i " << i;
        }
        const auto coarse = Random(W * nc, 9 + static_cast<unsigned>(N) + j);
        std::vector<double> up(W * nf), c1(nc), e1(nf);
        pyramid::ExpandLanes(step.Coarse(), coarse.data(), fine, up.data(), f);
        for (std::size_t w = 0; w < W; ++w)
        {
          for (std::size_t i = 0; i < nc; ++i)
            c1[i] = coarse[i * W + w];
          pyramid::ExpandLine(step.Coarse(), c1.data(), fine, e1.data(), f);
          for (std::size_t k = 0; k < nf; ++k)
            ASSERT_EQ(up[k * W + w], e1[k]) << "expand n " << n << " N " << N << " j " << j << " lane " << w << " k " << k;
        }
      }
    }
  }
}

template <class T>
void ExpectDetailIsTheWholeVolumeSubtraction(const pyramid::Dims& dims, int n)
{
  // Build computes detail j = c_j - EXPAND(c_{j+1}) in slabs of z; the reference here embeds c_j
  // in the residual's lattice and subtracts Expand3D (whole-volume passes): equal to the last bit.
  const auto s = Random(dims[0] * dims[1] * dims[2], 77);
  pyramid::BuildOptions opt;
  opt.Degree = n;
  opt.Levels = 2;
  const auto levels = pyramid::Build<T>(s.data(), dims, opt);
  for (std::size_t j = 0; j + 1 < levels.size(); ++j)
  {
    const auto& L = levels[j];
    const auto e = pyramid::Expand3D(levels[j + 1], L.DetailLattice(), n);
    ASSERT_EQ(L.Detail.size(), e.size());
    std::size_t i = 0;
    for (std::size_t z = 0; z < L.DetailSize[2]; ++z)
      for (std::size_t y = 0; y < L.DetailSize[1]; ++y)
        for (std::size_t x = 0; x < L.DetailSize[0]; ++x, ++i)
        {
          const long long k[3] = { L.DetailFirst[0] + static_cast<long long>(x) - L.First[0],
            L.DetailFirst[1] + static_cast<long long>(y) - L.First[1], L.DetailFirst[2] + static_cast<long long>(z) - L.First[2] };
          bool in = true;
          for (int a = 0; a < 3; ++a)
            in = in && k[a] >= 0 && k[a] < static_cast<long long>(L.Size[a]);
          T want = in ? L.Approximation[k[0] + L.Size[0] * (k[1] + L.Size[1] * k[2])] : T(0);
          want -= e[i];
          ASSERT_EQ(L.Detail[i], want) << "level " << j << " at " << x << " " << y << " " << z;
        }
  }
}

TEST(Pyramid, DetailBySlabsEqualsTheWholeVolumeSubtraction)
{
  for (int n : { 1, 3, 5 })
  {
    ExpectDetailIsTheWholeVolumeSubtraction<float>({ { 13, 10, 77 } }, n); // several slabs
    ExpectDetailIsTheWholeVolumeSubtraction<double>({ { 9, 12, 70 } }, n);
    ExpectDetailIsTheWholeVolumeSubtraction<float>({ { 21, 18, 2 } }, n); // z not reduced
  }
}

TEST(Pyramid, ConstantVolumeIsConstantAwayFromTheFaces)
{
  // The object of a constant volume is that constant on the samples' box, falling to 0 over the
  // last (n+1)/2 voxels: its projections equal the constant except within a few coarse steps of
  // the faces, where the influence of the domain's boundary decays like |z|^d (z = -0.535, the
  // Gram filter's pole, d in coarse steps).
  const pyramid::Dims dims{ { 96, 1, 1 } };
  std::vector<float> s(96, 3.5f);
  pyramid::BuildOptions opt;
  opt.Levels = 2;
  const auto levels = pyramid::Build<float>(s.data(), dims, opt);
  const pyramid::Domain d = pyramid::Domain::Of(dims, 3);
  for (std::size_t j = 1; j < levels.size(); ++j)
  {
    const auto& l = levels[j];
    const double step = std::ldexp(1.0, l.Log2Step[0]);
    for (std::size_t i = 0; i < l.Size[0]; ++i)
    {
      const double x = (l.First[0] + static_cast<double>(i)) * step;
      const double dist = std::min(x - d.Lo[0], d.Hi[0] - x) / step - 2; // coarse steps beyond the support
      if (dist < 4)
        continue;
      const float v = l.Approximation[i];
      EXPECT_NEAR(v, 3.5, 3.5 * 4.0 * std::pow(0.54, dist) + 1e-5) << "level " << j << " i " << i;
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
  // 1D in x (the other axes of length 1 contribute b^{2n+1}(0) = int beta^2 each), at levels 0-2:
  // the squared norm on the domain.
  for (int n : { 1, 3 })
  {
    for (std::size_t N : { 2u, 5u, 12u, 25u })
    {
      const auto L = Line(N, n, 900 + static_cast<unsigned>(N));
      const pyramid::Domain d = pyramid::Domain::Of({ { N, 1, 1 } }, n);
      const double b0 = wsplat::test::PiecewiseGauss(
        [&](double x) { return bspline::Value(n, x) * bspline::Value(n, x); }, { -3, -2, -1, 0, 1, 2, 3 }, 8);
      for (std::size_t j = 0; j < L.size() && j < 3; ++j)
      {
        const int lj = L[j].Log2Step[0];
        const double ref = OverDomain(
          [&](double x) {
            const double f = SplineAt(n, L[j].Approximation, L[j].First[0], lj, x);
            return f * f;
          },
          d.Lo[0], d.Hi[0], 2 * n + 2) / std::ldexp(1.0, lj); // level-j lattice units
        EXPECT_NEAR(pyramid::SplineEnergy(L[j].Approximation, L[j].Lattice(), d, n), ref * b0 * b0, 1e-11 * ref)
          << n << " " << N << " level " << j;
      }
    }
  }
}

TEST(Pyramid, PythagorasOnTheDomain)
{
  for (const pyramid::Dims& dims : { pyramid::Dims{ { 17, 9, 5 } }, pyramid::Dims{ { 16, 10, 4 } } })
  {
    const auto s = Random(dims[0] * dims[1] * dims[2], 77);
    pyramid::BuildOptions opt;
    const auto levels = pyramid::Build<double>(s.data(), dims, opt);
    const pyramid::Domain d = pyramid::Domain::Of(dims, 3);
    for (std::size_t j = 0; j + 1 < levels.size(); ++j)
    {
      // The coarse level in the fine basis (on the residual's lattice), energies on the domain.
      const auto dl = levels[j].DetailLattice();
      const auto e = pyramid::Expand3D(levels[j + 1], dl, 3);
      const double ef = pyramid::SplineEnergy(levels[j].Approximation, levels[j].Lattice(), d, 3);
      const double ec = pyramid::SplineEnergy(e, dl, d, 3);
      const double ed = pyramid::SplineEnergy(levels[j].Detail, dl, d, 3);
      const double ecc = pyramid::SplineEnergy(levels[j + 1].Approximation, levels[j + 1].Lattice(), d, 3);
      EXPECT_NEAR(ef, ec + ed, 1e-10 * ef) << "level " << j;
      EXPECT_NEAR(ec, ecc * std::ldexp(1.0, (levels[j + 1].Log2Step[0] - levels[j].Log2Step[0]) +
                          (levels[j + 1].Log2Step[1] - levels[j].Log2Step[1]) +
                          (levels[j + 1].Log2Step[2] - levels[j].Log2Step[2])),
        1e-10 * ef)
        << "level " << j;
      EXPECT_GT(ed, 1e-3 * ef);
    }
  }
}
