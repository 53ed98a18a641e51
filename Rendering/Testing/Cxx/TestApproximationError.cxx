// SPDX-License-Identifier: BSD-3-Clause
// Eqs. (10)-(11) against independent references: the error kernel against its defining periodic
// sum, and the 1D relative error against an explicit least-squares projection in the space
// domain averaged over shifts (Blu & Unser 1999: eq. (10) is that average).
#include "wsplatApproximationError.h"
#include "wsplatBSpline.h"
#include "wsplatMath.h"
#include "wsplatSliceGrid.h"
#include "wsplatSplat.h"
#include "wsplatTestLinearAlgebra.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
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

// Eq. (10) in 2D for oblique views, against a brute-force least-squares projection in the space
// domain: the splat chi (the box spline's closed form, itself checked against quadrature in
// TestSplat) sampled on a fine lattice, projected onto the tensor B-splines of step h shifted by
// tau (Gram matrix T (x) T with T(l, m) = h b^{2n_g+1}(l - m), the splines within 8 steps of the
// support, a dense solve), the squared relative error averaged over 6 x 6 shifts. Independent of
// Relative1D and of the Fourier quadrature of RelativeSplat.
namespace
{
/**
 * The shift-averaged relative L2 error of the least-squares projection of f (given on a du-lattice
 * of nq x nq samples over [-reach, reach]^2, c[j nq + i] at (-reach + (i + 1/2) du, ...)) onto the
 * tensor B-splines of degree ng and step h, averaged over 6 x 6 shifts: the Gram matrix
 * h^2 T (x) T with T(l, m) = b^{2n_g+1}(l - m), the splines within 8 steps of the support, dense solves
 * (`shifts` x `shifts` shifts, 6 unless given).
 */
double BruteForceShiftAveragedError(const std::vector<double>& c, int nq, double du, double reach, int ng, double h,
  int shifts = 6)
{
  double norm2 = 0;
  for (double v : c)
    norm2 += v * v * du * du;
  const int margin = 8;
  const int l0 = static_cast<int>(std::floor(-reach / h)) - margin - ng,
            l1 = static_cast<int>(std::ceil(reach / h)) + margin + ng;
  const int nl = l1 - l0 + 1;
  // T^-1 (the 1D Gram of the unit-step splines; the h's are applied below).
  std::vector<double> T(static_cast<std::size_t>(nl) * nl), Tinv(T.size());
  for (int a = 0; a < nl; ++a)
    for (int b = 0; b < nl; ++b)
      T[static_cast<std::size_t>(a) * nl + b] = bspline::Value(2 * ng + 1, a - b);
  for (int col = 0; col < nl; ++col)
  {
    std::vector<double> e(nl, 0.0);
    e[col] = 1.0;
    const std::vector<double> x = test::SolveDense(T, e);
    for (int r = 0; r < nl; ++r)
      Tinv[static_cast<std::size_t>(r) * nl + col] = x[r];
  }
  double mean2 = 0;
  for (int s1 = 0; s1 < shifts; ++s1)
    for (int s0 = 0; s0 < shifts; ++s0)
    {
      const double tau0 = (s0 + 0.5) / shifts, tau1 = (s1 + 0.5) / shifts;
      // B(l, m) = int f(u, v) beta(u / h - l - tau0) beta(v / h - m - tau1), separably.
      std::vector<double> wu(static_cast<std::size_t>(nq) * nl), wv(wu.size());
      for (int i = 0; i < nq; ++i)
        for (int l = 0; l < nl; ++l)
        {
          const double x = -reach + (i + 0.5) * du;
          wu[static_cast<std::size_t>(i) * nl + l] = bspline::Value(ng, x / h - (l0 + l) - tau0);
          wv[static_cast<std::size_t>(i) * nl + l] = bspline::Value(ng, x / h - (l0 + l) - tau1);
        }
      std::vector<double> rowSum(static_cast<std::size_t>(nq) * nl, 0.0); // sum_i f(i, j) wu(i, l)
      for (int j = 0; j < nq; ++j)
        for (int i = 0; i < nq; ++i)
        {
          const double v = c[static_cast<std::size_t>(j) * nq + i];
          if (v == 0)
            continue;
          for (int l = 0; l < nl; ++l)
            rowSum[static_cast<std::size_t>(j) * nl + l] += v * wu[static_cast<std::size_t>(i) * nl + l];
        }
      std::vector<double> B(static_cast<std::size_t>(nl) * nl, 0.0);
      for (int j = 0; j < nq; ++j)
        for (int m = 0; m < nl; ++m)
        {
          const double w = wv[static_cast<std::size_t>(j) * nl + m] * du * du;
          if (w == 0)
            continue;
          for (int l = 0; l < nl; ++l)
            B[static_cast<std::size_t>(l) * nl + m] += w * rowSum[static_cast<std::size_t>(j) * nl + l];
        }
      // b^T (h^2 T (x) T)^-1 b = sum (T^-1 B T^-1) . B / h^2.
      std::vector<double> TB(B.size(), 0.0);
      for (int a = 0; a < nl; ++a)
        for (int k = 0; k < nl; ++k)
          for (int b = 0; b < nl; ++b)
            TB[static_cast<std::size_t>(a) * nl + b] += Tinv[static_cast<std::size_t>(a) * nl + k] * B[static_cast<std::size_t>(k) * nl + b];
      double proj = 0;
      for (int a = 0; a < nl; ++a)
        for (int b = 0; b < nl; ++b)
        {
          double v = 0;
          for (int k = 0; k < nl; ++k)
            v += TB[static_cast<std::size_t>(a) * nl + k] * Tinv[static_cast<std::size_t>(k) * nl + b];
          proj += v * B[static_cast<std::size_t>(a) * nl + b];
        }
      mean2 += (1.0 - proj / (h * h * norm2)) / (shifts * shifts);
    }
  return std::sqrt(std::max(mean2, 0.0));
}
} // namespace

TEST(ErrorModel, ObliqueSplatErrorIsTheShiftAverageOfTheSpaceDomainError)
{
  struct View
  {
    glm::dvec3 Direction;
    glm::dmat3 A;
  };
  const View views[] = { { { 0.3, -0.5, 0.81 }, glm::dmat3(1.0) },
    { { 0.7, 0.2, 0.68 }, glm::dmat3(glm::dvec3(1.0, 0, 0), glm::dvec3(0.2, 0.8, 0), glm::dvec3(0, 0, 1.4)) } };
  double worst = 0;
  for (const View& view : views)
  {
    const ScreenFrame f = FrameFromDirectionUp(view.Direction, { 0, 1, 0 });
    const BoxSplineSplat chi(3, glm::inverse(view.A), f);
    const double du = 0.025;
    const double reach = std::max(chi.HalfExtentU(), chi.HalfExtentV()) + 0.5;
    const int nq = static_cast<int>(std::ceil(2 * reach / du));
    std::vector<double> c(static_cast<std::size_t>(nq) * nq);
    for (int j = 0; j < nq; ++j)
      for (int i = 0; i < nq; ++i)
        c[static_cast<std::size_t>(j) * nq + i] = chi.Evaluate(-reach + (i + 0.5) * du, -reach + (j + 0.5) * du);
    for (int ng : { 1, 3 })
      for (double h : { 0.7, 1.0 })
      {
        const double brute = BruteForceShiftAveragedError(c, nq, du, reach, ng, h);
        const double model = error::RelativeSplat(3, view.A, f, ng, h);
        worst = std::max(worst, std::fabs(model - brute) / brute);
        std::printf("oblique splat, n_g %d, h %.1f: eq. (10) %.5e, brute force %.5e\n", ng, h, model, brute);
        EXPECT_NEAR(model, brute, 2e-3 * brute) << "n_g " << ng << " h " << h; // measured <= 4.4e-4
      }
  }
  std::printf("oblique splats: eq. (10) within %.1e of the brute force\n", worst);
}

// Issue 46, item 10: RelativeSplatOnSliceGrid (the exact shift-averaged eq. (10) on a slice grid,
// via the splat's inner-product function) against the same space-domain projection in the grid's
// own coordinates z (screen point = Basis z): the splat chi(Basis z) sampled, projected onto the
// unit tensor B-splines in z (a linear change of variables leaves the relative error unchanged),
// for a sheared oblique view of an anisotropic lattice and a near-axis one, steps 1 and 1/2 (12 x 12
// shifts: the linear grid's error varies with the shift more than 6 x 6 average out, 0.9 % there).
TEST(ErrorModel, SliceGridSplatErrorIsTheShiftAverageOfTheSpaceDomainError)
{
  struct View
  {
    glm::dvec3 Direction;
    glm::dmat3 A;
    double Step;
  };
  const View views[] = { { { 0.35, -0.25, 0.9 }, glm::dmat3(glm::dvec3(1.0, 0, 0), glm::dvec3(0, 1.0, 0), glm::dvec3(0, 0, 1.6)), 1.0 },
    { { 0.1, 0.05, 1.0 }, glm::dmat3(1.0), 0.5 } };
  double worst = 0;
  for (const View& view : views)
  {
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(view.Direction), { 0, 1, 0 });
    SliceGrid g;
    ASSERT_TRUE(MakeSliceGrid(view.A, glm::dvec3(0.0), f, { { view.Step, view.Step, view.Step } }, g));
    const BoxSplineSplat chi(3, glm::inverse(view.A), f);
    // The splat's reach in grid coordinates: its screen half-extent through |Basis^-1|.
    const double screenReach = std::max(chi.HalfExtentU(), chi.HalfExtentV()) + 0.5;
    const glm::dmat2 inv = glm::inverse(g.Basis);
    const double gain = std::max(std::fabs(inv[0][0]) + std::fabs(inv[1][0]), std::fabs(inv[0][1]) + std::fabs(inv[1][1]));
    const double reach = screenReach * gain, du = reach / 320.0;
    const int nq = static_cast<int>(std::ceil(2 * reach / du));
    std::vector<double> c(static_cast<std::size_t>(nq) * nq);
    for (int j = 0; j < nq; ++j)
      for (int i = 0; i < nq; ++i)
      {
        const glm::dvec2 x = g.Basis * glm::dvec2(-reach + (i + 0.5) * du, -reach + (j + 0.5) * du);
        c[static_cast<std::size_t>(j) * nq + i] = chi.Evaluate(x.x, x.y);
      }
    for (int ng : { 1, 3 })
    {
      const double brute = BruteForceShiftAveragedError(c, nq, du, reach, ng, 1.0, 12);
      const double exact = error::RelativeSplatOnSliceGrid(3, ng, g);
      worst = std::max(worst, std::fabs(exact - brute) / brute);
      std::printf("slice grid, t (%.2f, %.2f, %.2f), steps %g x %g, n_g %d: exact %.5e, brute force %.5e\n", view.Direction.x,
        view.Direction.y, view.Direction.z, g.Steps[0].Value(), g.Steps[1].Value(), ng, exact, brute);
      EXPECT_NEAR(exact, brute, 5e-4 * brute) << "n_g " << ng; // measured <= 6e-5
    }
  }
  std::printf("slice grids: RelativeSplatOnSliceGrid within %.1e of the brute force\n", worst);
}
