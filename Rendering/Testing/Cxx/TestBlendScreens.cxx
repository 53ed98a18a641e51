// SPDX-License-Identifier: BSD-3-Clause
// The Additive and AverageIntensity screens (wsplatBlendScreens.h) and the emission they integrate
// (wsplatTransferFunction.h). References: the box's chord in closed form for an axis view, and by
// marching each ray in steps of 1e-3 (a point-in-box and half-space test, no slab algebra) for an
// oblique, clipped and perspective view of a rotated, anisotropic lattice; the gray levels and
// the emission from the formulas VTK's GPU ray caster was measured to follow.
#include "wsplatBlendScreens.h"
#include "wsplatClip.h"
#include "wsplatTransferFunction.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
/// The length of the ray p + t d (t in [t0, t1]) inside the lattice's point box and the half-spaces, by marching.
double MarchedChord(const glm::dvec3& p, const glm::dvec3& d, double t0, double t1, const VolumeGeometry& g,
  const std::array<std::size_t, 3>& size, const std::vector<glm::dvec4>& planes, double dt)
{
  const glm::dmat3 Ainv = glm::inverse(LatticeMatrix(g, { { 0, 0, 0 } }));
  double inside = 0;
  for (double t = t0 + 0.5 * dt; t < t1; t += dt)
  {
    const glm::dvec3 x = p + t * d, k = Ainv * (x - g.Origin);
    bool in = true;
    for (int a = 0; a < 3; ++a)
      in = in && k[a] >= 0 && k[a] <= static_cast<double>(size[a]) - 1;
    for (const glm::dvec4& pl : planes)
      in = in && glm::dot(glm::dvec3(pl), x) + pl.w >= 0;
    inside += in ? dt : 0.0;
  }
  return inside;
}

Screen SmallScreen(const glm::dvec3& direction, const glm::dvec3& up, const glm::dvec3& centre, double pixel)
{
  Screen s;
  s.Frame = FrameFromDirectionUp(direction, up);
  s.Center = centre;
  s.Width = 24;
  s.Height = 20;
  s.Pixel = pixel;
  return s;
}

VolumeGeometry RotatedLattice()
{
  VolumeGeometry g;
  g.Origin = glm::dvec3(3.0, -2.0, 1.0);
  g.Spacing = glm::dvec3(1.0, 0.5, 2.0);
  const double c = std::cos(0.4), s = std::sin(0.4);
  g.Direction = glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
  return g;
}
} // namespace

TEST(BlendScreens, AxisViewChordIsTheBoxLength)
{
  VolumeGeometry g;
  g.Origin = glm::dvec3(3.0, -2.0, 1.0);
  g.Spacing = glm::dvec3(1.0, 0.5, 2.0);
  const std::array<std::size_t, 3> size{ { 11, 21, 31 } }; // box 10 x 10 x 60
  const glm::dvec3 centre = g.Origin + glm::dvec3(5.0, 5.0, 30.0);
  const Screen s = SmallScreen({ 0, 0, 1 }, { 0, 1, 0 }, centre, 0.75);
  const std::vector<float> chords = RayChords(s, g, size, {});
  int inside = 0;
  for (int j = 0; j < s.Height; ++j)
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 q = PixelPoint(s, i, j) - g.Origin;
      const bool in = q.x >= 0 && q.x <= 10 && q.y >= 0 && q.y <= 10;
      inside += in;
      EXPECT_NEAR(chords[j * s.Width + i], in ? 60.0 : 0.0, 1e-4) << i << " " << j;
    }
  EXPECT_GT(inside, 100); // the footprint and its outside are both on the screen
  EXPECT_LT(inside, s.Width * s.Height);
}

TEST(BlendScreens, ObliqueClippedAndPerspectiveChordsMatchMarchedRays)
{
  const VolumeGeometry g = RotatedLattice();
  const std::array<std::size_t, 3> size{ { 9, 17, 7 } };
  const glm::dvec3 centre = g.Origin + LatticeMatrix(g, { { 0, 0, 0 } }) * glm::dvec3(4.0, 8.0, 3.0);
  // A half-space through the centre that keeps about half the box.
  const glm::dvec3 n = glm::normalize(glm::dvec3(0.3, -1.0, 0.5));
  const std::vector<std::vector<glm::dvec4>> clips = { {}, { glm::dvec4(n, -glm::dot(n, centre)) } };
  double worst = 0, longest = 0;
  for (bool perspective : { false, true })
    for (const auto& planes : clips)
    {
      Screen s = SmallScreen(glm::normalize(glm::dvec3(0.6, 0.3, -0.74)), { 0, 0, 1 }, centre, 0.7);
      s.Perspective = perspective;
      s.Camera = centre - 40.0 * s.Frame.Direction;
      const std::vector<float> chords = RayChords(s, g, size, planes);
      for (int j = 0; j < s.Height; j += 3)
        for (int i = 0; i < s.Width; i += 3)
        {
          const glm::dvec3 focal = PixelPoint(s, i, j), d = RayDirection(s, focal);
          const glm::dvec3 p = perspective ? s.Camera : focal - 40.0 * d;
          const double marched = MarchedChord(p, d, 0.0, 80.0, g, size, planes, 1e-3);
          worst = std::max(worst, std::fabs(chords[j * s.Width + i] - marched));
          longest = std::max(longest, marched);
        }
    }
  std::printf("largest chord %.3f, largest difference from the marched rays %.2e\n", longest, worst);
  EXPECT_GT(longest, 5.0);
  EXPECT_LT(worst, 3e-3); // the march's own resolution: one step at each end
}

TEST(BlendScreens, GrayLevelsFollowTheBlendModes)
{
  const std::vector<float> integrals = { 0.5f, 3.0f, 30.0f, -1.0f, 2.0f };
  const std::vector<float> chords = { 2.0f, 4.0f, 10.0f, 5.0f, 0.0f };
  const std::vector<float> additive = EmissionGray(integrals.data(), chords.data(), 5, EmissionBlend::Additive, 10.0);
  const std::vector<float> average = EmissionGray(integrals.data(), chords.data(), 5, EmissionBlend::Average, 10.0);
  const float expectAdd[] = { 0.05f, 0.3f, 1.0f, 0.0f, -1.0f }, expectAvg[] = { 0.25f, 0.75f, 1.0f, 0.0f, -1.0f };
  for (int i = 0; i < 5; ++i)
  {
    EXPECT_NEAR(additive[i], expectAdd[i], 1e-7) << i;
    EXPECT_NEAR(average[i], expectAvg[i], 1e-7) << i;
  }
}

TEST(BlendScreens, EmissionIsOpacityTimesTheNormalisedSample)
{
  // A piecewise-linear opacity with nodes on the table's entries is read back exactly.
  OpacityTable t;
  t.Lo = -1000.0;
  t.Hi = 3000.0;
  t.Values.resize(4001);
  auto opacity = [](double s) { return s < 0 ? 0.0 : s < 1000 ? 0.3 * s / 1000 : s < 2000 ? 0.3 + 0.5 * (s - 1000) / 1000 : 0.8; };
  for (std::size_t k = 0; k < t.Values.size(); ++k)
    t.Values[k] = static_cast<float>(opacity(t.Lo + static_cast<double>(k)));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1500.0, 3500.0);
  std::vector<double> samples(2 * 500);
  for (double& v : samples)
    v = u(rng);
  std::vector<float> e(500);
  BlendEmission(samples.data(), 500, 2, 1, t, -1000.0, 3000.0, e.data()); // the second component of each pair
  for (std::size_t i = 0; i < 500; ++i)
  {
    const double s = samples[2 * i + 1], clamped = std::min(3000.0, std::max(-1000.0, s));
    EXPECT_NEAR(e[i], opacity(clamped) * (s + 1000.0) / 4000.0, 2e-6) << s;
  }
  EXPECT_EQ(NormalisedSample(5.0, 2.0, 2.0), 0.0); // a constant volume
}

TEST(BlendScreens, RaysStopAtTheDepthBuffer)
{
  // Chords stop at each pixel's eye depth (marched rays cut at the same depth), and the X-ray up to
  // a depth is linear between the cumulative images of the planes around it.
  const VolumeGeometry g = RotatedLattice();
  const std::array<std::size_t, 3> size{ { 9, 17, 7 } };
  const glm::dvec3 centre = g.Origin + LatticeMatrix(g, { { 0, 0, 0 } }) * glm::dvec3(4.0, 8.0, 3.0);
  double worst = 0;
  int cut = 0;
  for (bool perspective : { false, true })
  {
    Screen s = SmallScreen(glm::normalize(glm::dvec3(0.6, 0.3, -0.74)), { 0, 0, 1 }, centre, 0.7);
    s.Perspective = perspective;
    s.Camera = centre - 40.0 * s.Frame.Direction;
    double nearest = 0, farthest = 0;
    BoxDepthRange(s, g, size, nearest, farthest);
    std::vector<float> depth(static_cast<std::size_t>(s.Width) * s.Height);
    for (std::size_t p = 0; p < depth.size(); ++p) // a slanted surface through the box, and beyond it
      depth[p] = static_cast<float>(nearest + (farthest - nearest) * (0.15 + 1.0 * (p % s.Width) / s.Width));
    const std::vector<float> chords = RayChords(s, g, size, {}, ParallelFor(), depth.data());
    for (int j = 0; j < s.Height; j += 3)
      for (int i = 0; i < s.Width; i += 2)
      {
        const glm::dvec3 focal = PixelPoint(s, i, j), d = RayDirection(s, focal);
        const glm::dvec3 p = perspective ? s.Camera : focal - 40.0 * d;
        // March only up to the depth: the eye depth along the ray is EyeDepth(p) + t d . Direction.
        const double tDepth = (depth[j * s.Width + i] - EyeDepth(s, p)) / glm::dot(d, s.Frame.Direction);
        const double marched = MarchedChord(p, d, 0.0, std::min(80.0, tDepth), g, size, {}, 1e-3);
        const double whole = MarchedChord(p, d, 0.0, 80.0, g, size, {}, 1e-3);
        cut += marched < whole - 0.1;
        worst = std::max(worst, std::fabs(chords[j * s.Width + i] - marched));
      }
  }
  std::printf("rays cut by the depth: %d, largest difference from the marched rays %.2e\n", cut, worst);
  EXPECT_GT(cut, 20);
  EXPECT_LT(worst, 3e-3);
  // Piecewise-linear in depth between the cumulative images.
  const std::vector<double> depths = { 1.0, 2.0, 4.0 };
  const std::vector<float> c0 = { 0, 0, 0, 0, 0 }, c1 = { 3, 3, 3, 3, 3 }, c2 = { 5, 5, 5, 5, 5 };
  const std::vector<float> z = { 0.5f, 1.5f, 3.0f, 9.0f, 2.0f };
  const std::vector<float> out = DepthLimitedImage(z.data(), 5, depths, { c0.data(), c1.data(), c2.data() });
  const float expect[] = { 0.0f, 1.5f, 4.0f, 5.0f, 3.0f };
  for (int i = 0; i < 5; ++i)
    EXPECT_NEAR(out[i], expect[i], 1e-6) << i;
}

TEST(BlendScreens, SlabsBetweenPlanesAddUpToTheHalfSpace)
{
  // The depth slabs (wsplatClip.h): for basis functions of an oblique, anisotropic lattice, the
  // kept fractions of the slabs between consecutive planes normal to a view add up to the
  // fraction in front of the last plane (the mass between the planes, not their product); a box
  // reported wholly outside holds only basis functions whose kept fraction is 0.
  const VolumeGeometry g = RotatedLattice();
  const glm::dmat3 A = LatticeMatrix(g, { { 0, 0, 0 } });
  const glm::dvec3 t = glm::normalize(glm::dvec3(0.6, 0.3, -0.74));
  const std::vector<double> d = { -1.0, 0.3, 1.1, 2.6, 3.0, 4.4 };
  std::vector<ClipSet> slabs;
  for (std::size_t k = 0; k + 1 < d.size(); ++k)
  {
    std::vector<glm::dvec4> planes;
    if (k > 0)
      planes.emplace_back(t, -d[k]); // t . x >= d_k
    planes.emplace_back(-t, d[k + 1]); // t . x <= d_{k+1}
    slabs.emplace_back(planes, g.Origin, A, 3);
  }
  const ClipSet front({ glm::dvec4(-t, d.back()) }, g.Origin, A, 3);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-4.0, 8.0);
  double worst = 0, straddling = 0;
  for (int i = 0; i < 2000; ++i)
  {
    const double x = u(rng), y = u(rng), z = u(rng);
    double sum = 0;
    int parts = 0;
    for (const ClipSet& s : slabs)
    {
      const double f = s.KeptFraction(x, y, z);
      EXPECT_GE(f, 0.0);
      sum += f;
      parts += f > 1e-9;
    }
    straddling += parts > 1;
    worst = std::max(worst, std::fabs(sum - front.KeptFraction(x, y, z)));
  }
  std::printf("basis functions in more than one slab: %.0f of 2000; largest |sum - front| %.1e\n", straddling, worst);
  EXPECT_GT(straddling, 200);
  EXPECT_LT(worst, 1e-12);
  // BoxOutside against the fractions at the box's points.
  int outside = 0;
  for (int i = 0; i < 300; ++i)
  {
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = u(rng);
      hi[a] = lo[a] + 2.0;
    }
    if (!slabs[2].BoxOutside(lo, hi))
      continue;
    ++outside;
    for (int c = 0; c < 8; ++c)
      EXPECT_EQ(slabs[2].KeptFraction((c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]), 0.0);
  }
  EXPECT_GT(outside, 20);
}
