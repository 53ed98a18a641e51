// SPDX-License-Identifier: BSD-3-Clause
// The error model and the budget chooser of wsplatErrorModel.h against measured errors: the axis
// truncation against rendered axis views, the modelled error of oblique frames against their
// measured error (reference: level 0 on a four times finer grid), and the chosen configuration
// against the measured errors of every configuration.
#include "wsplatErrorModel.h"
#include "wsplatMath.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestImages.h"
#include "wsplatTestScenes.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <thread>
#include <random>
#include <vector>

using namespace wsplat;
using wsplat::test::RelL2;

namespace
{
/// A smooth, non-phantom scene: random waves in a box (not zero at its faces) with a few bumps.
struct Scene
{
  std::vector<pyramid::Level<float>> Levels;
  std::vector<LevelView> Views;
  VolumeGeometry Geometry;
  int M = 40;
};

/// `levels` levels of a volume of samples v of `size`, voxels of `spacing`.
Scene Pyramid(const std::vector<float>& v, const pyramid::Dims& size, int levels, const glm::dvec3& spacing)
{
  Scene r;
  r.M = static_cast<int>(size[0]);
  pyramid::BuildOptions o;
  o.Levels = levels;
  r.Levels = pyramid::Build<float>(v.data(), size, o);
  for (const auto& l : r.Levels)
    r.Views.push_back(ViewOf(l));
  r.Geometry.Spacing = spacing;
  return r;
}

/// Three levels of an M^3 volume of samples v (unit spacing).
Scene Pyramid(const std::vector<float>& v, int M)
{
  return Pyramid(v, { { std::size_t(M), std::size_t(M), std::size_t(M) } }, 3, glm::dvec3(1.0));
}

const Scene& Waves()
{
  static Scene s = [] {
    Scene r;
    const int M = r.M;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    struct Wave
    {
      glm::dvec3 K;
      double Phase, Amp;
    };
    std::vector<Wave> waves;
    for (int i = 0; i < 24; ++i)
    {
      const glm::dvec3 k(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
      waves.push_back({ 2.4 * k, 6.28 * u(rng), 0.2 + u(rng) });
    }
    std::vector<float> v(static_cast<std::size_t>(M) * M * M);
    for (int z = 0; z < M; ++z)
      for (int y = 0; y < M; ++y)
        for (int x = 0; x < M; ++x)
        {
          double s = 2.0;
          for (const Wave& w : waves)
            s += w.Amp * std::cos(glm::dot(w.K, glm::dvec3(x, y, z)) + w.Phase) / std::sqrt(24.0);
          v[x + M * (y + M * z)] = static_cast<float>(s);
        }
    pyramid::BuildOptions o;
    o.Levels = 3;
    r.Levels = pyramid::Build<float>(v.data(), { { std::size_t(M), std::size_t(M), std::size_t(M) } }, o);
    for (const auto& l : r.Levels)
      r.Views.push_back(ViewOf(l));
    r.Geometry.Spacing = glm::dvec3(1.0, 1.0, 1.2);
    return r;
  }();
  return s;
}

} // namespace

TEST(Budget, AxisTruncationMatchesRenderedAxisViews)
{
  const Scene& s = Waves();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  SplatRenderer r;
  for (int a = 0; a < 3; ++a)
  {
    glm::dvec3 t(0.0);
    t[a] = 1.0;
    const ScreenFrame f = FrameFromDirectionUp(t, a == 1 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    // Fine pixels: the pixel sums approximate the L2 norms of the axis X-rays (exact splines at h = 1).
    Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 240, 240);
    RenderOptions opt;
    opt.SkipFraction = 0;
    const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, opt);
    for (int j = 1; j < 3; ++j)
    {
      const RenderResult rj = r.Render(s.Views[j], j, s.Geometry, sc, opt);
      const double measured = RelL2(rj.Image, r0.Image);
      // Measured agreement 2.5-5 % (the model slightly above): the pixel sums sample the X-rays.
      EXPECT_NEAR(model.AxisTruncation(j, a), measured, 0.08 * measured) << "axis " << a << " level " << j;
      EXPECT_NEAR(model.Truncation(j, t), model.AxisTruncation(j, a), 1e-12);
    }
  }
}

TEST(Budget, PredictionWithinTwiceTheMeasuredErrorAndTheChoiceMeetsTheBudget)
{
  const Scene& s = Waves();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 160, 160);
  SplatRenderer r;
  RenderOptions ref;
  ref.Step = 0.25;
  ref.SkipFraction = 0;
  const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, ref);
  struct Row
  {
    int J;
    double H, Measured, Predicted, Cost;
  };
  std::vector<Row> rows;
  for (int j = 0; j < 3; ++j)
    for (double h : { 0.5, 1.0, 2.0 })
    {
      RenderOptions opt;
      opt.Step = h;
      opt.SkipFraction = 0;
      const RenderResult rj = r.Render(s.Views[j], j, s.Geometry, sc, opt);
      rows.push_back({ j, h, RelL2(rj.Image, r0.Image), model.Predict(j, f, 3, h, true), model.Cost(j, sc, h) });
    }
  for (const Row& w : rows)
  {
    // Where the reference's own error (h = 1/4, about 1e-6 here) does not dominate: within 2x
    // at every level (the dropped details of an oblique view from the exact axis values and the
    // image-located spectral ratio; docs/budget.md).
    if (w.Measured > 1e-5)
    {
      std::printf("level %d h %.2f: measured %.3e, model %.3e (%.2f)\n", w.J, w.H, w.Measured, w.Predicted,
        w.Predicted / w.Measured);
      EXPECT_LE(w.Predicted, 2.0 * w.Measured) << w.J << " " << w.H;
      EXPECT_GE(w.Predicted, 0.5 * w.Measured) << w.J << " " << w.H;
    }
  }
  for (double budget : { 3e-2, 1e-2, 3e-3, 1e-3 })
  {
    const FrameChoice c = ChooseFrame(model, sc, 3, 0, 2, budget);
    RenderOptions opt;
    opt.Step = c.Step;
    opt.SkipFraction = 0;
    const RenderResult rc = r.Render(s.Views[c.Level], c.Level, s.Geometry, sc, opt);
    EXPECT_LE(RelL2(rc.Image, r0.Image), budget) << budget << ": level " << c.Level << " h " << c.Step;
    // No configuration of the table that meets the budget (measured) is modelled twice as cheap.
    for (const Row& w : rows)
    {
      if (w.Measured <= budget)
      {
        EXPECT_LE(c.Cost, 2.0 * w.Cost) << budget << ": level " << w.J << " h " << w.H << " is cheaper";
      }
    }
  }
}

TEST(Budget, UnmeetableBudgetGivesTheMostAccurateAndSaysSo)
{
  // No configuration meets 1e-12: the choice is the most accurate one (the least predicted error
  // over every level and step the decision considers), marked BudgetMet false; a budget that one
  // meets is marked met and honoured.
  const Scene& s = Waves();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 160, 160);
  double least = 1e300;
  for (int j = 0; j < 3; ++j)
    for (double h : { 0.25, 1.0 / 3, 0.5, 1.0, 2.0 })
      least = std::min(least, model.Predict(j, sc, 3, h));
  const FrameChoice none = ChooseFrame(model, sc, 3, 0, 2, 1e-12);
  EXPECT_FALSE(none.BudgetMet);
  EXPECT_NEAR(none.PredictedError, least, 1e-12 * least);
  EXPECT_EQ(none.Level, 0);
  const FrameChoice some = ChooseFrame(model, sc, 3, 0, 2, 1e-2);
  EXPECT_TRUE(some.BudgetMet);
  EXPECT_LE(some.PredictedError, 1e-2);
}

TEST(Budget, ZoomedOutScreenMeetsTheBudgetFromLevelZero)
{
  // Pixels of 4 voxels (the footprint rule would say level 2): the decision starts at level 0, so
  // a budget that only level 0 meets is met, measured against level 0 on a grid of step 1/8 at
  // the same pixels.
  const Scene& s = Waves();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 40, 40);
  const double voxel = std::min({ s.Geometry.Spacing[0], s.Geometry.Spacing[1], s.Geometry.Spacing[2] });
  sc.Pixel = 4 * voxel;
  SplatRenderer r;
  RenderOptions ref;
  ref.Step = 0.125;
  ref.SkipFraction = 0;
  const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, ref);
  const double budget = 0.5 * model.Predict(1, sc, 3, 0.25); // below what level 1 can do
  const FrameChoice c = ChooseFrame(model, sc, 3, 0, 2, budget);
  ASSERT_TRUE(c.BudgetMet);
  EXPECT_EQ(c.Level, 0);
  RenderOptions opt;
  opt.Step = c.Step;
  opt.SkipFraction = 0;
  const RenderResult rc = r.Render(s.Views[0], 0, s.Geometry, sc, opt);
  EXPECT_LE(RelL2(rc.Image, r0.Image), budget) << "h " << c.Step;
}

TEST(Budget, SmoothObjectLosesLessOffTheAxesAsModelled)
{
  // Gaussian blobs: an axis plane contains the images of the coarse lattice that an oblique plane
  // misses, so level 1 loses far less along (0.48, -0.36, 0.8) than along x; the model follows the
  // rendered truncation within 2x on axis, near-axis, diagonal and oblique views (reference: level 0
  // on a grid of step 1/8; the grid step 1/4 of the coarse frames keeps their grid error small).
  const int M = 64;
  const std::vector<GaussianBlob> blobs = DefaultBlobs(M);
  const std::vector<float> v = SampledBlobs(blobs, M, M, M);
  const Scene sc3 = Pyramid(v, M);
  const std::vector<LevelView>& views = sc3.Views;
  const VolumeGeometry g;
  ErrorModel model;
  model.Build(views, g, 3);
  SplatRenderer r;
  double axisLevel1 = 0, obliqueLevel1 = 0;
  for (const glm::dvec3& t : { glm::dvec3(1, 0, 0), glm::dvec3(1, 0.1, 0), glm::dvec3(1, 1, 1),
         glm::dvec3(0.48, -0.36, 0.8) })
  {
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(t), std::fabs(t.y) > 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0));
    const Screen sc = SplatRenderer::FitScreen(g, views[0].Size, f, 128, 128);
    RenderOptions ref;
    ref.Step = 0.125;
    ref.SkipFraction = 0;
    const RenderResult r0 = r.Render(views[0], 0, g, sc, ref);
    for (int j = 1; j <= 2; ++j)
    {
      RenderOptions opt;
      opt.Step = 0.25;
      opt.SkipFraction = 0;
      const double measured = RelL2(r.Render(views[j], j, g, sc, opt).Image, r0.Image);
      const double predicted = model.Predict(j, f, 3, 0.25, true);
      std::printf("t (%.2f, %.2f, %.2f) level %d: measured %.3e, model %.3e (%.2f)\n", t.x, t.y, t.z, j, measured,
        predicted, predicted / measured);
      EXPECT_LE(predicted, 2.0 * measured) << j;
      EXPECT_GE(predicted, 0.5 * measured) << j;
      if (j == 1 && t.y == 0 && t.z == 0)
        axisLevel1 = measured;
      if (j == 1 && t.z == 0.8)
        obliqueLevel1 = measured;
    }
  }
  EXPECT_LT(obliqueLevel1, 0.2 * axisLevel1) << "the oblique view loses far less of the smooth blobs";
}

TEST(Budget, ConeBeamAcrossAThinPlatePredictedFromItsRaysDirections)
{
  // Issue 38: a CT's table seen edge-on. A plate one slice thick (the slices 3.6 times thicker
  // than the in-plane voxels, as a chest CT's) below a smooth blob, seen along the plate's plane by
  // a cone beam from 1.6 volume widths whose source lies three slices above it: the rays fan
  // across the plate, which the parallel view along the central ray sees edge-on, so the coarse
  // levels lose less than that view does. The model's truncation averages the rays' directions
  // (RayFrames): within 1.2x of the measured error at levels 1 and 2 (reference: level 0 on a grid
  // of step 1/4), where the central ray's truncation alone is 1.29-1.48x too high. (On the chest
  // CT the same average moves level 1's prediction from 5x to 1.2x of the measured error.)
  const std::size_t nx = 48, ny = 48, nz = 16;
  const std::vector<float> v = test::PlateBelowBlob(nx, ny, nz);
  const Scene scene = Pyramid(v, { { nx, ny, nz } }, 3, glm::dvec3(1.0, 1.0, 3.6));
  const std::vector<LevelView>& views = scene.Views;
  const VolumeGeometry& g = scene.Geometry;
  ErrorModel model;
  model.Build(views, g, 3);
  Screen sc;
  sc.Frame = FrameFromDirectionUp(glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  sc.Width = sc.Height = 160;
  sc.Pixel = 0.45;
  sc.Center = glm::dvec3(23.5, 23.5, 3.6 * 7.0); // 3 slices above the plate, as a CT table below the isocentre
  sc.Perspective = true;
  sc.Camera = sc.Center - 1.6 * 57.6 * sc.Frame.Direction;
  SplatRenderer r;
  RenderOptions ref;
  ref.Step = 0.25;
  ref.SkipFraction = 0;
  const RenderResult r0 = r.Render(views[0], 0, g, sc, ref);
  ASSERT_TRUE(r0.Perspective);
  for (int j = 1; j <= 2; ++j)
  {
    RenderOptions opt;
    opt.SkipFraction = 0;
    const double measured = RelL2(r.Render(views[j], j, g, sc, opt).Image, r0.Image);
    const double predicted = model.Predict(j, sc, 3, 1.0);
    const double central = model.Truncation(j, sc.Frame);
    std::printf("level %d: measured %.3e, model %.3e (%.2f), the central ray's truncation %.3e (%.2f)\n", j, measured,
      predicted, predicted / measured, central, central / measured);
    // Measured 1.02-1.03 x; the central ray alone 1.29-1.48 x, which the 1.2 bound refuses.
    EXPECT_LE(predicted, 1.2 * measured) << j;
    EXPECT_GE(predicted, measured / 1.2) << j;
    EXPECT_GT(central, 1.25 * measured) << "the scene no longer tells the cone beam from its central ray " << j;
  }
}

namespace
{
/// Gaussian-smoothed white noise (sigma 2 voxels) of unit spread about 4 in an Nx x Ny x Nz box:
/// data that fill the volume to its faces, as a cropped CT does. Larger than 64 along x, so the
/// model takes its isotropic spectrum and the face sheets, not the exact small-volume 3D spectrum.
/// White noise (seed) in an n[0] x n[1] x n[2] box blurred by a separable Gaussian of sigma[a]
/// voxels along axis a (taps within `radius`, clamped at the faces).
std::vector<double> BlurredNoise(const std::size_t n[3], const double sigma[3], unsigned seed, int radius)
{
  std::vector<double> v(n[0] * n[1] * n[2]);
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double& x : v)
    x = normal(rng);
  const std::size_t stride[3] = { 1, n[0], n[0] * n[1] };
  for (int a = 0; a < 3; ++a)
  {
    std::vector<double> g;
    for (int k = -radius; k <= radius; ++k)
      g.push_back(std::exp(-k * k / (2 * sigma[a] * sigma[a])));
    std::vector<double> out(v.size(), 0.0);
    for (std::size_t i = 0; i < v.size(); ++i)
    {
      const long long c = static_cast<long long>((i / stride[a]) % n[a]);
      for (int k = -radius; k <= radius; ++k)
      {
        const long long m = std::min<long long>(std::max<long long>(c + k, 0), static_cast<long long>(n[a]) - 1);
        out[i] += g[k + radius] * v[i + (m - c) * static_cast<long long>(stride[a])];
      }
    }
    v.swap(out);
  }
  return v;
}

const Scene& SmoothNoiseBox()
{
  static Scene b = [] {
    Scene r;
    const std::size_t n[3] = { 80, 72, 68 };
    const double sigma[3] = { 2.0, 2.0, 2.0 };
    std::vector<double> v = BlurredNoise(n, sigma, 3, 8);
    double mean = 0, sq = 0;
    for (double x : v)
    {
      mean += x;
      sq += x * x;
    }
    mean /= v.size();
    const double spread = std::sqrt(sq / v.size() - mean * mean);
    std::vector<float> f(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      f[i] = static_cast<float>(4.0 + (v[i] - mean) / spread);
    pyramid::BuildOptions o;
    o.Levels = 3;
    r.Levels = pyramid::Build<float>(f.data(), { { n[0], n[1], n[2] } }, o);
    for (const auto& l : r.Levels)
      r.Views.push_back(ViewOf(l));
    return r;
  }();
  return b;
}
} // namespace

TEST(Budget, FaceSheetsOfAConstantBoxMatchTheClosedForm)
{
  // A box of constant M: the zone means are M on every face, so on the lattice frequencies of the
  // tables the face sheets are, in closed form, sum_a 2 Z(nu_a) M^2 D_b(nu_b)^2 D_c(nu_c)^2 with
  // D_n(x)^2 = sin^2(n x / 2) / sin^2(x / 2) (n^2 at 0) and Z the zone profile's transform.
  const std::size_t n[3] = { 20, 24, 28 };
  const double M = 2.5;
  std::vector<float> c(n[0] * n[1] * n[2], static_cast<float>(M));
  LevelView v;
  v.Float = c.data();
  v.Size = { { n[0], n[1], n[2] } };
  ErrorModel model;
  model.Build({ v }, VolumeGeometry(), 3);
  auto D2 = [](double x, std::size_t len) {
    const double s = std::sin(0.5 * x);
    return std::fabs(s) < 1e-12 ? double(len * len) : std::pow(std::sin(0.5 * len * x) / s, 2);
  };
  auto Z = [](double x, std::size_t len) {
    // 1 - the raised cosine 0.5 (1 - cos(pi (d + 1/2) / zone)) over the zone of 4 slices.
    const int zone = std::min<int>(ErrorModel::FaceZone, static_cast<int>(len / 4));
    double re = 0, im = 0;
    for (int d = 0; d < zone; ++d)
    {
      const double w = 1.0 - 0.5 * (1.0 - std::cos(Pi * (d + 0.5) / zone));
      re += w * std::cos(x * d);
      im -= w * std::sin(x * d);
    }
    return re * re + im * im;
  };
  const double step = 2 * Pi / 32; // a node of every table (32 >= 20, 24, 28)
  for (const glm::dvec3& k : { glm::dvec3(0, 0, 0), glm::dvec3(3, 0, 0), glm::dvec3(0, 5, 0), glm::dvec3(1, 2, 7),
         glm::dvec3(11, 0, 4) })
  {
    const glm::dvec3 nu = step * k;
    double expected = 0;
    for (int a = 0; a < 3; ++a)
    {
      const int b = a == 0 ? 1 : 0, cc = a == 2 ? 1 : 2;
      expected += 2 * Z(nu[a], n[a]) * M * M * D2(nu[b], n[b]) * D2(nu[cc], n[cc]);
    }
    ASSERT_GT(expected, 0.0);
    EXPECT_NEAR(model.FaceSpectrum(0, nu), expected, 1e-5 * expected) << k.x << " " << k.y << " " << k.z;
  }
  // Data that vanish at the faces have none.
  std::fill(c.begin(), c.end(), 0.0f);
  c[10 + n[0] * (12 + n[1] * 14)] = 1.0f;
  ErrorModel inside;
  inside.Build({ v }, VolumeGeometry(), 3);
  EXPECT_EQ(inside.FaceSpectrum(0, glm::dvec3(0.3, 0.2, 0.1)), 0.0);
}

TEST(Budget, VolumeFilledToItsFacesPredictedWithinThreeTimesAtEveryTilt)
{
  // Smoothed noise filling its box: the faces' jumps dominate what an axis view loses and barely
  // reach an oblique one (their sheets lie on the lines and planes of frequency normal to the
  // faces). The model follows the rendered error (reference: level 0 at h 1/8, same pixels) within
  // 3x on oblique, tilted, near-axis and axis views; exactly along an axis at h 1 both are at the
  // float floor (the grid holds the level's X-ray), and 0.002 off it the error is back.
  const Scene& s = SmoothNoiseBox();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  SplatRenderer r;
  for (const glm::dvec3& t : { glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(0.3, 0.1, 1), glm::dvec3(0.1, 0.05, 1),
         glm::dvec3(0.002, 0.001, 1), glm::dvec3(0, 0, 1) })
  {
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(t), glm::dvec3(0, 1, 0));
    Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 64, 64);
    sc.Pixel = 2.0;
    RenderOptions ref;
    ref.Step = 0.125;
    ref.SkipFraction = 0;
    ref.Parallel = test::Threads(2);
    const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, ref);
    for (int j = 0; j <= 2; ++j)
      for (double h : { 1.0, 0.5 })
      {
        RenderOptions opt = ref;
        opt.Step = h;
        const double measured = RelL2(r.Render(s.Views[j], j, s.Geometry, sc, opt).Image, r0.Image);
        const double predicted = model.Predict(j, f, 3, h, true);
        std::printf("t (%.3f, %.3f, %.2f) level %d h %.1f: measured %.3e, model %.3e (%.2f)\n", t.x, t.y, t.z, j, h,
          measured, predicted, predicted / measured);
        if (t.x == 0 && j == 0 && h == 1.0)
        {
          EXPECT_LT(measured, 1e-6);
          EXPECT_LT(predicted, 1e-6);
        }
        else if (measured > 1e-5)
        {
          EXPECT_LE(predicted, 3.0 * measured) << j << " " << h;
          EXPECT_GE(predicted, measured / 3.0) << j << " " << h;
        }
      }
  }
}

// Issue 38: a CT's in-plane axes are smooth at their voxel scale where its slices are not. Noise
// blurred by sigma 3 voxels along x and y and 0.7 along z (slices 3 times thicker), seen near y
// in parallel: the level-0 grid error at h 1 and 1/2 (reference: h 1/8) within 1.5x (measured
// 0.92-0.97x). The radial average of the three planes does nearly as well here (0.71-1.06x): the
// chest CT's 2x gain from the directional high band has no small scene yet.
TEST(Budget, AxesOfDifferentSmoothnessKeepTheirOwnHighBand)
{
  const std::size_t n[3] = { 72, 64, 24 };
  const double sigma[3] = { 3.0, 3.0, 0.7 };
  const std::vector<double> v = BlurredNoise(n, sigma, 11, 10);
  std::vector<float> f(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    f[i] = static_cast<float>(4.0 + v[i]);
  const Scene scene = Pyramid(f, { { n[0], n[1], n[2] } }, 2, glm::dvec3(1.0, 1.0, 3.0));
  const std::vector<LevelView>& views = scene.Views;
  const VolumeGeometry& g = scene.Geometry;
  ErrorModel model;
  model.Build(views, g, 3);
  const ScreenFrame fr = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.12, 1.0, 0.05)), glm::dvec3(0, 0, 1));
  const Screen sc = SplatRenderer::FitScreen(g, views[0].Size, fr, 160, 160);
  SplatRenderer r;
  RenderOptions ref;
  ref.Step = 0.125;
  ref.SkipFraction = 0;
  const RenderResult r0 = r.Render(views[0], 0, g, sc, ref);
  for (double h : { 1.0, 0.5 })
  {
    RenderOptions opt;
    opt.Step = h;
    opt.SkipFraction = 0;
    const double measured = RelL2(r.Render(views[0], 0, g, sc, opt).Image, r0.Image);
    const double predicted = model.Predict(0, sc, 3, h);
    std::printf("h %g: measured %.3e, model %.3e (%.2f)\n", h, measured, predicted, predicted / measured);
    EXPECT_LE(predicted, 1.5 * measured) << h;
    EXPECT_GE(predicted, measured / 1.5) << h;
  }
}

TEST(Budget, FewPixelsCarryingTheErrorGetASamplingMargin)
{
  // Three sharp 2-voxel cubes in 64^3: the error lies in a few cells, so at pixels of 4 voxels the
  // sampled error of one frame changes with a sub-pixel shift of the screen. A budget that the
  // model's continuous error of level 0 at h 1 meets by 20 % alone is still met, measured at every
  // shift (reference: level 0 at h 1/8 on the same pixels), because the decision keeps the
  // margin; the smoothed noise box, whose details spread along its faces and through it, gets less.
  const int M = 64;
  std::vector<float> v(static_cast<std::size_t>(M) * M * M, 0.0f);
  for (const glm::ivec3& c : { glm::ivec3(20, 30, 28), glm::ivec3(40, 25, 36), glm::ivec3(31, 41, 22) })
    for (int z = 0; z < 2; ++z)
      for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
          v[(c.x + x) + M * ((c.y + y) + static_cast<std::size_t>(M) * (c.z + z))] = 1.0f;
  const Scene sc3 = Pyramid(v, M);
  const std::vector<LevelView>& views = sc3.Views;
  const VolumeGeometry g;
  ErrorModel model;
  model.Build(views, g, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  Screen sc = SplatRenderer::FitScreen(g, views[0].Size, f, 24, 24);
  sc.Pixel = 4.0;
  const double margin = model.SamplingMargin(sc);
  const double budget = 1.2 * model.Predict(0, sc, 3, 1.0);
  const FrameChoice c = ChooseFrame(model, sc, 3, 0, 2, budget);
  ASSERT_TRUE(c.BudgetMet);
  EXPECT_EQ(c.SamplingMargin, margin);
  std::printf("margin %.2f, budget %.3e: level %d h %.3g (model %.3e)\n", margin, budget, c.Level, c.Step,
    c.PredictedError);
  EXPECT_GT(margin, 1.2);
  SplatRenderer r;
  double lo = 1e9, hi = 0;
  for (double shift : { 0.0, 0.25, 0.5, 0.75 })
  {
    Screen shifted = sc;
    shifted.Center += shift * sc.Pixel * (f.X + f.Y);
    RenderOptions ref;
    ref.Step = 0.125;
    ref.SkipFraction = 0;
    const RenderResult r0 = r.Render(views[0], 0, g, shifted, ref);
    RenderOptions opt = ref;
    opt.Step = 1.0;
    const double h1 = RelL2(r.Render(views[0], 0, g, shifted, opt).Image, r0.Image);
    opt.Step = c.Step;
    const double chosen = RelL2(r.Render(views[c.Level], c.Level, g, shifted, opt).Image, r0.Image);
    std::printf("shift %.2f px: level 0 h 1 measures %.3e, the choice %.3e\n", shift, h1, chosen);
    lo = std::min(lo, h1);
    hi = std::max(hi, h1);
    EXPECT_LE(chosen, budget) << "shift " << shift;
  }
  EXPECT_GT(hi, 1.2 * lo) << "the sampled error of one frame varies with the pixels' phase";
  const Scene& noise = SmoothNoiseBox();
  ErrorModel spread;
  spread.Build(noise.Views, noise.Geometry, 3);
  EXPECT_LT(spread.SamplingMargin(sc), 1.3);
  EXPECT_LT(spread.SamplingMargin(sc), margin - 0.3);
}

namespace
{
/// Reductions across K threads standing in for K processes: every thread deposits its vector,
/// the last one to arrive combines them, all leave with the result.
class ThreadReductions
{
public:
  explicit ThreadReductions(int k)
    : K(k)
  {
  }
  void Reduce(std::vector<double>& v, bool min)
  {
    std::unique_lock<std::mutex> lock(this->Mutex);
    const long long round = this->Round;
    if (this->Arrived == 0)
      this->Result = v;
    else
      for (std::size_t i = 0; i < v.size(); ++i)
        this->Result[i] = min ? std::min(this->Result[i], v[i]) : this->Result[i] + v[i];
    if (++this->Arrived == this->K)
    {
      this->Arrived = 0;
      ++this->Round;
      this->Done.notify_all();
    }
    else
      this->Done.wait(lock, [&] { return this->Round != round; });
    v = this->Result;
    // Everyone copies before the next round starts: a second barrier.
    if (++this->Left == this->K)
    {
      this->Left = 0;
      ++this->LeftRound;
      this->Done.notify_all();
    }
    else
    {
      const long long lr = this->LeftRound;
      this->Done.wait(lock, [&] { return this->LeftRound != lr; });
    }
  }

private:
  int K, Arrived = 0, Left = 0;
  long long Round = 0, LeftRound = 0;
  std::vector<double> Result;
  std::mutex Mutex;
  std::condition_variable Done;
};

/// Slices [z0, z1) of a level, placed in the whole level's lattice (as OwnedSlices does).
LevelView Slab(const LevelView& v, std::size_t z0, std::size_t z1)
{
  LevelView s = v;
  s.Size[2] = z1 - z0;
  s.Float += z0 * v.Size[0] * v.Size[1];
  if (s.Fraction[2])
    s.Fraction[2] += z0;
  s.First[2] += static_cast<long long>(z0);
  return s;
}
} // namespace

TEST(Budget, DistributedModelEqualsTheSingleProcessOne)
{
  // The waves scene split into three slabs of every level (one of them empty at level 2), each
  // built in its own thread with reductions across the threads: the same truncation, grid error
  // and choice as one process.
  const Scene& s = Waves();
  ErrorModel whole;
  whole.Build(s.Views, s.Geometry, 3);
  const int K = 3;
  ThreadReductions red(K);
  std::vector<ErrorModel> parts(K);
  std::vector<std::thread> threads;
  int empties = 0;
  for (const LevelView& v : s.Views)
    empties += v.Size[2] < 16 ? 1 : 0;
  EXPECT_GT(empties, 0) << "a thread owns no slice of some level";
  for (int k = 0; k < K; ++k)
    threads.emplace_back([&, k] {
      std::vector<LevelView> mine;
      for (const LevelView& v : s.Views)
      {
        const std::size_t n = v.Size[2], cut1 = n / 3, cut2 = n < 16 ? cut1 : 2 * n / 3; // thread 1: none of a small level
        const std::size_t z0 = k == 0 ? 0 : (k == 1 ? cut1 : cut2), z1 = k == 0 ? cut1 : (k == 1 ? cut2 : n);
        mine.push_back(Slab(v, z0, z1));
      }
      parts[k].Build(mine, s.Geometry, 3, ParallelFor(),
        [&](std::vector<double>& v) { red.Reduce(v, false); }, [&](std::vector<double>& v) { red.Reduce(v, true); });
    });
  for (auto& t : threads)
    t.join();
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 160, 160);
  for (int k = 0; k < K; ++k)
  {
    ASSERT_EQ(parts[k].Levels(), whole.Levels());
    for (int j = 0; j < whole.Levels(); ++j)
    {
      EXPECT_NEAR(parts[k].Truncation(j, f), whole.Truncation(j, f), 1e-9 * whole.Truncation(j, f) + 1e-15) << k << " " << j;
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(parts[k].AxisTruncation(j, a), whole.AxisTruncation(j, a), 1e-9 * whole.AxisTruncation(j, a) + 1e-15);
      EXPECT_NEAR(parts[k].GridError(j, f, 3, 0.5, true), whole.GridError(j, f, 3, 0.5, true),
        1e-9 * whole.GridError(j, f, 3, 0.5, true));
      EXPECT_NEAR(parts[k].Cost(j, sc, 1.0), whole.Cost(j, sc, 1.0), 1e-12 * whole.Cost(j, sc, 1.0));
    }
    const FrameChoice a = ChooseFrame(parts[k], sc, 3, 0, 2, 1e-2), b = ChooseFrame(whole, sc, 3, 0, 2, 1e-2);
    EXPECT_EQ(a.Level, b.Level);
    EXPECT_EQ(a.Step, b.Step);
  }
}

TEST(Budget, ModelledCostFollowsTheWork)
{
  // The cost model is the chooser's only notion of speed: finer grids, more coefficients, more
  // classes (steps P / M with P > 1) and finer levels cost more (its constants: docs/budget.md).
  EXPECT_GT(FrameCost(1e6, 100, 0.25, 1e5, 1e5), FrameCost(1e6, 100, 0.5, 1e5, 1e5));
  EXPECT_GT(FrameCost(1e6, 100, 0.5, 1e5, 1e5), FrameCost(1e6, 100, 1.0, 1e5, 1e5));
  EXPECT_GT(FrameCost(2e6, 100, 1.0, 1e5, 1e5), FrameCost(1e6, 100, 1.0, 1e5, 1e5));
  EXPECT_GT(FrameCost(1e6, 100, 1.5, 1e5, 1e5, 3), FrameCost(1e6, 100, 1.0, 1e5, 1e5, 1));
  const Scene& s = Waves();
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 1, 0));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 160, 160);
  for (int j = 0; j + 1 < model.Levels(); ++j)
  {
    EXPECT_GT(model.Cost(j, sc, 1.0), model.Cost(j + 1, sc, 1.0)) << j;
    EXPECT_GT(model.Cost(j, sc, 0.25), model.Cost(j, sc, 1.0)) << j;
  }
}
