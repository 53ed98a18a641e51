// SPDX-License-Identifier: BSD-3-Clause
// Least-squares kernel tables (eq. (12)): table + dual -> spline equals the orthogonal projection
// of a splat onto the grid space computed by a direct Galerkin solve (inner products by 2D
// quadrature of the exact splat, Gram system solved densely); the table's own error and its
// O(Q^-2) convergence.
#include "wsplatBSpline.h"
#include "wsplatGridFilters.h"
#include "wsplatKernelTable.h"
#include "wsplatTestLinearAlgebra.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

using namespace wsplat;

TEST(KernelTable, TableErrorAndConvergence)
{
  const ScreenFrame f = FrameFromDirectionUp({ 0.3, -0.5, 0.8 }, { 0, 1, 0 });
  const BoxSplineSplat s(3, glm::dmat3(1.0), f);
  double prev = 0;
  for (int q : { 8, 16, 32 })
  {
    KernelTable t;
    t.Build(s, 1.0, 3, q, KernelTable::Kind::LeastSquares);
    double maxErr = 0, maxVal = 0;
    for (int i = 0; i < 60; ++i)
    {
      const double u = -4.7 + 0.157 * i, v = 3.9 - 0.131 * i;
      const double ref = t.Direct(u, v);
      maxErr = std::max(maxErr, std::fabs(t.Lookup(u, v) - ref));
      maxVal = std::max(maxVal, std::fabs(ref));
    }
    const double rel = maxErr / maxVal;
    std::printf("Q = %d: max relative table error %.2e, build %.4f s\n", q, rel, t.BuildSeconds());
    if (q == 32)
    {
      EXPECT_LT(rel, 1e-3);
      EXPECT_LT(rel, prev / 3.0); // O(Q^-2)
    }
    prev = rel;
    EXPECT_NEAR(t.Mass(), 1.0, 1e-6); // partition of unity: sum over the lattice = splat mass / H^2
  }
}

TEST(KernelTable, TablePlusDualToSplineIsTheOrthogonalProjection)
{
  const ScreenFrame f = FrameFromDirectionUp({ 0.2, 0.9, -0.4 }, { 0, 0, 1 });
  const BoxSplineSplat s(3, glm::dmat3(1.0), f);
  const double H = 1.0;
  const int ng = 3;
  const glm::dvec2 p0(0.37, -0.21); // splat centre on the screen
  const int L = 24, n = 2 * L + 1;  // nodes -L..L per axis
  // Reference inner products g(l) = 1/H^2 <chi(. - p0), beta((. - H l)/H)>, 2D Gauss quadrature.
  const auto rule = wsplat::test::GaussLegendre(6);
  const int cells = 4;
  auto inner = [&](int lu, int lv) {
    double sum = 0;
    const double half = 0.5 * (ng + 1);
    for (int cy = 0; cy < (ng + 1) * cells; ++cy)
      for (int cx = 0; cx < (ng + 1) * cells; ++cx)
        for (const auto& ry : rule)
          for (const auto& rx : rule)
          {
            const double tx = -half + (cx + 0.5 + 0.5 * rx.first) / cells;
            const double ty = -half + (cy + 0.5 + 0.5 * ry.first) / cells;
            const double w = 0.25 * rx.second * ry.second / (cells * cells);
            sum += w * bspline::Value(ng, tx) * bspline::Value(ng, ty) *
              s.Evaluate(H * (lu + tx) - p0.x, H * (lv + ty) - p0.y);
          }
    return sum;
  };
  // Separable Gram matrix b^7 (x) b^7: solve rows then columns with a dense 1D system.
  const std::vector<double> b7 = bspline::SampledKernel(2 * ng + 1);
  std::vector<double> G(n * n, 0.0);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (std::abs(i - j) <= 3)
        G[i * n + j] = b7[i - j + 3];
  Grid2D dual;
  dual.Nu = dual.Nv = n;
  dual.OriginU = dual.OriginV = -L * H;
  dual.Step = H;
  dual.Values.assign(n * n, 0.0);
  std::vector<double> gref(n * n, 0.0);
  const int R = 8;
  for (int lv = -R; lv <= R; ++lv)
    for (int lu = -R; lu <= R; ++lu)
      gref[(lv + L) * n + lu + L] = inner(lu, lv);
  std::vector<double> aref = gref;
  for (int r = 0; r < n; ++r)
  {
    std::vector<double> row(aref.begin() + r * n, aref.begin() + (r + 1) * n);
    row = test::SolveDense(G, row);
    std::copy(row.begin(), row.end(), aref.begin() + r * n);
  }
  for (int c = 0; c < n; ++c)
  {
    std::vector<double> col(n);
    for (int r = 0; r < n; ++r)
      col[r] = aref[r * n + c];
    col = test::SolveDense(G, col);
    for (int r = 0; r < n; ++r)
      aref[r * n + c] = col[r];
  }
  // The table path: xi(H l - p0), then dual -> spline with mirror boundaries.
  KernelTable t;
  t.Build(s, H, ng, 32, KernelTable::Kind::LeastSquares);
  for (int lv = -L; lv <= L; ++lv)
    for (int lu = -L; lu <= L; ++lu)
      dual.Values[(lv + L) * n + lu + L] = t.Lookup(H * lu - p0.x, H * lv - p0.y);
  double gErr = 0, gMax = 0;
  for (int i = 0; i < n * n; ++i)
  {
    gErr = std::max(gErr, std::fabs(dual.Values[i] - gref[i]));
    gMax = std::max(gMax, std::fabs(gref[i]));
  }
  DualToSpline(dual, ng);
  double aErr = 0, aMax = 0;
  for (int lv = -12; lv <= 12; ++lv)
    for (int lu = -12; lu <= 12; ++lu)
    {
      const int i = (lv + L) * n + lu + L;
      aErr = std::max(aErr, std::fabs(dual.Values[i] - aref[i]));
      aMax = std::max(aMax, std::fabs(aref[i]));
    }
  std::printf("dual coefficients: max rel error %.2e; spline coefficients: %.2e\n", gErr / gMax, aErr / aMax);
  EXPECT_LT(gErr / gMax, 1e-3);
  EXPECT_LT(aErr / aMax, 3e-3);
}

TEST(KernelTable, SampledTableIsTheSplat)
{
  const ScreenFrame f = FrameFromDirectionUp({ 1, 1, 1 }, { 0, 0, 1 });
  const BoxSplineSplat s(3, glm::dmat3(1.0), f);
  KernelTable t;
  t.Build(s, 0.5, 0, 16, KernelTable::Kind::Sampled);
  for (int i = 0; i < 50; ++i)
  {
    const double u = -2.0 + 0.08 * i, v = 1.5 - 0.06 * i;
    EXPECT_NEAR(t.Lookup(u, v), s.Evaluate(u, v), 2e-3);
  }
}

TEST(KernelTable, BadArguments)
{
  const BoxSplineSplat s(3, glm::dmat3(1.0), ScreenFrame());
  KernelTable t;
  EXPECT_THROW(t.Build(s, 0.0, 3, 16, KernelTable::Kind::LeastSquares), std::invalid_argument);
  EXPECT_THROW(t.Build(s, 1.0, 2, 16, KernelTable::Kind::LeastSquares), std::invalid_argument);
  EXPECT_THROW(t.Build(s, 1.0, 3, 0, KernelTable::Kind::LeastSquares), std::invalid_argument);
}
