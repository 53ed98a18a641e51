// SPDX-License-Identifier: BSD-3-Clause
// The error model and the budget chooser of wsplatBudget.h against measured errors: the axis
// truncation against rendered axis views, the modelled error of oblique frames against their
// measured error (reference: level 0 on a four times finer grid), and the chosen configuration
// against the measured errors of every configuration.
#include "wsplatBudget.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestImages.h"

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
  std::vector<float> v(static_cast<std::size_t>(M) * M * M);
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
        v[x + M * (y + M * z)] = static_cast<float>(BlobValue(blobs, glm::dvec3(x, y, z)));
  pyramid::BuildOptions o;
  o.Levels = 3;
  const auto levels = pyramid::Build<float>(v.data(), { { std::size_t(M), std::size_t(M), std::size_t(M) } }, o);
  std::vector<LevelView> views;
  for (const auto& l : levels)
    views.push_back(ViewOf(l));
  VolumeGeometry g;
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
