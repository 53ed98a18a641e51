// SPDX-License-Identifier: BSD-3-Clause
// Perspective (cone-beam) screens: the local affine splat's moments against brute-force
// quadrature of one basis function's rays, and whole images against the closed-form cone-beam
// X-ray of Gaussian blobs (a Gaussian's integral along a whole line depends only on its centre's
// distance to the line).
#include "wsplatBSpline.h"
#include "wsplatErrorModel.h"
#include "wsplatMath.h"
#include "wsplatPerspective.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestScreens.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace wsplat;
using test::ConeBeam;
using test::FocalPoint;

namespace
{

struct Volume
{
  std::vector<pyramid::Level<float>> Levels;
  std::vector<GaussianBlob> Blobs;
};

const Volume& Blobs(int M)
{
  static std::map<int, Volume> cache;
  auto it = cache.find(M);
  if (it != cache.end())
    return it->second;
  Volume r;
  r.Blobs = DefaultBlobs(M);
  std::vector<float> s(static_cast<std::size_t>(M) * M * M);
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
        s[x + M * (y + static_cast<std::size_t>(M) * z)] = static_cast<float>(BlobValue(r.Blobs, glm::dvec3(x, y, z)));
  pyramid::BuildOptions o;
  o.Levels = 3;
  const std::size_t m = static_cast<std::size_t>(M);
  r.Levels = pyramid::Build<float>(s.data(), { { m, m, m } }, o);
  return cache.emplace(M, std::move(r)).first->second;
}

std::vector<double> ClosedForm(const Screen& s, const std::vector<GaussianBlob>& b)
{
  std::vector<double> r(static_cast<std::size_t>(s.Width) * s.Height);
  for (int j = 0; j < s.Height; ++j)
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 p = FocalPoint(s, i, j);
      r[static_cast<std::size_t>(j) * s.Width + i] = BlobProjection(b, p, RayDirection(s, p));
    }
  return r;
}

double RelativeL2(const std::vector<float>& img, const std::vector<double>& ref)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
  {
    const double e = img[i] - ref[i];
    num += e * e;
    den += ref[i] * ref[i];
  }
  return std::sqrt(num / den);
}


/// The X-ray of one cubic basis function beta(w1) beta(w2) beta(w3), w = A^-1 (x - x0), along the
/// ray from c through the point p: composite Gauss-Legendre over the ray's span of the support.
double RayOfBasisFunction(const glm::dmat3& Ainv, const glm::dvec3& x0, const glm::dvec3& c, const glm::dvec3& p)
{
  const glm::dvec3 u = glm::normalize(p - c);
  // The support is inside the ball of radius 2 |A| around x0: integrate over s where it may be.
  const double reach = 2.0 * std::sqrt(3.0) / std::min({ 1.0 / glm::length(Ainv[0]), 1.0 / glm::length(Ainv[1]), 1.0 / glm::length(Ainv[2]) }) + 8.0;
  const double s0 = glm::dot(x0 - c, u) - reach, s1 = s0 + 2 * reach;
  static const double gx[4] = { -0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526 };
  static const double gw[4] = { 0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538 };
  const int pieces = 240;
  double sum = 0;
  for (int k = 0; k < pieces; ++k)
  {
    const double a = s0 + (s1 - s0) * k / pieces, b = s0 + (s1 - s0) * (k + 1) / pieces;
    for (int g = 0; g < 4; ++g)
    {
      const double s = 0.5 * (a + b) + 0.5 * (b - a) * gx[g];
      const glm::dvec3 w = Ainv * (c + s * u - x0);
      sum += 0.5 * (b - a) * gw[g] * bspline::Value(3, w.x) * bspline::Value(3, w.y) * bspline::Value(3, w.z);
    }
  }
  return sum;
}
} // namespace

// The moments of the local splat (mass, centre, covariance; wsplatPerspective.h's closed forms)
// against the moments of one basis function's cone-beam X-ray integrated ray by ray, for a
// rotated anisotropic lattice close to the camera and off its axis.
TEST(Perspective, LocalSplatMomentsMatchQuadrature)
{
  const glm::dmat3 rot = glm::dmat3(glm::dvec3(0.8, 0.6, 0), glm::dvec3(-0.6, 0.8, 0), glm::dvec3(0, 0, 1)) *
    glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, 0.96, 0.28), glm::dvec3(0, -0.28, 0.96));
  const glm::dmat3 A = rot * glm::dmat3(glm::dvec3(1.0, 0, 0), glm::dvec3(0, 0.7, 0), glm::dvec3(0, 0, 1.3));
  const glm::dmat3 Ainv = glm::inverse(A);
  const ScreenFrame frame = FrameFromDirectionUp(glm::dvec3(0.3, -0.2, 1.0), glm::dvec3(0, 1, 0));
  const glm::dvec3 centre(0.0);
  const double D = 30.0;
  PerspectiveCamera cam;
  ASSERT_TRUE(PerspectiveCamera::Make(centre - D * frame.Direction, centre, frame, cam));
  const PerspectiveSplats splats(A, 3, cam);
  for (const glm::dvec3 offset : { glm::dvec3(0.0), glm::dvec3(7.0, -5.0, 0.0), glm::dvec3(-6.0, 4.0, -12.0) })
  {
    const glm::dvec3 x0 = centre + offset.x * frame.X + offset.y * frame.Y + offset.z * frame.Direction;
    const glm::dvec3 q = cam.CameraCoordinates(x0);
    glm::dvec2 predicted;
    double mass, m2;
    splats.Local(q, predicted, mass, m2);
    // Brute force: the X-ray on a fine lattice of the focal plane around the projected centre.
    const glm::dvec2 y0 = cam.Project(q);
    const double step = 0.08 * std::sqrt(m2), half = 6.5 * std::sqrt(m2);
    const int n = static_cast<int>(2 * half / step) + 1;
    double M0 = 0;
    glm::dvec2 M1(0.0);
    glm::dmat2 M2(0.0);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const glm::dvec2 y = y0 + glm::dvec2(-half + i * step, -half + j * step);
        const double v = RayOfBasisFunction(Ainv, x0, cam.Position, centre + y.x * frame.X + y.y * frame.Y) * step * step;
        M0 += v;
        M1 += v * y;
        M2 += v * glm::outerProduct(y, y);
      }
    const glm::dvec2 mean = M1 / M0;
    const glm::dmat2 cov = M2 / M0 - glm::outerProduct(mean, mean);
    const glm::dmat2 model = m2 * splats.Covariance(glm::dvec2(q.x, q.y) / q.z);
    const double second = mass / (m2 * std::sqrt(1 + (q.x * q.x + q.y * q.y) / (q.z * q.z))) - 1;
    std::printf("offset (%g, %g, %g): mass %.9f vs %.9f (second-order factor 1 + %.2e), centre shift %.5f (model %.5f, error %.2e), covariance %.5f %.5f %.5f vs %.5f %.5f %.5f\n",
      offset.x, offset.y, offset.z, M0, mass * std::fabs(glm::determinant(A)), second, glm::length(mean - y0),
      glm::length(predicted - y0), glm::length(mean - predicted), cov[0][0], cov[0][1], cov[1][1], model[0][0],
      model[0][1], model[1][1]);
    // The mass's second-order factor is 1 + 1e-4 ... 1e-3 here; what it leaves is of fourth order.
    EXPECT_NEAR(M0 / (mass * std::fabs(glm::determinant(A))), 1.0, 1e-4);
    // The second-order shift is 1e-2-3e-2 here; the model leaves less than 5 % of it.
    EXPECT_LT(glm::length(mean - predicted), 0.05 * glm::length(predicted - y0) + 1e-5);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        EXPECT_NEAR(cov[a][b], model[a][b], 0.02 * (model[0][0] + model[1][1]));
  }
}

// Issues 18 and 23: 128^3 blobs, the camera 1.6 volume widths away, 30 degrees. The perspective
// slice grid (the default): level 0 within 3e-5 of the closed form, level 2 within 1e-2 with at
// least 8x fewer node updates, where the parallel projection through the centre is 0.7-2 % off. The
// cone-beam kernel table (Kernel = Table, per-coefficient local affine splats): level 0 within
// 2e-4, level 2 within 1e-2.
TEST(Perspective, ConeBeamOfGaussianBlobsMeetsTheIssueTargets)
{
  const Volume& V = Blobs(128);
  VolumeGeometry g;
  const glm::dvec3 centre(63.5);
  for (const glm::dvec3& d : { glm::dvec3(0, 0, 1), glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(1, 1, 1) })
  {
    const ScreenFrame f = FrameFromDirectionUp(d, glm::dvec3(0, 1, 0));
    const Screen s = ConeBeam(centre, f, 1.6 * 128, 30.0, 256);
    const std::vector<double> ref = ClosedForm(s, V.Blobs);
    Screen parallel = s;
    parallel.Perspective = false;
    RenderOptions o;
    o.Parallel = test::Threads(2);
    SplatRenderer r;
    const RenderResult fine = r.Render(ViewOf(V.Levels[0]), 0, g, s, o);
    const RenderResult coarse = r.Render(ViewOf(V.Levels[2]), 2, g, s, o);
    const RenderResult flat = r.Render(ViewOf(V.Levels[0]), 0, g, parallel, o);
    RenderOptions t = o;
    t.Kernel = SplatKernel::Table;
    const RenderResult tableFine = r.Render(ViewOf(V.Levels[0]), 0, g, s, t);
    const RenderResult tableCoarse = r.Render(ViewOf(V.Levels[2]), 2, g, s, t);
    const double e0 = RelativeL2(fine.Image, ref), e2 = RelativeL2(coarse.Image, ref), ep = RelativeL2(flat.Image, ref);
    const double t0 = RelativeL2(tableFine.Image, ref), t2 = RelativeL2(tableCoarse.Image, ref);
    std::printf("direction (%g, %g, %g): level 0 %.3e, level 2 %.3e (kernel table %.3e, %.3e), parallel through the "
                "centre %.3e; magnification %.3f-%.3f; node updates %zu / %zu\n",
      d.x, d.y, d.z, e0, e2, t0, t2, ep, fine.MagnificationMin, fine.MagnificationMax, fine.StencilNodes, coarse.StencilNodes);
    EXPECT_TRUE(fine.Perspective && !flat.Perspective);
    EXPECT_TRUE(fine.SliceGrid && coarse.SliceGrid && !tableFine.SliceGrid);
    EXPECT_LT(e0, 3e-5);
    EXPECT_LT(e2, 1e-2);
    EXPECT_LT(t0, 2e-4);
    EXPECT_LT(t2, 1e-2);
    EXPECT_GT(ep, 5e-3); // the scene does need the perspective
    EXPECT_GE(static_cast<double>(fine.StencilNodes), 8.0 * static_cast<double>(coarse.StencilNodes));
  }
}

// A far camera is a parallel view: on the perspective slice grid the cone beam from 1e4 widths
// renders every level of the blobs as accurately as the parallel slice grid does (the two grids'
// phases differ, so not the same image), and the slices' magnifications approach 1.
TEST(Perspective, FarCameraOnTheSliceGridIsAsAccurateAsParallel)
{
  const Volume& V = Blobs(48);
  VolumeGeometry g;
  for (const glm::dvec3& d : { glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(0.1, 0.2, 1.0) })
  {
    const ScreenFrame f = FrameFromDirectionUp(d, glm::dvec3(0, 1, 0));
    const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 96, 96);
    Screen far = s;
    far.Perspective = true;
    far.Camera = s.Center - 48e4 * f.Direction;
    Screen farRays = far; // the closed form along the far camera's rays
    std::vector<double> refParallel(static_cast<std::size_t>(96) * 96), refFar(refParallel.size());
    for (int j = 0; j < 96; ++j)
      for (int i = 0; i < 96; ++i)
      {
        const glm::dvec3 p = FocalPoint(s, i, j);
        refParallel[static_cast<std::size_t>(j) * 96 + i] = BlobProjection(V.Blobs, p, f.Direction);
        refFar[static_cast<std::size_t>(j) * 96 + i] = BlobProjection(V.Blobs, p, RayDirection(farRays, p));
      }
    SplatRenderer r;
    for (int level = 0; level < 3; ++level)
    {
      RenderOptions o;
      const RenderResult a = r.Render(ViewOf(V.Levels[level]), level, g, s, o);
      const RenderResult b = r.Render(ViewOf(V.Levels[level]), level, g, far, o);
      const double ea = RelativeL2(a.Image, refParallel), eb = RelativeL2(b.Image, refFar);
      std::printf("direction (%g, %g, %g), level %d: parallel %.3e, camera 1e4 widths away %.3e\n", d.x, d.y, d.z, level,
        ea, eb);
      EXPECT_TRUE(b.SliceGrid);
      EXPECT_LT(eb, 1.5 * ea + 1e-6);
      EXPECT_GT(eb, ea / 1.5 - 1e-6);
      EXPECT_NEAR(b.MagnificationMin, 1.0, 1e-3);
    }
  }
}

// A far camera is a parallel view: the cone beam from 1e5 widths equals the parallel table render
// (the kernel table: the grid is the screen's for both).
TEST(Perspective, FarCameraIsTheParallelView)
{
  const Volume& V = Blobs(48);
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(0, 1, 0));
  Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 96, 96);
  Screen far = s;
  far.Perspective = true;
  far.Camera = s.Center - 48e5 * f.Direction;
  RenderOptions o;
  o.Kernel = SplatKernel::Table;
  SplatRenderer r;
  const RenderResult a = r.Render(ViewOf(V.Levels[0]), 0, g, s, o);
  const RenderResult b = r.Render(ViewOf(V.Levels[0]), 0, g, far, o);
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.Image.size(); ++i)
  {
    num += (a.Image[i] - b.Image[i]) * (a.Image[i] - b.Image[i]);
    den += a.Image[i] * a.Image[i];
  }
  EXPECT_LT(std::sqrt(num / den), 1e-5);
  EXPECT_NEAR(b.MagnificationMin, 1.0, 1e-4);
}

// Bit-identical for every thread count, linear in the coefficients, and a clear refusal of
// cameras that would need rays from inside the volume.
TEST(Perspective, DeterministicAndRefusesCamerasInside)
{
  const Volume& V = Blobs(48);
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(1, 1, 1), glm::dvec3(0, 1, 0));
  const glm::dvec3 centre(23.5);
  const Screen s = ConeBeam(centre, f, 80, 40, 128);
  RenderOptions o;
  SplatRenderer r;
  const RenderResult one = r.Render(ViewOf(V.Levels[1]), 1, g, s, o);
  o.Parallel = test::Threads(3);
  const RenderResult three = r.Render(ViewOf(V.Levels[1]), 1, g, s, o);
  ASSERT_EQ(one.Image.size(), three.Image.size());
  for (std::size_t i = 0; i < one.Image.size(); ++i)
    ASSERT_EQ(one.Image[i], three.Image[i]) << "pixel " << i;
  const std::vector<double> ref = ClosedForm(s, V.Blobs);
  EXPECT_LT(RelativeL2(three.Image, ref), 1e-2);

  Screen inside = ConeBeam(centre, f, 30, 40, 128); // the camera inside the box
  EXPECT_THROW(r.Render(ViewOf(V.Levels[0]), 0, g, inside, o), std::invalid_argument);
  Screen behind = s;
  behind.Camera = centre + 80.0 * f.Direction; // the focal plane behind the camera
  EXPECT_THROW(r.Render(ViewOf(V.Levels[0]), 0, g, behind, o), std::invalid_argument);
  o.Method = SplatMethod::FullResolution;
  EXPECT_THROW(r.Render(ViewOf(V.Levels[0]), 0, g, s, o), std::invalid_argument);
}

// The error model of a cone beam (ErrorModel::Predict on a perspective screen: truncation, the
// slice grid at h / m where the X-ray's energy lies, the resampling, the neglected terms of (H)
// and the rounding floor) against the measured error against level 0's own cone beam (level 0 at
// h = 1/4), levels 0-2 and h 1, 1/2, within 2x either way (2.1x at the floors); and the budget's choice meets the budget
// against the closed form.
TEST(Perspective, ErrorModelFollowsTheMeasuredError)
{
  const Volume& V = Blobs(128);
  VolumeGeometry g;
  std::vector<LevelView> views;
  for (const auto& l : V.Levels)
    views.push_back(ViewOf(l));
  ErrorModel model;
  model.Build(views, g, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(0, 1, 0));
  const Screen s = ConeBeam(glm::dvec3(63.5), f, 1.6 * 128, 30.0, 128);
  const std::vector<double> ref = ClosedForm(s, V.Blobs);
  SplatRenderer r;
  // Level 0's own X-ray (the sampled blobs' spline differs from the closed form by 2.3e-6): h = 1/4.
  RenderOptions fine;
  fine.Step = 0.25;
  fine.Parallel = test::Threads(2);
  const std::vector<float> level0 = r.Render(views[0], 0, g, s, fine).Image;
  const std::vector<double> own(level0.begin(), level0.end());
  double lo = 1e9, hi = 0;
  for (int level = 0; level <= 2; ++level)
    for (double h : { 1.0, 0.5 })
    {
      RenderOptions o;
      o.Step = h;
      o.Parallel = test::Threads(2);
      const double measured = RelativeL2(r.Render(views[level], level, g, s, o).Image, own);
      const double predicted = model.Predict(level, s, 3, h);
      const ErrorModel::PerspectiveTerms terms = model.Perspective(level, s);
      std::printf("level %d, h %g: model %.3e (truncation %.2e, grid %.2e at h / %.3f, neglected %.2e, floor %.1e, %s), "
                  "measured %.3e\n",
        level, h, predicted, model.Truncation(level, s.Frame),
        model.GridError(level, s.Frame, 3, h / model.EnergyMagnification(s), terms.Slices, true), model.EnergyMagnification(s),
        terms.Neglected, terms.Floor, terms.Slices ? "slices" : "table", measured);
      lo = std::min(lo, predicted / measured);
      hi = std::max(hi, predicted / measured);
    }
  std::printf("model / measured: %.2f - %.2f\n", lo, hi);
  // Measured 0.85 - 2.02: the top is level 0 at h 1/2, at the floors (measured 4.3e-7, the
  // modelled rounding floor alone 5e-7); below 2 there before the directional high band (issue 38).
  EXPECT_GT(lo, 0.5);
  EXPECT_LT(hi, 2.1);
  for (double budget : { 1e-3, 1e-4 })
  {
    const FrameChoice c = ChooseFrame(model, s, 3, 0, 2, budget);
    RenderOptions o;
    o.Step = c.Step;
    const double measured = RelativeL2(r.Render(views[c.Level], c.Level, g, s, o).Image, ref);
    std::printf("budget %.0e: level %d, h %.3g, model %.3e, measured %.3e\n", budget, c.Level, c.Step, c.PredictedError, measured);
    EXPECT_LE(measured, budget);
  }
}
