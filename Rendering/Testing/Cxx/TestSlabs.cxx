// SPDX-License-Identifier: BSD-3-Clause
// Slab decomposition for distributed splatting: the owned coefficients of every rank partition
// each level of the global pyramid, equal the global coefficients (ghosts wide enough), and the
// sum of the ranks' images equals the single-volume image.
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatSlabs.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

using namespace wsplat;

namespace
{
// A deterministic rough volume (uniform noise in [0, 1)): the ghost bound must hold for any data.
std::vector<double> Noise(std::size_t n)
{
  std::vector<double> v(n);
  std::uint64_t s = 12345;
  for (auto& x : v)
  {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    x = static_cast<double>(s >> 11) / 9007199254740992.0;
  }
  return v;
}
} // namespace

TEST(Slabs, OwnedCoefficientsPartitionEveryLevel)
{
  // Every level's lattice (the basis functions meeting the domain, wsplatPyramid.h) is split by
  // the ranks' owned views without gap or overlap: global index of a piece's coefficient i is
  // ReadBegin / 2^j + First + i.
  pyramid::BuildOptions o;
  o.ComputeDetails = false;
  for (int nz : { 1, 2, 3, 7, 17, 64, 100, 129, 300, 1000 })
    for (int L = 0; L <= 3; ++L)
    {
      o.Levels = L;
      const std::vector<float> ones(static_cast<std::size_t>(nz), 1.0f);
      const auto global = pyramid::Build<float>(ones.data(), { { 1, 1, static_cast<std::size_t>(nz) } }, o);
      for (int K = 1; K <= 6; ++K)
        for (std::size_t j = 0; j < global.size(); ++j)
        {
          long long next = global[j].First[2]; // the next global coefficient to be owned
          for (int r = 0; r < K; ++r)
          {
            const SlabPiece p = SlabForRank(nz, r, K, L);
            if (p.Empty())
              continue;
            ASSERT_EQ(p.ReadBegin % (1 << L), 0);
            ASSERT_LE(p.ReadBegin, p.OwnedBegin);
            ASSERT_GE(p.ReadEnd, p.OwnedEnd - 1);
            const auto piece = pyramid::Build<float>(ones.data() + p.ReadBegin,
              { { 1, 1, static_cast<std::size_t>(p.ReadEnd - p.ReadBegin + 1) } }, o);
            ASSERT_EQ(piece.size(), global.size()) << "nz " << nz << " K " << K << " L " << L;
            ASSERT_EQ(piece[j].Log2Step[2], global[j].Log2Step[2]);
            VolumeGeometry g;
            const LevelView v = ViewOf(piece[j]);
            const LevelView own = OwnedSlices(v, p, g);
            EXPECT_EQ(g.Origin.z, 0.0); // the geometry stays level 0's: First places the view
            if (own.Size[2] == 0)
              continue;
            const long long first = (p.ReadBegin >> piece[j].Log2Step[2]) + own.First[2];
            EXPECT_EQ(own.Float - v.Float, own.First[2] - v.First[2]);
            EXPECT_EQ(first, next) << "nz " << nz << " K " << K << " L " << L << " j " << j << " rank " << r;
            next = first + static_cast<long long>(own.Size[2]);
          }
          EXPECT_EQ(next, global[j].First[2] + static_cast<long long>(global[j].Size[2]))
            << "nz " << nz << " K " << K << " L " << L << " j " << j;
        }
    }
}

TEST(Slabs, PieceCoefficientsEqualTheGlobalOnes)
{
  const int nx = 6, ny = 5, nz = 420, L = 2, K = 3;
  const std::vector<double> s = Noise(static_cast<std::size_t>(nx) * ny * nz);
  pyramid::BuildOptions o;
  o.Levels = L;
  o.ComputeDetails = false;
  const auto global = pyramid::Build<double>(s.data(), { { nx, ny, nz } }, o);
  double worst = 0;
  for (int r = 0; r < K; ++r)
  {
    const SlabPiece p = SlabForRank(nz, r, K, L);
    ASSERT_FALSE(p.Empty());
    const std::size_t slab = static_cast<std::size_t>(nx) * ny;
    const auto piece = pyramid::Build<double>(s.data() + slab * p.ReadBegin,
      { { nx, ny, static_cast<std::size_t>(p.ReadEnd - p.ReadBegin + 1) } }, o);
    for (int j = 0; j <= L; ++j)
    {
      const LevelView v = ViewOf(piece[j]);
      VolumeGeometry g;
      const LevelView own = OwnedSlices(v, p, g);
      const std::size_t n = own.Size[0] * own.Size[1] * own.Size[2];
      ASSERT_EQ(own.Size[0], global[j].Size[0]);
      ASSERT_EQ(own.Size[1], global[j].Size[1]);
      // The owned slices' place in the global level: global z index minus the level's First.
      const long long z = (p.ReadBegin >> piece[j].Log2Step[2]) + own.First[2] - global[j].First[2];
      ASSERT_GE(z, 0);
      const std::size_t first = global[j].Size[0] * global[j].Size[1] * static_cast<std::size_t>(z);
      double cmax = 0;
      for (double c : global[j].Approximation)
        cmax = std::max(cmax, std::abs(c));
      ASSERT_LE(first + n, global[j].Approximation.size());
      for (std::size_t i = 0; i < n; ++i)
        worst = std::max(worst, std::abs(own.Double[i] - global[j].Approximation[first + i]) / cmax);
    }
  }
  // The doc's bound (1e-7 relative) with the measured value printed.
  std::printf("max relative coefficient difference %.3g\n", worst);
  EXPECT_LT(worst, 1e-7);
  EXPECT_GT(worst, 0.0); // the pieces really are truncated volumes
}

TEST(Slabs, SumOfPieceImagesEqualsTheWholeImage)
{
  const int M = 40, nz = 360, L = 2, K = 4;
  std::vector<GaussianBlob> blobs;
  for (int k = 0; k < 8; ++k)
    blobs.push_back({ glm::dvec3(0.5 * (M - 1) + 3 * std::sin(k), 0.5 * (M - 1) + 3 * std::cos(k), 30.0 + 43.0 * k),
      3.0 + 0.3 * k, 1.0 });
  const std::vector<float> s = SampledBlobs(blobs, M, M, nz);
  pyramid::BuildOptions o;
  o.Levels = L;
  o.ComputeDetails = false;
  const auto global = pyramid::Build<float>(s.data(), { { M, M, nz } }, o);
  VolumeGeometry g;
  g.Origin = glm::dvec3(-3.0, 2.0, 1.0);
  g.Spacing = glm::dvec3(1.0, 1.0, 0.8);
  const ScreenFrame frame = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.6, 0.3, 0.2)), glm::dvec3(0, 0, 1));
  const Screen screen = SplatRenderer::FitScreen(g, { { M, M, nz } }, frame, 96, 96);
  RenderOptions opt;
  for (int j = 0; j <= L; ++j)
  {
    const LevelView whole = ViewOf(global[j]);
    SplatRenderer renderer;
    const RenderResult ref = renderer.Render(whole, j, g, screen, opt);
    std::vector<double> sum(ref.Image.size(), 0.0);
    for (int r = 0; r < K; ++r)
    {
      const SlabPiece p = SlabForRank(nz, r, K, L);
      const std::size_t slab = static_cast<std::size_t>(M) * M;
      const auto piece = pyramid::Build<float>(s.data() + slab * p.ReadBegin,
        { { M, M, static_cast<std::size_t>(p.ReadEnd - p.ReadBegin + 1) } }, o);
      const LevelView v = ViewOf(piece[j]);
      VolumeGeometry gp = g;
      gp.Origin += LatticeMatrix(g, { { 0, 0, 0 } }) * glm::dvec3(0, 0, p.ReadBegin);
      const LevelView own = OwnedSlices(v, p, gp);
      if (own.Size[2] == 0)
        continue;
      const RenderResult part = renderer.Render(own, j, gp, screen, opt);
      for (std::size_t i = 0; i < sum.size(); ++i)
        sum[i] += part.Image[i];
    }
    double num = 0, den = 0;
    for (std::size_t i = 0; i < sum.size(); ++i)
    {
      num = std::max(num, std::abs(sum[i] - ref.Image[i]));
      den = std::max(den, std::abs(static_cast<double>(ref.Image[i])));
    }
    // Stated bound: float rounding of K partial images plus the 1e-7 ghost truncation.
    EXPECT_LT(num / den, 1e-6) << "level " << j;
    EXPECT_GT(den, 0.0);
  }
}

TEST(Slabs, BadArguments)
{
  EXPECT_THROW(SlabForRank(0, 0, 1, 0), std::invalid_argument);
  EXPECT_THROW(SlabForRank(10, 1, 1, 0), std::invalid_argument);
  EXPECT_THROW(SlabForRank(10, -1, 2, 0), std::invalid_argument);
  EXPECT_THROW(SlabForRank(10, 0, 0, 0), std::invalid_argument);
  EXPECT_THROW(SlabForRank(10, 0, 1, -1), std::invalid_argument);
  // More ranks than aligned slabs: the extra ranks own nothing and read nothing.
  const SlabPiece p = SlabForRank(8, 1, 4, 3);
  EXPECT_TRUE(p.Empty());
  EXPECT_LT(p.ReadEnd, p.ReadBegin);
}
