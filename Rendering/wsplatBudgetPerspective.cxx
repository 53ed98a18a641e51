// SPDX-License-Identifier: BSD-3-Clause
// The error model of perspective (cone-beam) screens: where the X-ray's energy lies, the table grid
// at the magnification there, and the local affine splats' neglected terms (wsplatBudget.h).
#include "wsplatBudget.h"
#include "wsplatBudgetQuadrature.h"

#include "wsplatPerspective.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wsplat
{
using namespace budget;

double ErrorModel::Predict(int j, const Screen& screen, int ng, double step) const
{
  if (!screen.Perspective)
  {
    return this->Predict(j, screen.Frame, ng, step, true);
  }
  // The table grid against the least magnified splats where the X-ray's energy lies (h / m), the
  // local affine splats' neglected terms and the table's floor.
  const double t = this->Truncation(j, screen.Frame);
  const double g = this->GridError(j, screen.Frame, ng, step / this->EnergyMagnification(screen), false);
  const double p = this->PerspectiveError(j, screen);
  const double table = PerspectiveTableFloor(j);
  return std::sqrt(t * t + g * g + p * p + table * table + RoundingFloor * RoundingFloor);
}

std::vector<std::pair<double, glm::dvec2>> ErrorModel::EnergySplats(const PerspectiveCamera& cam, std::vector<double>& weights) const
{
  // The splats where the X-ray's energy lies: at its centre and 1.5 spreads to either side along
  // every lattice axis (the centre weighted 1/4, the six others 1/8 each).
  std::vector<std::pair<double, glm::dvec2>> local;
  weights.clear();
  const glm::dmat3 A0 = SplatRenderer::LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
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
  const glm::dmat3 A = SplatRenderer::LatticeMatrix(this->Geometry, this->Log2Step.at(j));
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
    double num = 0, den = 0;
    for (const auto& nv : plane.Nodes)
    {
      for (const auto& nu_ : plane.Nodes)
      {
        glm::dvec3 nu;
        const double f = nu_.second * nv.second * Density(plane.Axes, nu_.first, nv.first, this->Degree, R, nu);
        if (!(f > 1e-300))
          continue;
        const glm::dvec2 w(nu_.first, nv.first);
        const double q = glm::dot(w, dC * w);
        double quartic = 0;
        for (int a = 0; a < 3; ++a)
        {
          const double x = glm::dot(w, P[a]);
          quartic += x * x * x * x;
        }
        const double e = 0.125 * q * q + (m * m * m * m - 1.0) * k4 * quartic / 24.0;
        num += f * e * e;
        den += f;
      }
    }
    if (den > 0)
    {
      total += weights[s] * num / den;
      weightSum += weights[s];
    }
  }
  return weightSum > 0 ? std::min(1.0, std::sqrt(total / weightSum)) : 0.0;
}
} // namespace wsplat
