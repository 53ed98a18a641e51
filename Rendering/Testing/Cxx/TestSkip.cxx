// SPDX-License-Identifier: BSD-3-Clause
// The automatic skip of wsplatSkip.h: the splat norm against brute-force quadrature of the exact
// splat and the closed form of axis views, the histogram threshold against a direct count, and
// the bound (*) against the measured change of rendered images (dense and sparse volumes).
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestImages.h"
#include "wsplatSkip.h"
#include "wsplatSplat.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace wsplat;
using wsplat::test::RelL2;

namespace
{
/// ||chi||_2 by a midpoint sum of the exact splat on a fine screen grid.
double BruteForceNorm(int n, const glm::dmat3& A, const ScreenFrame& frame)
{
  const BoxSplineSplat chi(n, glm::inverse(A), frame);
  const double hu = chi.HalfExtentU(), hv = chi.HalfExtentV();
  const int N = 600;
  const double du = 2 * hu / N, dv = 2 * hv / N;
  double s = 0;
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
    {
      const double c = chi.Evaluate(-hu + (i + 0.5) * du, -hv + (j + 0.5) * dv);
      s += c * c;
    }
  return std::sqrt(s * du * dv);
}

} // namespace

TEST(Skip, BinsFollowFrexp)
{
  using H = MagnitudeHistogram;
  EXPECT_EQ(H::BinOf(0.0), 0);
  EXPECT_EQ(H::BinOf(1e-310), 0); // subnormal
  EXPECT_EQ(H::BinOf(1e-100), 0); // below 2^-160
  for (double x : { 1.0, 0.75, 0.5, 3.0, 1e-20, 123456.0, 2.0 - 1e-15 })
  {
    int e;
    std::frexp(x, &e);
    EXPECT_EQ(H::BinOf(x), e - H::MinExponent) << x;
  }
  EXPECT_EQ(H::BinOf(1e300), H::Bins - 1);
}

TEST(Skip, ThresholdKeepsTheSkippedMassWithinTheAllowance)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> e(-40, 2);
  std::vector<double> c(5000);
  MagnitudeHistogram h;
  for (double& x : c)
  {
    x = (rng() & 1 ? 1 : -1) * std::pow(2.0, e(rng));
    h.Add(x);
  }
  const double total = h.AbsMass();
  for (double allowed : { 0.0, 1e-9 * total, 1e-4 * total, 0.01 * total, 0.3 * total })
  {
    const double t = h.Threshold(allowed);
    double skipped = 0, next = 0;
    const double t2 = t > 0 ? 2 * std::nextafter(t, 1.0) : std::ldexp(1.0, MagnitudeHistogram::MinExponent);
    for (double x : c)
    {
      skipped += std::fabs(x) <= t ? std::fabs(x) : 0.0;
      next += std::fabs(x) < t2 ? std::fabs(x) : 0.0;
    }
    EXPECT_LE(skipped, allowed) << allowed;
    // The next power of two would exceed the allowance: the threshold is the largest one.
    if (next > skipped)
    {
      EXPECT_GT(next, allowed) << allowed;
    }
  }
}

TEST(Skip, SplatNormMatchesQuadratureOfTheExactSplat)
{
  // Axis view of the unit lattice: chi = beta^n(u) beta^n(v), ||chi||^2 = beta^{2n+1}(0)^2.
  EXPECT_NEAR(SplatL2Norm(3, glm::dmat3(1.0), glm::dvec3(0, 0, -1)), 151.0 / 315.0, 1e-14);
  EXPECT_NEAR(SplatL2Norm(1, glm::dmat3(1.0), glm::dvec3(0, 0, -1)), 2.0 / 3.0, 1e-14);
  const glm::dvec3 dirs[] = { glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::normalize(glm::dvec3(1, 1, 0)),
    glm::normalize(glm::dvec3(1, 1, 1)) };
  glm::dmat3 A(0.0);
  A[0] = glm::dvec3(1.3, 0.1, 0.0);
  A[1] = glm::dvec3(0.0, 0.8, 0.2);
  A[2] = glm::dvec3(0.1, 0.0, 2.1);
  for (const auto& d : dirs)
  {
    const ScreenFrame f = FrameFromDirectionUp(d, glm::dvec3(0, 0, 1));
    for (int n : { 1, 3 })
    {
      const double ref = BruteForceNorm(n, A, f);
      EXPECT_NEAR(SplatL2Norm(n, A, f.Direction), ref, 2e-5 * ref) << n;
    }
  }
}

TEST(Skip, BoundHoldsForRenderedImages)
{
  // A small blob in air (values below 1e-9 set to 0) and a dense smooth volume: the image change
  // from the automatic skip stays within fraction x budget, and the sparse volume skips most.
  const int M = 48;
  std::vector<float> sparse(M * M * M), dense(M * M * M);
  const std::vector<GaussianBlob> blob{ { glm::dvec3(20.3, 25.1, 22.7), 2.5, 1.0 } };
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
      {
        const double v = BlobValue(blob, glm::dvec3(x, y, z));
        sparse[x + M * (y + M * z)] = v < 1e-9 ? 0.0f : static_cast<float>(v);
        dense[x + M * (y + M * z)] = static_cast<float>(1.0 + 0.5 * std::sin(0.3 * x + 0.2 * y) * std::cos(0.25 * z));
      }
  pyramid::BuildOptions o;
  o.Levels = 1;
  const auto ls = pyramid::Build<float>(sparse.data(), { { std::size_t(M), std::size_t(M), std::size_t(M) } }, o);
  const auto ld = pyramid::Build<float>(dense.data(), { { std::size_t(M), std::size_t(M), std::size_t(M) } }, o);
  const VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.48, -0.36, 0.8)), glm::dvec3(0, 0, 1));
  const Screen s = SplatRenderer::FitScreen(g, ls[0].Size, f, 96, 96);
  SplatRenderer r;
  for (const auto* level : { &ls[0], &ld[0] })
  {
    RenderOptions base;
    const RenderResult full = r.Render(ViewOf(*level), 0, g, s, base);
    for (double budget : { 1e-2, 1e-4 })
    {
      RenderOptions opt;
      opt.SkipFraction = 0.1;
      opt.SkipBudget = budget;
      const RenderResult skip = r.Render(ViewOf(*level), 0, g, s, opt);
      const double change = RelL2(skip.Image, full.Image);
      EXPECT_LE(change, 0.1 * budget) << budget;
      EXPECT_LE(change, skip.SkipL2Bound * (1 + 1e-6) + 1e-7) << budget; // float images
      EXPECT_LE(skip.SkipL2Bound, 0.1 * budget * (1 + 1e-12)) << budget;
      EXPECT_EQ(skip.SkipBudget, budget);
      if (level == &ls[0])
      {
        // Almost all of the box is air around the blob: most coefficients go.
        EXPECT_GT(skip.Skipped, 0.8 * M * M * M) << budget;
      }
      else
      {
        EXPECT_EQ(skip.Skipped, full.Skipped) << budget; // nothing small in a dense volume
      }
    }
    // Default budget: the frame's predicted error.
    RenderOptions opt;
    opt.SkipFraction = 0.1;
    const RenderResult skip = r.Render(ViewOf(*level), 0, g, s, opt);
    EXPECT_EQ(skip.SkipBudget, skip.PredictedError); // LevelError 0, DetailRatio 1
    EXPECT_LE(RelL2(skip.Image, full.Image), 0.1 * skip.PredictedError);
  }
}
