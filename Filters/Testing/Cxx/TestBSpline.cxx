// SPDX-License-Identifier: BSD-3-Clause
// B-spline values, Fourier transforms, sampled kernels, poles and the direct transform,
// against closed forms, quadrature and the interpolation condition.
#include "wsplatBSpline.h"
#include "wsplatPyramid.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace wsplat;

TEST(BSpline, CubicClosedForm)
{
  for (double x = -2.5; x <= 2.5; x += 0.01)
  {
    const double a = std::fabs(x);
    const double ref = a < 1 ? 2.0 / 3.0 - a * a + a * a * a / 2 : (a < 2 ? std::pow(2 - a, 3) / 6 : 0.0);
    EXPECT_NEAR(bspline::Value(3, x), ref, 1e-15) << x;
  }
  EXPECT_DOUBLE_EQ(bspline::Value(0, 0.5), 0.5);
  EXPECT_DOUBLE_EQ(bspline::Value(1, 0.25), 0.75);
}

TEST(BSpline, PartitionOfUnityAndIntegral)
{
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int n = 0; n <= bspline::MaxDegree; ++n)
  {
    for (int t = 0; t < 20; ++t)
    {
      const double x = u(rng);
      double s = 0;
      for (int k = -10; k <= 10; ++k)
      {
        s += bspline::Value(n, x - k);
      }
      EXPECT_NEAR(s, 1.0, 1e-13) << "n=" << n << " x=" << x;
    }
    if (n < bspline::MaxDegree)
    {
      // Integral against piecewise Gauss quadrature of Value on its knots.
      const double half = 0.5 * (n + 1);
      for (double x : { -1.3, -0.2, 0.0, 0.7, 2.1 })
      {
        std::vector<double> knots{ -half };
        for (double k = -half + 1; k < x; k += 1)
        {
          knots.push_back(k);
        }
        knots.push_back(std::max(-half, std::min(x, half)));
        const double ref = x <= -half ? 0.0
                                      : wsplat::test::PiecewiseGauss(
                                          [&](double y) { return bspline::Value(n, y); }, knots, 8);
        EXPECT_NEAR(bspline::Integral(n, x), ref + (x > half ? 0.0 : 0.0), 1e-13) << n << " " << x;
      }
    }
  }
}

TEST(BSpline, FourierTransformAgainstQuadrature)
{
  for (int n = 0; n <= 5; ++n)
  {
    const double half = 0.5 * (n + 1);
    std::vector<double> knots;
    for (double k = -half; k <= half + 1e-12; k += 1)
    {
      knots.push_back(k);
    }
    for (double w : { 0.0, 0.3, 1.0, 3.14159, 7.5, 20.0 })
    {
      const double ref = wsplat::test::PiecewiseGauss(
        [&](double x) { return bspline::Value(n, x) * std::cos(w * x); }, knots, 24);
      EXPECT_NEAR(bspline::FourierTransform(n, w), ref, 1e-13) << n << " " << w;
    }
  }
}

TEST(BSpline, SampledKernels)
{
  const auto b3 = bspline::SampledKernel(3);
  ASSERT_EQ(b3.size(), 3u);
  EXPECT_DOUBLE_EQ(b3[0], 1.0 / 6);
  EXPECT_DOUBLE_EQ(b3[1], 2.0 / 3);
  const auto b7 = bspline::SampledKernel(7);
  ASSERT_EQ(b7.size(), 7u);
  const double ref7[4] = { 2416.0 / 5040, 1191.0 / 5040, 120.0 / 5040, 1.0 / 5040 };
  for (int k = 0; k < 4; ++k)
  {
    EXPECT_DOUBLE_EQ(b7[3 + k], ref7[k]);
    EXPECT_DOUBLE_EQ(b7[3 - k], ref7[k]);
  }
  for (int n = 0; n <= bspline::MaxDegree; ++n)
  {
    const auto b = bspline::SampledKernel(n);
    const int K = bspline::KernelRadius(n);
    for (int k = -K; k <= K; ++k)
    {
      EXPECT_NEAR(b[k + K], bspline::Value(n, k), 1e-15);
    }
  }
}

TEST(BSpline, Poles)
{
  EXPECT_NEAR(bspline::Poles(3)[0], -0.26794919243112270647, 2e-16);
  EXPECT_NEAR(bspline::Poles(2)[0], -0.17157287525380990239, 2e-16);
  const auto p5 = bspline::Poles(5);
  EXPECT_NEAR(p5[0], -0.43057534709997379, 1e-15);
  EXPECT_NEAR(p5[1], -0.043096288203264653, 1e-16);
  const auto p7 = bspline::Poles(7);
  EXPECT_NEAR(p7[0], -0.53528043079643816554, 1e-15);
  EXPECT_NEAR(p7[1], -0.12255461519232669052, 1e-15);
  EXPECT_NEAR(p7[2], -0.0091486948096082769286, 1e-16);
  for (int n = 2; n <= bspline::MaxDegree; ++n)
  {
    const auto b = bspline::SampledKernel(n);
    const int K = n / 2;
    for (double z : bspline::Poles(n))
    {
      // z is a root of B(z) = sum_k b(k) z^k; scale by z^K to compare with the largest term.
      long double s = 0;
      for (int k = -K; k <= K; ++k)
      {
        s += b[k + K] * std::pow(static_cast<long double>(z), k + K);
      }
      EXPECT_LT(std::fabs(static_cast<double>(s)), 1e-16) << "n=" << n << " z=" << z;
      EXPECT_GT(z, -1.0);
      EXPECT_LT(z, 0.0);
    }
  }
}

namespace
{
// Value of the mirror-extended spline sum_k c~(k) beta^n(x-k) at x.
double SplineValue(const std::vector<double>& c, int n, double x)
{
  const int R = (n + 2) / 2 + 1;
  double s = 0;
  const long long k0 = static_cast<long long>(std::floor(x));
  for (long long k = k0 - R; k <= k0 + R; ++k)
  {
    s += c[pyramid::MirrorIndex(k, c.size())] * bspline::Value(n, x - static_cast<double>(k));
  }
  return s;
}
} // namespace

TEST(BSpline, DirectTransformInterpolatesInDouble)
{
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int n = 0; n <= 7; ++n)
  {
    for (std::size_t len : { 1u, 2u, 3u, 4u, 5u, 17u, 64u, 101u })
    {
      std::vector<double> s(len);
      for (auto& v : s)
      {
        v = g(rng);
      }
      std::vector<double> c = s;
      bspline::DirectTransformLine(c.data(), len, bspline::Poles(n));
      double maxErr = 0, maxVal = 0;
      for (std::size_t k = 0; k < len; ++k)
      {
        maxErr = std::max(maxErr, std::fabs(SplineValue(c, n, static_cast<double>(k)) - s[k]));
        maxVal = std::max(maxVal, std::fabs(s[k]));
      }
      EXPECT_LE(maxErr, 1e-12 * maxVal) << "n=" << n << " len=" << len;
    }
  }
}

TEST(BSpline, DirectTransform3DFloatAndDouble)
{
  const pyramid::Dims dims{ { 7, 4, 5 } };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-100, 100);
  std::vector<double> s(7 * 4 * 5);
  for (auto& v : s)
  {
    v = u(rng);
  }
  std::vector<double> cd = s;
  std::vector<float> cf(s.begin(), s.end());
  bspline::DirectTransform3D(cd.data(), dims, 3);
  bspline::DirectTransform3D(cf.data(), dims, 3);
  // Sample the tensor spline at the grid points.
  auto at = [&](const auto& c, int x, int y, int z) {
    double v = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
        {
          const std::size_t i = pyramid::MirrorIndex(x + dx, 7) +
            7 * (pyramid::MirrorIndex(y + dy, 4) + 4 * pyramid::MirrorIndex(z + dz, 5));
          v += c[i] * bspline::Value(3, dx) * bspline::Value(3, dy) * bspline::Value(3, dz);
        }
    return v;
  };
  double ed = 0, ef = 0;
  for (int z = 0; z < 5; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 7; ++x)
      {
        const double ref = s[x + 7 * (y + 4 * z)];
        ed = std::max(ed, std::fabs(at(cd, x, y, z) - ref) / 100);
        ef = std::max(ef, std::fabs(at(cf, x, y, z) - ref) / 100);
      }
  EXPECT_LE(ed, 1e-12);
  EXPECT_LE(ef, 1e-5);
  EXPECT_GT(ef, 0.0); // float storage really is float
}

TEST(BSpline, InterleavedLinesEqualOneLineAtATime)
{
  // DirectTransformLines (the 3D transform's lines across x, 16 at a time) performs each line's
  // operations in the scalar order: bit-identical to DirectTransformLine, short lines (horizon
  // beyond the mirror period) and long ones, one pole and two.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int degree : { 3, 5 })
    for (std::size_t n : { 2, 3, 5, 40, 700 })
    {
      const std::size_t W = 13;
      std::vector<double> lanes(n * W);
      for (double& v : lanes)
        v = u(rng);
      std::vector<std::vector<double>> lines(W, std::vector<double>(n));
      for (std::size_t w = 0; w < W; ++w)
        for (std::size_t k = 0; k < n; ++k)
          lines[w][k] = lanes[k * W + w];
      bspline::DirectTransformLines(lanes.data(), n, W, bspline::Poles(degree));
      for (std::size_t w = 0; w < W; ++w)
      {
        bspline::DirectTransformLine(lines[w].data(), n, bspline::Poles(degree));
        for (std::size_t k = 0; k < n; ++k)
          ASSERT_EQ(lanes[k * W + w], lines[w][k]) << "degree " << degree << " n " << n << " line " << w;
      }
    }
  // The 3D transform with partial tiles (37 = 2 x 16 + 5) against the lines one by one.
  const pyramid::Dims dims{ { 37, 23, 19 } };
  std::vector<float> v(37 * 23 * 19);
  for (float& x : v)
    x = static_cast<float>(u(rng));
  std::vector<float> ref = v;
  const std::size_t stride[3] = { 1, 37, 37 * 23 };
  for (int a = 0; a < 3; ++a)
  {
    const int b = a == 0 ? 1 : 0, c = a == 2 ? 1 : 2;
    std::vector<double> line(dims[a]);
    for (std::size_t j = 0; j < dims[c]; ++j)
      for (std::size_t i = 0; i < dims[b]; ++i)
      {
        float* p = ref.data() + i * stride[b] + j * stride[c];
        for (std::size_t k = 0; k < dims[a]; ++k)
          line[k] = p[k * stride[a]];
        bspline::DirectTransformLine(line.data(), dims[a], bspline::Poles(3));
        for (std::size_t k = 0; k < dims[a]; ++k)
          p[k * stride[a]] = static_cast<float>(line[k]);
      }
  }
  bspline::DirectTransform3D(v.data(), dims, 3);
  for (std::size_t i = 0; i < v.size(); ++i)
    ASSERT_EQ(v[i], ref[i]) << i;
}

TEST(BSpline, BadDegree)
{
  EXPECT_THROW(bspline::Value(12, 0.0), std::invalid_argument);
  EXPECT_THROW(bspline::Value(-1, 0.0), std::invalid_argument);
  EXPECT_THROW(bspline::TwoScaleFilter(2), std::invalid_argument);
}
