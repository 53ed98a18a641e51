// SPDX-License-Identifier: BSD-3-Clause
// The error model of perspective (cone-beam) screens: where the X-ray's energy lies, the table grid
// at the magnification there, and the local affine splats' neglected terms (wsplatErrorModel.h).
#include "wsplatErrorModel.h"
#include "wsplatErrorModelSpectra.h"
#include "wsplatBSpline.h"

#include "wsplatPerspective.h"
#include "wsplatPerspectiveSlices.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wsplat
{
using namespace budget;
namespace
{
/// The mean of e(w)^2 over the view's plane weighted by the data's power there (GridErrors' weights);
/// false when the data have no power on the plane.
template <class E>
bool PlaneMeanSquare(const PlaneNodes& plane, const std::vector<double>& R, int degree, E e, double& mean)
{
  double num = 0, den = 0;
  for (const auto& nv : plane.Nodes)
  {
    for (const auto& nu_ : plane.Nodes)
    {
      glm::dvec3 nu;
      const double f = nu_.second * nv.second * Density(plane.Axes, nu_.first, nv.first, degree, R, nu);
      if (!(f > 1e-300))
        continue;
      const double v = e(glm::dvec2(nu_.first, nv.first));
      num += f * v * v;
      den += f;
    }
  }
  mean = den > 0 ? num / den : 0.0;
  return den > 0;
}
} // namespace

double ErrorModel::Predict(int j, const Screen& screen, int ng, double step, const ParallelFor& pf) const
{
  if (!screen.Perspective)
  {
    return this->Predict(j, screen.Frame, ng, step, true);
  }
  // The grid against the least magnified splats where the X-ray's energy lies (h / m): the slice
  // grid's, or the table's; the neglected terms and the floor of the path the renderer takes.
  const PerspectiveTerms p = this->Perspective(j, screen);
  const double t = this->Truncation(j, screen, pf);
  const double g = this->MagnifiedGridErrors(j, screen, ng, { step }, p.Slices, pf)[0];
  const double r = this->PerspectiveResampleErrors(j, screen, ng, { step })[0];
  return std::sqrt(
    t * t + g * g + r * r + p.Neglected * p.Neglected + p.Floor * p.Floor + RoundingFloor * RoundingFloor);
}

std::vector<std::pair<double, ScreenFrame>> ErrorModel::RayFrames(const Screen& screen, int nodes) const
{
  std::vector<std::pair<double, ScreenFrame>> out;
  PerspectiveCamera cam;
  if (!screen.Perspective || this->Sizes.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    out.push_back({ 1.0, screen.Frame });
    return out;
  }
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const glm::dvec3 centre = this->Geometry.Origin + A0 * this->EnergyCentre;
  // The energy's spread along the screen axes (world units; the lattice axes' spreads independent).
  double sx = 0, sy = 0;
  for (int a = 0; a < 3; ++a)
  {
    const glm::dvec3 axis = A0[a] * this->EnergySpread[a];
    sx += glm::dot(axis, screen.Frame.X) * glm::dot(axis, screen.Frame.X);
    sy += glm::dot(axis, screen.Frame.Y) * glm::dot(axis, screen.Frame.Y);
  }
  sx = std::sqrt(sx);
  sy = std::sqrt(sy);
  // The Gauss rule of a normal distribution (probabilists' Gauss-Hermite) per screen axis, as a
  // product: 2 nodes (+-1 spread, weights 1/2) or 4; none through the centre, where structures
  // seen edge-on by the central ray alone would count for the whole screen.
  static const double x2[2] = { -1.0, 1.0 }, w2[2] = { 0.5, 0.5 };
  static const double x4[4] = { -2.3344142183389773, -0.7419637843027259, 0.7419637843027259, 2.3344142183389773 };
  static const double w4[4] = { 0.0458758547680685, 0.4541241452319315, 0.4541241452319315, 0.0458758547680685 };
  const int n = nodes == 4 ? 4 : 2;
  const double* x = n == 4 ? x4 : x2;
  const double* w = n == 4 ? w4 : w2;
  std::vector<std::pair<double, glm::dvec3>> offsets;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      offsets.push_back({ w[a] * w[b], x[a] * sx * screen.Frame.X + x[b] * sy * screen.Frame.Y });
  for (std::size_t k = 0; k < offsets.size(); ++k)
  {
    const glm::dvec3 d = centre + offsets[k].second - screen.Camera;
    if (!(glm::length(d) > 0) || !(glm::dot(d, screen.Frame.Direction) > 0))
      continue;
    ScreenFrame f;
    f.Direction = glm::normalize(d);
    f.Y = glm::normalize(screen.Frame.Y - glm::dot(screen.Frame.Y, f.Direction) * f.Direction);
    f.X = glm::cross(f.Direction, f.Y);
    out.push_back({ offsets[k].first, f });
  }
  double total = 0;
  for (const auto& w : out)
    total += w.first;
  for (auto& w : out)
    w.first /= total;
  if (out.empty())
    out.push_back({ 1.0, screen.Frame });
  return out;
}

double ErrorModel::Truncation(int j, const Screen& screen, const ParallelFor& pf) const
{
  if (!screen.Perspective)
    return this->Truncation(j, screen.Frame);
  // The 2 x 2 rule, and the 4 x 4 one where its frames disagree by more than 1.5x: the loss of a
  // structure seen edge-on falls within a degree or two of it, which four frames can straddle.
  auto rms = [&](int nodes, double* spreadRatio) {
    const auto frames = this->RayFrames(screen, nodes);
    std::vector<double> t(frames.size());
    RunParallel(pf, frames.size(), [&](std::size_t b, std::size_t e) {
      for (std::size_t k = b; k < e; ++k)
        t[k] = this->Truncation(j, frames[k].second);
    });
    double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (std::size_t k = 0; k < frames.size(); ++k)
    {
      sum += frames[k].first * t[k] * t[k];
      lo = std::min(lo, t[k]);
      hi = std::max(hi, t[k]);
    }
    if (spreadRatio)
      *spreadRatio = lo > 0 ? hi / lo : (hi > 0 ? std::numeric_limits<double>::infinity() : 1.0);
    return std::sqrt(sum);
  };
  double ratio = 1;
  const double coarse = rms(2, &ratio);
  return ratio > TruncationRefineRatio ? rms(4, nullptr) : coarse;
}

std::vector<double> ErrorModel::PerspectiveGridErrors(int j, const Screen& screen, int ng, const std::vector<double>& steps,
  bool sliceGrid, const ParallelFor& pf) const
{
  if (!screen.Perspective)
    return this->GridErrors(j, screen.Frame, ng, steps, sliceGrid, false);
  const auto frames = this->RayFrames(screen);
  std::vector<std::vector<double>> g(frames.size());
  RunParallel(pf, frames.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t k = b; k < e; ++k)
      g[k] = this->GridErrors(j, frames[k].second, ng, steps, sliceGrid, true);
  });
  std::vector<double> sum(steps.size(), 0.0);
  for (std::size_t f = 0; f < frames.size(); ++f)
    for (std::size_t k = 0; k < steps.size(); ++k)
      sum[k] += frames[f].first * g[f][k] * g[f][k];
  for (double& v : sum)
    v = std::sqrt(v);
  return sum;
}

std::vector<double> ErrorModel::PerspectiveResampleErrors(int j, const Screen& screen, int ng,
  const std::vector<double>& steps) const
{
  std::vector<double> out(steps.size(), 0.0);
  PerspectiveSliceGrid grid;
  if (!this->PerspectiveSlices(j, screen, &grid))
  {
    return out;
  }
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const glm::dmat3 toLevel = glm::inverse(A) * A0;
  const int S = grid.SliceAxis, U = grid.Axes[0], V = grid.Axes[1];
  // The magnifications of the splats where the X-ray's energy lies, and its lateral spread in the
  // level's lattice steps.
  double muMin = std::numeric_limits<double>::infinity(), muMax = -muMin;
  for (int k = 0; k < 7; ++k)
  {
    glm::dvec3 at = this->EnergyCentre;
    if (k > 0)
      at[(k - 1) / 2] += ((k & 1) ? 1.5 : -1.5) * this->EnergySpread[(k - 1) / 2];
    const double mu = grid.Magnification((toLevel * at)[S]);
    if (mu > 0 && std::isfinite(mu))
    {
      muMin = std::min(muMin, mu);
      muMax = std::max(muMax, mu);
    }
  }
  const glm::dvec3 spread = glm::abs(toLevel * this->EnergySpread);
  const double lateral = std::sqrt(spread[U] * spread[U] + spread[V] * spread[V]);
  if (!(muMax >= muMin))
  {
    return out;
  }
  // The slices' own plane: the view along the slice axis.
  const glm::dvec3 n = glm::normalize(A[S]);
  const glm::dvec3 up = std::fabs(n.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  const ScreenFrame along = FrameFromDirectionUp(n, up);
  // The in-plane error at the magnifications of the splats where the X-ray's energy lies (RMS).
  std::vector<double> scaled = steps;
  const double mG = this->GridMagnification(screen, ng);
  for (double& h : scaled)
    h /= mG;
  const std::vector<double> inPlane = this->GridErrors(j, along, ng, scaled, true, true);
  for (std::size_t k = 0; k < steps.size(); ++k)
  {
    const double drift = std::min(1.0, (muMax - muMin) / steps[k] * lateral);
    out[k] = 0.45 * drift * inPlane[k];
  }
  return out;
}

ErrorModel::PerspectiveTerms ErrorModel::Perspective(int j, const Screen& screen) const
{
  PerspectiveTerms p;
  if (!screen.Perspective)
  {
    return p;
  }
  p.Slices = this->PerspectiveSlices(j, screen);
  p.Neglected = p.Slices ? this->PerspectiveSliceError(j, screen) : this->PerspectiveError(j, screen);
  p.Floor = p.Slices ? PerspectiveRoundingFloor : PerspectiveTableFloor(j);
  return p;
}

bool ErrorModel::PerspectiveSlices(int j, const Screen& screen, PerspectiveSliceGrid* out) const
{
  PerspectiveCamera cam;
  if (!screen.Perspective || this->Sizes.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return false;
  }
  // As SplatRenderer::SetUpPerspectiveSlices: the level's box, the screen's corner rays, h = 1
  // (the slice axis does not depend on h).
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const std::array<std::size_t, 3>& n = this->Sizes.at(j);
  glm::dvec3 lo, hi;
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = static_cast<double>(this->Firsts.at(j)[a]);
    hi[a] = lo[a] + static_cast<double>(n[a]) - 1.0;
  }
  const double su = 0.5 * (screen.Width - 1) * screen.Pixel, sv = 0.5 * (screen.Height - 1) * PixelHeight(screen);
  std::vector<glm::dvec3> corners;
  for (int corner = 0; corner < 4; ++corner)
  {
    corners.push_back(screen.Center + ((corner & 1) ? su : -su) * screen.Frame.X + ((corner & 2) ? sv : -sv) * screen.Frame.Y);
  }
  PerspectiveSliceGrid g;
  const bool ok = MakePerspectiveSliceGrid(A, this->Geometry.Origin, cam, screen.Center, { { 1.0, 1.0, 1.0 } }, lo, hi,
    this->Degree, g, corners);
  if (ok && out)
  {
    *out = g;
  }
  return ok;
}

double ErrorModel::PerspectiveSliceError(int j, const Screen& screen) const
{
  PerspectiveSliceGrid grid;
  if (!this->PerspectiveSlices(j, screen, &grid))
  {
    return 0.0;
  }
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const glm::dmat3 toLevel = glm::inverse(A) * A0;
  const int S = grid.SliceAxis, U = grid.Axes[0], V = grid.Axes[1];
  // Lattice steps of U and V on the screen: the base plane's map to the screen near the centre.
  const glm::dmat2 Q(glm::dvec2(glm::dot(A[U], screen.Frame.X), glm::dot(A[U], screen.Frame.Y)),
    glm::dvec2(glm::dot(A[V], screen.Frame.X), glm::dot(A[V], screen.Frame.Y)));
  const double variance = (this->Degree + 1) / 12.0, k4 = -(this->Degree + 1) / 120.0;
  // The data's power on the view's plane, as the grid term weighs it (directional, faces included).
  const std::vector<std::array<double, 3>> points = this->PlanePoints(j, screen.Frame);
  double total = 0, weightSum = 0;
  // The splats where the X-ray's energy lies: its centre (weight 1/4) and 1.5 spreads to either
  // side along every lattice axis (1/8 each), as EnergySplats.
  for (int k = 0; k < 7; ++k)
  {
    glm::dvec3 at = this->EnergyCentre;
    if (k > 0)
      at[(k - 1) / 2] += ((k & 1) ? 1.5 : -1.5) * this->EnergySpread[(k - 1) / 2];
    const glm::dvec3 q = toLevel * at; // level-j lattice coordinates
    const double dz = q[S] - grid.Camera[S];
    if (!(dz * (grid.BaseDepth - grid.Camera[S]) > 0))
      continue;
    const double mu = grid.Magnification(q[S]);
    const glm::dvec2 s = (glm::dvec2(q[U], q[V]) - grid.CameraUV()) / dz;
    const glm::dvec2 v = Q * (mu * s), v0 = Q * (mu * grid.Slope);
    const glm::dmat2 dC = variance * (glm::outerProduct(v, v) - glm::outerProduct(v0, v0));
    double mean = 0;
    // What eq. (H) leaves: the smear's exact transform against the reference's, beta^(a) / beta^(b),
    // less the renderer's correction to second order with the fourth cumulant (CorrectRayDirections,
    // wsplatPerspectiveSlices.h). The Taylor terms of that order alone put a chest CT's oblique
    // level 0 at 4.3e-4 (measured floor 0.7e-4), this residual at 0.3e-4 (0.84e-4 with the radial
    // spectrum, which put smoothed noise in the same box 28x above its floor).
    auto residual = [&](const glm::dvec2& w) {
      const double c = glm::dot(w, dC * w), a = glm::dot(w, v), b = glm::dot(w, v0);
      const double fb = bspline::FourierTransform(this->Degree, b);
      if (!(std::fabs(fb) > 0.05))
        return 0.0;
      const double ratio = bspline::FourierTransform(this->Degree, a) / fb;
      return ratio - (1.0 - 0.5 * c + 0.125 * c * c + k4 * (a * a * a * a - b * b * b * b) / 24.0);
    };
    bool any = false;
    {
      double num = 0, den = 0;
      for (const auto& pt : points)
      {
        const double e = residual(glm::dvec2(pt[0], pt[1]));
        num += pt[2] * e * e;
        den += pt[2];
      }
      any = den > 0;
      mean = any ? num / den : 0.0;
    }
    if (any)
    {
      const double weight = k == 0 ? 0.25 : 0.125;
      total += weight * mean;
      weightSum += weight;
    }
  }
  return weightSum > 0 ? std::min(1.0, std::sqrt(total / weightSum)) : 0.0;
}

std::vector<std::pair<double, glm::dvec2>> ErrorModel::EnergySplats(const PerspectiveCamera& cam, std::vector<double>& weights) const
{
  // The splats where the X-ray's energy lies: at its centre and 1.5 spreads to either side along
  // every lattice axis (the centre weighted 1/4, the six others 1/8 each).
  std::vector<std::pair<double, glm::dvec2>> local;
  weights.clear();
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  for (int k = 0; k < 7; ++k)
  {
    glm::dvec3 at = this->EnergyCentre;
    if (k > 0)
      at[(k - 1) / 2] += ((k & 1) ? 1.5 : -1.5) * this->EnergySpread[(k - 1) / 2];
    const glm::dvec3 q = cam.CameraCoordinates(this->Geometry.Origin + A0 * at);
    if (q.z > 0)
    {
      local.push_back({ cam.Distance / q.z, glm::dvec2(q.x, q.y) / q.z });
      weights.push_back(k == 0 ? 0.25 : 0.125);
    }
  }
  return local;
}

double ErrorModel::GridMagnification(const Screen& screen, int ng) const
{
  PerspectiveCamera cam;
  if (!screen.Perspective || this->Sizes.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return 1.0;
  }
  std::vector<double> weights;
  const auto splats = this->EnergySplats(cam, weights);
  // The grid's error of a splat falls as (h / m)^(n + 1) in amplitude below the grid's band: the
  // RMS over the splats of G(h / m_k) is G(h / m) at this power mean of the m_k.
  const double p = 2.0 * (std::max(0, ng) + 1);
  double sum = 0, total = 0;
  for (std::size_t k = 0; k < splats.size(); ++k)
  {
    sum += weights[k] * std::pow(splats[k].first, -p);
    total += weights[k];
  }
  return total > 0 && sum > 0 ? std::pow(sum / total, -1.0 / p) : 1.0;
}

std::vector<double> ErrorModel::MagnifiedGridErrors(int j, const Screen& screen, int ng, const std::vector<double>& steps,
  bool sliceGrid, const ParallelFor& pf) const
{
  std::vector<double> scaled = steps;
  const double m = this->GridMagnification(screen, ng);
  for (double& h : scaled)
    h /= m;
  return this->PerspectiveGridErrors(j, screen, ng, scaled, sliceGrid, pf);
}

double ErrorModel::EnergyMagnification(const Screen& screen) const
{
  PerspectiveCamera cam;
  if (!screen.Perspective || this->Sizes.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return 1.0;
  }
  std::vector<double> weights;
  double m = std::numeric_limits<double>::infinity();
  for (const auto& s : this->EnergySplats(cam, weights))
    m = std::min(m, s.first);
  return std::isfinite(m) ? m : 1.0;
}

double ErrorModel::PerspectiveError(int j, const Screen& screen) const
{
  PerspectiveCamera cam;
  if (!screen.Perspective || this->Sizes.empty() || !PerspectiveCamera::Make(screen.Camera, screen.Center, screen.Frame, cam))
  {
    return 0.0;
  }
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const PerspectiveSplats splats(A, this->Degree, cam);
  const glm::dmat2 C0 = splats.Reference();
  std::vector<double> weights;
  const std::vector<std::pair<double, glm::dvec2>> local = this->EnergySplats(cam, weights);
  // Their error in frequency, relative to the splat: the exact splat's transform against the
  // reference's times the heat step, exp(-1/2 w^T dC w + dk4(w) / 24) / (1 - 1/2 w^T dC w) - 1
  // = (w^T dC w)^2 / 8 + dk4(w) / 24 to fourth order, with dC = m^2 C(yhat) - C(0) and the change
  // of the 4th cumulant dk4(w) = (m^4 - 1) k4 sum_a (w . P a_a)^4, k4 = -(n + 1) / 120 that of beta^n;
  // weighted by the data's power on the view's plane as GridErrors weights the grid's error.
  const PlaneNodes plane(A, screen.Frame);
  const std::vector<double>& R = this->Radial.at(j);
  glm::dvec2 P[3];
  for (int a = 0; a < 3; ++a)
    P[a] = glm::dvec2(glm::dot(A[a], screen.Frame.X), glm::dot(A[a], screen.Frame.Y));
  const double k4 = -(this->Degree + 1) / 120.0;
  double total = 0, weightSum = 0;
  for (std::size_t s = 0; s < local.size(); ++s)
  {
    const double m = local[s].first;
    const auto& mk = local[s];
    const glm::dmat2 dC = m * m * splats.Covariance(mk.second) - C0;
    double mean = 0;
    const bool any = PlaneMeanSquare(plane, R, this->Degree, [&](const glm::dvec2& w) {
      const double q = glm::dot(w, dC * w);
      double quartic = 0;
      for (int a = 0; a < 3; ++a)
      {
        const double x = glm::dot(w, P[a]);
        quartic += x * x * x * x;
      }
      return 0.125 * q * q + (m * m * m * m - 1.0) * k4 * quartic / 24.0;
    }, mean);
    if (any)
    {
      total += weights[s] * mean;
      weightSum += weights[s];
    }
  }
  return weightSum > 0 ? std::min(1.0, std::sqrt(total / weightSum)) : 0.0;
}
} // namespace wsplat
