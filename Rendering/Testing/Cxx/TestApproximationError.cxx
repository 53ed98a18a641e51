// SPDX-License-Identifier: BSD-3-Clause
// Eqs. (10)-(11) against independent references: the error kernel against its defining periodic
// sum, and the 1D relative error against an explicit least-squares projection in the space
// domain averaged over shifts (Blu & Unser 1999: eq. (10) is that average).
#include "wsplatApproximationError.h"
#include "wsplatBSpline.h"
#include "wsplatMath.h"
#include "wsplatTestLinearAlgebra.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace wsplat;

namespace
{
// Relative L2 error of the least-squares projection of beta^3(x - tau) onto splines of degree
// ng and step h, by explicit inner products (exact piecewise Gauss) and a dense Gram solve.
double SpaceDomainError(int ng, double h, double tau)
{
  const int L = static_cast<int>(std::ceil(2.0 / h)) + 40; // nodes -L..L
  const int n = 2 * L + 1;
  std::vector<double> G(n * n), g(n);
  auto knotsOf = [&](double a, double b, int l) {
    std::vector<double> k;
    for (double x = std::ceil(a - tau) + tau; x <= b; x += 1)
      k.push_back(x);
    const double half = 0.5 * (ng + 1);
    for (double m = -half; m <= half + 1e-12; m += 1)
      k.push_back(h * (l + m));
    k.push_back(a);
    k.push_back(b);
    std::sort(k.begin(), k.end());
    std::vector<double> out;
    for (double x : k)
      if (x >= a && x <= b && (out.empty() || x > out.back()))
        out.push_back(x);
    return out;
  };
  for (int i = 0; i < n; ++i)
  {
    const int l = i - L;
    const double a = std::max(tau - 2.0, h * (l - 0.5 * (ng + 1)));
    const double b = std::min(tau + 2.0, h * (l + 0.5 * (ng + 1)));
    g[i] = a < b ? wsplat::test::PiecewiseGauss(
                     [&](double x) { return bspline::Value(3, x - tau) * bspline::Value(ng, x / h - l); },
                     knotsOf(a, b, l), 8)
                 : 0.0;
    for (int j = 0; j < n; ++j)
    {
      // <beta(x/h - l), beta(x/h - m)> = h b^{2ng+1}(l - m), by quadrature as well
      const int m = j - L;
      const double lo = h * (std::max(l, m) - 0.5 * (ng + 1)), hi = h * (std::min(l, m) + 0.5 * (ng + 1));
      if (lo >= hi)
        continue;
      std::vector<double> k;
      for (double x = lo; x <= hi + 1e-12; x += 0.5 * h)
        k.push_back(x);
      G[i * n + j] = wsplat::test::PiecewiseGauss(
        [&](double x) { return bspline::Value(ng, x / h - l) * bspline::Value(ng, x / h - m); }, k, 8);
    }
  }
  const std::vector<double> a = test::SolveDense(G, g);
  double proj = 0;
  for (int i = 0; i < n; ++i)
    proj += a[i] * g[i];
  const double f2 = bspline::SampledKernel(7)[3]; // |beta^3|^2 = b^7(0)
  return std::sqrt(std::max(0.0, 1.0 - proj / f2));
}
} // namespace

TEST(ErrorModel, KernelAgainstItsPeriodicSum)
{
  for (int ng : { 0, 1, 3, 5 })
  {
    for (double w : { 0.1, 1.0, 2.5, 3.1, 4.0 })
    {
      long double s = 0;
      const int N = ng == 0 ? 200000 : 2000;
      for (int k = -N; k <= N; ++k)
      {
        const double b = bspline::FourierTransform(ng, w + 2 * Pi * k);
        s += static_cast<long double>(b) * b;
      }
      const double b0 = bspline::FourierTransform(ng, w);
      const double ref = 1.0 - b0 * b0 / static_cast<double>(s);
      EXPECT_NEAR(error::Kernel(ng, w), ref, ng == 0 ? 2e-6 : 1e-11) << ng << " " << w;
    }
  }
  EXPECT_NEAR(error::Kernel(3, 0.0), 0.0, 1e-15);
}

TEST(ErrorModel, OneDimensionalErrorIsTheShiftAverageOfTheSpaceDomainError)
{
  for (int ng : { 0, 1, 3 })
  {
    for (double h : { 1.0, 0.5 })
    {
      double mean2 = 0;
      const int shifts = 16;
      for (int k = 0; k < shifts; ++k)
      {
        const double e = SpaceDomainError(ng, h, (k + 0.5) * h / shifts);
        mean2 += e * e / shifts;
      }
      const double model = error::Relative1D(3, ng, h);
      EXPECT_NEAR(model, std::sqrt(mean2), 2e-3 * model) << "ng=" << ng << " h=" << h;
    }
  }
}

TEST(ErrorModel, AxisAlignedSplatIsTheTensorOfTwo1DErrors)
{
  const ScreenFrame f = FrameFromDirectionUp({ 0, 0, 1 }, { 0, 1, 0 });
  for (int ng : { 0, 1, 3 })
  {
    for (double h : { 1.0, 0.5 })
    {
      const double e = error::Relative1D(3, ng, h);
      const double ref = std::sqrt(2 * e * e - e * e * e * e);
      EXPECT_NEAR(error::RelativeSplat(3, glm::dmat3(1.0), f, ng, h), ref, 2e-3 * ref) << ng << " " << h;
    }
  }
}

TEST(ErrorModel, DecreasesWithStepAndDegree)
{
  for (int ng : { 0, 1, 3, 5 })
  {
    EXPECT_LT(error::Relative1D(3, ng, 0.5), error::Relative1D(3, ng, 1.0));
  }
  EXPECT_LT(error::Relative1D(3, 3, 1.0), error::Relative1D(3, 1, 1.0));
  EXPECT_LT(error::Relative1D(3, 1, 1.0), error::Relative1D(3, 0, 1.0));
}

TEST(ErrorModel, AxisAlignedCutIsTheOneDimensionalError)
{
  // Seen along z, chi(u, 0) = beta^3(u) beta^3(0): the cut's relative error is eq. (10) in 1D.
  const ScreenFrame f = FrameFromDirectionUp({ 0, 0, 1 }, { 0, 1, 0 });
  for (int ng : { 0, 1, 3 })
  {
    for (double h : { 1.0, 0.5 })
    {
      const double ref = error::Relative1D(3, ng, h);
      EXPECT_NEAR(error::RelativeCut(3, glm::dmat3(1.0), f, 0.0, ng, h), ref, 2e-3 * ref) << ng << " " << h;
    }
  }
}
