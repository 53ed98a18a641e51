// SPDX-License-Identifier: BSD-3-Clause
// The splat engine against the closed-form X-ray of Gaussian blobs for every view class, and
// against invariants: mass conservation, linearity, view reversal, impulse = splat, and
// bit-identical output for any thread count.
#include "wsplatApproximationError.h"
#include "wsplatMath.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestScreens.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>
#include <vector>

using namespace wsplat;

namespace
{
struct Volume
{
  std::vector<pyramid::Level<float>> Levels;
  std::vector<GaussianBlob> Blobs;
  int M;
};

const Volume& Blobs48()
{
  static Volume v = [] {
    Volume r;
    r.M = 48;
    r.Blobs = DefaultBlobs(r.M);
    // Wider blobs so that the cubic-spline model error stays well below the renderer's.
    for (auto& b : r.Blobs)
      b.Sigma *= 1.6;
    std::vector<float> s(48 * 48 * 48);
    for (int z = 0; z < 48; ++z)
      for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 48; ++x)
          s[x + 48 * (y + 48 * z)] = static_cast<float>(BlobValue(r.Blobs, glm::dvec3(x, y, z)));
    pyramid::BuildOptions o;
    o.Levels = 2;
    r.Levels = pyramid::Build<float>(s.data(), { { 48, 48, 48 } }, o);
    return r;
  }();
  return v;
}

LevelView View(const pyramid::Level<float>& l)
{
  return ViewOf(l);
}

double ErrorVsClosedForm(const std::vector<float>& img, const Screen& s, const std::vector<GaussianBlob>& b)
{
  double num = 0, den = 0;
  for (int j = 0; j < s.Height; ++j)
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 p = s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * s.Frame.X +
        (j - 0.5 * (s.Height - 1)) * s.Pixel * s.Frame.Y;
      const double r = BlobProjection(b, p, s.Frame.Direction);
      const double e = img[j * s.Width + i] - r;
      num += e * e;
      den += r * r;
    }
  return std::sqrt(num / den);
}

} // namespace

TEST(Renderer, ClosedFormForEveryViewClass)
{
  const Volume& V = Blobs48();
  VolumeGeometry g;
  const double tiny = 1e-9;
  const glm::dvec3 dirs[] = { { 0, 0, 1 }, { 1, 0, 0 }, { 1, 0, 1 }, { 0, 1, -1 }, { 0.48, -0.36, 0.8 },
    { tiny, 0, 1 }, { 1, tiny, -tiny } };
  SplatRenderer r;
  for (const glm::dvec3& d : dirs)
  {
    const ScreenFrame f = FrameFromDirectionUp(d, std::fabs(d.y) > 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 96, 96);
    for (int method = 0; method < 2; ++method)
    {
      RenderOptions o;
      o.Method = method ? SplatMethod::FullResolution : SplatMethod::LeastSquares;
      o.AccurateError = false;
      const auto res = r.Render(View(V.Levels[0]), 0, g, s, o);
      const double err = ErrorVsClosedForm(res.Image, s, V.Blobs);
      EXPECT_LT(err, 1e-4) << "direction " << d.x << "," << d.y << "," << d.z << " method " << method;
    }
  }
}

TEST(Renderer, ErrorFallsWithStepAndGridDegree)
{
  const Volume& V = Blobs48();
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  const Screen s = SplatRenderer::FitScreen(g, V.Levels[1].Size, f, 96, 96);
  SplatRenderer r;
  double e[3];
  int k = 0;
  for (int ng : { 0, 1, 3 })
  {
    RenderOptions o;
    o.GridDegree = ng;
    o.AccurateError = false;
    e[k++] = ErrorVsClosedForm(r.Render(View(V.Levels[1]), 1, g, s, o).Image, s, V.Blobs);
  }
  EXPECT_LT(e[2], e[1]);
  EXPECT_LT(e[1], e[0]);
  RenderOptions fine;
  fine.Step = 0.5;
  fine.AccurateError = false;
  EXPECT_LT(ErrorVsClosedForm(r.Render(View(V.Levels[1]), 1, g, s, fine).Image, s, V.Blobs), 1.01 * e[2]);
}

TEST(Renderer, MassIsConserved)
{
  // sum(image) P^2 = integral of the spline model = sum of coefficients x voxel volume.
  const Volume& V = Blobs48();
  VolumeGeometry g;
  g.Spacing = glm::dvec3(0.8, 1.1, 1.3);
  // Every level models the object of level 0: the same mass (wsplatPyramid.h).
  double mass = 0;
  for (float c : V.Levels[0].Approximation)
    mass += c;
  mass *= 0.8 * 1.1 * 1.3;
  double worstScale = 0;
  for (int j = 0; j < 3; ++j)
  {
    const auto& L = V.Levels[j];
    for (int method = 0; method < 2; ++method)
    {
      const ScreenFrame f = FrameFromDirectionUp({ 0.3, 0.4, -0.85 }, { 0, 1, 0 });
      Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 160, 160, 1.2);
      RenderOptions o;
      o.Method = method ? SplatMethod::FullResolution : SplatMethod::LeastSquares;
      o.AccurateError = false;
      SplatRenderer r;
      const auto res = r.Render(View(L), j, g, s, o);
      double sum = 0;
      for (float v : res.Image)
        sum += v;
      EXPECT_NEAR(sum * s.Pixel * s.Pixel, mass, 2e-4 * mass) << "level " << j << " method " << method;
    }
  }
}

TEST(Renderer, SliceGridConservesMassToDoubleRounding)
{
  // The projected mass (the integral of the grid spline) against sum(c_0) |det A_0|, the mass of
  // the object, for oblique views, an anisotropic lattice and grid steps h = p / m, levels 0-2.
  const Volume& V = Blobs48();
  VolumeGeometry g;
  g.Spacing = glm::dvec3(0.8, 1.1, 1.3);
  double mass = 0; // the object's (level 0), which every level has (wsplatPyramid.h)
  for (float c : V.Levels[0].Approximation)
    mass += c;
  mass *= 0.8 * 1.1 * 1.3;
  double worstScale = 0;
  for (int j = 0; j < 3; ++j)
  {
    const auto& L = V.Levels[j];
    for (double h : { 0.5, 1.0, 2.0 / 3.0, 2.0 })
      for (const glm::dvec3& d : { glm::dvec3(0.3, 0.4, -0.85), glm::dvec3(0.9, -0.2, 0.3) })
      {
        const ScreenFrame f = FrameFromDirectionUp(d, { 0, 1, 0 });
        const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 160, 160, 1.2);
        RenderOptions o;
        o.Step = h;
        SplatRenderer r;
        const RenderResult res = r.Render(View(L), j, g, s, o);
        ASSERT_TRUE(res.SliceGrid);
        // Level 0 to double rounding; coarse levels hold float coefficients (rounded, ~1e-9 of the sum).
        EXPECT_NEAR(res.GridMass, mass, (j == 0 ? 1e-10 : 1e-8) * mass) << "level " << j << " h " << h << " t " << d.x;
        // GridMass is read after the slice splat's mass correction, which takes any scale within
        // 1e-6 of 1: the scale itself says how far the stencils and the accumulation were off.
        worstScale = std::max(worstScale, std::fabs(res.MassScale - 1.0));
        EXPECT_LT(std::fabs(res.MassScale - 1.0), 2e-8) << "level " << j << " h " << h << " t " << d.x;
      }
  }
  std::printf("slice grids: mass correction within %.1e of 1\n", worstScale);
}

TEST(Renderer, CoarseLevelsModelTheSameObject)
{
  // A smooth volume that does not vanish at its faces (and random data of a prime size): every
  // level has the projected mass of level 0, and the level-j image converges to level 0's as j
  // falls. (Before the pyramid lived on the object's domain, coarse levels grew by the mirror
  // padding: +16 %, +32 %, +73 % of mass at levels 1-3 for random 40^3 data.)
  for (int kind = 0; kind < 2; ++kind)
  {
    const std::size_t M = kind == 0 ? 48 : 41;
    std::vector<float> samples(M * M * M);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> U(0, 1);
    for (std::size_t z = 0; z < M; ++z)
      for (std::size_t y = 0; y < M; ++y)
        for (std::size_t x = 0; x < M; ++x)
          samples[x + M * (y + M * z)] = static_cast<float>(kind == 0
              ? 1.0 + 0.5 * std::sin(0.13 * x + 0.3) * std::cos(0.11 * y) + 0.3 * std::cos(0.09 * z + 0.2 * x)
              : U(rng));
    pyramid::BuildOptions po;
    po.Levels = 3;
    const auto levels = pyramid::Build<float>(samples.data(), { { M, M, M } }, po);
    double mass = 0;
    for (float c : levels[0].Approximation)
      mass += c;
    VolumeGeometry g;
    g.Spacing = glm::dvec3(1.0, 0.9, 1.1);
    mass *= 0.99;
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.3, -0.4, 0.87)), { 0, 1, 0 });
    const Screen s = SplatRenderer::FitScreen(g, levels[0].Size, f, 128, 128, 1.3);
    RenderOptions o;
    o.Step = 0.5;
    SplatRenderer r;
    std::vector<RenderResult> images;
    for (int j = 0; j <= 3; ++j)
    {
      images.push_back(r.Render(View(levels[j]), j, g, s, o));
      EXPECT_NEAR(images.back().GridMass, mass, 1e-7 * mass) << "kind " << kind << " level " << j;
    }
    if (kind == 1)
      continue; // white noise has no scale: only its mass is compared
    std::vector<double> d;
    for (int j = 1; j <= 3; ++j)
    {
      double num = 0, den = 0;
      for (std::size_t i = 0; i < images[0].Image.size(); ++i)
      {
        const double e = images[j].Image[i] - images[0].Image[i];
        num += e * e;
        den += static_cast<double>(images[0].Image[i]) * images[0].Image[i];
      }
      d.push_back(std::sqrt(num / den));
    }
    EXPECT_LT(d[0], 0.05) << "level 1 differs from level 0 by " << d[0];
    EXPECT_LT(d[0], d[1]);
    EXPECT_LT(d[1], d[2]);
  }
}

TEST(Renderer, SliceStencilsMatchAFineKernelTable)
{
  // Seen along a lattice axis the slice grid is the table's Cartesian grid: the two
  // implementations of eq. (12) must agree up to the table's error (Q = 128: ~2e-5 of a splat,
  // far less on smooth data), and both match the closed form.
  const Volume& V = Blobs48();
  VolumeGeometry g;
  for (const glm::dvec3& d : { glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0) })
  {
    const ScreenFrame f = FrameFromDirectionUp(d, std::fabs(d.y) > 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 96, 96);
    s.Center = glm::dvec3(24.0); // a node of both grids (the table's nodes are offsets from the centre)
    for (int j = 0; j < 2; ++j)
    {
      RenderOptions exact, table;
      table.Kernel = SplatKernel::Table;
      table.Oversampling = 128;
      table.AccurateError = false;
      SplatRenderer r;
      const RenderResult a = r.Render(View(V.Levels[j]), j, g, s, exact), b = r.Render(View(V.Levels[j]), j, g, s, table);
      ASSERT_TRUE(a.SliceGrid);
      ASSERT_FALSE(b.SliceGrid);
      double num = 0, den = 0;
      for (std::size_t i = 0; i < a.Image.size(); ++i)
      {
        num += (a.Image[i] - b.Image[i]) * (a.Image[i] - b.Image[i]);
        den += static_cast<double>(b.Image[i]) * b.Image[i];
      }
      EXPECT_LT(std::sqrt(num / den), 2e-6) << "t " << d.x << "," << d.y << "," << d.z << " level " << j;
      // The same eq. (10) for the same grid (exact lattice formula against the Fourier quadrature).
      EXPECT_NEAR(a.PredictedError, error::RelativeSplat(3, LatticeMatrix(g, V.Levels[j].Log2Step) / b.GridStep,
        f, 3, 1.0), 2e-3 * a.PredictedError);
    }
  }
}

TEST(Renderer, SliceStencilsHaveNoTableFloor)
{
  // Oblique views, level 0, the blob phantom at 96^3 (sigma 3.6 to 6 voxels): at h = 1 the slice
  // kernels are within 20 % of their own h = 1/4 result, i.e. at the spline model's accuracy, and
  // clearly below the default table (Q = 32), whose phase interpolation sets a floor there.
  const std::size_t M = 96;
  const std::vector<GaussianBlob> blobs = DefaultBlobs(static_cast<int>(M));
  const std::vector<float> samples = SampledBlobs(blobs, static_cast<int>(M), static_cast<int>(M), static_cast<int>(M));
  pyramid::BuildOptions po;
  po.Levels = 1;
  const auto levels = pyramid::Build<float>(samples.data(), { { M, M, M } }, po);
  VolumeGeometry g;
  for (const glm::dvec3& d : { glm::dvec3(0.48, -0.36, 0.8), glm::dvec3(1, 1, 1), glm::dvec3(-0.2, 0.9, 0.4) })
  {
    const ScreenFrame f = FrameFromDirectionUp(d, std::fabs(d.y) > 0.8 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    const Screen s = SplatRenderer::FitScreen(g, levels[0].Size, f, 160, 160);
    RenderOptions exact, fine, table;
    fine.Step = 0.25;
    table.Kernel = SplatKernel::Table;
    table.AccurateError = false;
    SplatRenderer r;
    const double e = ErrorVsClosedForm(r.Render(View(levels[0]), 0, g, s, exact).Image, s, blobs);
    const double e4 = ErrorVsClosedForm(r.Render(View(levels[0]), 0, g, s, fine).Image, s, blobs);
    const double t = ErrorVsClosedForm(r.Render(View(levels[0]), 0, g, s, table).Image, s, blobs);
    EXPECT_LT(e, 1.2 * e4) << "t " << d.x << "," << d.y << "," << d.z << ": h = 1 " << e << ", h = 1/4 " << e4;
    EXPECT_LT(e, 0.75 * t) << "t " << d.x << "," << d.y << "," << d.z << ": slices " << e << ", table " << t;
  }
}

TEST(Renderer, LinearityReversalAndDeterminism)
{
  const Volume& V = Blobs48();
  VolumeGeometry g;
  const auto& L = V.Levels[1];
  std::vector<float> c2(L.Approximation.size());
  for (std::size_t i = 0; i < c2.size(); ++i)
    c2[i] = static_cast<float>(std::sin(0.37 * i));
  std::vector<float> mix(c2.size());
  for (std::size_t i = 0; i < c2.size(); ++i)
    mix[i] = 2.0f * L.Approximation[i] - 0.5f * c2[i];
  const ScreenFrame f = FrameFromDirectionUp({ 0.7, 0.1, 0.7 }, { 0, 1, 0 });
  const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 80, 80);
  RenderOptions o;
  o.AccurateError = false;
  SplatRenderer r;
  LevelView a = View(L), b = View(L), m = View(L);
  b.Float = c2.data();
  m.Float = mix.data();
  const auto ia = r.Render(a, 1, g, s, o).Image, ib = r.Render(b, 1, g, s, o).Image,
             im = r.Render(m, 1, g, s, o).Image;
  double maxv = 0, maxd = 0;
  for (std::size_t i = 0; i < ia.size(); ++i)
  {
    maxv = std::max(maxv, std::fabs(static_cast<double>(im[i])));
    maxd = std::max(maxd, std::fabs(im[i] - (2.0 * ia[i] - 0.5 * ib[i])));
  }
  EXPECT_LE(maxd, 1e-5 * maxv);

  // Reversed view with the same up: screen x flips.
  Screen rev = s;
  rev.Frame = FrameFromDirectionUp(-f.Direction, f.Y);
  const auto ir = r.Render(a, 1, g, rev, o).Image;
  double revd = 0, revv = 0;
  for (int j = 0; j < 80; ++j)
    for (int i = 0; i < 80; ++i)
    {
      revd = std::max(revd, std::fabs(static_cast<double>(ir[j * 80 + (79 - i)]) - ia[j * 80 + i]));
      revv = std::max(revv, std::fabs(static_cast<double>(ia[j * 80 + i])));
    }
  EXPECT_LE(revd, 2e-4 * revv);

  // Bit-identical for 1, 2 and 3 threads.
  for (int n : { 2, 3 })
  {
    RenderOptions p = o;
    p.Parallel = test::Threads(n);
    SplatRenderer rp;
    const auto ip = rp.Render(a, 1, g, s, p).Image;
    ASSERT_EQ(ip.size(), ia.size());
    for (std::size_t i = 0; i < ip.size(); ++i)
      ASSERT_EQ(ip[i], ia[i]) << n << " threads, pixel " << i;
  }
}

TEST(Renderer, ImpulseGivesTheSplat)
{
  // One coefficient: Method 1 samples chi; Method 2 at h = 0.25 approximates it within eq. (10).
  std::vector<float> c(9 * 9 * 9, 0.0f);
  c[4 + 9 * (4 + 9 * 4)] = 1.0f;
  LevelView v;
  v.Float = c.data();
  v.Size = { { 9, 9, 9 } };
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp({ 0.3, -0.5, 0.8 }, { 0, 1, 0 });
  const Screen s = test::ParallelScreen(f, glm::dvec3(4.0), 64, 0.125);
  const BoxSplineSplat chi(3, glm::dmat3(1.0), f);
  SplatRenderer r;
  RenderOptions m1;
  m1.Method = SplatMethod::FullResolution;
  m1.Oversampling = 64;
  RenderOptions m2;
  m2.Step = 0.25;
  const auto i1 = r.Render(v, 0, g, s, m1).Image;
  const auto res2 = r.Render(v, 0, g, s, m2);
  double e1 = 0, e2 = 0, n = 0;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
    {
      const double ref = chi.Evaluate((i - 31.5) * 0.125, (j - 31.5) * 0.125);
      e1 += (i1[j * 64 + i] - ref) * (i1[j * 64 + i] - ref);
      e2 += (res2.Image[j * 64 + i] - ref) * (res2.Image[j * 64 + i] - ref);
      n += ref * ref;
    }
  e1 = std::sqrt(e1 / n);
  e2 = std::sqrt(e2 / n);
  std::printf("impulse: Method 1 error %.2e, Method 2 (h=0.25) error %.2e, eq. (10) predicts %.2e\n", e1, e2,
    res2.PredictedError);
  // Measured: Method 1 2.4e-8 (its 8-point table per pixel, bilinear in the phase); Method 2 0.98
  // of eq. (10)'s prediction (the single splat on the slice grid is the case eq. (10) describes).
  EXPECT_LT(e1, 1e-7);
  EXPECT_LT(e2, 1.2 * res2.PredictedError);
  EXPECT_GT(e2, 0.8 * res2.PredictedError);
}

TEST(Renderer, SkippingSmallCoefficientsStaysWithinItsBound)
{
  // Nonnegative data: the skipped coefficients bound the L1 error of the image exactly,
  // |image - image_skip|_1 P^2 <= sum_skipped |c| |det A| (screen covering the projection).
  const Volume& V = Blobs48();
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp({ 0.3, 0.4, -0.85 }, { 0, 1, 0 });
  const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 160, 160, 1.3);
  SplatRenderer r;
  RenderOptions o;
  o.AccurateError = false;
  o.Method = SplatMethod::FullResolution; // point samples: no least-squares tails
  const auto full = r.Render(View(V.Levels[0]), 0, g, s, o);
  float cmax = 0;
  for (float c : V.Levels[0].Approximation)
    cmax = std::max(cmax, std::fabs(c));
  for (double rel : { 1e-4, 1e-3, 1e-2 })
  {
    o.SkipBelow = rel * cmax;
    const auto skip = r.Render(View(V.Levels[0]), 0, g, s, o);
    double l1 = 0, norm = 0;
    for (std::size_t i = 0; i < full.Image.size(); ++i)
    {
      l1 += std::fabs(full.Image[i] - skip.Image[i]);
      norm += std::fabs(full.Image[i]);
    }
    EXPECT_GT(skip.Skipped, full.Skipped) << rel;
    // Line summaries pass over empty lines without changing anything.
    const LineSummary lines = SummarizeLines(View(V.Levels[0]));
    LevelView withLines = View(V.Levels[0]);
    withLines.Lines = &lines;
    const auto skip2 = r.Render(withLines, 0, g, s, o);
    EXPECT_EQ(skip2.Image, skip.Image) << rel;
    EXPECT_EQ(skip2.Skipped, skip.Skipped) << rel;
    EXPECT_NEAR(skip2.SkippedMass, skip.SkippedMass, 1e-9 * skip.TotalMass) << rel;
    EXPECT_LE(l1 / norm, skip.SkipErrorBound() * 1.02 + 1e-7) << rel;
    EXPECT_GT(skip.SkipErrorBound(), 0.0);
  }
}

TEST(Renderer, ClippingPlanesAgainstTheClippedClosedForm)
{
  const Volume& V = Blobs48();
  VolumeGeometry g;
  SplatRenderer r;
  struct Case
  {
    glm::dvec3 Normal, Direction;
    double Tolerance;
  };
  // A plane normal to a lattice axis (exact mass split) seen sideways and obliquely, and an
  // oblique plane (normal law).
  // Seen edge-on the cut is a sharp line in the image that the splats blur over the basis
  // support (two voxels each side): there only pixels farther than eight voxels from the line (the least-squares image rings beyond
  // the blur by 0.54 per node)
  // are compared. Oblique views compare every pixel.
  for (const Case& c : { Case{ { 0, 0, 1 }, { 1, 0, 0 }, 1e-3 }, Case{ { 0, 0, 1 }, { 0.48, -0.36, 0.8 }, 0.015 },
         Case{ { 0.6, 0.0, 0.8 }, { 0.3, 0.9, 0.2 }, 0.05 } })
  {
    const glm::dvec3 n = glm::normalize(c.Normal);
    const double d = -glm::dot(n, glm::dvec3(24.0, 23.0, 24.5)); // through the middle
    const ScreenFrame f = FrameFromDirectionUp(c.Direction, std::fabs(c.Direction.y) > 0.5 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
    const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 96, 96);
    RenderOptions o;
    o.AccurateError = false;
    o.ClipPlanes = { glm::dvec4(n, d) };
    const auto img = r.Render(View(V.Levels[0]), 0, g, s, o).Image;
    double num = 0, den = 0;
    for (int j = 0; j < s.Height; ++j)
      for (int i = 0; i < s.Width; ++i)
      {
        const glm::dvec3 p = s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * f.X + (j - 0.5 * (s.Height - 1)) * s.Pixel * f.Y;
        const double ref = ClippedBlobProjection(V.Blobs, p, f.Direction, n, d);
        if (std::fabs(glm::dot(n, f.Direction)) < 1e-12 && std::fabs(glm::dot(n, p) + d) < 8.0)
        {
          continue; // within eight voxels of the edge-on cut (basis reach and least-squares ringing)
        }
        num += (img[j * s.Width + i] - ref) * (img[j * s.Width + i] - ref);
        den += ref * ref;
      }
    const double err = std::sqrt(num / den);
    std::printf("clip normal (%.2f, %.2f, %.2f), view (%.2f, %.2f, %.2f): relative L2 error %.2e\n", n.x, n.y, n.z,
      c.Direction.x, c.Direction.y, c.Direction.z, err);
    EXPECT_LT(err, c.Tolerance);
  }
  // A plane that keeps everything changes nothing; one that keeps nothing gives a black image.
  const ScreenFrame f = FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  const Screen s = SplatRenderer::FitScreen(g, V.Levels[0].Size, f, 48, 48);
  RenderOptions o;
  o.AccurateError = false;
  const auto plain = r.Render(View(V.Levels[0]), 0, g, s, o).Image;
  o.ClipPlanes = { glm::dvec4(0, 0, 1, 100.0) };
  EXPECT_EQ(r.Render(View(V.Levels[0]), 0, g, s, o).Image, plain);
  o.ClipPlanes = { glm::dvec4(0, 0, 1, -100.0) };
  for (float v : r.Render(View(V.Levels[0]), 0, g, s, o).Image)
    ASSERT_EQ(v, 0.0f);
}

TEST(Renderer, BadArguments)
{
  std::vector<float> c(8, 1.0f);
  LevelView v;
  v.Float = c.data();
  v.Size = { { 2, 2, 2 } };
  VolumeGeometry g;
  Screen s;
  SplatRenderer r;
  RenderOptions o;
  o.GridDegree = 2;
  EXPECT_THROW(r.Render(v, 0, g, s, o), std::invalid_argument);
  o.GridDegree = 3;
  s.Pixel = 0;
  EXPECT_THROW(r.Render(v, 0, g, s, o), std::invalid_argument);
  s.Pixel = 1;
  g.Spacing = glm::dvec3(1, 0, 1);
  EXPECT_THROW(r.Render(v, 0, g, s, o), std::invalid_argument);
  LevelView empty;
  g.Spacing = glm::dvec3(1);
  EXPECT_THROW(r.Render(empty, 0, g, s, o), std::invalid_argument);
}

TEST(Renderer, BlocksRenderLikeTheWholeLevel)
{
  // The level-1 coefficients cut into blocks (along x, y and z, with negative offsets from a
  // shifted origin) render like the uncut level, up to the summation order.
  const Volume& vol = Blobs48();
  const auto& L = vol.Levels[1];
  VolumeGeometry g;
  g.Spacing = glm::dvec3(1.0, 0.9, 1.2);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.3, 0.5, 0.8)), glm::dvec3(0, 0, 1));
  const Screen s = SplatRenderer::FitScreen(g, { { 48, 48, 48 } }, f, 64, 64);
  RenderOptions o;
  SplatRenderer r;
  const RenderResult whole = r.Render(View(L), 1, g, s, o);
  // Blocks: copies of sub-boxes [x0, x1) x [y0, y1) x [z0, z1) of the level.
  const std::size_t nx = L.Size[0], ny = L.Size[1], nz = L.Size[2];
  const std::size_t cuts[3][3] = { { 0, 7, nx }, { 0, 11, ny }, { 0, 5, nz } };
  std::vector<std::vector<float>> store;
  std::vector<LevelBlock> blocks;
  const long long shift = -9; // the blocks' lattice indices start at -9 ...
  VolumeGeometry gs = g;      // ... and the origin moves by +9 lattice steps of level 1
  gs.Origin = g.Origin - LatticeMatrix(g, L.Log2Step) * glm::dvec3(shift);
  for (int bz = 0; bz < 2; ++bz)
    for (int by = 0; by < 2; ++by)
      for (int bx = 0; bx < 2; ++bx)
      {
        const std::size_t x0 = cuts[0][bx], x1 = cuts[0][bx + 1], y0 = cuts[1][by], y1 = cuts[1][by + 1];
        const std::size_t z0 = cuts[2][bz], z1 = cuts[2][bz + 1];
        std::vector<float> c;
        for (std::size_t z = z0; z < z1; ++z)
          for (std::size_t y = y0; y < y1; ++y)
            for (std::size_t x = x0; x < x1; ++x)
              c.push_back(L.Approximation[(z * ny + y) * nx + x]);
        store.push_back(std::move(c));
        LevelBlock b;
        b.View.Float = store.back().data();
        b.View.Size = { { x1 - x0, y1 - y0, z1 - z0 } };
        b.View.Log2Step = L.Log2Step;
        b.View.First = L.First; // the level's lattice origin and domain shares, cut like the coefficients
        b.View.Fraction = { { L.Fraction[0].data() + x0, L.Fraction[1].data() + y0, L.Fraction[2].data() + z0 } };
        b.Offset = { { static_cast<long long>(x0) + shift, static_cast<long long>(y0) + shift,
          static_cast<long long>(z0) + shift } };
        blocks.push_back(b);
      }
  for (std::size_t i = 0; i < blocks.size(); ++i) // `store` may have moved while growing
    blocks[i].View.Float = store[i].data();
  const RenderResult cut = r.Render(blocks, 1, gs, s, o);
  double diff = 0, peak = 0;
  for (std::size_t i = 0; i < whole.Image.size(); ++i)
  {
    diff = std::max(diff, std::fabs(static_cast<double>(whole.Image[i]) - cut.Image[i]));
    peak = std::max(peak, std::fabs(static_cast<double>(whole.Image[i])));
  }
  EXPECT_LT(diff / peak, 1e-6);
  EXPECT_EQ(cut.Splats, whole.Splats);
  // Blocks of different levels are refused.
  blocks[1].View.Log2Step = { { 0, 0, 0 } };
  EXPECT_THROW(r.Render(blocks, 1, gs, s, o), std::invalid_argument);
}

TEST(Renderer, ZoomedInViewCullsLinesAndKeepsTheClosedForm)
{
  // A 4 x 4 voxel window off the volume centre, at 0.05 voxel pixels: most lines project off the
  // grid (the window plus the dual -> spline margin of 2 x 24 nodes of 0.25 voxel) and are passed
  // over, the window still matches the closed form.
  const Volume& V = Blobs48();
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(0.2, 0.1, 1.0)), glm::dvec3(0, 1, 0));
  const Screen s = test::ParallelScreen(f, V.Blobs[0].Center, 80, 0.05); // on the first blob
  for (int method = 0; method < 2; ++method)
  {
    RenderOptions o;
    o.Method = method ? SplatMethod::FullResolution : SplatMethod::LeastSquares;
    o.GridDegree = 1; // a short dual -> spline margin, so the grid is close to the window
    o.Step = 0.25;
    SplatRenderer r;
    const auto res = r.Render(View(V.Levels[0]), 0, g, s, o);
    const double err = ErrorVsClosedForm(res.Image, s, V.Blobs);
    EXPECT_LT(err, method ? 1e-4 : 2e-3) << "method " << method;
    const std::size_t all = V.Levels[0].Size[0] * V.Levels[0].Size[1] * V.Levels[0].Size[2];
    EXPECT_GT(res.Skipped, all / 4) << "method " << method;
    EXPECT_EQ(res.Skipped + res.Splats, all);
  }
}
