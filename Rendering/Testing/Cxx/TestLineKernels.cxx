// SPDX-License-Identifier: BSD-3-Clause
// The exact 1D pieces of the slice stencils against independent references: Gauss rules against
// the moments of x^k, the scaled B-spline and the B-spline correlation against the closed-form
// B-splines (a correlation of unit B-splines is the B-spline of the summed degree plus one) and
// against adaptive quadrature, and the line integral of their products against adaptive quadrature.
#include "wsplatBSpline.h"
#include "wsplatLineKernels.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

using namespace wsplat;

TEST(LineKernels, GaussRulesIntegratePolynomialsExactly)
{
  for (int n = 1; n <= 40; ++n)
  {
    const GaussLegendreRule& g = GaussLegendre(n);
    ASSERT_EQ(static_cast<int>(g.X.size()), n);
    for (int k = 0; k <= 2 * n - 1; ++k)
    {
      double s = 0;
      for (int i = 0; i < n; ++i)
        s += g.W[i] * std::pow(g.X[i], k);
      const double exact = k % 2 ? 0.0 : 2.0 / (k + 1);
      EXPECT_NEAR(s, exact, 2e-14) << "n " << n << " k " << k;
    }
  }
  EXPECT_THROW(GaussLegendre(0), std::invalid_argument);
  EXPECT_THROW(GaussLegendre(65), std::invalid_argument);
}

TEST(LineKernels, ScaledBSplineIsTheScaledBSpline)
{
  const int ratios[][2] = { { 1, 1 }, { 2, 1 }, { 1, 2 }, { 3, 4 }, { 4, 3 }, { 1, 16 } };
  for (int n = 0; n <= 7; ++n)
  {
    for (const auto& r : ratios)
    {
      const UniformPiecewisePolynomial f = ScaledBSpline(n, r[0], r[1]);
      const double h = static_cast<double>(r[0]) / r[1];
      double worst = 0;
      for (int i = 0; i < 400; ++i)
      {
        const double x = (i - 200 + 0.37) / 200.0 * (n + 2) / h; // avoids the knots
        worst = std::max(worst, std::fabs(f.Evaluate(x) - h * bspline::Value(n, h * x)));
      }
      EXPECT_LT(worst, 1e-13 * h) << "n " << n << " p/m " << r[0] << "/" << r[1];
    }
  }
}

TEST(LineKernels, CorrelationOfUnitBSplinesIsTheBSplineOfTheSummedDegree)
{
  for (int n : { 0, 1, 2, 3, 5 })
  {
    for (int g : { 0, 1, 3, 5, 7 })
    {
      if (n + g + 1 > bspline::MaxDegree)
        continue;
      // The integral (Gauss on the knot intervals) against the closed form, and the piecewise
      // polynomial of unit steps against the integral.
      const UniformPiecewisePolynomial K = ScaledCorrelation(n, g, 1, 1);
      EXPECT_EQ(K.GetDegree(), n + g + 1);
      double worst = 0, worstK = 0;
      for (int i = 0; i < 500; ++i)
      {
        const double e = (i - 250 + 0.31) / 250.0 * (0.5 * (n + g + 2) + 1);
        const double direct = ScaledCorrelationDirect(n, g, 1.0, e);
        worst = std::max(worst, std::fabs(direct - bspline::Value(n + g + 1, e)));
        worstK = std::max(worstK, std::fabs(K.Evaluate(e) - direct));
      }
      EXPECT_LT(worst, 2e-14) << "n " << n << " g " << g;
      EXPECT_LT(worstK, 2e-14) << "n " << n << " g " << g;
    }
  }
}

TEST(LineKernels, CorrelationMatchesAdaptiveQuadrature)
{
  const int ratios[][2] = { { 2, 1 }, { 1, 2 }, { 3, 4 }, { 4, 3 }, { 2, 3 }, { 1, 16 } };
  for (const auto& r : ratios)
  {
    for (int n : { 1, 3 })
    {
      for (int g : { 0, 1, 3 })
      {
        const UniformPiecewisePolynomial K = ScaledCorrelation(n, g, r[0], r[1]);
        const double h = static_cast<double>(r[0]) / r[1];
        const double R = 0.5 * (n + 1) / h + 0.5 * (g + 1);
        for (int i = 0; i < 23; ++i)
        {
          const double e = -R - 0.5 + (2 * R + 1) * (i + 0.41) / 23.0;
          auto f = [&](double u) { return h * bspline::Value(n, h * u) * bspline::Value(g, e - u); };
          // Gauss on the pieces between the knots of both factors (exact for the polynomial pieces).
          std::vector<double> knots;
          for (int k = 0; k <= n + 1; ++k)
            knots.push_back((k - 0.5 * (n + 1)) / h);
          for (int k = 0; k <= g + 1; ++k)
            knots.push_back(e - (k - 0.5 * (g + 1)));
          std::sort(knots.begin(), knots.end());
          const double ref = wsplat::test::PiecewiseGauss(f, knots, 12);
          EXPECT_NEAR(K.Evaluate(e), ref, 1e-13) << "h " << h << " n " << n << " g " << g << " e " << e;
        }
      }
    }
  }
}

TEST(LineKernels, LineIntegralMatchesAdaptiveQuadrature)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1, 1);
  const UniformPiecewisePolynomial& K1 = CachedScaledCorrelation(3, 3, 1, 1);
  const UniformPiecewisePolynomial& K2 = CachedScaledCorrelation(3, 3, 1, 2);
  for (int t = 0; t < 40; ++t)
  {
    const double c1 = 1.5 * U(rng), c2 = t % 5 == 0 ? 0.0 : 2.5 * U(rng);
    const double x1 = 5 * U(rng), x2 = 7 * U(rng);
    auto f = [&](double w) { return bspline::Value(3, w) * K1.Evaluate(x1 - w * c1) * K2.Evaluate(x2 - w * c2); };
    const double ref = wsplat::test::AdaptiveBisection(f, -2, 2, 1e-15, wsplat::test::Kronrod15(f, -2, 2));
    EXPECT_NEAR(LineIntegral(3, K1, K2, c1, c2, x1, x2), ref, 1e-13) << c1 << " " << c2 << " " << x1 << " " << x2;
  }
  // A lattice accumulation equals the point values (phase, offsets and scale).
  std::vector<double> lattice(9 * 7, 0.0);
  AccumulateLineIntegral(3, K1, K2, 0.7, -0.4, 0.3, 0.8, -4, 9, -3, 7, 2.5, lattice.data());
  for (int l2 = -3; l2 < 4; ++l2)
    for (int l1 = -4; l1 < 5; ++l1)
      EXPECT_NEAR(lattice[(l2 + 3) * 9 + (l1 + 4)], 2.5 * LineIntegral(3, K1, K2, 0.7, -0.4, l1 - 0.3, l2 - 0.8), 1e-15);
}

TEST(LineKernels, BadArguments)
{
  EXPECT_THROW(ScaledBSpline(-1, 1, 1), std::invalid_argument);
  EXPECT_THROW(ScaledCorrelation(3, 12, 1, 1), std::invalid_argument);
  EXPECT_THROW(ScaledCorrelation(3, 3, 0, 1), std::invalid_argument);
}
