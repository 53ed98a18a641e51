// SPDX-License-Identifier: BSD-3-Clause
// The perspective slice grid (wsplatPerspectiveSlices.h, issue 23): the resampling cross-Gram
// against quadrature and the least-squares property, the homothety against the camera's rays, one
// basis function's cone-beam X-ray against ray-by-ray quadrature, and whole frames that equal the
// same frame split into blocks and distributed over threads.
#include "wsplatBSpline.h"
#include "wsplatMath.h"
#include "wsplatPerspectiveSlices.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestQuadrature.h"
#include "wsplatTestScreens.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace wsplat;
using test::ConeBeam;
using test::FocalPoint;

namespace
{
/// int beta^n(y) beta^n((y + d) / rho) dy by Gauss on every knot interval of both factors.
double GramByQuadrature(int n, double rho, double d)
{
  const double r = 0.5 * (n + 1);
  std::vector<double> knots;
  for (int i = 0; i <= n + 1; ++i)
  {
    knots.push_back(i - r);            // knots of beta^n(y)
    knots.push_back(rho * (i - r) - d); // knots of beta^n((y + d) / rho)
  }
  std::sort(knots.begin(), knots.end());
  return wsplat::test::PiecewiseGauss(
    [&](double y) { return bspline::Value(n, y) * bspline::Value(n, (y + d) / rho); }, knots, n + 2);
}

/// The X-ray of one cubic basis function beta(w1) beta(w2) beta(w3), w = A^-1 (x - x0), along the
/// ray from c through the point p: composite Gauss-Legendre over the ray's span of the support.
double RayOfBasisFunction(const glm::dmat3& Ainv, const glm::dvec3& x0, const glm::dvec3& c, const glm::dvec3& p)
{
  const glm::dvec3 u = glm::normalize(p - c);
  const double s0 = glm::dot(x0 - c, u) - 8.0, s1 = s0 + 16.0;
  std::vector<double> knots;
  for (int k = 0; k <= 400; ++k)
    knots.push_back(s0 + (s1 - s0) * k / 400);
  return wsplat::test::PiecewiseGauss(
    [&](double s) {
      const glm::dvec3 w = Ainv * (c + s * u - x0);
      return bspline::Value(3, w.x) * bspline::Value(3, w.y) * bspline::Value(3, w.z);
    },
    knots, 4);
}

double RelativeL2(const std::vector<float>& a, const std::vector<double>& b)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
  {
    num += (a[i] - b[i]) * (a[i] - b[i]);
    den += b[i] * b[i];
  }
  return std::sqrt(num / den);
}
} // namespace

// tau_rho, exact: its truncated-power form and its polynomial pieces against quadrature of the two
// B-splines, its mass rho, and tau_1 = beta^(2n+1).
TEST(PerspectiveSlices, CrossGramIsTheInnerProductOfTwoBSplines)
{
  double worst = 0;
  for (int n : { 1, 3, 5 })
    for (double rho : { 0.37, 0.8, 1.0, 1.7, 3.2 })
    {
      const ScaledGramPolynomial tau(n, rho);
      double mass = 0;
      const double step = 1.0 / 64;
      for (double d = -tau.Radius() - 0.5; d <= tau.Radius() + 0.5; d += step)
      {
        const double ref = GramByQuadrature(n, rho, d);
        worst = std::max({ worst, std::fabs(ScaledGram(n, rho, d) - ref), std::fabs(tau.Evaluate(d) - ref) });
        mass += step * ref;
        if (rho == 1.0)
          EXPECT_NEAR(tau.Evaluate(d), bspline::Value(2 * n + 1, d), 1e-13);
      }
      EXPECT_NEAR(mass, rho, 1e-9 * rho) << "n " << n << " rho " << rho;
      EXPECT_EQ(tau.Evaluate(tau.Radius() + 1e-9), 0.0);
    }
  std::printf("cross-Gram: max |tau - quadrature| = %.2e\n", worst);
  EXPECT_LT(worst, 1e-12);
}

// The resampling is the least-squares projection: the residual of the scaled spline minus its
// resampled unit-step spline (b = T c, c' = (b^(2n+1))^-1 b) is orthogonal to every unit B-spline.
TEST(PerspectiveSlices, ResamplingIsTheLeastSquaresProjection)
{
  const int n = 3;
  for (double rho : { 0.7, 1.13, 2.4 })
  {
    const int count = 11;
    std::vector<double> c(count);
    for (int k = 0; k < count; ++k)
      c[k] = std::sin(1.7 * k + 0.3) + 0.4 * std::cos(0.6 * k * k);
    const double y0 = 30.37;
    const ScaledGramPolynomial tau(n, rho);
    LineResample T;
    T.Build(tau, rho, y0, count);
    // b on a long zero-padded line (the Gram inverse's tails decay like 0.535^k).
    const int pad = 60, N = T.Outputs + 2 * pad;
    std::vector<double> b(N, 0.0);
    for (int k = 0; k < count; ++k)
      for (int q = 0; q < T.Width; ++q)
        b[pad + T.Offset[k] + q] += T.Weights[static_cast<std::size_t>(k) * T.Width + q] * c[k];
    bspline::DirectTransformLine(b.data(), N, bspline::Poles(2 * n + 1));
    // s(x) = sum c_k beta((x - y_k) / rho), x in output units; the projection sum_m c'_m beta(x - m).
    auto s = [&](double x) {
      double v = 0;
      for (int k = 0; k < count; ++k)
        v += c[k] * bspline::Value(n, (x - (y0 + rho * k)) / rho);
      return v;
    };
    auto p = [&](double x) {
      double v = 0;
      for (int m = 0; m < N; ++m)
        v += b[m] * bspline::Value(n, x - static_cast<double>(T.First + m - pad));
      return v;
    };
    double worst = 0, scale = 0;
    for (long long l = T.First - 4; l < T.First + T.Outputs + 4; ++l)
    {
      std::vector<double> knots;
      for (double x = static_cast<double>(l) - 2; x <= static_cast<double>(l) + 2; x += 1.0 / 64)
        knots.push_back(x);
      const double inner = wsplat::test::PiecewiseGauss(
        [&](double x) { return (s(x) - p(x)) * bspline::Value(n, x - static_cast<double>(l)); }, knots, 4);
      const double norm = wsplat::test::PiecewiseGauss([&](double x) { return s(x) * bspline::Value(n, x - static_cast<double>(l)); }, knots, 4);
      worst = std::max(worst, std::fabs(inner));
      scale = std::max(scale, std::fabs(norm));
    }
    std::printf("rho %.2f: max |<s - P s, beta_l>| = %.2e (|<s, beta_l>| up to %.2f)\n", rho, worst, scale);
    // The knots of s are not on the quadrature's lattice: Gauss on 1/64 pieces leaves ~1e-10.
    EXPECT_LT(worst, 1e-8 * scale);
  }
}

// The homothety of every slice onto the base plane is the central projection: a lattice point's
// base-plane image lies on its ray from the camera, and SlopeAt is that ray's slope.
TEST(PerspectiveSlices, HomothetyIsTheCentralProjection)
{
  const glm::dmat3 rot = glm::dmat3(glm::dvec3(0.8, 0.6, 0), glm::dvec3(-0.6, 0.8, 0), glm::dvec3(0, 0, 1));
  const glm::dmat3 A = rot * glm::dmat3(glm::dvec3(1.2, 0, 0), glm::dvec3(0, 0.7, 0), glm::dvec3(0.1, 0, 1.3));
  const glm::dvec3 origin(3.0, -2.0, 5.0);
  const ScreenFrame frame = FrameFromDirectionUp(glm::dvec3(0.3, -0.2, 1.0), glm::dvec3(0, 1, 0));
  const glm::dvec3 centre = origin + A * glm::dvec3(20.0, 15.0, 25.0);
  PerspectiveCamera cam;
  ASSERT_TRUE(PerspectiveCamera::Make(centre - 90.0 * frame.Direction, centre, frame, cam));
  PerspectiveSliceGrid g;
  ASSERT_TRUE(MakePerspectiveSliceGrid(A, origin, cam, centre, { { 0.5, 0.5, 0.5 } }, glm::dvec3(0.0),
    glm::dvec3(40.0, 30.0, 50.0), 3, g));
  const int S = g.SliceAxis, U = g.Axes[0], V = g.Axes[1];
  EXPECT_TRUE(g.Camera[S] < -2 || g.Camera[S] > 52);
  for (const glm::dvec3 k : { glm::dvec3(3, 4, 5), glm::dvec3(37, 2, 44), glm::dvec3(10, 28, 1) })
  {
    const glm::dvec2 z = g.Position(glm::dvec2(k[U], k[V]), k[S]);
    // The base-plane point in world coordinates and its distance to the ray through k.
    glm::dvec3 b;
    b[S] = g.BaseDepth;
    b[U] = z.x * g.Steps.x;
    b[V] = z.y * g.Steps.y;
    const glm::dvec3 wb = origin + A * b, wk = origin + A * k;
    const glm::dvec3 ray = glm::normalize(wk - cam.Position);
    const glm::dvec3 off = (wb - cam.Position) - glm::dot(wb - cam.Position, ray) * ray;
    EXPECT_LT(glm::length(off), 1e-10 * glm::length(wb - cam.Position));
    // The ray's slope: in-plane lattice steps per slice step, divided by the grid step.
    const glm::dvec2 slope = g.SlopeAt(z);
    const glm::dvec3 r = glm::inverse(A) * (wk - cam.Position);
    EXPECT_NEAR(slope.x, r[U] / r[S] / g.Steps.x, 1e-12);
    EXPECT_NEAR(slope.y, r[V] / r[S] / g.Steps.y, 1e-12);
  }
  // A camera level with the slices of every axis (inside the box's slabs) gets no grid.
  PerspectiveCamera inside;
  ASSERT_TRUE(PerspectiveCamera::Make(origin + A * glm::dvec3(20, 15, 25) - 1e-3 * frame.Direction, centre, frame, inside));
  EXPECT_FALSE(MakePerspectiveSliceGrid(A, origin, inside, centre, { { 1, 1, 1 } }, glm::dvec3(0.0),
    glm::dvec3(40.0, 30.0, 50.0), 3, g));
}

// One basis function's cone-beam X-ray, close to the camera and off its axis (rays up to 15 and
// 30 degrees from the reference one), on a fine grid (h = 1/4), against ray-by-ray quadrature at
// every pixel: within a few times the grid's own error (the ray-direction step to second order and
// the smear's fourth cumulant; without them 5-30x worse), where the kernel table is 20-100x off.
TEST(PerspectiveSlices, OneBasisFunctionMatchesRayQuadrature)
{
  const int M = 24;
  struct Case
  {
    glm::ivec3 At;
    double D, Angle, Tolerance;
  };
  for (const Case& k : { Case{ { 12, 12, 12 }, 80, 30, 1e-3 }, Case{ { 4, 19, 6 }, 80, 30, 2.5e-3 },
         Case{ { 20, 3, 18 }, 80, 30, 1e-3 }, Case{ { 2, 2, 2 }, 80, 30, 1.5e-3 }, Case{ { 21, 21, 3 }, 80, 30, 1.5e-3 },
         Case{ { 4, 19, 6 }, 40, 60, 8e-3 }, Case{ { 20, 3, 18 }, 40, 60, 2e-3 } })
  {
    const glm::ivec3 at = k.At;
    std::vector<double> c(static_cast<std::size_t>(M) * M * M, 0.0);
    c[at.x + M * (at.y + static_cast<std::size_t>(M) * at.z)] = 1.0;
    LevelView v;
    v.Double = c.data();
    v.Size = { { static_cast<std::size_t>(M), static_cast<std::size_t>(M), static_cast<std::size_t>(M) } };
    VolumeGeometry g;
    const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(0, 1, 0));
    const Screen s = ConeBeam(glm::dvec3(11.5), f, k.D, k.Angle, 96);
    RenderOptions o;
    o.Step = 0.25;
    SplatRenderer r;
    const RenderResult res = r.Render(v, 0, g, s, o);
    ASSERT_TRUE(res.SliceGrid);
    std::vector<double> ref(static_cast<std::size_t>(s.Width) * s.Height);
    for (int j = 0; j < s.Height; ++j)
      for (int i = 0; i < s.Width; ++i)
        ref[static_cast<std::size_t>(j) * s.Width + i] =
          RayOfBasisFunction(glm::dmat3(1.0), glm::dvec3(at), s.Camera, FocalPoint(s, i, j));
    const double e = RelativeL2(res.Image, ref);
    RenderOptions ot = o;
    ot.Kernel = SplatKernel::Table;
    const double et = RelativeL2(r.Render(v, 0, g, s, ot).Image, ref);
    std::printf("basis function at (%d, %d, %d), D %g, %g degrees: relative L2 %.3e against ray quadrature (kernel "
                "table %.3e)\n",
      at.x, at.y, at.z, k.D, k.Angle, e, et);
    EXPECT_LT(e, k.Tolerance);
  }
}

// The same frame from the volume split into blocks (as sparse bricks and MPI pieces render), and
// from 1 or 3 threads: bit-identical across threads, equal to rounding across the split.
TEST(PerspectiveSlices, BlocksAndThreadsRenderTheSameFrame)
{
  const int M = 40;
  const std::vector<GaussianBlob> blobs = DefaultBlobs(M);
  const std::vector<float> samples = SampledBlobs(blobs, M, M, M);
  pyramid::BuildOptions po;
  po.Levels = 1;
  const auto levels = pyramid::Build<float>(samples.data(), { { 40, 40, 40 } }, po);
  const LevelView whole = ViewOf(levels[0]);
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(-0.3, 0.5, 0.8), glm::dvec3(0, 1, 0));
  const Screen s = ConeBeam(glm::dvec3(19.5), f, 70.0, 40.0, 80);
  RenderOptions o;
  SplatRenderer r;
  const RenderResult one = r.Render(whole, 0, g, s, o);
  o.Parallel = test::Threads(3);
  const RenderResult three = r.Render(whole, 0, g, s, o);
  ASSERT_TRUE(one.SliceGrid);
  for (std::size_t i = 0; i < one.Image.size(); ++i)
    ASSERT_EQ(one.Image[i], three.Image[i]) << "pixel " << i;
  // Eight 20^3 blocks.
  std::vector<std::vector<float>> parts;
  std::vector<LevelBlock> blocks;
  for (int b = 0; b < 8; ++b)
  {
    const int ox = (b & 1) * 20, oy = ((b >> 1) & 1) * 20, oz = (b >> 2) * 20;
    std::vector<float> p(20 * 20 * 20);
    for (int z = 0; z < 20; ++z)
      for (int y = 0; y < 20; ++y)
        for (int x = 0; x < 20; ++x)
          p[x + 20 * (y + 20 * z)] = levels[0].Approximation[(ox + x) + M * ((oy + y) + static_cast<std::size_t>(M) * (oz + z))];
    parts.push_back(std::move(p));
  }
  for (int b = 0; b < 8; ++b)
  {
    LevelBlock blk;
    blk.View.Float = parts[b].data();
    blk.View.Size = { { 20, 20, 20 } };
    blk.Offset = { { (b & 1) * 20, ((b >> 1) & 1) * 20, (b >> 2) * 20 } };
    blocks.push_back(blk);
  }
  const RenderResult split = r.Render(blocks, 0, g, s, o);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < one.Image.size(); ++i)
  {
    num += (split.Image[i] - one.Image[i]) * (split.Image[i] - one.Image[i]);
    den += one.Image[i] * one.Image[i];
  }
  std::printf("eight blocks against the whole level: %.2e\n", std::sqrt(num / den));
  // Float sums grouped otherwise (per block), through the preconditioned Gram inverse (2.1x per axis
  // at Nyquist): a few 1e-7.
  EXPECT_LT(std::sqrt(num / den), 2e-6);
}

// Issue 38: slices across the lattice's x lines (slice axis 0, a CT's lateral view) read their
// coefficients through transposed planes (TransposeSlices in wsplatPerspectiveSplat.cxx), the
// lines that skip drops zeroed there. The frame must equal the one read element by element, which
// a clipping plane that keeps the whole volume forces: every pixel, the splat and skip tallies, at
// level 0 (no domain shares) and level 1 (shares), with a skip threshold and line summaries (the
// elementwise read had counted a skipped line's elements twice).
TEST(PerspectiveSlices, SlicesAcrossTheXLinesEqualTheElementwiseRead)
{
  const std::size_t nx = 36, ny = 30, nz = 20;
  std::vector<float> samples(nx * ny * nz, 0.0f);
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x)
      {
        // A blob and an empty corner (whole x lines of zeros), with small noise elsewhere.
        const double dx = x - 17.0, dy = y - 14.0, dz = z - 9.0;
        const bool air = y < 6 && z < 5;
        samples[x + nx * (y + ny * z)] =
          air ? 0.0f : static_cast<float>(std::exp(-(dx * dx + dy * dy + dz * dz) / 40.0) + 1e-4 * ((x * 7 + y * 3 + z) % 11));
      }
  pyramid::BuildOptions po;
  po.Levels = 2;
  const auto levels = pyramid::Build<float>(samples.data(), { { nx, ny, nz } }, po);
  VolumeGeometry g;
  g.Spacing = glm::dvec3(0.8, 0.8, 2.0);
  for (int level = 0; level < 2; ++level)
  {
    LevelView view = ViewOf(levels[level]);
    const LineSummary lines = SummarizeLines(view);
    view.Lines = &lines;
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(1, 0.2, 0.1)), glm::dvec3(0, 0, 1));
    const Screen s = ConeBeam(glm::dvec3(14.0, 12.0, 19.0), f, 60.0, 40.0, 64);
    RenderOptions o;
    o.SkipBelow = 2e-4;
    SplatRenderer r;
    const RenderResult planes = r.Render(view, level, g, s, o);
    o.ClipPlanes.push_back(glm::dvec4(1, 0, 0, 1e6)); // keeps everything, read element by element
    const RenderResult elementwise = r.Render(view, level, g, s, o);
    ASSERT_TRUE(planes.SliceGrid && planes.Perspective);
    ASSERT_EQ(planes.SliceAxis, 0);
    EXPECT_EQ(planes.Splats, elementwise.Splats) << level;
    EXPECT_EQ(planes.Skipped, elementwise.Skipped) << level;
    EXPECT_GT(planes.Skipped, 0u) << level;
    EXPECT_NEAR(planes.SkippedMass, elementwise.SkippedMass, 1e-12 * elementwise.TotalMass) << level;
    EXPECT_NEAR(planes.TotalMass, elementwise.TotalMass, 1e-12 * elementwise.TotalMass) << level;
    double num = 0, den = 0;
    for (std::size_t i = 0; i < planes.Image.size(); ++i)
    {
      num += (planes.Image[i] - elementwise.Image[i]) * (planes.Image[i] - elementwise.Image[i]);
      den += elementwise.Image[i] * elementwise.Image[i];
    }
    std::printf("level %d: transposed planes against the elementwise read: %.2e relative L2, %zu splats, %zu skipped\n", level,
      std::sqrt(num / den), planes.Splats, planes.Skipped);
    EXPECT_LT(std::sqrt(num / den), 1e-12) << level;
  }
}
