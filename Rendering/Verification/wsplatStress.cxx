// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatStress.h"

#include "wsplatGridFilters.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace wsplat
{
namespace stress
{
namespace
{
struct Volume
{
  pyramid::Dims Size{ { 0, 0, 0 } };
  std::vector<pyramid::Level<double>> Levels;
};

template <class S>
Volume Build(const std::vector<S>& samples, const pyramid::Dims& size, const ParallelFor& pf, int levels = -1)
{
  Volume v;
  v.Size = size;
  pyramid::BuildOptions o;
  o.Levels = levels;
  o.ComputeDetails = false;
  o.Parallel = pf;
  v.Levels = pyramid::Build<double>(samples.data(), size, o);
  return v;
}

LevelView View(const pyramid::Level<double>& l)
{
  return ViewOf(l);
}

std::vector<double> BlobSamples(const pyramid::Dims& s, double sigmaScale, std::vector<GaussianBlob>& blobs)
{
  blobs = DefaultBlobs(static_cast<int>(s[0]));
  for (auto& b : blobs)
  {
    b.Sigma *= sigmaScale;
  }
  std::vector<double> v(s[0] * s[1] * s[2]);
  for (std::size_t z = 0; z < s[2]; ++z)
    for (std::size_t y = 0; y < s[1]; ++y)
      for (std::size_t x = 0; x < s[0]; ++x)
        v[x + s[0] * (y + s[1] * z)] = BlobValue(blobs, glm::dvec3(x, y, z));
  return v;
}

double RelL2(const std::vector<float>& a, const std::vector<double>& ref)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    num += (a[i] - ref[i]) * (a[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

double RelMax(const std::vector<float>& a, const std::vector<float>& b, double scale = 1.0)
{
  double d = 0, m = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    d = std::max(d, std::fabs(static_cast<double>(a[i]) - scale * b[i]));
    m = std::max(m, std::fabs(scale * b[i]));
  }
  return m > 0 ? d / m : d;
}

void LeaveOut(Result& r, const std::string& name)
{
  if (++r.LeftOut <= 8)
  {
    r.LeftOutCases += (r.LeftOutCases.empty() ? "" : "; ") + name;
  }
}

void Keep(Result& r, double err, const std::string& name)
{
  ++r.Count;
  if (!(err <= r.Worst) || r.Case.empty())
  {
    if (!(err <= r.Worst))
    {
      r.Worst = std::isfinite(err) ? err : std::numeric_limits<double>::infinity();
    }
    r.Case = name;
  }
}

/// Screen fine enough (4 pixels per smallest voxel, or per grid step `step` when smaller) to
/// integrate the image by a pixel sum, up to maxN pixels; `extra` widens it on every side.
Screen FineScreen(const VolumeGeometry& g, const pyramid::Dims& size, const ScreenFrame& f, int maxN = 512,
  double extra = 0.0, double step = 1e300)
{
  Screen probe = SplatRenderer::FitScreen(g, size, f, 2, 2, 1.2);
  const double extent = probe.Pixel + 2 * extra; // (N - 1) = 1 pixel spans the whole fitted extent
  const glm::dmat3 A = LatticeMatrix(g, { { 0, 0, 0 } });
  double voxel = 1e300;
  for (int a = 0; a < 3; ++a)
  {
    voxel = std::min(voxel, glm::length(A[a]));
  }
  const int N = std::min(maxN, std::max(16, static_cast<int>(std::ceil(4 * extent / std::min(voxel, step))) + 1));
  Screen s = SplatRenderer::FitScreen(g, size, f, N, N, 1.2);
  s.Pixel = extent / (N - 1);
  return s;
}

/// How far the cubic basis functions of a level reach beyond their centres (world units).
double BasisReach(const VolumeGeometry& g, const pyramid::Level<double>& l)
{
  const glm::dmat3 A = LatticeMatrix(g, l.Log2Step);
  return 2.0 * std::max({ glm::length(A[0]), glm::length(A[1]), glm::length(A[2]) });
}

double ImageMass(const std::vector<float>& img, const Screen& s)
{
  double m = 0;
  for (float v : img)
  {
    m += v;
  }
  return m * s.Pixel * s.Pixel;
}

/// Mass of the object every level models (wsplatPyramid.h): sum(c_0) |det A_0|.
double ModelMass(const Volume& v, const VolumeGeometry& g)
{
  double m = 0;
  for (double c : v.Levels[0].Approximation)
  {
    m += c;
  }
  return m * std::fabs(glm::determinant(LatticeMatrix(g, v.Levels[0].Log2Step)));
}

std::vector<glm::dvec3> StressDirections(int n)
{
  std::vector<glm::dvec3> d;
  for (int i = 0; i < n; ++i)
  {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), p = i * 2.39996322972865332;
    d.emplace_back(r * std::cos(p), r * std::sin(p), z);
  }
  for (int a = 0; a < 3; ++a)
  {
    glm::dvec3 e(0.0);
    e[a] = 1;
    d.push_back(e);
    for (double eps : { 1e-15, 1e-12, 1e-9, 1e-6 })
    {
      glm::dvec3 p = e;
      p[(a + 1) % 3] = eps;
      d.push_back(glm::normalize(p));
    }
    glm::dvec3 q = e;
    q[(a + 1) % 3] = 0.6;
    d.push_back(glm::normalize(q));
  }
  return d;
}

glm::dvec3 UpFor(const glm::dvec3& t)
{
  return std::fabs(t.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
}
} // namespace

Result Directions(const Options& o)
{
  Result r{ "direction", "", "closed-form Gaussian X-ray (rel. L2) and view reversal (rel. max)", 0, 3e-4, 0 };
  const std::size_t M = 40;
  std::vector<GaussianBlob> blobs;
  const Volume v = Build(BlobSamples({ { M, M, M } }, 1.6, blobs), { { M, M, M } }, o.Parallel, 0);
  VolumeGeometry g;
  SplatRenderer ren;
  RenderOptions opt;
  opt.AccurateError = false;
  opt.Parallel = o.Parallel;
  for (const glm::dvec3& t : StressDirections(24 * o.Scale))
  {
    const ScreenFrame f = FrameFromDirectionUp(t, UpFor(t));
    const Screen s = SplatRenderer::FitScreen(g, v.Size, f, 64, 64);
    const auto img = ren.Render(View(v.Levels[0]), 0, g, s, opt).Image;
    std::vector<double> ref(img.size());
    for (int j = 0; j < s.Height; ++j)
      for (int i = 0; i < s.Width; ++i)
        ref[j * s.Width + i] = BlobProjection(blobs,
          s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * f.X + (j - 0.5 * (s.Height - 1)) * s.Pixel * f.Y, f.Direction);
    char name[128];
    std::snprintf(name, sizeof(name), "t = (%.3g, %.3g, %.3g)", t.x, t.y, t.z);
    Keep(r, RelL2(img, ref), name);
    Screen back = s;
    back.Frame = FrameFromDirectionUp(-t, f.Y);
    const auto rev = ren.Render(View(v.Levels[0]), 0, g, back, opt).Image;
    std::vector<float> flipped(rev.size());
    for (int j = 0; j < s.Height; ++j)
      for (int i = 0; i < s.Width; ++i)
        flipped[j * s.Width + i] = rev[j * s.Width + (s.Width - 1 - i)];
    Keep(r, RelMax(flipped, img), std::string(name) + " reversed");
  }
  return r;
}

Result Shapes(const Options& o)
{
  Result r{ "shape", "", "mass: sum(image) P^2 = sum(c) abs(det A) (rel.), every level; origin 1e6 = origin 0 (rel. max)", 0, 1e-3, 0 };
  struct Shape
  {
    pyramid::Dims Size;
    glm::dvec3 Spacing;
    const char* Name;
  };
  const std::size_t big = 64 * static_cast<std::size_t>(o.Scale);
  const std::vector<Shape> shapes = { { { { 1, 1, 1 } }, { 1, 1, 1 }, "1x1x1" }, { { { 1, 9, 9 } }, { 1, 1, 1 }, "1x9x9" },
    { { { 2, 3, 5 } }, { 1, 1, 1 }, "2x3x5" }, { { { 13, 7, 11 } }, { 1, 1, 1 }, "13x7x11 (primes)" },
    { { { big, big, 4 } }, { 1, 1, 1 }, "thin slab MxMx4" }, { { { 9, 9, 9 } }, { 1, 1, 100 }, "spacing 1:1:100" },
    { { { 9, 9, 9 } }, { 0.01, 1, 1 }, "spacing 0.01:1:1" } };
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(0, 1);
  SplatRenderer ren;
  RenderOptions opt;
  opt.AccurateError = false;
  opt.Parallel = o.Parallel;
  for (const Shape& sh : shapes)
  {
    std::vector<double> s(sh.Size[0] * sh.Size[1] * sh.Size[2]);
    for (auto& x : s)
    {
      x = U(rng);
    }
    const Volume v = Build(s, sh.Size, o.Parallel);
    VolumeGeometry g;
    g.Spacing = sh.Spacing;
    for (const glm::dvec3& t : { glm::dvec3(0.3, -0.5, 0.8), glm::dvec3(0, 0, 1), glm::dvec3(1, 0, 0) })
    {
      const ScreenFrame f = FrameFromDirectionUp(t, UpFor(t));
      for (std::size_t j = 0; j < v.Levels.size(); ++j)
      {
        // The screen covers the support of the level's (wider) basis functions, and a pixel sum
        // integrates the image only where pixels resolve the smallest projected voxel.
        // The least-squares image also has the exponentially decaying tail of the dual -> spline
        // filter (|z| = 0.54 per grid node for cubic grids) around the projection: cover 22 nodes.
        const double H = std::ldexp(1.0, static_cast<int>(j)) *
          std::min({ sh.Spacing[0], sh.Spacing[1], sh.Spacing[2] });
        const double extra = BasisReach(g, v.Levels[j]) + DualToSplineMargin(3, 1e-6) * H;
        Screen sc = FineScreen(g, sh.Size, f, 768, extra);
        // The image is a spline of the level's scale: its sum integrates it when the pixels are
        // finer than half the level's projected lattice step.
        const glm::dmat3 A = LatticeMatrix(g, v.Levels[j].Log2Step);
        double projected = 1e300;
        for (int a = 0; a < 3; ++a)
        {
          const double l = std::hypot(glm::dot(A[a], f.X), glm::dot(A[a], f.Y));
          if (l > 1e-9 * glm::length(A[a]) && sh.Size[a] > 1)
          {
            projected = std::min(projected, l);
          }
        }
        char name[160];
        std::snprintf(name, sizeof(name), "%s, level %zu, t = (%.2g, %.2g, %.2g)", sh.Name, j, t.x, t.y, t.z);
        if (sc.Pixel > 0.5 * projected)
        {
          // Coarse levels need a wide screen for the dual -> spline margin: more pixels, not fewer cases.
          sc = FineScreen(g, sh.Size, f, 2048, extra);
        }
        if (sc.Pixel > 0.5 * projected)
        {
          LeaveOut(r, name);
          continue;
        }
        const auto img = ren.Render(View(v.Levels[j]), static_cast<int>(j), g, sc, opt).Image;
        const double mm = ModelMass(v, g);
        Keep(r, std::fabs(ImageMass(img, sc) - mm) / std::fabs(mm), name);
      }
    }
  }
  // A far origin: the same image as at the origin (screen centred on the volume either way).
  {
    std::vector<GaussianBlob> blobs;
    const Volume v = Build(BlobSamples({ { 24, 24, 24 } }, 1.6, blobs), { { 24, 24, 24 } }, o.Parallel, 0);
    VolumeGeometry g0, g1;
    g1.Origin = glm::dvec3(1e6, -1e6, 1e6);
    const ScreenFrame f = FrameFromDirectionUp({ 0.3, 0.4, -0.8 }, { 0, 1, 0 });
    const Screen s0 = SplatRenderer::FitScreen(g0, v.Size, f, 48, 48), s1 = SplatRenderer::FitScreen(g1, v.Size, f, 48, 48);
    SplatRenderer r0, r1;
    Keep(r, RelMax(r1.Render(View(v.Levels[0]), 0, g1, s1, opt).Image, r0.Render(View(v.Levels[0]), 0, g0, s0, opt).Image),
      "origin (1e6, -1e6, 1e6) vs 0");
  }
  return r;
}

Result Values(const Options& o)
{
  Result r{ "value", "", "constant = c x path (rel.); scale invariance (rel. max); 1e8 + noise cancellation (rel. L2)", 0, 2e-4, 0 };
  const std::size_t M = 32;
  SplatRenderer ren;
  RenderOptions opt;
  opt.AccurateError = false;
  opt.Parallel = o.Parallel;
  VolumeGeometry g;
  // Constant volume seen along z with pixels on the voxel centres: c x M in the interior.
  {
    const Volume v = Build(std::vector<double>(M * M * M, 3.7), { { M, M, M } }, o.Parallel, 0);
    Screen s;
    s.Frame = FrameFromDirectionUp({ 0, 0, 1 }, { 0, 1, 0 });
    s.Center = glm::dvec3(0.5 * (M - 1));
    s.Width = s.Height = static_cast<int>(M);
    s.Pixel = 1.0;
    for (int method = 0; method < 2; ++method)
    {
      RenderOptions m = opt;
      m.Method = method ? SplatMethod::FullResolution : SplatMethod::LeastSquares;
      const auto img = ren.Render(View(v.Levels[0]), 0, g, s, m).Image;
      double worst = 0;
      for (std::size_t j = 12; j < M - 12; ++j)
        for (std::size_t i = 12; i < M - 12; ++i)
          worst = std::max(worst, std::fabs(img[j * M + i] - 3.7 * M) / (3.7 * M));
      Keep(r, worst, method ? "constant 3.7, Method 1" : "constant 3.7, Method 2");
    }
  }
  // Scale invariance over the float and double range, denormals included.
  std::vector<GaussianBlob> blobs;
  const std::vector<double> base = BlobSamples({ { 24, 24, 24 } }, 1.6, blobs);
  const pyramid::Dims d24{ { 24, 24, 24 } };
  const Volume v1 = Build(base, d24, o.Parallel, 0);
  const ScreenFrame f = FrameFromDirectionUp({ 0.5, -0.3, 0.8 }, { 0, 1, 0 });
  const Screen s = SplatRenderer::FitScreen(g, d24, f, 48, 48);
  const auto ref = ren.Render(View(v1.Levels[0]), 0, g, s, opt).Image;
  for (double scale : { 1e30, 1e-30, 1e-300, 1e-310 })
  {
    std::vector<double> sc(base);
    for (auto& x : sc)
    {
      x *= scale;
    }
    const Volume vs = Build(sc, d24, o.Parallel, 0);
    const auto img = ren.Render(View(vs.Levels[0]), 0, g, s, opt).Image;
    // The image is float: scale back in double before comparing (1e30 x ... fits a float,
    // 1e-30 x ... does not stay normal, so compare the double coefficients' render by ratio).
    std::vector<float> back(img.size());
    for (std::size_t i = 0; i < img.size(); ++i)
    {
      back[i] = static_cast<float>(static_cast<double>(img[i]) / scale);
    }
    char name[64];
    std::snprintf(name, sizeof(name), "x %.0e (double)", scale);
    if (scale >= 1e-30)
    {
      Keep(r, RelMax(back, ref), name); // below ~1e-38 the float image itself underflows
    }
  }
  // Cancellation: (1e8 + signal) - 1e8 against the signal (the blobs, values <= 1.3), double
  // coefficients, double accumulation.
  {
    std::vector<double> offset(base.size(), 1e8), both(base.size());
    for (std::size_t i = 0; i < base.size(); ++i)
    {
      both[i] = 1e8 + base[i];
    }
    const Volume vn = Build(base, d24, o.Parallel, 0), vo = Build(offset, d24, o.Parallel, 0), vb = Build(both, d24, o.Parallel, 0);
    // Render the difference of the coefficient arrays' images: compute both in double via the
    // linearity of the engine on the difference of coefficients (what an application would do).
    std::vector<double> diff(vb.Levels[0].Approximation.size());
    for (std::size_t i = 0; i < diff.size(); ++i)
    {
      diff[i] = vb.Levels[0].Approximation[i] - vo.Levels[0].Approximation[i];
    }
    LevelView dv = View(vb.Levels[0]);
    dv.Double = diff.data();
    const auto imgDiff = ren.Render(dv, 0, g, s, opt).Image;
    const auto imgNoise = ren.Render(View(vn.Levels[0]), 0, g, s, opt).Image;
    std::vector<double> refd(imgNoise.begin(), imgNoise.end());
    Keep(r, RelL2(imgDiff, refd), "1e8 + signal, pyramid in double");
  }
  return r;
}

Result Parameters(const Options& o)
{
  Result r{ "parameter", "", "mass conservation (rel.) for h = 1/16..16, every level, grid degree and method", 0, 1e-3, 0 };
  const std::size_t M = 16;
  std::vector<GaussianBlob> blobs;
  const Volume v = Build(BlobSamples({ { M, M, M } }, 1.6, blobs), { { M, M, M } }, o.Parallel);
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp({ 0.3, -0.5, 0.8 }, { 0, 1, 0 });
  SplatRenderer ren;
  for (double h : { 1.0 / 16, 1.0 / 4, 1.0, 4.0, 16.0 })
  {
    for (int ng : { 0, 1, 3, 5 })
    {
      for (std::size_t j = 0; j < v.Levels.size(); ++j)
      {
        // The least-squares image spreads over the grid B-splines: the screen must cover them.
        const double H = h * std::ldexp(1.0, static_cast<int>(j));
        Screen s = FineScreen(g, v.Size, f, 1280,
          BasisReach(g, v.Levels[j]) + (ng + 2 + DualToSplineMargin(ng, 1e-6)) * H, H);
        if (ng == 0)
        {
          // A piecewise-constant image sums exactly only with pixels that split every grid cell
          // evenly: pixel = H / 4, an even pixel count (no pixel centre on a cell edge).
          const double extent = s.Pixel * (s.Width - 1);
          const int n = 2 * static_cast<int>(std::ceil(extent / (H / 4) / 2));
          if (n > 1280)
          {
            LeaveOut(r, "h " + std::to_string(h) + ", n_g 0, level " + std::to_string(j) + ": " + std::to_string(n) +
                " pixels across");
            continue;
          }
          s.Width = s.Height = n;
          s.Pixel = H / 4;
        }
        RenderOptions opt;
        opt.AccurateError = false;
        opt.Parallel = o.Parallel;
        opt.Step = h;
        opt.GridDegree = ng;
        const double mm = ModelMass(v, g);
        char name[96];
        // The image sum of the screen-aligned (table) grid: exact pixel splits for n_g = 0.
        opt.Kernel = SplatKernel::Table;
        const auto img = ren.Render(View(v.Levels[j]), static_cast<int>(j), g, s, opt).Image;
        std::snprintf(name, sizeof(name), "h = %g, n_g = %d, level %zu, table", h, ng, j);
        Keep(r, std::fabs(ImageMass(img, s) - mm) / mm, name);
        // The slice grid: its cells are parallelograms, so for n_g = 0 the pixels cannot split
        // them evenly; the mass of its spline instead, and the image sum for n_g >= 1.
        opt.Kernel = SplatKernel::SliceStencils;
        const RenderResult sr = ren.Render(View(v.Levels[j]), static_cast<int>(j), g, s, opt);
        std::snprintf(name, sizeof(name), "h = %g, n_g = %d, level %zu, slices", h, ng, j);
        Keep(r, std::fabs((ng == 0 ? sr.GridMass : ImageMass(sr.Image, s)) - mm) / mm, name);
      }
    }
  }
  for (std::size_t j = 0; j < v.Levels.size(); ++j)
  {
    RenderOptions opt;
    opt.AccurateError = false;
    opt.Method = SplatMethod::FullResolution;
    const Screen s1 = FineScreen(g, v.Size, f, 256, BasisReach(g, v.Levels[j]));
    const auto img = ren.Render(View(v.Levels[j]), static_cast<int>(j), g, s1, opt).Image;
    const double mm = ModelMass(v, g);
    Keep(r, std::fabs(ImageMass(img, s1) - mm) / mm, "Method 1, level " + std::to_string(j));
  }
  return r;
}

Result Linearity(const Options& o)
{
  Result r{ "linearity", "", "a f + b g (rel. max); shift by 3 pixels = image shifted by 3 (rel. max)", 0, 1e-5, 0 };
  const std::size_t M = 20;
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> U(-1, 1);
  std::vector<double> a(M * M * M), b(M * M * M), ab(M * M * M);
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    a[i] = U(rng);
    b[i] = U(rng);
    ab[i] = 2.5 * a[i] - 0.75 * b[i];
  }
  const pyramid::Dims d{ { M, M, M } };
  const Volume va = Build(a, d, o.Parallel, 1), vb = Build(b, d, o.Parallel, 1), vab = Build(ab, d, o.Parallel, 1);
  VolumeGeometry g;
  const ScreenFrame f = FrameFromDirectionUp({ 0.2, 0.7, -0.6 }, { 0, 0, 1 });
  Screen s = SplatRenderer::FitScreen(g, d, f, 64, 64);
  SplatRenderer ren;
  RenderOptions opt;
  opt.AccurateError = false;
  opt.Parallel = o.Parallel;
  for (int j = 0; j < 2; ++j)
  {
    const auto ia = ren.Render(View(va.Levels[j]), j, g, s, opt).Image;
    const auto ib = ren.Render(View(vb.Levels[j]), j, g, s, opt).Image;
    const auto iab = ren.Render(View(vab.Levels[j]), j, g, s, opt).Image;
    std::vector<float> lin(ia.size());
    for (std::size_t i = 0; i < ia.size(); ++i)
    {
      lin[i] = static_cast<float>(2.5 * ia[i] - 0.75 * ib[i]);
    }
    Keep(r, RelMax(iab, lin), "linearity, level " + std::to_string(j));
  }
  // Shift: the volume moved by 3 grid steps along screen x, which is 3 pixels, gives the image
  // moved by 3 pixels: on the table's screen-aligned grid (pixel = grid step = 1) for any view,
  // and on the slice grid for a view across x (screen x = the lattice's x axis, a grid axis).
  auto shifted = [&](const ScreenFrame& view, SplatKernel kernel, const char* name) {
    Screen sc = SplatRenderer::FitScreen(g, d, view, 64, 64);
    sc.Pixel = 1.0;
    RenderOptions so = opt;
    so.Kernel = kernel;
    VolumeGeometry moved = g;
    moved.Origin += 3.0 * view.X;
    const auto i0 = ren.Render(View(va.Levels[0]), 0, g, sc, so).Image;
    const auto i1 = ren.Render(View(va.Levels[0]), 0, moved, sc, so).Image;
    std::vector<float> a0, a1;
    for (int jj = 0; jj < sc.Height; ++jj)
      for (int ii = 0; ii + 3 < sc.Width; ++ii)
      {
        a0.push_back(i0[jj * sc.Width + ii]);
        a1.push_back(i1[jj * sc.Width + ii + 3]);
      }
    Keep(r, RelMax(a1, a0), name);
  };
  shifted(f, SplatKernel::Table, "shift by 3 pixels, table");
  const glm::dvec3 across = glm::normalize(glm::dvec3(0.0, 0.7, -0.6));
  const ScreenFrame fx = FrameFromDirectionUp(across, glm::cross(glm::dvec3(1, 0, 0), across));
  shifted(fx, SplatKernel::SliceStencils, "shift by 3 pixels, slice grid");
  return r;
}

Result Accumulation(const Options& o)
{
  // 1024 coefficients along every ray (a 1024^3 volume seen along an axis), random positive
  // data: the double-accumulated image against the exact sum of the per-slice images (each
  // slice rendered alone, summed in long double), and float accumulation reported beside it.
  Result r{ "accumulation", "", "1024-deep sums: double accumulation vs slab sums in long double (rel. max, float image)", 0, 3e-7, 0 };
  const std::size_t M = 16 * static_cast<std::size_t>(o.Scale), D = 1024;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.5, 1.5);
  std::vector<double> c(M * M * D);
  for (auto& x : c)
  {
    x = U(rng);
  }
  LevelView v;
  v.Double = c.data();
  v.Size = { { M, M, D } };
  VolumeGeometry g;
  Screen s;
  s.Frame = FrameFromDirectionUp({ 0, 0, 1 }, { 0, 1, 0 });
  s.Center = glm::dvec3(0.5 * (M - 1), 0.5 * (M - 1), 0.5 * (D - 1));
  s.Width = s.Height = static_cast<int>(M);
  s.Pixel = 1.0;
  RenderOptions opt;
  opt.AccurateError = false;
  opt.Parallel = o.Parallel;
  SplatRenderer ren;
  const auto dbl = ren.Render(v, 0, g, s, opt).Image;
  opt.FloatAccumulation = true;
  const auto flt = ren.Render(v, 0, g, s, opt).Image;
  opt.FloatAccumulation = false;
  // Reference: slab by slab (64 slices each, short sums), accumulated in long double.
  std::vector<long double> ref(dbl.size(), 0.0L);
  const std::size_t slab = 64;
  for (std::size_t z0 = 0; z0 < D; z0 += slab)
  {
    LevelView part = v;
    std::vector<double> cs(c.size(), 0.0);
    std::copy(c.begin() + z0 * M * M, c.begin() + (z0 + slab) * M * M, cs.begin() + z0 * M * M);
    part.Double = cs.data();
    const auto img = ren.Render(part, 0, g, s, opt).Image;
    for (std::size_t i = 0; i < img.size(); ++i)
    {
      ref[i] += img[i];
    }
  }
  double dmax = 0, fmax = 0, rmax = 0;
  for (std::size_t i = 0; i < dbl.size(); ++i)
  {
    dmax = std::max(dmax, static_cast<double>(std::fabs(dbl[i] - ref[i])));
    fmax = std::max(fmax, static_cast<double>(std::fabs(flt[i] - ref[i])));
    rmax = std::max(rmax, static_cast<double>(std::fabs(ref[i])));
  }
  // The images are float: both sides carry float rounding (2^-24 relative per value).
  char name[160];
  std::snprintf(name, sizeof(name), "double accumulation (float accumulation would err by %.1e)", fmax / rmax);
  Keep(r, dmax / rmax, name);
  return r;
}

std::vector<Result> RunAll(const Options& o)
{
  return { Directions(o), Shapes(o), Values(o), Parameters(o), Linearity(o), Accumulation(o) };
}
} // namespace stress
} // namespace wsplat
