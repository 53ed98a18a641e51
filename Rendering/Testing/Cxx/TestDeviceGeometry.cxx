// SPDX-License-Identifier: BSD-3-Clause
// The geometry of real devices (wsplatDeviceGeometry.h): isocentre, source-to-detector distance,
// W x H detectors of rectangular pixels, principal points, projection matrices and RTK's circular
// geometry. The references are written out independently of the Screen: each pixel's ray is
// back-projected from a textbook pinhole P = K [R | -R C] built from the device's parameters
// (K = [S/du 0 i0; 0 S/dv j0; 0 0 1]), and the Gaussian blobs' X-ray along it is closed form. RTK's
// matrix is checked against the example matrix printed in RTK's own geometry documentation.
#include "wsplatDeviceGeometry.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <stdexcept>
#include <vector>

using namespace wsplat;

namespace
{
struct Volume
{
  std::vector<pyramid::Level<float>> Levels;
  std::vector<GaussianBlob> Blobs; ///< world units
  VolumeGeometry Geometry;
  pyramid::Dims Size{ { 0, 0, 0 } };
};

/// The default blobs of a 128^3 unit box, sampled on a lattice placed by `g` (world blobs).
Volume MakeVolume(const VolumeGeometry& g, const pyramid::Dims& n, const glm::dvec3& shift)
{
  Volume v;
  v.Geometry = g;
  v.Size = n;
  v.Blobs = DefaultBlobs(128);
  for (GaussianBlob& b : v.Blobs)
    b.Center += shift;
  std::vector<float> s(n[0] * n[1] * n[2]);
  for (std::size_t z = 0; z < n[2]; ++z)
    for (std::size_t y = 0; y < n[1]; ++y)
      for (std::size_t x = 0; x < n[0]; ++x)
      {
        const glm::dvec3 w = g.Origin + g.Direction * (g.Spacing * glm::dvec3(x, y, z));
        s[x + n[0] * (y + n[1] * z)] = static_cast<float>(BlobValue(v.Blobs, w));
      }
  pyramid::BuildOptions o;
  o.Levels = 2;
  v.Levels = pyramid::Build<float>(s.data(), n, o);
  return v;
}

const Volume& UnitVolume()
{
  static const Volume v = MakeVolume(VolumeGeometry(), { { 128, 128, 128 } }, glm::dvec3(0.0));
  return v;
}

/// 128 x 128 x 86 samples of 1 x 1 x 1.5 world units, origin (-40, 25, 7): the same world blobs.
const Volume& AnisotropicVolume()
{
  static const Volume v = [] {
    VolumeGeometry g;
    g.Origin = glm::dvec3(-40, 25, 7);
    g.Spacing = glm::dvec3(1.0, 1.0, 1.5);
    return MakeVolume(g, { { 128, 128, 86 } }, g.Origin);
  }();
  return v;
}

/// A device's parameters, written as a textbook pinhole (independent of DeviceScreen).
struct Device
{
  glm::dvec3 Direction{ 0, 0, 1 }, Up{ 0, 1, 0 };
  glm::dvec3 Isocenter{ 63.5, 63.5, 63.5 };
  double SID = 300, SDD = 300;
  int W = 160, H = 160;
  double Du = 0.5, Dv = 0.5; ///< detector pixels (at SDD)
  glm::dvec2 PP{ 79.5, 79.5 };
};

ProjectionMatrix Textbook(const Device& d)
{
  // R's rows: the detector axes x = t x y, y = up orthogonalised, and t.
  const glm::dvec3 t = glm::normalize(d.Direction);
  const glm::dvec3 y = glm::normalize(d.Up - glm::dot(d.Up, t) * t);
  const glm::dvec3 x = glm::cross(t, y);
  const glm::dvec3 C = d.Isocenter - d.SID * t;
  const double K[3][3] = { { d.SDD / d.Du, 0, d.PP.x }, { 0, d.SDD / d.Dv, d.PP.y }, { 0, 0, 1 } };
  const glm::dvec3 R[3] = { x, y, t };
  ProjectionMatrix P{};
  for (int r = 0; r < 3; ++r)
  {
    glm::dvec3 row(0.0);
    for (int k = 0; k < 3; ++k)
      row += K[r][k] * R[k];
    P[4 * r] = row.x;
    P[4 * r + 1] = row.y;
    P[4 * r + 2] = row.z;
    P[4 * r + 3] = -glm::dot(row, C);
  }
  return P;
}

/// Every parameter off its default: isocentre off the centre, SDD = 1.5 SID, a 320 x 200
/// detector, du != dv, the principal point 40 and -25 pixels off the detector's centre.
Device AllTogether()
{
  Device d;
  d.Direction = glm::dvec3(0.2, -0.3, 0.93);
  d.Isocenter = glm::dvec3(58, 70.5, 61);
  d.SDD = 1.5 * d.SID;
  d.W = 320;
  d.H = 200;
  d.Du = 0.66;
  d.Dv = 0.81;
  d.PP = glm::dvec2(159.5 + 40, 99.5 - 25);
  return d;
}

DeviceView ViewOfDevice(const Device& d, bool isocenter = true)
{
  DeviceView v;
  v.Frame = FrameFromDirectionUp(d.Direction, d.Up);
  v.Width = d.W;
  v.Height = d.H;
  v.PixelU = d.Du;
  v.PixelV = d.Dv;
  v.HasIsocenter = isocenter;
  v.Isocenter = d.Isocenter;
  v.SourceToIsocenter = d.SID;
  v.SourceToDetector = d.SDD;
  v.HasPrincipalPoint = true;
  v.PrincipalPoint = d.PP;
  return v;
}

/// Closed-form X-ray of every pixel of a pinhole: the ray from the source C through M^-1 (i, j, 1).
std::vector<double> ClosedForm(const ProjectionMatrix& P, int W, int H, const std::vector<GaussianBlob>& blobs)
{
  const glm::dmat3 M = glm::transpose(glm::dmat3(glm::dvec3(P[0], P[1], P[2]), glm::dvec3(P[4], P[5], P[6]),
    glm::dvec3(P[8], P[9], P[10])));
  const glm::dmat3 Minv = glm::inverse(M);
  const glm::dvec3 C = -(Minv * glm::dvec3(P[3], P[7], P[11]));
  std::vector<double> r(static_cast<std::size_t>(W) * H);
  for (int j = 0; j < H; ++j)
    for (int i = 0; i < W; ++i)
      r[static_cast<std::size_t>(j) * W + i] = BlobProjection(blobs, C, glm::normalize(Minv * glm::dvec3(i, j, 1)));
  return r;
}

double RelativeL2(const std::vector<float>& img, const std::vector<double>& ref)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
  {
    num += (img[i] - ref[i]) * (img[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  return std::sqrt(num / den);
}

RenderOptions Options()
{
  RenderOptions o;
  o.SkipFraction = 0.0;
  return o;
}

/// Level j of a volume on a screen, against the closed form of P's rays.
double LevelError(const Volume& v, int j, const Screen& s, const ProjectionMatrix& P)
{
  SplatRenderer r;
  const RenderResult res = r.Render(ViewOf(v.Levels[j]), j, v.Geometry, s, Options());
  EXPECT_EQ(res.Width, s.Width);
  EXPECT_EQ(res.Height, s.Height);
  return RelativeL2(res.Image, ClosedForm(P, s.Width, s.Height, v.Blobs));
}
} // namespace

// RTK's ThreeDCircularProjectionGeometry: the first projection of the example XML in RTK's
// docs/Geometry.md (SID 1000, SDD 1536, gantry 271.847..., projection offsets) and its <Matrix>.
TEST(DeviceGeometry, RtkMatrixEqualsRtksDocumentedExample)
{
  RtkProjection p;
  p.SourceToIsocenter = 1000;
  p.SourceToDetector = 1536;
  p.GantryAngle = 271.847274780273;
  p.ProjectionOffsetX = -117.056503295898;
  p.ProjectionOffsetY = -1.01195001602173;
  const ProjectionMatrix rtk = { -166.5093078829, 0, -1531.42837748039, -117056.503295898, -1.01142410874151, -1536,
    0.0326206557691505, -1011.95001602173, -0.999480303105996, 0, 0.0322354417240802, -1000 };
  const ProjectionMatrix ours = RtkProjectionMatrix(p);
  for (int k = 0; k < 12; ++k)
  {
    EXPECT_NEAR(ours[k], rtk[k], 1e-9 * (1 + std::fabs(rtk[k]))) << "entry " << k;
  }
}

// The angles and offsets each move the source and the detector as RTK's drawing says: the source
// is at (sx, sy, SID) of the rotated frame, the detector origin at (px, py, SID - SDD).
TEST(DeviceGeometry, RtkMatrixPlacesSourceAndDetectorOrigin)
{
  RtkProjection p;
  p.SourceToIsocenter = 800;
  p.SourceToDetector = 1200;
  p.GantryAngle = 37;
  p.OutOfPlaneAngle = -8;
  p.InPlaneAngle = 12;
  p.SourceOffsetX = 15;
  p.SourceOffsetY = -6;
  p.ProjectionOffsetX = -40;
  p.ProjectionOffsetY = 22;
  const ProjectionMatrix P = RtkProjectionMatrix(p);
  // The rotated frame's axes in the fixed frame: the rows of M_R = Rz(-q) Rx(-o) Ry(-g).
  const double rad = Pi / 180;
  const double g = -p.GantryAngle * rad, o = -p.OutOfPlaneAngle * rad, q = -p.InPlaneAngle * rad;
  const glm::dmat3 Rz(glm::dvec3(std::cos(q), std::sin(q), 0), glm::dvec3(-std::sin(q), std::cos(q), 0), glm::dvec3(0, 0, 1));
  const glm::dmat3 Rx(glm::dvec3(1, 0, 0), glm::dvec3(0, std::cos(o), std::sin(o)), glm::dvec3(0, -std::sin(o), std::cos(o)));
  const glm::dmat3 Ry(glm::dvec3(std::cos(g), 0, -std::sin(g)), glm::dvec3(0, 1, 0), glm::dvec3(std::sin(g), 0, std::cos(g)));
  const glm::dmat3 MR = Rz * Rx * Ry; // fixed -> rotated coordinates
  const glm::dmat3 back = glm::transpose(MR);
  const glm::dvec3 source = back * glm::dvec3(p.SourceOffsetX, p.SourceOffsetY, p.SourceToIsocenter);
  // The source is P's null vector.
  for (int r = 0; r < 3; ++r)
  {
    const double w = P[4 * r] * source.x + P[4 * r + 1] * source.y + P[4 * r + 2] * source.z + P[4 * r + 3];
    EXPECT_NEAR(w, 0.0, 1e-9 * 1200 * 800);
  }
  // Detector points (px + u, py + v, SID - SDD) of the rotated frame project to (u, v).
  for (double u : { 0.0, 31.0, -17.5 })
    for (double v : { 0.0, -12.0, 44.0 })
    {
      const glm::dvec3 x = back * glm::dvec3(p.ProjectionOffsetX + u, p.ProjectionOffsetY + v, p.SourceToIsocenter - p.SourceToDetector);
      const glm::dvec2 uv = ProjectPoint(P, x);
      EXPECT_NEAR(uv.x, u, 1e-9 * 100);
      EXPECT_NEAR(uv.y, v, 1e-9 * 100);
    }
}

// ProjectionMatrixOf and ScreenFromProjectionMatrix are inverses, and the matrix maps each pixel's
// focal point back to its pixel.
TEST(DeviceGeometry, ProjectionMatrixRoundTrip)
{
  Device d = AllTogether();
  d.Direction = glm::dvec3(0.3, -0.5, 0.81);
  d.Dv = 0.55;
  const ProjectionMatrix P = Textbook(d);
  const Screen s = ScreenFromProjectionMatrix(P, d.W, d.H, glm::dvec3(63.5));
  const ProjectionMatrix Q = ProjectionMatrixOf(s);
  // Equal up to the scale of a homogeneous matrix.
  const double scale = Q[10] != 0 ? P[10] / Q[10] : 1.0;
  for (int k = 0; k < 12; ++k)
  {
    EXPECT_NEAR(scale * Q[k], P[k], 1e-9 * (std::fabs(P[k]) + std::fabs(P[3]) * 1e-3)) << k;
  }
  for (double i : { 0.0, 17.25, 319.0 })
    for (double j : { 0.0, 99.5, 199.0 })
    {
      const glm::dvec2 ij = ProjectPoint(P, PixelPoint(s, i, j));
      EXPECT_NEAR(ij.x, i, 1e-9 * 320);
      EXPECT_NEAR(ij.y, j, 1e-9 * 320);
    }
  // A parallel screen's affine matrix.
  Screen par = s;
  par.Perspective = false;
  const ProjectionMatrix A = ProjectionMatrixOf(par);
  EXPECT_EQ(A[8], 0.0);
  EXPECT_EQ(A[11], 1.0);
  const glm::dvec2 ij = ProjectPoint(A, PixelPoint(par, 12, 150) + 37.0 * par.Frame.Direction);
  EXPECT_NEAR(ij.x, 12, 1e-9 * 320);
  EXPECT_NEAR(ij.y, 150, 1e-9 * 320);
}

// Each device parameter alone and all together, level 0 and level 2, by DeviceScreen from the
// parameters and by ScreenFromProjectionMatrix from the textbook matrix, against the closed form.
TEST(DeviceGeometry, ClosedFormConeBeamsForEveryParameter)
{
  const Volume& V = UnitVolume();
  struct Case
  {
    const char* Name;
    Device D;
  };
  std::vector<Case> cases;
  Device base;
  base.Direction = glm::dvec3(0.2, -0.3, 0.93);
  cases.push_back({ "today's default", base });
  Device iso = base;
  iso.Isocenter = glm::dvec3(58, 70.5, 61);
  cases.push_back({ "isocentre off the centre", iso });
  Device sdd = base;
  sdd.SDD = 1.5 * base.SID;
  sdd.Du = sdd.Dv = 0.75;
  cases.push_back({ "SDD = 1.5 SID", sdd });
  Device rect = base;
  rect.W = 320;
  rect.H = 200;
  rect.PP = glm::dvec2(159.5, 99.5);
  rect.Du = rect.Dv = 0.42;
  cases.push_back({ "320 x 200 detector", rect });
  Device aniso = base;
  aniso.Du = 0.5;
  aniso.Dv = 0.62;
  cases.push_back({ "du != dv", aniso });
  Device pp = base;
  pp.PP = glm::dvec2(79.5 + 40, 79.5 - 25);
  cases.push_back({ "principal point 40, -25 off", pp });
  cases.push_back({ "all together", AllTogether() });
  for (const Case& c : cases)
  {
    const ProjectionMatrix P = Textbook(c.D);
    const Screen fromParameters = DeviceScreen(ViewOfDevice(c.D), V.Geometry, V.Size);
    DeviceView m;
    m.Width = c.D.W;
    m.Height = c.D.H;
    m.HasProjectionMatrix = true;
    m.Matrix = P;
    const Screen fromMatrix = DeviceScreen(m, V.Geometry, V.Size);
    // Negating the matrix is the same camera.
    for (double& e : m.Matrix)
      e = -e;
    const Screen fromNegated = DeviceScreen(m, V.Geometry, V.Size);
    const double e0 = LevelError(V, 0, fromParameters, P), e2 = LevelError(V, 2, fromParameters, P);
    const double m0 = LevelError(V, 0, fromMatrix, P), n0 = LevelError(V, 0, fromNegated, P);
    std::printf("%-28s level 0 %.2e, level 2 %.2e; from the matrix %.2e (negated %.2e)\n", c.Name, e0, e2, m0, n0);
    EXPECT_LT(e0, 3e-5) << c.Name;
    EXPECT_LT(e2, 1e-2) << c.Name;
    EXPECT_LT(m0, 3e-5) << c.Name;
    EXPECT_LT(n0, 3e-5) << c.Name;
  }
}

// The reference can tell: the same screen against a device whose principal point is a tenth of a
// pixel off, whose SDD is 1 % off, or whose du and dv are swapped, is far outside the tolerance.
TEST(DeviceGeometry, ClosedFormSeesSmallGeometryErrors)
{
  const Volume& V = UnitVolume();
  const Device all = AllTogether();
  const Screen s = DeviceScreen(ViewOfDevice(all), V.Geometry, V.Size);
  Device tenth = all;
  tenth.PP.x += 0.1;
  Device sdd = all;
  sdd.SDD *= 1.01;
  Device swapped = all;
  std::swap(swapped.Du, swapped.Dv);
  for (const Device* d : { &tenth, &sdd, &swapped })
  {
    EXPECT_GT(LevelError(V, 0, s, Textbook(*d)), 1e-3);
  }
}

// An anisotropic volume whose origin is not 0, in oblique views: level 0 against the closed form.
TEST(DeviceGeometry, AnisotropicVolumeOffTheOrigin)
{
  const Volume& V = AnisotropicVolume();
  for (const glm::dvec3& t : { glm::dvec3(0.45, 0.85, 0.27), glm::dvec3(-0.6, 0.1, 0.79), glm::dvec3(1, 0, 0) })
  {
    Device d;
    d.Direction = t;
    d.Up = std::fabs(t.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(0, 1, 0);
    d.Isocenter = glm::dvec3(-40 + 66, 25 + 60, 7 + 65);
    d.SID = 400;
    d.SDD = 600;
    d.W = 240;
    d.H = 180;
    d.Du = 0.9;
    d.Dv = 0.8;
    d.PP = glm::dvec2(119.5 - 12, 89.5 + 9);
    const Screen s = DeviceScreen(ViewOfDevice(d), V.Geometry, V.Size);
    const double e0 = LevelError(V, 0, s, Textbook(d));
    std::printf("anisotropic, direction (%.2f, %.2f, %.2f): level 0 %.2e\n", t.x, t.y, t.z, e0);
    EXPECT_LT(e0, 3e-5);
  }
}

// The parallel device: isocentre, W x H, du != dv and principal point without a source.
TEST(DeviceGeometry, ParallelDetector)
{
  const Volume& V = UnitVolume();
  DeviceView v;
  v.Frame = FrameFromDirectionUp(glm::dvec3(0.3, 0.2, 0.93), glm::dvec3(0, 1, 0));
  v.Width = 300;
  v.Height = 180;
  v.PixelU = 0.5;
  v.PixelV = 0.75;
  v.HasIsocenter = true;
  v.Isocenter = glm::dvec3(60, 66, 64);
  v.HasPrincipalPoint = true;
  v.PrincipalPoint = glm::dvec2(149.5 + 30, 89.5 - 20);
  const Screen s = DeviceScreen(v, V.Geometry, V.Size);
  SplatRenderer r;
  const RenderResult res = r.Render(ViewOf(V.Levels[0]), 0, V.Geometry, s, Options());
  // Reference: pixel (i, j) lies (i - pp) du x + (j - pp) dv y from the isocentre, rays along t.
  std::vector<double> ref(static_cast<std::size_t>(v.Width) * v.Height);
  for (int j = 0; j < v.Height; ++j)
    for (int i = 0; i < v.Width; ++i)
      ref[static_cast<std::size_t>(j) * v.Width + i] = BlobProjection(V.Blobs,
        v.Isocenter + (i - v.PrincipalPoint.x) * v.PixelU * v.Frame.X + (j - v.PrincipalPoint.y) * v.PixelV * v.Frame.Y,
        v.Frame.Direction);
  const double e = RelativeL2(res.Image, ref);
  std::printf("parallel 300 x 180, du 0.5, dv 0.75, principal point off: level 0 %.2e\n", e);
  EXPECT_LT(e, 3e-5);
  // The kernel table's screen-aligned grid too.
  RenderOptions table = Options();
  table.Kernel = SplatKernel::Table;
  const RenderResult t = r.Render(ViewOf(V.Levels[0]), 0, V.Geometry, s, table);
  EXPECT_FALSE(t.SliceGrid);
  EXPECT_LT(RelativeL2(t.Image, ref), 2e-4);
  // Method 1 needs square pixels.
  RenderOptions full = Options();
  full.Method = SplatMethod::FullResolution;
  EXPECT_THROW(r.Render(ViewOf(V.Levels[1]), 1, V.Geometry, s, full), std::invalid_argument);
}

// The adjoint on the device's screens: <A x, y> = <x, A^T y> for a random volume and image.
TEST(DeviceGeometry, AdjointIsTheTransposeOnDeviceScreens)
{
  const std::size_t M = 40;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<float> c(M * M * M);
  for (float& x : c)
    x = static_cast<float>(u(rng));
  pyramid::BuildOptions o;
  o.Levels = 0;
  const pyramid::Level<float> level = pyramid::Build<float>(c.data(), { { M, M, M } }, o)[0];
  const std::vector<float>& coefficients = level.Approximation;
  VolumeGeometry g;
  g.Origin = glm::dvec3(-3, 5, 2);
  g.Spacing = glm::dvec3(1.0, 0.9, 1.6);
  Device d;
  d.Direction = glm::dvec3(0.45, 0.85, 0.27);
  d.Up = glm::dvec3(0, 0, 1);
  d.Isocenter = glm::dvec3(17, 24, 33);
  d.SID = 150;
  d.SDD = 225;
  d.W = 64;
  d.H = 40;
  d.Du = 1.5;
  d.Dv = 1.9;
  d.PP = glm::dvec2(31.5 + 6, 19.5 - 4);
  DeviceView parallel = ViewOfDevice(d);
  parallel.SourceToIsocenter = parallel.SourceToDetector = 0;
  parallel.PixelU = 1.1;
  parallel.PixelV = 1.3;
  for (const DeviceView& v : { ViewOfDevice(d), parallel })
  {
    const Screen s = DeviceScreen(v, g, level.Size);
    std::vector<double> y(static_cast<std::size_t>(s.Width) * s.Height);
    for (double& x : y)
      x = u(rng);
    SplatRenderer r;
    const RenderResult fwd = r.Render(ViewOf(level), 0, g, s, Options());
    const std::vector<double> back = r.Adjoint(ViewOf(level), 0, g, s, Options(), y.data());
    double ax = 0, ax2 = 0, y2 = 0, xb = 0;
    for (std::size_t i = 0; i < y.size(); ++i)
    {
      ax += fwd.Image[i] * y[i];
      ax2 += double(fwd.Image[i]) * fwd.Image[i];
      y2 += y[i] * y[i];
    }
    for (std::size_t k = 0; k < coefficients.size(); ++k)
      xb += coefficients[k] * back[k];
    const double rel = std::fabs(ax - xb) / std::sqrt(ax2 * y2);
    std::printf("%s: <Ax, y> - <x, A^T y> = %.1e |Ax| |y|\n", s.Perspective ? "cone beam" : "parallel", rel);
    EXPECT_LT(rel, 1e-6);
  }
}

// Bad matrices and views: clear errors, not a wrong picture.
TEST(DeviceGeometry, RefusesBadGeometry)
{
  const Volume& V = UnitVolume();
  DeviceView m;
  m.Width = 64;
  m.Height = 48;
  m.HasProjectionMatrix = true;
  m.Matrix = { 1, 0, 0, 0, 0, 1, 0, 0, 1, 1, 0, 5 }; // rank 2
  EXPECT_THROW(DeviceScreen(m, V.Geometry, V.Size), std::invalid_argument);
  m.Matrix = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1 }; // affine camera
  EXPECT_THROW(DeviceScreen(m, V.Geometry, V.Size), std::invalid_argument);
  Device d;
  ProjectionMatrix P = Textbook(d);
  m.Matrix = P;
  EXPECT_NO_THROW(DeviceScreen(m, V.Geometry, V.Size));
  // Row 0 plus 6 x row 1: a skew of 6 fy, which moves the last rows by 6 x 24 pixels.
  for (int k = 0; k < 4; ++k)
    m.Matrix[k] = P[k] + 6.0 * P[4 + k];
  EXPECT_THROW(DeviceScreen(m, V.Geometry, V.Size), std::invalid_argument);
  m.Matrix = P;
  m.Matrix[5] = std::nan("");
  EXPECT_THROW(DeviceScreen(m, V.Geometry, V.Size), std::invalid_argument);
  DeviceView v = ViewOfDevice(d);
  v.PixelV = -1;
  EXPECT_THROW(DeviceScreen(v, V.Geometry, V.Size), std::invalid_argument);
  v = ViewOfDevice(d);
  v.SourceToIsocenter = 0; // a detector distance without a source
  EXPECT_THROW(DeviceScreen(v, V.Geometry, V.Size), std::invalid_argument);
  v = ViewOfDevice(d);
  v.Width = 0;
  EXPECT_THROW(DeviceScreen(v, V.Geometry, V.Size), std::invalid_argument);
  // A source inside the volume: the renderer refuses the screen.
  v = ViewOfDevice(d);
  v.SourceToIsocenter = 20;
  v.SourceToDetector = 30;
  const Screen inside = DeviceScreen(v, V.Geometry, V.Size);
  SplatRenderer r;
  EXPECT_THROW(r.Render(ViewOf(V.Levels[0]), 0, V.Geometry, inside, Options()), std::invalid_argument);
  RtkProjection parallel;
  parallel.SourceToIsocenter = 1000;
  EXPECT_THROW(RtkProjectionMatrix(parallel), std::invalid_argument);
}
