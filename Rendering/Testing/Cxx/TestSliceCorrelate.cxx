// SPDX-License-Identifier: BSD-3-Clause
// The slice splat's inner loops (wsplatSliceCorrelate.h) at every instruction-set level this CPU
// runs: the float correlation against a double brute-force sum, the gather's tallies against a
// direct count, and a whole cone-beam frame at each level against the widest one.
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatSliceCorrelate.h"
#include "wsplatTestImages.h"
#include "wsplatTestScreens.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
/// Every level up to the CPU's, restoring the one in use afterwards.
class EachSimdLevel
{
public:
  EachSimdLevel()
    : Saved(CorrelateSimd())
  {
  }
  ~EachSimdLevel() { SetCorrelateSimd(this->Saved); }
  std::vector<SimdLevel> Levels() const
  {
    std::vector<SimdLevel> l;
    for (int i = 0; i <= static_cast<int>(SupportedSimd()); ++i)
      l.push_back(static_cast<SimdLevel>(i));
    return l;
  }

private:
  SimdLevel Saved;
};

struct Image
{
  int N0 = 0, N1 = 0, Pad = 0;
  std::ptrdiff_t Stride = 0;
  std::vector<float> Data;
  float At(long long i, long long j) const
  {
    return this->Data[static_cast<std::size_t>((j + this->Pad) * this->Stride + i + this->Pad)];
  }
};

/// Level 0 of the blobs sampled on an M^3 lattice.
std::vector<pyramid::Level<float>> LevelZero(const std::vector<GaussianBlob>& blobs, int M)
{
  const std::vector<float> samples = SampledBlobs(blobs, M, M, M);
  pyramid::BuildOptions bo;
  bo.Levels = 1;
  const std::size_t m = static_cast<std::size_t>(M);
  return pyramid::Build<float>(samples.data(), { { m, m, m } }, bo);
}

/// The blobs' closed-form X-ray at every pixel of a screen.
std::vector<double> ExactImage(const std::vector<GaussianBlob>& blobs, const Screen& screen)
{
  std::vector<double> exact(static_cast<std::size_t>(screen.Width) * screen.Height);
  for (int j = 0; j < screen.Height; ++j)
    for (int i = 0; i < screen.Width; ++i)
    {
      const glm::dvec3 p = test::FocalPoint(screen, i, j);
      exact[static_cast<std::size_t>(j) * screen.Width + i] = BlobProjection(blobs, p, RayDirection(screen, p));
    }
  return exact;
}

Image RandomImage(int n0, int n1, int pad, unsigned seed)
{
  Image img;
  img.N0 = n0;
  img.N1 = n1;
  img.Pad = pad;
  img.Stride = n0 + 2 * pad + Lanes;
  img.Data.assign(static_cast<std::size_t>(img.Stride) * (n1 + 2 * pad), 0.0f);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int j = 0; j < n1; ++j)
    for (int i = 0; i < n0; ++i)
      img.Data[static_cast<std::size_t>((j + pad) * img.Stride + i + pad)] = u(rng);
  return img;
}
} // namespace

TEST(SliceCorrelate, EveryLevelIsTheBruteForceCorrelation)
{
  EachSimdLevel guard;
  // Stencil widths that are and are not multiples of the accumulator chains, an odd window.
  for (const auto& size : std::vector<std::pair<int, int>>{ { 8, 8 }, { 13, 9 }, { 16, 10 }, { 3, 1 } })
  {
    const int sw = size.first, sh = size.second;
    const Image img = RandomImage(75, 11, std::max(sw, sh), 7u + sw);
    std::vector<float> st(static_cast<std::size_t>(sw * sh));
    std::mt19937 rng(11u * sw + sh);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    for (float& v : st)
      v = u(rng);
    for (SimdLevel level : guard.Levels())
    {
      SetCorrelateSimd(level);
      ASSERT_EQ(CorrelateSimd(), level);
      for (int y = 0; y < img.N1 + sh - 1; ++y)
      {
        const int xa = 3, xb = img.N0 + sw - 1 - 2;
        std::vector<double> out(static_cast<std::size_t>(img.N0 + sw), 0.5), g0(out), g2(out);
        const float* origin = img.Data.data() + (y + img.Pad) * img.Stride + img.Pad;
        CorrelateRow(origin, img.Stride, st.data(), sw, sh, xa, xb, 2.0, out.data());
        const double scale[2] = { 1.0, -3.0 };
        double* rows[2] = { g0.data(), g2.data() };
        CorrelateRowMoments(origin, img.Stride, st.data(), sw, sh, xa, xb, scale, rows, 2);
        for (int x = 0; x < static_cast<int>(out.size()); ++x)
        {
          double ref = 0, mag = 0;
          for (int b = 0; b < sh; ++b)
            for (int a = 0; a < sw; ++a)
            {
              const long long i = x - a, j = y - b;
              const double v = i >= -img.Pad && j >= -img.Pad ? img.At(i, j) : 0.0;
              ref += static_cast<double>(st[static_cast<std::size_t>(b * sw + a)]) * v;
              mag += std::fabs(st[static_cast<std::size_t>(b * sw + a)] * v);
            }
          const bool inside = x >= xa && x < xb;
          // Float sums of sw sh terms: a few units of float rounding of the sum of magnitudes.
          const double tol = 4e-7 * sw * sh * (mag + 1e-30);
          ASSERT_NEAR(out[static_cast<std::size_t>(x)], inside ? 0.5 + 2.0 * ref : 0.5, 2.0 * tol)
            << SimdName(level) << " " << sw << "x" << sh << " y " << y << " x " << x;
          ASSERT_NEAR(g0[static_cast<std::size_t>(x)], inside ? 0.5 + ref : 0.5, tol) << SimdName(level);
          ASSERT_NEAR(g2[static_cast<std::size_t>(x)], inside ? 0.5 - 3.0 * ref : 0.5, 3.0 * tol) << SimdName(level);
        }
      }
    }
  }
}

TEST(SliceCorrelate, EveryLevelGathersAndTalliesAsADirectCount)
{
  EachSimdLevel guard;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int n : { 0, 1, 7, 8, 9, 37 })
  {
    std::vector<float> src(static_cast<std::size_t>(n));
    std::vector<double> share(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
    {
      src[static_cast<std::size_t>(i)] = u(rng);
      share[static_cast<std::size_t>(i)] = 0.5 + 0.5 * std::fabs(u(rng));
    }
    const double skip = 0.3, scale = 1.5;
    for (SimdLevel level : guard.Levels())
    {
      SetCorrelateSimd(level);
      for (const double* sh : { static_cast<const double*>(nullptr), static_cast<const double*>(share.data()) })
      {
        std::vector<double> dst(static_cast<std::size_t>(n), 9.0);
        double sums[4];
        long long kept = -1;
        GatherKeptFloats(src.data(), sh, n, skip, scale, dst.data(), sums, kept);
        double total = 0, skipped = 0, keptSum = 0, largest = 0;
        long long count = 0;
        for (int i = 0; i < n; ++i)
        {
          const double c = src[static_cast<std::size_t>(i)] * scale * (sh ? sh[i] : 1.0);
          const bool keep = std::fabs(c) > skip;
          total += std::fabs(c);
          skipped += keep ? 0.0 : std::fabs(c);
          keptSum += keep ? c : 0.0;
          largest = keep ? std::max(largest, std::fabs(c)) : largest;
          count += keep ? 1 : 0;
          EXPECT_EQ(dst[static_cast<std::size_t>(i)], keep ? c : 0.0) << SimdName(level) << " n " << n << " i " << i;
        }
        EXPECT_NEAR(sums[0], total, 1e-14 * (1 + total)) << SimdName(level);
        EXPECT_NEAR(sums[1], skipped, 1e-14 * (1 + total)) << SimdName(level);
        EXPECT_NEAR(sums[2], keptSum, 1e-14 * (1 + total)) << SimdName(level);
        EXPECT_EQ(sums[3], largest) << SimdName(level);
        EXPECT_EQ(kept, count) << SimdName(level);
      }
    }
  }
}

TEST(SliceCorrelate, EveryLevelRendersTheSameConeBeam)
{
  // A cone beam of Gaussian blobs (the perspective slice splat, its gather and correlation) at
  // each level: equal to the widest level's frame within float rounding, and to the closed form.
  EachSimdLevel guard;
  const int M = 48;
  const std::vector<GaussianBlob> blobs = DefaultBlobs(M);
  const std::vector<pyramid::Level<float>> levels = LevelZero(blobs, M);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(1.0, 0.6, 0.35)), glm::dvec3(0, 1, 0));
  const Screen screen = test::ConeBeam(glm::dvec3(0.5 * (M - 1)), f, 2.0 * M, 30.0, 96);
  const std::vector<double> exact = ExactImage(blobs, screen);
  std::vector<std::vector<float>> images;
  for (SimdLevel level : guard.Levels())
  {
    SetCorrelateSimd(level);
    SplatRenderer r;
    const RenderResult frame = r.Render(ViewOf(levels[0]), 0, VolumeGeometry(), screen, RenderOptions());
    ASSERT_TRUE(frame.Perspective && frame.SliceGrid);
    images.push_back(frame.Image);
  }
  for (std::size_t i = 0; i < images.size(); ++i)
  {
    std::printf("%s: %.3e from the widest level, %.3e from the closed form\n", SimdName(static_cast<SimdLevel>(i)),
      test::RelL2(images[i], images.back()), test::RelL2(images[i], exact));
    EXPECT_LT(test::RelL2(images[i], images.back()), 2e-6) << SimdName(static_cast<SimdLevel>(i));
    EXPECT_LT(test::RelL2(images[i], exact), 5e-4) << SimdName(static_cast<SimdLevel>(i));
  }
}

TEST(SliceCorrelate, SeparableTermsReproduceTheStencil)
{
  // An outer product is one term, the sum of two is two; a random stencil needs more than two.
  const int w0 = 11, w1 = 7;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.1, 1.0);
  std::vector<double> a0(w0), b0(w1), a1(w0), b1(w1), one(w0 * w1), two(w0 * w1), full(w0 * w1);
  for (double* v : { a0.data(), a1.data() })
    for (int i = 0; i < w0; ++i)
      v[i] = u(rng);
  for (double* v : { b0.data(), b1.data() })
    for (int i = 0; i < w1; ++i)
      v[i] = u(rng);
  for (int b = 0; b < w1; ++b)
    for (int a = 0; a < w0; ++a)
    {
      one[b * w0 + a] = a0[a] * b0[b];
      two[b * w0 + a] = a0[a] * b0[b] + 0.3 * a1[a] * b1[b];
      full[b * w0 + a] = u(rng);
    }
  const auto check = [&](const std::vector<double>& g, int rank) {
    const SeparableStencil t = SeparateStencil(g.data(), w0, w1, 1e-6, 2);
    ASSERT_EQ(t.Rank, rank);
    double err = 0, norm = 0, sum = 0, termsSum = 0;
    for (int b = 0; b < w1; ++b)
      for (int a = 0; a < w0; ++a)
      {
        double v = 0;
        for (int r = 0; r < t.Rank; ++r)
          v += static_cast<double>(t.U[r * w0 + a]) * t.V[r * w1 + b];
        err += (v - g[b * w0 + a]) * (v - g[b * w0 + a]);
        norm += g[b * w0 + a] * g[b * w0 + a];
        sum += g[b * w0 + a];
        termsSum += v;
      }
    // Float terms: a few float roundings of the norm; the sum kept to float rounding.
    EXPECT_LT(std::sqrt(err / norm), 1e-6);
    EXPECT_NEAR(termsSum, sum, 1e-6 * sum);
  };
  check(one, 1);
  check(two, 2);
  EXPECT_EQ(SeparateStencil(full.data(), w0, w1, 1e-6, 2).Rank, 0);
  EXPECT_EQ(SeparateStencil(full.data(), w0, w1, 1e-6, 7).Rank, 7); // full rank: every term
}

TEST(SliceCorrelate, EveryLevelCorrelatesSeparableTermsAsTheStencil)
{
  // CorrelateSeparable (row passes in a ring, the column pass) against the brute-force correlation
  // with the 2D stencil the terms make, on an image with empty and partial rows, over bands.
  EachSimdLevel guard;
  const int sw = 9, sh = 6, pad = 10;
  PaddedImage img;
  img.N0 = 70;
  img.N1 = 23;
  img.Stride = img.N0 + 2 * pad + Lanes;
  img.Data.assign(static_cast<std::size_t>(img.Stride) * (img.N1 + 2 * pad), 0.0f);
  img.RowFirst.assign(img.N1, img.N0);
  img.RowLast.assign(img.N1, -1);
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int j = 0; j < img.N1; ++j)
  {
    if (j % 7 == 3)
      continue; // an empty row
    const int first = (j * 5) % 20, last = img.N0 - 1 - (j * 3) % 15;
    img.RowFirst[j] = first;
    img.RowLast[j] = last;
    for (int i = first; i <= last; ++i)
      img.Data[static_cast<std::size_t>((j + pad) * img.Stride + i + pad)] = u(rng);
  }
  std::vector<double> g(sw * sh);
  for (int b = 0; b < sh; ++b)
    for (int a = 0; a < sw; ++a)
      g[b * sw + a] = std::exp(-0.1 * (a - 4) * (a - 4)) * std::exp(-0.2 * (b - 2.5) * (b - 2.5)) +
        0.2 * std::cos(0.5 * a) * std::sin(0.7 * b + 0.3);
  const SeparableStencil t = SeparateStencil(g.data(), sw, sh, 1e-6, 2);
  ASSERT_EQ(t.Rank, 2);
  const int outW = img.N0 + sw - 1, outH = img.N1 + sh - 1;
  for (SimdLevel level : guard.Levels())
  {
    SetCorrelateSimd(level);
    std::vector<double> g0(static_cast<std::size_t>(outW) * outH, 0.25), g2(g0);
    double* out[2] = { g0.data(), g2.data() };
    const double scale[2] = { 2.0, -0.5 };
    std::vector<float> ring;
    for (long long y0 = 0; y0 < outH; y0 += 8) // bands of eight rows, the last one short
      CorrelateSeparable(img, pad, pad, t, sw, sh, y0, std::min<long long>(outH, y0 + 8), 2, outW - 1, scale, out, 2, 0,
        outW, ring);
    for (int y = 0; y < outH; ++y)
      for (int x = 0; x < outW; ++x)
      {
        double ref = 0, mag = 0;
        for (int b = 0; b < sh; ++b)
          for (int a = 0; a < sw; ++a)
          {
            const int i = x - a, j = y - b;
            if (i < 0 || j < 0 || i >= img.N0 || j >= img.N1)
              continue;
            const double v = img.Data[static_cast<std::size_t>((j + pad) * img.Stride + i + pad)];
            ref += g[b * sw + a] * v;
            mag += std::fabs(g[b * sw + a] * v);
          }
        const bool inside = x >= 2 && x < outW - 1;
        const std::size_t k = static_cast<std::size_t>(y) * outW + x;
        ASSERT_NEAR(g0[k], 0.25 + (inside ? 2.0 * ref : 0.0), 2e-6 * (mag + 1e-30) * 2.0) << SimdName(level) << " " << x << "," << y;
        ASSERT_NEAR(g2[k], 0.25 - (inside ? 0.5 * ref : 0.0), 2e-6 * (mag + 1e-30) * 0.5) << SimdName(level);
      }
  }
}

TEST(SliceCorrelate, SeparableStencilsRenderTheSameConeBeam)
{
  // A cone beam whose central ray runs along a lattice axis: its stencils are one exact separable
  // term each; the frame with them equals the 2D stencils' to float rounding and the closed form.
  const int M = 40;
  const std::vector<GaussianBlob> blobs = DefaultBlobs(M);
  const std::vector<pyramid::Level<float>> levels = LevelZero(blobs, M);
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  const Screen screen = test::ConeBeam(glm::dvec3(0.5 * (M - 1)), f, 2.0 * M, 30.0, 80);
  const std::vector<double> exact = ExactImage(blobs, screen);
  std::vector<std::vector<float>> images;
  for (double tolerance : { 0.0, 1e-5 })
  {
    RenderOptions opt;
    opt.SeparableTolerance = tolerance;
    SplatRenderer r;
    const RenderResult frame = r.Render(ViewOf(levels[0]), 0, VolumeGeometry(), screen, opt);
    ASSERT_TRUE(frame.Perspective && frame.SliceGrid);
    images.push_back(frame.Image);
  }
  std::printf("separable: %.3e from the 2D stencils, %.3e from the closed form\n", test::RelL2(images[1], images[0]),
    test::RelL2(images[1], exact));
  EXPECT_GT(test::RelL2(images[1], images[0]), 0.0); // the separable path ran (another float order)
  EXPECT_LT(test::RelL2(images[1], images[0]), 1e-6);
  EXPECT_LT(test::RelL2(images[1], exact), 1e-3); // level 0 h 1 at 40^3 on 80^2 pixels: 6.2e-4
}
