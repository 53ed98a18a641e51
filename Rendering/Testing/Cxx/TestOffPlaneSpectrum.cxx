// SPDX-License-Identifier: BSD-3-Clause
// The error model's spectrum off the coordinate planes (wsplatErrorModel.h, issue 38): the axis
// profiles against a direct DFT, and the grid error of oblique views of structures that run along
// an axis against the measured error (reference: level 0 on a four times finer grid). The three
// scenes are the shapes of a real CT that a view at an angle to its slices meets: a texture that
// runs through the whole box (a table, the field of view's cylinder: a sheet of the spectrum),
// structures long along z but shorter than the box (vessels, the spine: power that falls off the
// plane), and the cone beam's ray directions across 1:1:3.6 voxels (the ray step's residual).
#include "wsplatErrorModel.h"
#include "wsplatErrorModelSpectra.h"
#include "wsplatMath.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatTestImages.h"
#include "wsplatTestScenes.h"
#include "wsplatTestScreens.h"
#include "wsplatTestThreads.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <random>
#include <vector>

using namespace wsplat;
using wsplat::test::RelL2;

namespace
{
struct Scene
{
  std::vector<pyramid::Level<float>> Levels;
  std::vector<LevelView> Views;
  VolumeGeometry Geometry;
};

Scene Pyramid(const std::vector<float>& v, const pyramid::Dims& size, const glm::dvec3& spacing)
{
  Scene r;
  pyramid::BuildOptions o;
  o.Levels = 2;
  r.Levels = pyramid::Build<float>(v.data(), size, o);
  for (const auto& l : r.Levels)
    r.Views.push_back(ViewOf(l));
  r.Geometry.Spacing = spacing;
  return r;
}

/// White noise smoothed by a Gaussian of standard deviations sigma (voxels) per axis (periodic),
/// plus 2: positive, not zero at the faces.
std::vector<float> SmoothedNoise(const pyramid::Dims& n, const glm::dvec3& sigma, unsigned seed)
{
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  const std::size_t N = n[0] * n[1] * n[2];
  std::vector<double> a(N), b(N);
  for (double& x : a)
    x = g(rng);
  const std::size_t stride[3] = { 1, n[0], n[0] * n[1] };
  for (int axis = 0; axis < 3; ++axis)
  {
    if (!(sigma[axis] > 0))
      continue;
    const int r = static_cast<int>(std::ceil(4 * sigma[axis]));
    std::vector<double> w(2 * r + 1);
    double total = 0;
    for (int k = -r; k <= r; ++k)
      total += w[k + r] = std::exp(-0.5 * k * k / (sigma[axis] * sigma[axis]));
    for (double& x : w)
      x /= total;
    const long long len = static_cast<long long>(n[axis]);
    for (std::size_t i = 0; i < N; ++i)
    {
      const long long c = static_cast<long long>((i / stride[axis]) % n[axis]);
      double s = 0;
      for (int k = -r; k <= r; ++k)
      {
        const long long m = ((c + k) % len + len) % len;
        s += w[k + r] * a[i + static_cast<std::size_t>(m - c) * stride[axis]];
      }
      b[i] = s;
    }
    a.swap(b);
  }
  double rms = 0;
  for (double x : a)
    rms += x * x;
  rms = std::sqrt(rms / static_cast<double>(N));
  std::vector<float> v(N);
  for (std::size_t i = 0; i < N; ++i)
    v[i] = static_cast<float>(2.0 + a[i] / rms);
  return v;
}

/// Measured (against h = 1/4) and modelled relative error of level 0 at grid step h.
struct Pair
{
  double Measured, Predicted;
};

Pair Level0(const Scene& s, const Screen& sc, double h)
{
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  SplatRenderer r;
  RenderOptions ref, opt;
  ref.Step = 0.25;
  ref.SkipFraction = opt.SkipFraction = 0;
  ref.Parallel = opt.Parallel = test::Threads(2);
  opt.Step = h;
  const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, ref);
  const RenderResult rh = r.Render(s.Views[0], 0, s.Geometry, sc, opt);
  return { RelL2(rh.Image, r0.Image), model.Predict(0, sc, 3, h) };
}
/// Level 0 at h 1 of a parallel view along (1, 1, 0.3): the model within 2x of the measured error.
void ExpectObliqueLevel0WithinTwice(const Scene& s, const char* label)
{
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(1, 1, 0.3)), glm::dvec3(0, 0, 1));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 200, 200);
  const Pair p = Level0(s, sc, 1.0);
  std::printf("%s, level 0 h 1: measured %.3e, model %.3e (%.2f)\n", label, p.Measured, p.Predicted, p.Predicted / p.Measured);
  EXPECT_LT(p.Predicted, 2.0 * p.Measured) << label;
  EXPECT_GT(p.Predicted, 0.5 * p.Measured) << label;
}
} // namespace

TEST(OffPlaneSpectrum, AxisProfilesAreTheDFTOfTheHighPassedLines)
{
  // Random coefficients 9 x 11 x 7 (every interior line sampled): against the direct DFT of each
  // line high-passed across it, its mean removed, at nu = 2 pi m / P.
  const pyramid::Dims n{ { 9, 11, 7 } };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> c(n[0] * n[1] * n[2]);
  for (double& x : c)
    x = u(rng);
  LevelView v;
  v.Double = c.data();
  v.Size = n;
  std::array<std::vector<double>, 3> profile;
  budget::AxisProfiles(v, n, 0, nullptr, ParallelFor(), profile);
  auto at = [&](std::size_t x, std::size_t y, std::size_t z) { return c[x + n[0] * (y + n[1] * z)]; };
  for (int a = 0; a < 3; ++a)
  {
    const int U = a == 0 ? 1 : 0, V = a == 2 ? 1 : 2;
    const std::size_t P = 16; // the least power of two >= 16 and >= the size
    ASSERT_EQ(profile[a].size(), P / 2 + 1);
    std::vector<double> expected(P / 2 + 1, 0.0);
    for (std::size_t iv = 1; iv + 1 < n[V]; ++iv)
      for (std::size_t iu = 1; iu + 1 < n[U]; ++iu)
        for (int across : { 0, 1 })
        {
          if (a != 2 && across != (a == 0 ? 1 : 0))
            continue;
          std::vector<double> line(n[a]);
          for (std::size_t k = 0; k < n[a]; ++k)
          {
            std::size_t p[3];
            p[a] = k;
            p[U] = iu;
            p[V] = iv;
            std::size_t lo[3] = { p[0], p[1], p[2] }, hi[3] = { p[0], p[1], p[2] };
            --lo[across];
            ++hi[across];
            line[k] = at(p[0], p[1], p[2]) - 0.5 * (at(lo[0], lo[1], lo[2]) + at(hi[0], hi[1], hi[2]));
          }
          double mean = 0;
          for (double x : line)
            mean += x / static_cast<double>(n[a]);
          for (std::size_t m = 0; m <= P / 2; ++m)
          {
            std::complex<double> s = 0;
            for (std::size_t k = 0; k < n[a]; ++k)
              s += (line[k] - mean) * std::polar(1.0, -2 * Pi * static_cast<double>(m * k) / static_cast<double>(P));
            expected[m] += std::norm(s);
          }
        }
    for (std::size_t m = 0; m <= P / 2; ++m)
      EXPECT_NEAR(profile[a][m], expected[m], 1e-10 * (1 + expected[m])) << "axis " << a << " bin " << m;
    EXPECT_NEAR(profile[a][0], 0.0, 1e-10); // the mean removed
  }
}

TEST(OffPlaneSpectrum, TextureThroughTheBoxSeenObliquelyLosesOnItsSheetOnly)
{
  // A 2D texture (x, y) that runs unchanged through the box along z (voxels 1 x 1 x 2.5), seen
  // along (1, 1, 0.3): its spectrum is a sheet of thickness 2 pi / N_z at nu_z = 0, which the
  // view's plane crosses in one line. The nearest coordinate plane's spectrum alone spread it over
  // the whole wedge of the plane nearest to nu_z = 0.
  const pyramid::Dims n{ { 64, 64, 20 } };
  const std::vector<float> texture = SmoothedNoise({ { 64, 64, 1 } }, glm::dvec3(0.7, 0.7, 0), 11);
  std::vector<float> v(n[0] * n[1] * n[2]);
  for (std::size_t z = 0; z < n[2]; ++z)
    for (std::size_t i = 0; i < n[0] * n[1]; ++i)
      v[i + n[0] * n[1] * z] = texture[i];
  ExpectObliqueLevel0WithinTwice(Pyramid(v, n, glm::dvec3(1.0, 1.0, 2.5)), "extruded texture");
}

TEST(OffPlaneSpectrum, StructuresLongAlongAnAxisLoseLessOffItsPlane)
{
  // Smoothed noise with correlation lengths 0.7, 0.7 and 3 voxels (vessels, a spine): its power at
  // high in-plane frequencies falls within a few 2 pi / N_z off nu_z = 0, which the plane's own
  // spectrum (and the one just off it) does not show; the axis profile does.
  const pyramid::Dims n{ { 64, 64, 24 } };
  ExpectObliqueLevel0WithinTwice(Pyramid(SmoothedNoise(n, glm::dvec3(0.7, 0.7, 3.0), 12), n, glm::dvec3(1.0, 1.0, 2.5)),
    "elongated noise");
}

TEST(OffPlaneSpectrum, ConeBeamAcrossLongVoxelsAtTheRayStepsFloor)
{
  // Smoothed noise (0.6 voxels) in voxels 1 x 1 x 3.6 seen along (1, 1, 0.3) by a cone beam
  // (30 degrees, source 160 voxels from the centre): at h 1/2 the model's error is mostly the ray-
  // direction step's residual after its second order and fourth cumulant (eq. (H)), taken from the
  // smear's exact transform. Measured 1.36x (h 1), 2.25x (h 1/2); a wider cone (45 degrees, 110
  // voxels) is modelled 11x above at h 1/2 (open: docs/budget.md).
  const pyramid::Dims n{ { 72, 72, 20 } };
  const Scene s = Pyramid(SmoothedNoise(n, glm::dvec3(0.6), 13), n, glm::dvec3(1.0, 1.0, 3.6));
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(1, 1, 0.3)), glm::dvec3(0, 0, 1));
  const glm::dvec3 centre(35.5, 35.5, 9.5 * 3.6);
  const Screen sc = test::ConeBeam(centre, f, 160.0, 30.0, 160);
  for (double h : { 1.0, 0.5 })
  {
    const Pair p = Level0(s, sc, h);
    std::printf("cone beam, long voxels, level 0 h %g: measured %.3e, model %.3e (%.2f)\n", h, p.Measured, p.Predicted,
      p.Predicted / p.Measured);
    EXPECT_LT(p.Predicted, 2.5 * p.Measured) << "h " << h;
    EXPECT_GT(p.Predicted, 0.5 * p.Measured) << "h " << h;
  }
}

TEST(OffPlaneSpectrum, ConeBeamTruncationRefinesWhereItsFramesDisagree)
{
  // A plate one slice thick (voxels 1 x 1 x 3.6, a CT's table) below a smooth blob, seen along
  // (1, 1, 0.25) by a cone beam from 1.6 volume widths: the 2 x 2 rule's frames differ by more
  // than TruncationRefineRatio (a loss that changes within a few degrees of the rays' direction),
  // so the truncation is the 4 x 4 rule's RMS; the rules integrate the moments of a normal
  // distribution (1, 3, 15 for x^2, x^4, x^6: the 4-point rule exactly, the 2-point to x^2). On the
  // chest CT's oblique view the refinement brings levels 1-2 from 2.1x to 0.9-1.1x of the measured
  // error (docs/benchmark.md); along (0, 1, 0) the frames agree and the 2 x 2 rule stands.
  const std::size_t nx = 48, ny = 48, nz = 16;
  const std::vector<float> v = test::PlateBelowBlob(nx, ny, nz);
  const Scene s = Pyramid(v, { { nx, ny, nz } }, glm::dvec3(1.0, 1.0, 3.6));
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  auto rule = [&](const Screen& sc, int j, int nodes, double& ratio) {
    double sum = 0, weight = 0, lo = 1e300, hi = 0;
    const auto frames = model.RayFrames(sc, nodes);
    EXPECT_EQ(frames.size(), static_cast<std::size_t>(nodes * nodes));
    for (const auto& w : frames)
    {
      const double t = model.Truncation(j, w.second);
      sum += w.first * t * t;
      weight += w.first;
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    EXPECT_NEAR(weight, 1.0, 1e-12);
    ratio = hi / lo;
    return std::sqrt(sum);
  };
  for (const glm::dvec3& t : { glm::dvec3(1, 1, 0.25), glm::dvec3(0, 1, 0) })
  {
    const ScreenFrame f = FrameFromDirectionUp(glm::normalize(t), glm::dvec3(0, 0, 1));
    const Screen sc = test::ConeBeam(glm::dvec3(23.5, 23.5, 3.6 * 7.0), f, 1.6 * 57.6, 30.0, 160);
    double r2 = 1, r4 = 1;
    const double t2 = rule(sc, 1, 2, r2), t4 = rule(sc, 1, 4, r4);
    std::printf("(%g, %g, %g): 2 x 2 rule %.4e (frames differ %.2fx), 4 x 4 rule %.4e, Truncation %.4e\n", t.x, t.y,
      t.z, t2, r2, t4, model.Truncation(1, sc));
    if (t.z != 0)
    {
      ASSERT_GT(r2, ErrorModel::TruncationRefineRatio) << "the scene no longer needs the finer rule";
      EXPECT_NEAR(model.Truncation(1, sc), t4, 1e-12 * t4);
    }
    else
    {
      ASSERT_LT(r2, ErrorModel::TruncationRefineRatio);
      EXPECT_NEAR(model.Truncation(1, sc), t2, 1e-12 * t2);
    }
  }
  // The rules' nodes as offsets of the energy's spread: the moments of a normal distribution.
  const ScreenFrame f = FrameFromDirectionUp(glm::dvec3(0, 1, 0), glm::dvec3(0, 0, 1));
  Screen far = test::ConeBeam(glm::dvec3(23.5, 23.5, 3.6 * 7.0), f, 1e6, 1e-3, 16); // nearly parallel rays
  for (int nodes : { 2, 4 })
  {
    const auto frames = model.RayFrames(far, nodes);
    // The angle of each frame's ray from the central one, in units of the smallest non-zero one.
    std::vector<double> x;
    for (const auto& w : frames)
      x.push_back(glm::dot(w.second.Direction - f.Direction, f.X));
    double unit = 1e300;
    for (double a : x)
      if (std::fabs(a) > 1e-300)
        unit = std::min(unit, std::fabs(a));
    double m[4] = { 0, 0, 0, 0 };
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
      const double u = x[k] / unit * (nodes == 4 ? 0.7419637843027259 : 1.0);
      for (int p = 0; p < 4; ++p)
        m[p] += frames[k].first * std::pow(u, 2 * p);
    }
    EXPECT_NEAR(m[0], 1.0, 1e-9) << nodes;
    EXPECT_NEAR(m[1], 1.0, 1e-6) << nodes;
    if (nodes == 4)
    {
      EXPECT_NEAR(m[2], 3.0, 1e-5);
      EXPECT_NEAR(m[3], 15.0, 1e-4);
    }
  }
}

TEST(OffPlaneSpectrum, TruncationOfAnObliqueViewReadsThePlanesHighBand)
{
  // Smoothed noise as a chest CT's box holds it: smooth across the slices' planes (sigma 2.1
  // voxels), nearly white along z (0.6 voxels of 2.5), 72 x 72 x 24 (above 64^3: no exact 3D
  // spectrum). Seen along (1, 1, 0.3), level 1 loses the slices' high band, which the radial average
  // of the three planes' spectra shares out over every direction (measured 0.36x of the rendered
  // truncation on the CT's box); the plane tables keep it where it lies.
  const pyramid::Dims n{ { 72, 72, 24 } };
  const Scene s = Pyramid(SmoothedNoise(n, glm::dvec3(2.1, 2.1, 0.6), 15), n, glm::dvec3(1.0, 1.0, 2.5));
  ErrorModel model;
  model.Build(s.Views, s.Geometry, 3);
  const ScreenFrame f = FrameFromDirectionUp(glm::normalize(glm::dvec3(1, 1, 0.3)), glm::dvec3(0, 0, 1));
  const Screen sc = SplatRenderer::FitScreen(s.Geometry, s.Views[0].Size, f, 200, 200);
  SplatRenderer r;
  RenderOptions ref, opt;
  ref.Step = 0.25;
  ref.SkipFraction = opt.SkipFraction = 0;
  ref.Parallel = opt.Parallel = test::Threads(2);
  const RenderResult r0 = r.Render(s.Views[0], 0, s.Geometry, sc, ref);
  const double measured = RelL2(r.Render(s.Views[1], 1, s.Geometry, sc, opt).Image, r0.Image);
  const double predicted = model.Predict(1, sc, 3, 1.0);
  std::printf("level 1 h 1: measured %.3e, model %.3e (%.2f), its truncation %.3e\n", measured, predicted,
    predicted / measured, model.Truncation(1, sc));
  EXPECT_LT(predicted, 1.8 * measured);
  EXPECT_GT(predicted, 0.6 * measured);
}
