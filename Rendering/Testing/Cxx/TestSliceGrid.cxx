// SPDX-License-Identifier: BSD-3-Clause
// The slice grid of a view against independent references: its geometry against the direct
// projection of lattice points, its stencils against eq. (12) integrated by brute force from the
// exact splat (wsplatSplat.h), their mass against the closed form |det A| / |det Basis|, and the
// exact eq. (10) of the grid against the paper's Fourier-domain quadrature (wsplatApproximationError.h).
#include "wsplatBSpline.h"
#include "wsplatApproximationError.h"
#include "wsplatSliceGrid.h"
#include "wsplatSplat.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
glm::dmat3 Rotated(const glm::dvec3& spacing)
{
  // A rotated, anisotropic lattice: R diag(spacing).
  const double a = 0.4, b = -0.7;
  const glm::dmat3 Rz(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  const glm::dmat3 Rx(1, 0, 0, 0, std::cos(b), std::sin(b), 0, -std::sin(b), std::cos(b));
  return Rz * Rx * glm::dmat3(spacing.x, 0, 0, 0, spacing.y, 0, 0, 0, spacing.z);
}

struct Case
{
  glm::dvec3 Direction;
  double Step;
  glm::dmat3 A;
};

std::vector<Case> Cases()
{
  return { { { 0.48, -0.36, 0.8 }, 1.0, glm::dmat3(1.0) }, { { 1, 1, 1 }, 0.5, glm::dmat3(1.0) },
    { { 0.2, 0.9, -0.3 }, 2.0, glm::dmat3(1.0) }, { { 0.3, -0.2, 0.9 }, 2.0 / 3.0, Rotated({ 1.0, 1.3, 0.8 }) },
    { { 0, 0, 1 }, 1.0, glm::dmat3(1.0) } };
}

ScreenFrame FrameOf(const glm::dvec3& d)
{
  return FrameFromDirectionUp(d, std::fabs(glm::normalize(d).y) > 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
}

/// Eq. (12) by brute force: int chi(Basis (z - phase)) beta(z_0 - d_0) beta(z_1 - d_1) dz over the
/// grid B-spline's support, 8 x 8 sub-cells per unit cell, 6 x 6 Gauss points each.
double BruteForceStencil(const BoxSplineSplat& splat, const SliceGrid& g, int ng, const glm::dvec2& phase, int d0, int d1)
{
  static const auto rule = wsplat::test::GaussLegendre(6);
  const double half = 0.5 * (ng + 1);
  const int sub = 8;
  double sum = 0;
  for (int cy = 0; cy < (ng + 1) * sub; ++cy)
    for (int cx = 0; cx < (ng + 1) * sub; ++cx)
    {
      const double x0 = d0 - half + static_cast<double>(cx) / sub, y0 = d1 - half + static_cast<double>(cy) / sub;
      for (const auto& ry : rule)
        for (const auto& rx : rule)
        {
          const glm::dvec2 z(x0 + 0.5 / sub * (rx.first + 1), y0 + 0.5 / sub * (ry.first + 1));
          const glm::dvec2 y = g.Basis * (z - phase);
          sum += rx.second * ry.second * bspline::Value(ng, z.x - d0) * bspline::Value(ng, z.y - d1) * splat.Evaluate(y.x, y.y);
        }
    }
  return sum * 0.25 / (sub * sub);
}
} // namespace

TEST(SliceGrid, SnapStepPicksTheNearestRatio)
{
  RationalStep s;
  ASSERT_TRUE(SnapStep(1.0, s));
  EXPECT_EQ(s.P, 1);
  EXPECT_EQ(s.M, 1);
  ASSERT_TRUE(SnapStep(0.25, s));
  EXPECT_EQ(s.M, 4);
  ASSERT_TRUE(SnapStep(0.7, s)); // 2/3 is nearer than 3/4 in log scale (5/7 has P M > 16)
  EXPECT_EQ(s.P, 2);
  EXPECT_EQ(s.M, 3);
  ASSERT_TRUE(SnapStep(1.45, s));
  EXPECT_DOUBLE_EQ(s.Value(), 1.5);
  ASSERT_TRUE(SnapStep(4.2, s));
  EXPECT_DOUBLE_EQ(s.Value(), 4.0);
  EXPECT_FALSE(SnapStep(5.0, s));
  EXPECT_FALSE(SnapStep(0.05, s));
  EXPECT_FALSE(SnapStep(std::nan(""), s));
}

TEST(SliceGrid, GeometryIsTheProjectedLattice)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-50, 50);
  for (const Case& c : Cases())
  {
    const ScreenFrame f = FrameOf(c.Direction);
    const glm::dvec3 origin(3.5, -7.25, 11.0);
    SliceGrid g;
    ASSERT_TRUE(MakeSliceGrid(c.A, origin, f, { { c.Step, c.Step, c.Step } }, g));
    glm::dvec2 p[3];
    for (int i = 0; i < 3; ++i)
      p[i] = glm::dvec2(glm::dot(c.A[i], f.X), glm::dot(c.A[i], f.Y));
    auto det = [&](int a, int b) { return std::fabs(p[a].x * p[b].y - p[a].y * p[b].x); };
    // The slices are the most face-on ones.
    EXPECT_GE(det(g.Axes[0], g.Axes[1]), det(g.SliceAxis, g.Axes[0]) * (1 - 1e-12));
    EXPECT_GE(det(g.Axes[0], g.Axes[1]), det(g.SliceAxis, g.Axes[1]) * (1 - 1e-12));
    EXPECT_EQ(g.Axes[0] + g.Axes[1] + g.SliceAxis, 3);
    // MassFactor = |det A| / (cell area): the cell spanned by h_U p_U and h_V p_V on the screen,
    // measured here from the lattice and the frame, not from the grid's Basis.
    const double cell = g.Steps[0].Value() * g.Steps[1].Value() * det(g.Axes[0], g.Axes[1]);
    EXPECT_NEAR(g.MassFactor, std::fabs(glm::determinant(c.A)) / cell, 1e-12 * g.MassFactor);
    // Position(k) is the screen projection of x(k) in units of the grid axes.
    for (int t = 0; t < 20; ++t)
    {
      const glm::dvec3 k(std::round(U(rng)), std::round(U(rng)), std::round(U(rng)));
      const glm::dvec3 x = origin + c.A * k;
      const glm::dvec2 screen(glm::dot(x, f.X), glm::dot(x, f.Y));
      const glm::dvec2 z = g.Position(k);
      const glm::dvec2 back = g.Basis * z;
      EXPECT_NEAR(back.x, screen.x, 1e-9);
      EXPECT_NEAR(back.y, screen.y, 1e-9);
    }
  }
}

TEST(SliceGrid, StencilsAreEquation12ByBruteForce)
{
  for (const Case& c : Cases())
  {
    const ScreenFrame f = FrameOf(c.Direction);
    SliceGrid g;
    ASSERT_TRUE(MakeSliceGrid(c.A, glm::dvec3(0.3, 0.1, -0.2), f, { { c.Step, c.Step, c.Step } }, g));
    for (int ng : { 1, 3 })
    {
      SliceStencils st;
      st.Build(g, 3, ng, -3, 4);
      const BoxSplineSplat splat(3, glm::inverse(c.A), f);
      for (long long kS : { -3LL, 2LL, 4LL })
      {
        const std::size_t key = st.Key(kS, g.Steps[0].P - 1, 0);
        const glm::dvec2 phase = st.Phase(key);
        double peak = 0;
        for (int d1 = st.First(1); d1 < st.First(1) + st.Width(1); ++d1)
          for (int d0 = st.First(0); d0 < st.First(0) + st.Width(0); ++d0)
            peak = std::max(peak, static_cast<double>(st.At(key, d0, d1)));
        // A cross through the stencil and its corners.
        for (int d1 = st.First(1); d1 < st.First(1) + st.Width(1); d1 += 2)
        {
          const int d0 = st.First(0) + (d1 - st.First(1)) * st.Width(0) / st.Width(1);
          const double ref = BruteForceStencil(splat, g, ng, phase, d0, d1);
          EXPECT_NEAR(st.At(key, d0, d1), ref, 1e-6 * peak)
            << "t " << c.Direction.x << "," << c.Direction.y << "," << c.Direction.z << " h " << c.Step << " n_g " << ng
            << " slice " << kS << " d " << d0 << "," << d1;
        }
      }
    }
  }
}

TEST(SliceGrid, EveryStencilHoldsTheMassOfItsBasisFunction)
{
  for (const Case& c : Cases())
  {
    const ScreenFrame f = FrameOf(c.Direction);
    SliceGrid g;
    ASSERT_TRUE(MakeSliceGrid(c.A, glm::dvec3(0.0), f, { { c.Step, c.Step, c.Step } }, g));
    for (int n : { 1, 3 })
      for (int ng : { 0, 1, 3, 5 })
      {
        SliceStencils st;
        st.Build(g, n, ng, 0, 9);
        for (std::size_t key = 0; key < st.Size(); ++key)
        {
          double sum = 0;
          for (int d1 = st.First(1); d1 < st.First(1) + st.Width(1); ++d1)
            for (int d0 = st.First(0); d0 < st.First(0) + st.Width(0); ++d0)
              sum += st.At(key, d0, d1);
          // sum_l xi(l - phase) = 1 (partition of unity) times |det A| / |det Basis|, up to the float
          // rounding that RoundPreservingSum leaves.
          EXPECT_NEAR(sum, std::fabs(glm::determinant(c.A)) / std::fabs(glm::determinant(g.Basis)), 1e-13 * g.MassFactor)
            << "n " << n << " n_g " << ng << " key " << key;
        }
      }
  }
}

TEST(SliceGrid, ErrorModelMatchesTheFourierQuadrature)
{
  for (const Case& c : Cases())
  {
    const ScreenFrame f = FrameOf(c.Direction);
    SliceGrid g;
    ASSERT_TRUE(MakeSliceGrid(c.A, glm::dvec3(0.0), f, { { c.Step, c.Step, c.Step } }, g));
    // The same splat in grid units for the Fourier model: a lattice whose axes project onto the
    // grid directions (1/h_U, 0), (0, 1/h_V) and the shear (the component along t is immaterial).
    glm::dmat3 Ag(0.0);
    Ag[g.Axes[0]] = f.X / g.Steps[0].Value() + 0.3 * f.Direction;
    Ag[g.Axes[1]] = f.Y / g.Steps[1].Value() - 0.2 * f.Direction;
    Ag[g.SliceAxis] = g.Shear.x * f.X + g.Shear.y * f.Y + f.Direction;
    for (int ng : { 1, 3 })
    {
      const double exact = error::RelativeSplatOnSliceGrid(3, ng, g);
      const double fourier = error::RelativeSplat(3, Ag, f, ng, 1.0);
      EXPECT_NEAR(exact, fourier, 2e-3 * fourier) << "t " << c.Direction.x << "," << c.Direction.y << "," << c.Direction.z
                                                  << " h " << c.Step << " n_g " << ng;
    }
  }
  // Seen along an axis of a cubic lattice the splat is a tensor product: eps^2 = 2 e^2 - e^4 with
  // e the 1D error of eq. (10).
  for (double h : { 0.5, 1.0, 2.0 })
    for (int ng : { 0, 1, 3 })
    {
      SliceGrid g;
      ASSERT_TRUE(MakeSliceGrid(glm::dmat3(1.0), glm::dvec3(0.0), FrameOf({ 0, 0, 1 }), { { h, h, h } }, g));
      const double e = error::Relative1D(3, ng, h);
      EXPECT_NEAR(error::RelativeSplatOnSliceGrid(3, ng, g), std::sqrt(2 * e * e - e * e * e * e), 1e-6 * e)
        << "h " << h << " n_g " << ng;
    }
}
