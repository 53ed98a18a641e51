// SPDX-License-Identifier: BSD-3-Clause
// The X-ray's adjoint, stage by stage and whole: every transpose against the forward it
// transposes, by the dot-product identity <F a, b> = <a, F^T b> for random a, b, and the 1D
// transposes also against the explicit matrix of their forward (its columns: the forward of the
// unit vectors).
#include "wsplatBSpline.h"
#include "wsplatGridFilters.h"
#include "wsplatPerspectiveSlices.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatSliceGrid.h"
#include "wsplatSliceSplat.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
std::vector<double> Random(std::size_t n, unsigned seed, double lo = 0.0, double hi = 1.0)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(n);
  for (double& x : v)
    x = u(rng);
  return v;
}

double Dot(const std::vector<double>& a, const std::vector<double>& b)
{
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
    s += a[i] * b[i];
  return s;
}

/// |<F a, b> - <a, F^T b>| / |<F a, b>|.
double DotMismatch(double forward, double adjoint)
{
  return std::fabs(forward - adjoint) / std::fabs(forward);
}

// A level of the pyramid of a `size` volume with random coefficients in [lo, hi) (float, as rendered).
struct RandomLevel
{
  pyramid::Level<double> Shape;
  std::vector<float> Values;
  LevelView View;
  RandomLevel(const pyramid::Dims& size, int degree, int level, unsigned seed, double lo = 0.0)
    : Shape(pyramid::LevelShape(size, degree, level))
  {
    const std::vector<double> r = Random(Shape.Size[0] * Shape.Size[1] * Shape.Size[2], seed, lo, 1.0);
    this->Values.assign(r.begin(), r.end());
    for (int a = 0; a < 3; ++a)
    {
      this->View.Size[a] = Shape.Size[a];
      this->View.First[a] = Shape.First[a];
      this->View.Log2Step[a] = Shape.Log2Step[a];
      this->View.Fraction[a] = Shape.Fraction[a].data();
    }
    this->View.Float = this->Values.data();
  }
  std::vector<double> AsDouble() const { return std::vector<double>(this->Values.begin(), this->Values.end()); }
};
} // namespace

TEST(Adjoint, PrefilterTransposeIsTheTransposedMatrix)
{
  for (int degree : { 2, 3, 5, 7, 11 })
  {
    const std::vector<double> poles = bspline::Poles(degree);
    for (std::size_t n : { 1u, 2u, 3u, 4u, 7u, 16u, 41u })
    {
      // Column c of the matrix: the forward of unit vector c.
      std::vector<double> M(n * n);
      for (std::size_t c = 0; c < n; ++c)
      {
        std::vector<double> e(n, 0.0);
        e[c] = 1.0;
        bspline::DirectTransformLine(e.data(), n, poles);
        for (std::size_t r = 0; r < n; ++r)
          M[r * n + c] = e[r];
      }
      for (std::size_t c = 0; c < n; ++c)
      {
        std::vector<double> e(n, 0.0);
        e[c] = 1.0;
        bspline::DirectTransformLineTransposed(e.data(), n, poles);
        for (std::size_t r = 0; r < n; ++r)
          EXPECT_NEAR(e[r], M[c * n + r], 1e-13) << "degree " << degree << " n " << n << " (" << r << ", " << c << ")";
      }
    }
  }
}

TEST(Adjoint, ReduceTransposeIsTheTransposedMatrix)
{
  for (int degree : { 1, 3, 5 })
  {
    const pyramid::Filters f(degree);
    for (std::size_t n : { 3u, 4u, 9u, 20u, 33u })
    {
      const pyramid::Dims size{ { n, 1, 1 } };
      const pyramid::Domain d = pyramid::Domain::Of(size, degree);
      for (int step = 0; step < 2; ++step)
      {
        // The lattice of level `step` of this axis, then its REDUCE.
        const pyramid::Level<double> fine = pyramid::LevelShape(size, degree, step);
        if (fine.Size[0] < 3 && step > 0)
          continue;
        const pyramid::AxisStep st(f, fine.Axis(0), d.Lo[0], d.Hi[0]);
        const std::size_t nf = st.Fine().Count, nc = st.Coarse().Count;
        std::vector<double> M(nc * nf);
        for (std::size_t c = 0; c < nf; ++c)
        {
          std::vector<double> e(nf, 0.0), out(nc);
          e[c] = 1.0;
          st.Reduce(e.data(), out.data());
          for (std::size_t r = 0; r < nc; ++r)
            M[r * nf + c] = out[r];
        }
        for (std::size_t r = 0; r < nc; ++r)
        {
          std::vector<double> e(nc, 0.0), out(nf);
          e[r] = 1.0;
          st.ReduceTransposed(e.data(), out.data());
          for (std::size_t c = 0; c < nf; ++c)
            EXPECT_NEAR(out[c], M[r * nf + c], 1e-13) << "degree " << degree << " n " << n << " step " << step;
        }
      }
    }
  }
}

TEST(Adjoint, LevelAdjointTransposesThePyramidBuild)
{
  for (int degree : { 1, 3, 5 })
  {
    for (const pyramid::Dims& size : { pyramid::Dims{ { 13, 9, 11 } }, pyramid::Dims{ { 20, 1, 7 } }, pyramid::Dims{ { 2, 17, 6 } } })
    {
      const std::vector<double> x = Random(size[0] * size[1] * size[2], 7);
      pyramid::BuildOptions opt;
      opt.Degree = degree;
      opt.ComputeDetails = false;
      const auto levels = pyramid::Build<double>(x.data(), size, opt);
      for (int J = 0; J < static_cast<int>(levels.size()) && J <= 3; ++J)
      {
        const std::vector<double>& c = levels[J].Approximation;
        const pyramid::Level<double> shape = pyramid::LevelShape(size, degree, J);
        ASSERT_EQ(shape.Size, levels[J].Size);
        ASSERT_EQ(shape.First, levels[J].First);
        ASSERT_EQ(shape.Fraction[0], levels[J].Fraction[0]);
        const std::vector<double> w = Random(c.size(), 11 + J, -1.0, 1.0);
        const std::vector<double> xt = pyramid::LevelAdjoint(w, size, degree, J);
        EXPECT_LT(DotMismatch(Dot(c, w), Dot(x, xt)), 1e-12) << "degree " << degree << " level " << J;
      }
    }
  }
  EXPECT_THROW(pyramid::LevelAdjoint({ 1.0 }, { { 4, 4, 4 } }, 3, 9), std::invalid_argument);
}

TEST(Adjoint, GridFilterTransposes)
{
  for (const std::array<int, 2>& n : { std::array<int, 2>{ { 1, 9 } }, std::array<int, 2>{ { 23, 17 } }, std::array<int, 2>{ { 2, 2 } } })
  {
    Grid2D a, b;
    a.Nu = b.Nu = n[0];
    a.Nv = b.Nv = n[1];
    for (int ng : { 1, 3, 5 })
    {
      a.Values = Random(static_cast<std::size_t>(n[0]) * n[1], 3);
      b.Values = Random(a.Values.size(), 4);
      const std::vector<double> a0 = a.Values, b0 = b.Values;
      DualToSpline(a, ng);
      DualToSplineAdjoint(b, ng);
      EXPECT_LT(DotMismatch(Dot(a.Values, b0), Dot(a0, b.Values)), 1e-13) << ng;
      a.Values = a0;
      b.Values = b0;
      const std::vector<double> poles = GramPreconditioner::For(ng).Poles(ng);
      ApplyPoles(a, poles);
      ApplyPolesAdjoint(b, poles);
      EXPECT_LT(DotMismatch(Dot(a.Values, b0), Dot(a0, b.Values)), 1e-13) << ng;
      a.Values = a0;
      b.Values = b0;
      DualToSpline(a, std::vector<int>{ ng, 1 });
      DualToSplineAdjoint(b, std::vector<int>{ ng, 1 });
      EXPECT_LT(DotMismatch(Dot(a.Values, b0), Dot(a0, b.Values)), 1e-13) << ng;
    }
  }
}

TEST(Adjoint, PixelSamplingTransposes)
{
  Grid2D g;
  g.Nu = 31;
  g.Nv = 26;
  const int W = 40, H = 33;
  const std::vector<double> y = Random(static_cast<std::size_t>(W) * H, 5);
  for (int ng : { 0, 1, 3, 5 })
  {
    g.Values = Random(static_cast<std::size_t>(g.Nu) * g.Nv, 6);
    std::vector<float> img(static_cast<std::size_t>(W) * H);
    // Affine: rotated, sheared, partly off the grid (no pixel exactly between two nodes: the
    // nearest-node rule of degree 0 could break such a tie either way in either direction).
    const double z00[2] = { -3.3137, 2.1049 }, dzdi[2] = { 0.70711, 0.13397 }, dzdj[2] = { -0.21213, 0.83137 };
    SplineToScreenAffine(g, ng, z00, dzdi, dzdj, W, H, img.data());
    Grid2D t = g;
    std::fill(t.Values.begin(), t.Values.end(), 0.0);
    SplineToScreenAffineAdjoint(y.data(), ng, z00, dzdi, dzdj, W, H, t);
    EXPECT_LT(DotMismatch(Dot(std::vector<double>(img.begin(), img.end()), y), Dot(g.Values, t.Values)), 1e-6) << ng;
    // Axis-aligned (the kernel table's grid), partly off the grid, pixels of 0.7 nodes.
    {
      Grid2D a = g;
      a.OriginU = -2.3;
      a.OriginV = 1.1;
      a.Step = 0.9;
      SplineToScreen(a, ng, -4.0, 0.35, 0.63, 0.71, W, H, img.data());
      Grid2D at = a;
      std::fill(at.Values.begin(), at.Values.end(), 0.0);
      SplineToScreenAdjoint(y.data(), ng, -4.0, 0.35, 0.63, 0.71, W, H, at);
      EXPECT_LT(DotMismatch(Dot(std::vector<double>(img.begin(), img.end()), y), Dot(a.Values, at.Values)), 1e-6) << ng;
    }
    // Projective, with a horizon (D <= 0) crossing the screen.
    const double num[2][3] = { { 3.0173, 0.9129, -0.0523 }, { -1.0411, 0.0217, 0.8062 } }, den[3] = { 0.4137, 0.0103, 0.0211 };
    const double ray[3][3] = { { 1.0, 0.1, 0.0 }, { 0.3, 0.0, 0.1 }, { 5.0, 0.0, 0.0 } };
    SplineToScreenProjective(g, ng, num, den, ray, W, H, img.data());
    std::fill(t.Values.begin(), t.Values.end(), 0.0);
    SplineToScreenProjectiveAdjoint(y.data(), ng, num, den, ray, W, H, t);
    EXPECT_LT(DotMismatch(Dot(std::vector<double>(img.begin(), img.end()), y), Dot(g.Values, t.Values)), 1e-6) << ng;
  }
}

TEST(Adjoint, RayDirectionCorrectionTransposes)
{
  PerspectiveSliceGrid grid;
  grid.Camera = glm::dvec3(4.0, -3.0, -60.0);
  grid.BaseDepth = 10.0;
  grid.Steps = glm::dvec2(1.0, 0.5);
  grid.Slope = glm::dvec2(0.2, -0.1);
  const std::array<long long, 2> lo{ { -7, 3 } };
  const std::array<int, 2> count{ { 29, 21 } };
  const std::size_t n = static_cast<std::size_t>(count[0]) * count[1];
  const std::vector<double> g2 = Random(n, 1), g4 = Random(n, 2), y0 = Random(n, 3, -1.0, 1.0);
  std::vector<double> g0(n, 0.0), y2, y4;
  CorrectRayDirections(g0, g2, &g4, lo, count, grid, 3);
  CorrectRayDirectionsAdjoint(y0, y2, y4, lo, count, grid, 3);
  EXPECT_LT(DotMismatch(Dot(g0, y0), Dot(g2, y2) + Dot(g4, y4)), 1e-12);
}

TEST(Adjoint, SliceSplatTransposes)
{
  // A coarse level (domain shares below 1 at its faces), oblique views, grid steps with classes.
  const pyramid::Dims size{ { 21, 17, 14 } };
  for (int level : { 0, 2 })
  {
    const RandomLevel L(size, 3, level, 9 + level);
    for (double step : { 1.0, 0.5, 1.5 })
    {
      const glm::dmat3 A = LatticeMatrix(VolumeGeometry(), L.View.Log2Step);
      const ScreenFrame frame = FrameFromDirectionUp(glm::dvec3(0.3, 0.4, 0.87), glm::dvec3(0, 1, 0));
      std::array<double, 3> targets;
      for (int i = 0; i < 3; ++i)
        targets[i] = step * std::ldexp(1.0, level) / glm::length(A[i]);
      SliceGrid g;
      ASSERT_TRUE(MakeSliceGrid(A, glm::dvec3(0.0), frame, targets, g));
      LevelBlock blk{ L.View, { { L.View.First[0], L.View.First[1], L.View.First[2] } } };
      blk.View.First = { { 0, 0, 0 } };
      const long long k0 = blk.Offset[g.SliceAxis], k1 = k0 + static_cast<long long>(L.View.Size[g.SliceAxis]) - 1;
      SliceStencils st;
      st.Build(g, 3, 3, k0, k1);
      // A window around the footprint's centre that cuts some stencils off.
      const glm::dvec2 zc = g.Position(glm::dvec3(blk.Offset[0] + 0.5 * L.View.Size[0], blk.Offset[1] + 0.5 * L.View.Size[1],
        blk.Offset[2] + 0.5 * L.View.Size[2]));
      std::array<long long, 2> lo;
      for (int a = 0; a < 2; ++a)
      {
        const long long M = g.Steps[a].M;
        lo[a] = static_cast<long long>(std::floor(zc[a])) - 12;
        lo[a] -= ((lo[a] % M) + M) % M;
      }
      const std::array<int, 2> count{ { 30, 28 } };
      auto ws = MakeSliceWorkspace();
      SplatTally t;
      const std::vector<double> grid = SplatSlices({ blk }, st, lo, count, 0.0, ClipSet({}, glm::dvec3(0.0), A, 3), ParallelFor(), *ws, t);
      const std::vector<double> y = Random(grid.size(), 21, -1.0, 1.0);
      std::vector<double> out(L.Values.size());
      SplatSlicesAdjoint(blk, st, lo, count, y.data(), out.data(), ParallelFor());
      EXPECT_LT(DotMismatch(Dot(grid, y), Dot(L.AsDouble(), out)), 1e-6) << "level " << level << " step " << step;
    }
  }
}

TEST(Adjoint, SliceSplatMassScaleStaysLinear)
{
  // The slice splat's mass correction scales the grid to the exact mass of the splatted
  // coefficients. That scale depends on the data, so it must stay within 1e-6 of 1: for signed
  // data whose sum nearly cancels (here 2e-6 of its absolute mass) the float rounding of the sum
  // is no longer small against it, and the scale is left out.
  const pyramid::Dims size{ { 21, 17, 14 } };
  const glm::dmat3 A = LatticeMatrix(VolumeGeometry(), { { 0, 0, 0 } });
  const ScreenFrame frame = FrameFromDirectionUp(glm::dvec3(0.3, 0.4, 0.87), glm::dvec3(0, 1, 0));
  SliceGrid g;
  ASSERT_TRUE(MakeSliceGrid(A, glm::dvec3(0.0), frame, { { 1.0, 1.0, 1.0 } }, g));
  for (double lo : { 0.0, -1.0 })
  {
    RandomLevel L(size, 3, 0, 77, lo);
    if (lo < 0)
    {
      // Shift to a sum of 2e-6 of the absolute mass (in float, twice to settle the rounding).
      for (int pass = 0; pass < 2; ++pass)
      {
        double sum = 0.0, abs = 0.0;
        for (float v : L.Values)
        {
          sum += v;
          abs += std::fabs(v);
        }
        const float shift = static_cast<float>((2e-6 * abs - sum) / static_cast<double>(L.Values.size()));
        for (float& v : L.Values)
          v += shift;
      }
    }
    const LevelBlock blk{ L.View, { { 0, 0, 0 } } };
    SliceStencils st;
    st.Build(g, 3, 3, 0, static_cast<long long>(size[g.SliceAxis]) - 1);
    // A window that holds every stencil.
    std::array<long long, 2> wlo{ { std::numeric_limits<long long>::max(), std::numeric_limits<long long>::max() } };
    std::array<long long, 2> whi{ { std::numeric_limits<long long>::min(), std::numeric_limits<long long>::min() } };
    for (int c = 0; c < 8; ++c)
    {
      const glm::dvec2 z = g.Position(glm::dvec3((c & 1) ? size[0] - 1.0 : 0.0, (c & 2) ? size[1] - 1.0 : 0.0,
        (c & 4) ? size[2] - 1.0 : 0.0));
      for (int a = 0; a < 2; ++a)
      {
        wlo[a] = std::min(wlo[a], static_cast<long long>(std::floor(z[a])) - st.Width(a) - 4);
        whi[a] = std::max(whi[a], static_cast<long long>(std::ceil(z[a])) + st.Width(a) + 4);
      }
    }
    const std::array<int, 2> count{ { static_cast<int>(whi[0] - wlo[0] + 1), static_cast<int>(whi[1] - wlo[1] + 1) } };
    auto ws = MakeSliceWorkspace();
    SplatTally t1, t2;
    const ClipSet clip({}, glm::dvec3(0.0), A, 3);
    const std::vector<double> plain = SplatSlices({ blk }, st, wlo, count, 0.0, clip, ParallelFor(), *ws, t1, false);
    const std::vector<double> kept = SplatSlices({ blk }, st, wlo, count, 0.0, clip, ParallelFor(), *ws, t2, true);
    double peak = 0.0, change = 0.0, sum = 0.0, mass = 0.0;
    for (std::size_t i = 0; i < plain.size(); ++i)
    {
      peak = std::max(peak, std::fabs(plain[i]));
      change = std::max(change, std::fabs(kept[i] - plain[i]));
      sum += kept[i];
    }
    for (float v : L.Values)
      mass += v;
    EXPECT_LE(change, 1e-6 * peak) << (lo < 0 ? "signed" : "positive");
    if (lo >= 0)
    {
      EXPECT_NEAR(sum, g.MassFactor * mass, 1e-12 * g.MassFactor * mass) << "the scale restores the mass";
    }
  }
}

namespace
{
// Render (skip off) and Adjoint of one view of a random level: the relative dot-product mismatch.
double RendererMismatch(const RandomLevel& L, int level, const VolumeGeometry& g, const Screen& s, const RenderOptions& opt,
  bool* slices = nullptr)
{
  SplatRenderer r;
  const RenderResult res = r.Render(L.View, level, g, s, opt);
  if (slices)
    *slices = res.SliceGrid;
  const std::vector<double> y = Random(res.Image.size(), 31);
  const std::vector<double> out = r.Adjoint(L.View, level, g, s, opt, y.data());
  return DotMismatch(Dot(std::vector<double>(res.Image.begin(), res.Image.end()), y), Dot(L.AsDouble(), out));
}
} // namespace

TEST(Adjoint, RendererParallelAndConeBeam)
{
  const pyramid::Dims size{ { 24, 19, 16 } };
  VolumeGeometry g;
  g.Spacing = glm::dvec3(1.0, 1.25, 0.8);
  g.Origin = glm::dvec3(-3.0, 2.0, 1.0);
  double worst[2] = { 0.0, 0.0 }; // parallel, cone beam
  int behind = 0;
  for (int degree : { 1, 3, 5 })
  {
    for (int level : { 0, 2 })
    {
      const RandomLevel L(size, degree, level, 40 + level);
      for (const glm::dvec3& dir : { glm::dvec3(0, 0, 1), glm::dvec3(0.3, 0.5, 0.8), glm::dvec3(1, 0.1, -0.2) })
      {
        RenderOptions opt;
        opt.SplatDegree = degree;
        const ScreenFrame frame = FrameFromDirectionUp(dir, glm::dvec3(0, 1, 0));
        Screen s = SplatRenderer::FitScreen(g, size, frame, 48, 40);
        bool slices = false;
        const double e = RendererMismatch(L, level, g, s, opt, &slices);
        EXPECT_LT(e, 1e-6) << "parallel degree " << degree << " level " << level;
        EXPECT_TRUE(slices);
        // Zoomed in: the screen cuts the projection.
        Screen z = s;
        z.Pixel *= 0.4;
        const double ez = RendererMismatch(L, level, g, z, opt);
        EXPECT_LT(ez, 1e-6) << "zoomed degree " << degree << " level " << level;
        // Cone beams, one close (magnifications about 0.7-1.5 across the volume).
        for (double D : { 80.0, 48.0 })
        {
          const Screen c = SplatRenderer::ConeBeam(s, D, 30.0);
          if (!SplatRenderer::InFrontOfCamera(L.View, g, c, degree))
          {
            ++behind; // a coarse level's wide supports reach behind the close camera
            continue;
          }
          const double ec = RendererMismatch(L, level, g, c, opt, &slices);
          EXPECT_LT(ec, 1e-6) << "cone " << D << " degree " << degree << " level " << level;
          EXPECT_TRUE(slices);
          worst[1] = std::max(worst[1], ec);
        }
        worst[0] = std::max({ worst[0], e, ez });
      }
    }
  }
  std::printf("worst dot-product mismatch: parallel %.1e, cone beam %.1e (%d cone beams too close for their level)\n",
    worst[0], worst[1], behind);
  EXPECT_LE(behind, 6);
}

TEST(Adjoint, KernelTableViewsTranspose)
{
  // Parallel views on the screen-aligned grid of the kernel table: the table kernel (SplatKernel::
  // Table) and grid steps beyond the slice grid's range (8 lattice steps; a lattice 40 times
  // thinner along one axis, cubic at level 0), degrees 1, 3, 5, levels 0 and 2, zoomed in.
  const pyramid::Dims size{ { 20, 17, 14 } };
  double worst = 0.0;
  for (int degree : { 1, 3, 5 })
  {
    for (int level : { 0, 2 })
    {
      const RandomLevel L(size, degree, level, 60 + level);
      struct Case
      {
        SplatKernel Kernel;
        double Step;
        glm::dvec3 Spacing;
      };
      for (const Case& c : { Case{ SplatKernel::Table, 1.0, glm::dvec3(1.0) }, Case{ SplatKernel::SliceStencils, 8.0, glm::dvec3(1.0) },
             Case{ SplatKernel::SliceStencils, 1.0, glm::dvec3(0.125, 0.125, 5.0) } })
      {
        if (c.Spacing.z > 1.0 && (degree != 3 || level != 0))
          continue; // the long splats' tables take seconds to build: one degree and level
        VolumeGeometry g;
        g.Spacing = c.Spacing;
        g.Origin = glm::dvec3(1.5, -2.0, 0.5);
        RenderOptions opt;
        opt.SplatDegree = degree;
        opt.Kernel = c.Kernel;
        opt.Step = c.Step;
        const ScreenFrame frame = FrameFromDirectionUp(glm::dvec3(0.9, 0.3, 0.35), glm::dvec3(0, 0, 1));
        Screen s = SplatRenderer::FitScreen(g, size, frame, 40, 36);
        bool slices = true;
        const double e = RendererMismatch(L, level, g, s, opt, &slices);
        EXPECT_FALSE(slices) << "the case must use the kernel table";
        s.Pixel *= 0.5;
        const double ez = c.Spacing.z > 1.0 ? 0.0 : RendererMismatch(L, level, g, s, opt);
        EXPECT_LT(e, 1e-6) << "degree " << degree << " level " << level << " step " << c.Step;
        EXPECT_LT(ez, 1e-6) << "zoomed degree " << degree << " level " << level << " step " << c.Step;
        worst = std::max({ worst, e, ez });
      }
    }
  }
  std::printf("kernel-table views: worst dot-product mismatch %.1e\n", worst);
  // Cone beams on the kernel table are refused.
  const RandomLevel L({ { 8, 8, 8 } }, 3, 0, 1);
  RenderOptions opt;
  opt.Kernel = SplatKernel::Table;
  const Screen s = SplatRenderer::ConeBeam(SplatRenderer::FitScreen(VolumeGeometry(), L.View.Size,
    FrameFromDirectionUp(glm::dvec3(0, 0, 1), glm::dvec3(0, 1, 0)), 16, 16), 60.0, 30.0);
  const std::vector<double> y(256, 1.0);
  SplatRenderer r;
  EXPECT_THROW(r.Adjoint(L.View, 0, VolumeGeometry(), s, opt, y.data()), std::invalid_argument);
}
