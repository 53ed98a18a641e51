// SPDX-License-Identifier: BSD-3-Clause
// A device's view as the renderer's Screen: isocentre, distances, detector, principal point,
// projection matrices, RTK's circular geometry (wsplatDeviceGeometry.h).
#include "wsplatDeviceGeometry.h"

#include "wsplatMath.h"
#include "wsplatRenderer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace wsplat
{
namespace
{
glm::dvec3 Row(const ProjectionMatrix& P, int r)
{
  return glm::dvec3(P[4 * r], P[4 * r + 1], P[4 * r + 2]);
}

bool Finite(const glm::dvec3& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// 3 x 4 (row major) times 4 x 4 or 3 x 3 times 3 x 4, for the RTK chain.
ProjectionMatrix Times(const double L[3][3], const ProjectionMatrix& P)
{
  ProjectionMatrix out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      out[4 * r + c] = L[r][0] * P[c] + L[r][1] * P[4 + c] + L[r][2] * P[8 + c];
  return out;
}
ProjectionMatrix Times(const ProjectionMatrix& P, const double R[4][4])
{
  ProjectionMatrix out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      out[4 * r + c] = P[4 * r] * R[0][c] + P[4 * r + 1] * R[1][c] + P[4 * r + 2] * R[2][c] + P[4 * r + 3] * R[3][c];
  return out;
}
void Multiply(double A[4][4], const double B[4][4])
{
  double C[4][4];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      C[r][c] = A[r][0] * B[0][c] + A[r][1] * B[1][c] + A[r][2] * B[2][c] + A[r][3] * B[3][c];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      A[r][c] = C[r][c];
}
} // namespace

Screen DeviceScreen(const DeviceView& v, const VolumeGeometry& g, const pyramid::Dims& size)
{
  if (v.Width < 1 || v.Height < 1 || v.Width > 16384 || v.Height > 16384)
  {
    throw std::invalid_argument("size must be in [1, 16384] per axis");
  }
  const Screen fit = SplatRenderer::FitScreen(g, size, v.Frame, v.Width, v.Height);
  if (v.HasProjectionMatrix)
  {
    return ScreenFromProjectionMatrix(v.Matrix, v.Width, v.Height, fit.Center);
  }
  const bool pixels = v.PixelU > 0 || v.PixelV > 0;
  if (pixels && !(v.PixelU > 0 && v.PixelV > 0 && std::isfinite(v.PixelU) && std::isfinite(v.PixelV)))
  {
    throw std::invalid_argument("pixel must be positive and finite");
  }
  if (v.HasIsocenter && !Finite(v.Isocenter))
  {
    throw std::invalid_argument("isocenter must be finite");
  }
  if (!(v.SourceToIsocenter >= 0) || !std::isfinite(v.SourceToIsocenter) || !(v.SourceToDetector >= 0) ||
    !std::isfinite(v.SourceToDetector))
  {
    throw std::invalid_argument("camera_distance and source_to_detector must be positive and finite");
  }
  if (v.SourceToDetector > 0 && !(v.SourceToIsocenter > 0))
  {
    throw std::invalid_argument("source_to_detector needs a cone beam (camera_distance > 0)");
  }
  Screen s = fit;
  s.Center = v.HasIsocenter ? v.Isocenter : fit.Center;
  const glm::dvec3 iso = s.Center;
  if (v.SourceToIsocenter > 0)
  {
    s.Perspective = true;
    s.Camera = iso - v.SourceToIsocenter * v.Frame.Direction;
    if (pixels)
    {
      // The detector's pixel seen at the isocentre's depth: du D / S.
      const double scale = v.SourceToDetector > 0 ? v.SourceToIsocenter / v.SourceToDetector : 1.0;
      s.Pixel = v.PixelU * scale;
      s.Aspect = v.PixelV / v.PixelU;
    }
    else
    {
      if (!(v.ViewAngle > 0 && v.ViewAngle < 170))
      {
        throw std::invalid_argument("view_angle must be in (0, 170) degrees");
      }
      s.Pixel = ConeBeamPixel(v.SourceToIsocenter, v.ViewAngle, v.Height);
      s.Aspect = 1.0;
    }
  }
  else if (pixels)
  {
    s.Pixel = v.PixelU;
    s.Aspect = v.PixelV / v.PixelU;
  }
  if (v.HasPrincipalPoint)
  {
    if (!std::isfinite(v.PrincipalPoint.x) || !std::isfinite(v.PrincipalPoint.y))
    {
      throw std::invalid_argument("principal_point must be finite");
    }
    // The principal ray through the isocentre hits pixel p: the detector's centre pixel is
    // ((W-1)/2 - p) pixels from it.
    s.Center = iso + (0.5 * (v.Width - 1) - v.PrincipalPoint.x) * s.Pixel * s.Frame.X +
      (0.5 * (v.Height - 1) - v.PrincipalPoint.y) * PixelHeight(s) * s.Frame.Y;
  }
  return s;
}

std::array<double, 2> DetectorPixel(const DeviceView& v, const Screen& s)
{
  if (v.HasProjectionMatrix)
  {
    if (v.PixelU > 0 && v.PixelV > 0)
    {
      return { { v.PixelU, v.PixelV } };
    }
    return { { s.Pixel, PixelHeight(s) } };
  }
  const double scale = (v.SourceToDetector > 0 && v.SourceToIsocenter > 0) ? v.SourceToDetector / v.SourceToIsocenter : 1.0;
  return { { s.Pixel * scale, PixelHeight(s) * scale } };
}

Screen ScreenFromProjectionMatrix(const ProjectionMatrix& P, int width, int height, const glm::dvec3& focus)
{
  for (double m : P)
  {
    if (!std::isfinite(m))
    {
      throw std::invalid_argument("projection_matrix must be finite");
    }
  }
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
  {
    throw std::invalid_argument("size must be in [1, 16384] per axis");
  }
  glm::dvec3 m1 = Row(P, 0), m2 = Row(P, 1), m3 = Row(P, 2);
  glm::dvec3 p(P[3], P[7], P[11]);
  // Columns of M^T are the rows m1, m2, m3: M = transpose(glm::dmat3(m1, m2, m3)).
  const glm::dmat3 M = glm::transpose(glm::dmat3(m1, m2, m3));
  const double det = glm::determinant(M);
  const double scale = glm::length(m1) * glm::length(m2) * glm::length(m3);
  if (!(std::fabs(det) > 1e-12 * scale))
  {
    throw std::invalid_argument(glm::length(m3) == 0
        ? "projection_matrix is an affine camera (its third row is 0, 0, 0, w): give a pinhole"
        : "projection_matrix is singular (its left 3 x 3 block has rank < 3)");
  }
  const glm::dvec3 C = -(glm::inverse(M) * p);
  // The front of the camera: the side of the volume's centre (w > 0 there).
  const double wFocus = glm::dot(m3, focus) + p.z;
  if (!(wFocus != 0))
  {
    throw std::invalid_argument("projection_matrix: the volume's centre lies in the source's plane");
  }
  if (wFocus < 0)
  {
    m1 = -m1;
    m2 = -m2;
    m3 = -m3;
  }
  // RQ by Gram-Schmidt from the last row: M / lambda = K R.
  const double lambda = glm::length(m3);
  const glm::dvec3 d = m3 / lambda;
  const double cy = glm::dot(m2, d) / lambda;
  const glm::dvec3 yv = m2 / lambda - cy * d;
  const double fy = glm::length(yv);
  const glm::dvec3 Y = yv / fy;
  const double cx = glm::dot(m1, d) / lambda;
  const double skew = glm::dot(m1, Y) / lambda;
  const glm::dvec3 xv = m1 / lambda - cx * d - skew * Y;
  const double fx = glm::length(xv);
  const glm::dvec3 X = xv / fx;
  // Leaving the skew out moves pixel (i, j) by skew (j - cy) / fx pixels along i.
  const double worstShift = std::fabs(skew) / fx * std::max(std::fabs(cy), std::fabs(height - 1 - cy));
  if (!(worstShift <= 1e-3))
  {
    throw std::invalid_argument("projection_matrix has skewed pixel axes (K[0][1] = " + std::to_string(skew) +
      " moves pixels by up to " + std::to_string(worstShift) + "); only rectangular pixels are supported");
  }
  const double D = glm::dot(focus - C, d);
  Screen s;
  s.Frame.Direction = d;
  s.Frame.X = X;
  s.Frame.Y = Y;
  s.Width = width;
  s.Height = height;
  s.Perspective = true;
  s.Camera = C;
  s.Pixel = D / fx;
  s.Aspect = fx / fy;
  s.Center = C + D * d + (0.5 * (width - 1) - cx) * s.Pixel * X + (0.5 * (height - 1) - cy) * PixelHeight(s) * Y;
  return s;
}

ProjectionMatrix ProjectionMatrixOf(const Screen& s)
{
  const glm::dvec3 X = s.Frame.X, Y = s.Frame.Y, d = s.Frame.Direction;
  const double pu = s.Pixel, pv = PixelHeight(s);
  const double ci = 0.5 * (s.Width - 1), cj = 0.5 * (s.Height - 1);
  ProjectionMatrix P{};
  auto set = [&](int r, const glm::dvec3& m, double w) {
    P[4 * r] = m.x;
    P[4 * r + 1] = m.y;
    P[4 * r + 2] = m.z;
    P[4 * r + 3] = w;
  };
  if (!s.Perspective)
  {
    // i = ci + X . (x - Center) / pu, j = cj + Y . (x - Center) / pv.
    set(0, X / pu, ci - glm::dot(X, s.Center) / pu);
    set(1, Y / pv, cj - glm::dot(Y, s.Center) / pv);
    set(2, glm::dvec3(0.0), 1.0);
    return P;
  }
  const glm::dvec3 r = s.Center - s.Camera;
  const double D = glm::dot(r, d);
  const double fx = D / pu, fy = D / pv;
  // The principal point: the centre pixel minus the centre's offset from the principal ray.
  const double cx = ci - glm::dot(r, X) / pu, cy = cj - glm::dot(r, Y) / pv;
  const glm::dvec3 m1 = fx * X + cx * d, m2 = fy * Y + cy * d, m3 = d;
  set(0, m1, -glm::dot(m1, s.Camera));
  set(1, m2, -glm::dot(m2, s.Camera));
  set(2, m3, -glm::dot(m3, s.Camera));
  return P;
}

glm::dvec2 ProjectPoint(const ProjectionMatrix& P, const glm::dvec3& x)
{
  const double w = glm::dot(Row(P, 2), x) + P[11];
  if (w == 0)
  {
    return glm::dvec2(std::numeric_limits<double>::quiet_NaN());
  }
  return glm::dvec2((glm::dot(Row(P, 0), x) + P[3]) / w, (glm::dot(Row(P, 1), x) + P[7]) / w);
}

ProjectionMatrix RtkProjectionMatrix(const RtkProjection& p)
{
  if (!(p.SourceToDetector != 0) || !std::isfinite(p.SourceToDetector) || !std::isfinite(p.SourceToIsocenter))
  {
    throw std::invalid_argument("RTK geometry: a parallel geometry (SourceToDetectorDistance 0) is not supported");
  }
  const double rad = Pi / 180.0;
  const double g = -p.GantryAngle * rad, o = -p.OutOfPlaneAngle * rad, q = -p.InPlaneAngle * rad;
  // M_R = Rz(-inplane) Rx(-outofplane) Ry(-gantry) (RTK's docs/Geometry.md, ZXY Euler angles).
  double R[4][4] = { { std::cos(q), -std::sin(q), 0, 0 }, { std::sin(q), std::cos(q), 0, 0 }, { 0, 0, 1, 0 },
    { 0, 0, 0, 1 } };
  const double Rx[4][4] = { { 1, 0, 0, 0 }, { 0, std::cos(o), -std::sin(o), 0 }, { 0, std::sin(o), std::cos(o), 0 },
    { 0, 0, 0, 1 } };
  const double Ry[4][4] = { { std::cos(g), 0, std::sin(g), 0 }, { 0, 1, 0, 0 }, { -std::sin(g), 0, std::cos(g), 0 },
    { 0, 0, 0, 1 } };
  Multiply(R, Rx);
  Multiply(R, Ry);
  const double shift[4][4] = { { 1, 0, 0, -p.SourceOffsetX }, { 0, 1, 0, -p.SourceOffsetY }, { 0, 0, 1, 0 },
    { 0, 0, 0, 1 } };
  // T(-sx, -sy) M_R: the source offsets move the rotated frame.
  double TR[4][4];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      TR[r][c] = shift[r][0] * R[0][c] + shift[r][1] * R[1][c] + shift[r][2] * R[2][c] + shift[r][3] * R[3][c];
  const ProjectionMatrix mag = { -p.SourceToDetector, 0, 0, 0, 0, -p.SourceToDetector, 0, 0, 0, 0, 1,
    -p.SourceToIsocenter };
  const double T[3][3] = { { 1, 0, p.SourceOffsetX - p.ProjectionOffsetX },
    { 0, 1, p.SourceOffsetY - p.ProjectionOffsetY }, { 0, 0, 1 } };
  return Times(T, Times(mag, TR));
}

ProjectionMatrix DetectorPixelMatrix(const ProjectionMatrix& physical, double originU, double originV, double du, double dv)
{
  if (!(du > 0) || !(dv > 0) || !std::isfinite(du) || !std::isfinite(dv) || !std::isfinite(originU) ||
    !std::isfinite(originV))
  {
    throw std::invalid_argument("the detector's pixel spacing must be positive and its origin finite");
  }
  const double L[3][3] = { { 1 / du, 0, -originU / du }, { 0, 1 / dv, -originV / dv }, { 0, 0, 1 } };
  return Times(L, physical);
}
} // namespace wsplat
