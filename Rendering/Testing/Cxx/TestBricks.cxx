// SPDX-License-Identifier: BSD-3-Clause
// Sparse volumes in bricks: the brick coefficients equal those of a dense prefilter of the
// zero-padded volume, the coefficients left out are below the stated bound, bricks far from
// every sample are never built, and the bricks render the closed-form X-ray of the blobs.
#include "wsplatBricks.h"
#include "wsplatBSpline.h"
#include "wsplatMath.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatTestScreens.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using namespace wsplat;

namespace
{
// Blobs sampled on the lattice, cut to 0 below 1e-7 of the peak (a bounded active set), as a
// sparse source with an exact box occupancy test and, optionally, 8^3 leaves like OpenVDB.
struct BlobSource
{
  std::vector<GaussianBlob> Blobs;
  Index3 Begin, End;
  double Cut = 1e-7;
  double Value(long long x, long long y, long long z) const
  {
    if (x < Begin[0] || y < Begin[1] || z < Begin[2] || x >= End[0] || y >= End[1] || z >= End[2])
      return 0.0;
    const double v = BlobValue(this->Blobs, glm::dvec3(x, y, z));
    return v >= this->Cut ? v : 0.0;
  }
  SparseSamples Samples() const
  {
    SparseSamples s;
    s.Begin = Begin;
    s.End = End;
    s.Occupied = [this](const Index3& lo, const Index3& hi) {
      // Exact for the blobs: is the nearest point of the box within the cut radius of a blob?
      for (const auto& b : this->Blobs)
      {
        double d2 = 0;
        for (int a = 0; a < 3; ++a)
        {
          const double l = std::max<double>(lo[a], this->Begin[a]), h = std::min<double>(hi[a], this->End[a]) - 1;
          if (l > h)
            return false;
          const double c = std::min(std::max(b.Center[a], l), h);
          d2 += (c - b.Center[a]) * (c - b.Center[a]);
        }
        if (b.Amplitude * std::exp(-d2 / (2 * b.Sigma * b.Sigma)) >= this->Cut * 0.5)
          return true;
      }
      return false;
    };
    s.Fill = [this](const Index3& lo, const Index3& hi, float* out) {
      for (long long z = lo[2]; z < hi[2]; ++z)
        for (long long y = lo[1]; y < hi[1]; ++y)
          for (long long x = lo[0]; x < hi[0]; ++x)
            *out++ = static_cast<float>(this->Value(x, y, z));
    };
    return s;
  }
};

BlobSource TwoBlobs()
{
  BlobSource s;
  s.Blobs = { { glm::dvec3(-4.0, 20.0, 11.0), 3.0, 1.0 }, { glm::dvec3(9.0, 30.5, 18.0), 2.2, 0.8 } };
  s.Begin = { { -25, 2, -8 } };
  s.End = { { 28, 48, 35 } };
  return s;
}
} // namespace

TEST(Bricks, GhostWidthFollowsThePole)
{
  EXPECT_EQ(GhostFor(3, 1e-9), 16); // 0.268^16 = 7e-10
  EXPECT_EQ(GhostFor(5, 1e-9), 25); // 0.430^25 = 7e-10
  EXPECT_EQ(GhostFor(1, 1e-9), 0);
  EXPECT_LE(std::pow(std::fabs(bspline::Poles(3)[0]), GhostFor(3, 1e-9)), 1e-9);
}

TEST(Bricks, CoefficientsEqualTheDensePrefilterOfTheZeroPaddedVolume)
{
  const BlobSource src = TwoBlobs();
  // Reference: the box padded by P zeros on every side, prefiltered densely in double (from the
  // same float samples, so that only the ghost truncation and the float storage differ).
  const long long P = 64;
  Index3 lo, n;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = src.Begin[a] - P;
    n[a] = src.End[a] - src.Begin[a] + 2 * P;
  }
  std::vector<double> dense(static_cast<std::size_t>(n[0] * n[1] * n[2]));
  for (long long z = 0; z < n[2]; ++z)
    for (long long y = 0; y < n[1]; ++y)
      for (long long x = 0; x < n[0]; ++x)
        dense[static_cast<std::size_t>((z * n[1] + y) * n[0] + x)] =
          static_cast<float>(src.Value(lo[0] + x, lo[1] + y, lo[2] + z));
  bspline::DirectTransform3D(dense.data(),
    { { static_cast<std::size_t>(n[0]), static_cast<std::size_t>(n[1]), static_cast<std::size_t>(n[2]) } }, 3);
  double cmax = 0;
  for (double c : dense)
    cmax = std::max(cmax, std::fabs(c));
  for (int B : { 16, 40 })
  {
    BrickOptions o;
    o.BrickSize = B;
    BrickStats st;
    const auto bricks = BuildBricks(src.Samples(), o, &st);
    ASSERT_FALSE(bricks.empty());
    std::vector<char> covered(dense.size(), 0);
    double worst = 0;
    for (const auto& b : bricks)
      for (std::size_t z = 0; z < b.Size[2]; ++z)
        for (std::size_t y = 0; y < b.Size[1]; ++y)
          for (std::size_t x = 0; x < b.Size[0]; ++x)
          {
            const long long gx = b.Offset[0] + static_cast<long long>(x) - lo[0];
            const long long gy = b.Offset[1] + static_cast<long long>(y) - lo[1];
            const long long gz = b.Offset[2] + static_cast<long long>(z) - lo[2];
            ASSERT_TRUE(gx >= 0 && gy >= 0 && gz >= 0 && gx < n[0] && gy < n[1] && gz < n[2]);
            const std::size_t i = static_cast<std::size_t>((gz * n[1] + gy) * n[0] + gx);
            covered[i] = 1;
            worst = std::max(worst, std::fabs(b.Coefficients[(z * b.Size[1] + y) * b.Size[0] + x] - dense[i]));
          }
    // Float storage (6e-8) plus the ghost truncation (7e-10).
    EXPECT_LT(worst / cmax, 1e-7) << "brick " << B;
    double outside = 0;
    for (std::size_t i = 0; i < dense.size(); ++i)
      if (!covered[i])
        outside = std::max(outside, std::fabs(dense[i]));
    EXPECT_LT(outside / cmax, 1e-8) << "brick " << B; // coefficients left out: below |z1|^Ghost (x small constant)
    EXPECT_LT(st.Built, st.Candidates) << "brick " << B;
    EXPECT_EQ(st.Ghost, 16);
  }
}

TEST(Bricks, FarApartSamplesBuildOnlyTheirBricks)
{
  BlobSource src;
  src.Blobs = { { glm::dvec3(10, 10, 10), 2.0, 1.0 }, { glm::dvec3(1000, 700, -500), 2.0, 1.0 } };
  src.Begin = { { 0, 0, -520 } };
  src.End = { { 1020, 720, 30 } };
  BrickOptions o;
  o.BrickSize = 32;
  BrickStats st;
  const auto bricks = BuildBricks(src.Samples(), o, &st);
  // Each blob (cut radius 5.8 sigma = 11.6 voxels) plus 16 ghosts reaches 56 voxels across: at
  // most 3 bricks of 32 along each axis.
  EXPECT_LE(st.Built, 2u * 27u);
  EXPECT_GE(st.Built, 2u);
  EXPECT_GT(st.Candidates, 10000u);
  EXPECT_EQ(st.Coefficients, st.Built * 32u * 32u * 32u);
}

// Parallel and cone-beam screens (issue 23: the perspective slice grid renders bricks as blocks).
TEST(Bricks, BricksRenderTheClosedFormAndTheDenseImage)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 16;
  const auto bricks = BuildBricks(src.Samples(), o);
  VolumeGeometry g;
  g.Spacing = glm::dvec3(0.9, 1.1, 1.0);
  g.Origin = glm::dvec3(3.0, -2.0, 7.0);
  const ScreenFrame frame = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.4, -0.3, 0.85)), glm::dvec3(0, 1, 0));
  // The same volume densely (its box padded with 20 zeros).
  const long long P = 20;
  pyramid::Dims n;
  for (int a = 0; a < 3; ++a)
    n[a] = static_cast<std::size_t>(src.End[a] - src.Begin[a] + 2 * P);
  std::vector<float> dense(n[0] * n[1] * n[2]);
  for (std::size_t z = 0; z < n[2]; ++z)
    for (std::size_t y = 0; y < n[1]; ++y)
      for (std::size_t x = 0; x < n[0]; ++x)
        dense[(z * n[1] + y) * n[0] + x] = static_cast<float>(src.Value(src.Begin[0] - P + static_cast<long long>(x),
          src.Begin[1] - P + static_cast<long long>(y), src.Begin[2] - P + static_cast<long long>(z)));
  bspline::DirectTransform3D(dense.data(), n, 3);
  LevelBlock whole;
  whole.View.Float = dense.data();
  whole.View.Size = n;
  whole.Offset = { { src.Begin[0] - P, src.Begin[1] - P, src.Begin[2] - P } };
  for (const bool cone : { false, true })
  {
    Screen screen;
    screen.Frame = frame;
    screen.Width = screen.Height = 80;
    screen.Pixel = 0.75;
    const glm::dmat3 A = LatticeMatrix(g, { { 0, 0, 0 } });
    screen.Center = g.Origin + A * glm::dvec3(2.0, 25.0, 14.0);
    if (cone)
    {
      // 150 units before the centre: the blobs span a magnification of 0.8-1.2.
      screen.Perspective = true;
      screen.Camera = screen.Center - 150.0 * frame.Direction;
    }
    RenderOptions opt;
    SplatRenderer renderer;
    const RenderResult r = renderer.Render(BrickBlocks(bricks), 0, g, screen, opt);
    EXPECT_EQ(r.Perspective, cone);
    EXPECT_TRUE(r.SliceGrid);
    // Closed form of the blobs placed by the geometry: amplitude, centre and covariance mapped by A.
    double num = 0, den = 0;
    for (int j = 0; j < screen.Height; ++j)
      for (int i = 0; i < screen.Width; ++i)
      {
        const glm::dvec3 p = screen.Center + (i - 0.5 * (screen.Width - 1)) * screen.Pixel * frame.X +
          (j - 0.5 * (screen.Height - 1)) * screen.Pixel * frame.Y;
        const glm::dvec3 t = cone ? glm::normalize(p - screen.Camera) : frame.Direction;
        // Line integral of f(A^-1 (x - o)) along t: integrate numerically over the blob supports.
        double ref = 0;
        const glm::dmat3 Ai = glm::inverse(A);
        for (const auto& b : src.Blobs)
        {
          // x(s) = p + s t; lattice point k(s) = Ai (x - o): Gaussian in s, integral in closed form.
          const glm::dvec3 k0 = Ai * (p - g.Origin) - b.Center, kt = Ai * t;
          const double a = glm::dot(kt, kt), bb = glm::dot(k0, kt), c = glm::dot(k0, k0);
          const double s2 = b.Sigma * b.Sigma;
          ref += b.Amplitude * std::sqrt(2 * Pi * s2 / a) * std::exp(-(c - bb * bb / a) / (2 * s2));
        }
        const double e = r.Image[j * screen.Width + i] - ref;
        num += e * e;
        den += ref * ref;
      }
    std::printf("%s: bricks against the closed form %.3e\n", cone ? "cone beam" : "parallel", std::sqrt(num / den));
    EXPECT_LT(std::sqrt(num / den), 2e-4);
    // The dense volume: the images agree to float rounding.
    const RenderResult d = renderer.Render(std::vector<LevelBlock>{ whole }, 0, g, screen, opt);
    double diff = 0, peak = 0;
    for (std::size_t i = 0; i < d.Image.size(); ++i)
    {
      diff = std::max(diff, std::fabs(static_cast<double>(d.Image[i]) - r.Image[i]));
      peak = std::max(peak, std::fabs(static_cast<double>(d.Image[i])));
    }
    std::printf("%s: bricks against the dense volume %.3e of the peak\n", cone ? "cone beam" : "parallel", diff / peak);
    EXPECT_LT(diff / peak, cone ? 2e-6 : 1e-6);
    EXPECT_GT(peak, 0.0);
  }
}

TEST(Bricks, PartsTogetherAreTheWholeBuild)
{
  // BrickOptions::Part of Parts (one MPI rank's share): the parts, in order, are the bricks of one
  // build, offsets and coefficients equal to the last bit.
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 12;
  const auto whole = BuildBricks(src.Samples(), o);
  ASSERT_GT(whole.size(), 6u);
  for (int parts : { 2, 3, 5 })
  {
    std::vector<CoefficientBrick> joined;
    for (int k = 0; k < parts; ++k)
    {
      o.Part = k;
      o.Parts = parts;
      const auto part = BuildBricks(src.Samples(), o);
      EXPECT_GE(part.size() + 1, whole.size() / parts) << "parts of nearly equal length";
      joined.insert(joined.end(), part.begin(), part.end());
    }
    ASSERT_EQ(joined.size(), whole.size()) << parts;
    for (std::size_t b = 0; b < whole.size(); ++b)
    {
      ASSERT_EQ(joined[b].Offset, whole[b].Offset) << parts << " " << b;
      ASSERT_EQ(joined[b].Coefficients, whole[b].Coefficients) << parts << " " << b;
    }
  }
  o.Part = 3;
  o.Parts = 3;
  EXPECT_THROW(BuildBricks(src.Samples(), o), std::invalid_argument);
}

TEST(Bricks, BadArguments)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 2;
  EXPECT_THROW(BuildBricks(src.Samples(), o), std::invalid_argument);
  o.BrickSize = 16;
  o.Degree = 2;
  EXPECT_THROW(BuildBricks(src.Samples(), o), std::invalid_argument);
  o.Degree = 3;
  SparseSamples empty = src.Samples();
  empty.End = empty.Begin;
  EXPECT_THROW(BuildBricks(empty, o), std::invalid_argument);
  SparseSamples none;
  none.End = { { 1, 1, 1 } };
  EXPECT_THROW(BuildBricks(none, o), std::invalid_argument);
}

TEST(Bricks, SummariesAndWholeBrickSkipping)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 16;
  const auto bricks = BuildBricks(src.Samples(), o);
  double cmax = 0;
  for (const auto& b : bricks)
  {
    float mn = b.Coefficients[0], mx = b.Coefficients[0];
    double sum = 0, energy = 0;
    for (float c : b.Coefficients)
    {
      mn = std::min(mn, c);
      mx = std::max(mx, c);
      sum += std::fabs(c);
      energy += static_cast<double>(c) * c;
    }
    EXPECT_EQ(b.Min, mn);
    EXPECT_EQ(b.Max, mx);
    EXPECT_NEAR(b.SumAbs, sum, 1e-12 * sum + 1e-300);
    EXPECT_NEAR(b.Energy, energy, 1e-12 * energy + 1e-300);
    cmax = std::max(cmax, b.MaxAbs());
  }
  // With a threshold, bricks below it are passed over whole: the same image as without summaries.
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.3, 0.2, 0.9)), glm::dvec3(0, 1, 0));
  const Screen s = test::ParallelScreen(f, glm::dvec3(2.0, 25.0, 14.0), 64, 1.0);
  RenderOptions opt;
  opt.SkipBelow = 1e-3 * cmax;
  SplatRenderer r;
  const auto with = BrickBlocks(bricks);
  std::vector<LevelBlock> without = with;
  std::size_t below = 0;
  for (auto& b : without)
  {
    below += b.MaxAbs <= opt.SkipBelow ? 1 : 0;
    b.MaxAbs = std::numeric_limits<double>::infinity();
    b.SumAbs = -1;
  }
  EXPECT_GT(below, 0u);
  const RenderResult a = r.Render(with, 0, g, s, opt), b = r.Render(without, 0, g, s, opt);
  EXPECT_EQ(a.Image, b.Image);
  EXPECT_EQ(a.Splats, b.Splats);
  EXPECT_EQ(a.Skipped, b.Skipped);
  EXPECT_NEAR(a.SkippedMass, b.SkippedMass, 1e-9 * b.SkippedMass);
  EXPECT_NEAR(a.TotalMass, b.TotalMass, 1e-9 * b.TotalMass);
}

namespace
{
/// The bricks' coefficients in the box [lo, lo + n) of their lattice (0 elsewhere), x fastest.
std::vector<double> Densify(const std::vector<CoefficientBrick>& bricks, const Index3& lo, const pyramid::Dims& n)
{
  std::vector<double> out(n[0] * n[1] * n[2], 0.0);
  for (const CoefficientBrick& b : bricks)
    for (std::size_t z = 0; z < b.Size[2]; ++z)
      for (std::size_t y = 0; y < b.Size[1]; ++y)
        for (std::size_t x = 0; x < b.Size[0]; ++x)
        {
          const long long p[3] = { b.Offset[0] + static_cast<long long>(x) - lo[0],
            b.Offset[1] + static_cast<long long>(y) - lo[1], b.Offset[2] + static_cast<long long>(z) - lo[2] };
          if (p[0] < 0 || p[1] < 0 || p[2] < 0 || p[0] >= static_cast<long long>(n[0]) ||
            p[1] >= static_cast<long long>(n[1]) || p[2] >= static_cast<long long>(n[2]))
          {
            ADD_FAILURE() << "a brick leaves the reference box";
            return out;
          }
          out[(static_cast<std::size_t>(p[2]) * n[1] + static_cast<std::size_t>(p[1])) * n[0] + static_cast<std::size_t>(p[0])] =
            b.Coefficients[(z * b.Size[1] + y) * b.Size[0] + x];
        }
  return out;
}

/// The bricks' box of lattice indices, [lo, hi).
void BrickBox(const std::vector<CoefficientBrick>& bricks, Index3& lo, Index3& hi)
{
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = std::numeric_limits<long long>::max();
    hi[a] = std::numeric_limits<long long>::min();
  }
  for (const CoefficientBrick& b : bricks)
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = std::min(lo[a], b.Offset[a]);
      hi[a] = std::max(hi[a], b.Offset[a] + static_cast<long long>(b.Size[a]));
    }
}
} // namespace

// Each sparse REDUCE equals the dense pyramid's REDUCE (wsplatPyramid.h: the banded Cholesky of the
// restricted Gram matrix, another implementation) of the same coefficients zero-padded so far
// that the dense domain's faces cannot reach them, at every level, degree and brick size.
TEST(BrickPyramid, EveryReduceEqualsTheDenseReduceOfTheZeroPaddedLevel)
{
  const BlobSource src = TwoBlobs();
  // Brick sizes: level 0's, and the coarse levels' (0: the same).
  const std::array<std::array<int, 2>, 3> sizes{ { { { 16, 16 } }, { { 32, 16 } }, { { 32, 0 } } } };
  for (const int degree : { 1, 3, 5 })
    for (const auto& size : sizes)
    {
      const int B = size[0];
      BrickOptions o;
      o.Degree = degree;
      o.BrickSize = B;
      o.CoarseBrickSize = size[1];
      o.ReduceTolerance = 1e-7; // tighter than the default 1e-6: the comparison sees the passes
      std::vector<CoefficientBrick> fine = BuildBricks(src.Samples(), o);
      for (int level = 1; level <= 3; ++level)
      {
        BrickStats st;
        const std::vector<CoefficientBrick> coarse = ReduceBricks(fine, o, &st);
        ASSERT_FALSE(coarse.empty());
        EXPECT_EQ(coarse[0].Log2Step, level);
        // Reference: the fine bricks in a box padded by Q (even start: coarse node l on fine 2l).
        const long long Q = 2 * (st.Ghost + B + 8);
        Index3 lo, hi;
        BrickBox(fine, lo, hi);
        pyramid::Dims n;
        for (int a = 0; a < 3; ++a)
        {
          lo[a] -= Q; // bricks start at multiples of B: lo stays even
          n[a] = static_cast<std::size_t>(hi[a] + Q - lo[a]);
        }
        pyramid::Level<double> dense;
        dense.Size = n;
        dense.Approximation = Densify(fine, lo, n);
        pyramid::Level<double> reduced;
        pyramid::Reduce3D(dense, { { true, true, true } }, pyramid::Domain::Of(n, degree), degree, reduced);
        // Every dense coefficient against the bricks' (0 where no brick is).
        Index3 clo;
        for (int a = 0; a < 3; ++a)
          clo[a] = lo[a] / 2 + reduced.First[a];
        Index3 blo, bhi;
        BrickBox(coarse, blo, bhi);
        for (int a = 0; a < 3; ++a)
        {
          EXPECT_GE(blo[a], clo[a]);
          EXPECT_LE(bhi[a], clo[a] + static_cast<long long>(reduced.Size[a]));
        }
        const std::vector<double> mine = Densify(coarse, clo, reduced.Size);
        double peak = 0, diff = 0, massFine = 0, massCoarse = 0;
        for (std::size_t i = 0; i < mine.size(); ++i)
        {
          peak = std::max(peak, std::fabs(reduced.Approximation[i]));
          diff = std::max(diff, std::fabs(reduced.Approximation[i] - mine[i]));
          massCoarse += mine[i];
        }
        for (const auto& b : fine)
          for (float c : b.Coefficients)
            massFine += c;
        std::printf("degree %d, bricks %d/%d, level %d: %zu bricks, max |sparse - dense| / max %.2e, mass ratio - 1 %.2e\n",
          degree, B, size[1], level, coarse.size(), diff / peak, 8 * massCoarse / massFine - 1);
        EXPECT_LT(diff, 3e-7 * peak); // float storage (6e-8) and the ghosts (0.535^30 = 7e-9)
        // L2 projections keep the mass; the tails cut at 1e-7 of the peak change it by about 1e-6.
        EXPECT_NEAR(8 * massCoarse, massFine, 5e-6 * std::fabs(massFine));
        fine = coarse;
      }
    }
}

TEST(BrickPyramid, ThreadsAndPartsDoNotChangeTheBricks)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 16;
  const std::vector<CoefficientBrick> fine = BuildBricks(src.Samples(), o);
  const std::vector<CoefficientBrick> serial = ReduceBricks(fine, o);
  o.Parallel = [](std::size_t n, const std::function<void(std::size_t, std::size_t)>& body) {
    // Uneven chunks in reverse order: a stand-in for any thread schedule.
    for (std::size_t e = n; e > 0;)
    {
      const std::size_t b = e > 3 ? e - 3 : 0;
      body(b, e);
      e = b;
    }
  };
  const std::vector<CoefficientBrick> chunked = ReduceBricks(fine, o);
  ASSERT_EQ(serial.size(), chunked.size());
  for (std::size_t b = 0; b < serial.size(); ++b)
  {
    EXPECT_EQ(serial[b].Offset, chunked[b].Offset);
    EXPECT_EQ(serial[b].Coefficients, chunked[b].Coefficients);
  }
  std::size_t total = 0;
  for (int part = 0; part < 3; ++part)
  {
    const std::vector<CoefficientBrick> p = PartOfBricks(serial, part, 3);
    for (std::size_t b = 0; b < p.size(); ++b)
      EXPECT_EQ(p[b].Offset, serial[total + b].Offset);
    total += p.size();
  }
  EXPECT_EQ(total, serial.size());
  EXPECT_THROW(PartOfBricks(serial, 3, 3), std::invalid_argument);
  EXPECT_THROW(ReduceBricks({}, o), std::invalid_argument);
  std::vector<CoefficientBrick> mixed = fine;
  mixed[0].Offset[0] += 1;
  EXPECT_THROW(ReduceBricks(mixed, o), std::invalid_argument);
}

// The coarse bricks render what the dense pyramid's level renders: level 1 against the dense
// pyramid (pyramid::Build) of the zero-padded samples, parallel and cone beam; levels 2 and 3
// against their own coefficients as one dense block (the bricks' offsets and steps; each REDUCE
// against the dense one is checked above).
TEST(BrickPyramid, CoarseBricksRenderTheDenseLevel)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 16;
  std::vector<std::vector<CoefficientBrick>> levels{ BuildBricks(src.Samples(), o) };
  for (int j = 1; j <= 3; ++j)
    levels.push_back(ReduceBricks(levels.back(), o));
  VolumeGeometry g;
  g.Spacing = glm::dvec3(0.9, 1.1, 1.0);
  g.Origin = glm::dvec3(3.0, -2.0, 7.0);
  const glm::dmat3 A0 = LatticeMatrix(g, { { 0, 0, 0 } });
  const ScreenFrame frame = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.4, -0.3, 0.85)), glm::dvec3(0, 1, 0));
  // Level 1 densely: the samples in a box padded by 2 (26 + 16 + 8) zeros, starting at an even index.
  const long long P = 100;
  Index3 lo;
  pyramid::Dims n;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = src.Begin[a] - P - ((src.Begin[a] - P) % 2 != 0 ? 1 : 0);
    n[a] = static_cast<std::size_t>(src.End[a] + P - lo[a]);
  }
  std::vector<float> samples(n[0] * n[1] * n[2]);
  for (std::size_t z = 0; z < n[2]; ++z)
    for (std::size_t y = 0; y < n[1]; ++y)
      for (std::size_t x = 0; x < n[0]; ++x)
        samples[(z * n[1] + y) * n[0] + x] = static_cast<float>(src.Value(
          lo[0] + static_cast<long long>(x), lo[1] + static_cast<long long>(y), lo[2] + static_cast<long long>(z)));
  pyramid::BuildOptions bo;
  bo.Levels = 1;
  bo.ComputeDetails = false;
  const auto dense = pyramid::Build<double>(samples.data(), n, bo);
  for (const bool cone : { false, true })
  {
    Screen screen;
    screen.Frame = frame;
    screen.Width = screen.Height = 64;
    screen.Pixel = 1.0;
    screen.Center = g.Origin + A0 * glm::dvec3(2.0, 25.0, 14.0);
    if (cone)
    {
      screen.Perspective = true;
      screen.Camera = screen.Center - 700.0 * frame.Direction; // outside level 3's bricks
    }
    RenderOptions opt;
    SplatRenderer renderer;
    for (int j = 1; j <= 3; ++j)
    {
      const RenderResult r = renderer.Render(BrickBlocks(levels[j]), j, g, screen, opt);
      // The reference on the bricks' box (so that a cone beam's depth range and slices are the same).
      Index3 blo, bhi;
      BrickBox(levels[j], blo, bhi);
      const pyramid::Dims bn{ { static_cast<std::size_t>(bhi[0] - blo[0]), static_cast<std::size_t>(bhi[1] - blo[1]),
        static_cast<std::size_t>(bhi[2] - blo[2]) } };
      std::vector<double> whole = Densify(levels[j], blo, bn);
      if (j == 1)
      {
        // The dense pyramid's level 1 there (coefficient i: lattice index lo / 2 + First + i; its
        // coefficients outside the box are below 1e-7 of the peak).
        const auto& L = dense[1];
        for (std::size_t z = 0; z < bn[2]; ++z)
          for (std::size_t y = 0; y < bn[1]; ++y)
            for (std::size_t x = 0; x < bn[0]; ++x)
            {
              const long long q[3] = { blo[0] + static_cast<long long>(x) - lo[0] / 2 - L.First[0],
                blo[1] + static_cast<long long>(y) - lo[1] / 2 - L.First[1],
                blo[2] + static_cast<long long>(z) - lo[2] / 2 - L.First[2] };
              ASSERT_TRUE(q[0] >= 0 && q[1] >= 0 && q[2] >= 0 && q[0] < static_cast<long long>(L.Size[0]) &&
                q[1] < static_cast<long long>(L.Size[1]) && q[2] < static_cast<long long>(L.Size[2]));
              whole[(z * bn[1] + y) * bn[0] + x] = L.Approximation[(static_cast<std::size_t>(q[2]) * L.Size[1] +
                static_cast<std::size_t>(q[1])) * L.Size[0] + static_cast<std::size_t>(q[0])];
            }
      }
      LevelBlock block;
      block.View.Double = whole.data();
      block.View.Size = bn;
      block.View.Log2Step = { { j, j, j } };
      block.Offset = blo;
      const RenderResult d = renderer.Render(std::vector<LevelBlock>{ block }, j, g, screen, opt);
      double diff = 0, peak = 0;
      for (std::size_t i = 0; i < d.Image.size(); ++i)
      {
        diff = std::max(diff, std::fabs(static_cast<double>(d.Image[i]) - r.Image[i]));
        peak = std::max(peak, std::fabs(static_cast<double>(d.Image[i])));
      }
      std::printf("%s, level %d: bricks against the dense level %.3e of the peak\n", cone ? "cone beam" : "parallel", j,
        diff / peak);
      EXPECT_GT(peak, 0.0);
      EXPECT_LT(diff / peak, 1e-5);
    }
  }
}

// The bricks' energy equals the dense SplineEnergy (restricted Gram matrices, another
// implementation) of the zero-padded coefficients, and Pythagoras gives the level's error:
// E_0 - 8 E_1 = |f_0 - f_1|^2, with f_1 expanded densely (pyramid::Expand3D) onto level 0.
TEST(BrickPyramid, EnergiesGiveTheLevelsL2Error)
{
  const BlobSource src = TwoBlobs();
  BrickOptions o;
  o.BrickSize = 16;
  o.ReduceTolerance = 1e-7;
  const std::vector<CoefficientBrick> fine = BuildBricks(src.Samples(), o);
  const std::vector<CoefficientBrick> coarse = ReduceBricks(fine, o);
  const double e0 = BrickEnergy(fine, 3), e1 = BrickEnergy(coarse, 3);
  // Dense references on a box padded by 2 (23 + 16 + 8) zeros (even start).
  Index3 lo, hi;
  BrickBox(fine, lo, hi);
  const long long Q = 2 * (23 + 16 + 8);
  pyramid::Dims n;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] -= Q;
    n[a] = static_cast<std::size_t>(hi[a] + Q - lo[a]);
  }
  const std::vector<double> c0 = Densify(fine, lo, n);
  const pyramid::Domain domain = pyramid::Domain::Of(n, 3);
  std::array<pyramid::AxisLattice, 3> lattice0;
  for (int a = 0; a < 3; ++a)
    lattice0[a] = { 0, n[a], 0 };
  const double d0 = pyramid::SplineEnergy(c0, lattice0, domain, 3);
  // Level 1 on the lattice of the dense domain's level 1 (First -1 or -2: lo / 2 + First + i).
  pyramid::Level<double> l1;
  std::array<pyramid::AxisLattice, 3> lattice1;
  Index3 clo;
  for (int a = 0; a < 3; ++a)
  {
    lattice1[a] = pyramid::LatticeOnDomain(3, 1, domain.Lo[a], domain.Hi[a]);
    l1.Size[a] = lattice1[a].Count;
    l1.First[a] = lattice1[a].First;
    l1.Log2Step[a] = 1;
    clo[a] = lo[a] / 2 + lattice1[a].First;
  }
  l1.Approximation = Densify(coarse, clo, l1.Size);
  const double d1 = pyramid::SplineEnergy(l1.Approximation, lattice1, domain, 3);
  std::vector<double> diff = pyramid::Expand3D(l1, lattice0, 3);
  ASSERT_EQ(diff.size(), c0.size());
  for (std::size_t i = 0; i < diff.size(); ++i)
    diff[i] = c0[i] - diff[i];
  const double dd = pyramid::SplineEnergy(diff, lattice0, domain, 3);
  std::printf("energies: level 0 %.9g (dense %.9g), level 1 %.9g (dense %.9g); E0 - 8 E1 %.6g, |f0 - f1|^2 %.6g\n", e0,
    d0, e1, d1, e0 - 8 * e1, dd);
  EXPECT_NEAR(e0, d0, 1e-9 * d0);
  EXPECT_NEAR(e1, d1, 1e-7 * d1);
  EXPECT_NEAR(e0 - 8 * e1, dd, 1e-3 * dd);
  EXPECT_GT(dd, 1e-5 * d0); // a difference well above the float floor (2e-5 of E_0 here)
}
