// SPDX-License-Identifier: BSD-3-Clause
// The choice of a frame (wsplatErrorModel.h): the modelled cost of a level and grid step, the one
// decision of level and step from an error budget (ChooseFrame), and the footprint level.
#include "wsplatErrorModel.h"

#include "wsplatPerspective.h"
#include "wsplatSliceGrid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
double ErrorModel::Cost(int j, const Screen& screen, double step) const
{
  const glm::dmat3 A = LatticeMatrix(this->Geometry, this->Log2Step.at(j));
  const glm::dmat3 A0 = LatticeMatrix(this->Geometry, { { 0, 0, 0 } });
  const double sMin = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  const double Hw = step * std::ldexp(1.0, j) * sMin;
  const std::array<std::size_t, 3>& n = this->Sizes.at(j);
  double eu = 0, ev = 0, slices = 0, best = -1;
  for (int i = 0; i < 3; ++i)
  {
    eu += (n[i] + this->Degree + 1.0) * std::fabs(glm::dot(A[i], screen.Frame.X));
    ev += (n[i] + this->Degree + 1.0) * std::fabs(glm::dot(A[i], screen.Frame.Y));
    const double along = std::fabs(glm::dot(glm::normalize(A[i]), screen.Frame.Direction));
    if (along > best)
    {
      best = along;
      slices = static_cast<double>(n[i]);
    }
  }
  eu = std::min(eu, screen.Width * screen.Pixel);
  ev = std::min(ev, screen.Height * PixelHeight(screen));
  const double nodes = (eu / Hw + 12) * (ev / Hw + 12);
  const double coefficients = static_cast<double>(n[0]) * n[1] * n[2];
  const double pixels = static_cast<double>(screen.Width) * screen.Height;
  if (screen.Perspective)
  {
    // Cone beams (measured, docs/budget.md "Cost"): on the perspective slice grid every slice is
    // resampled (1.9x a parallel splat's cost a coefficient, the slices' magnification included) and
    // has its stencil and cross-Gram set up (2.2x), the grid three Gram-type filters (1.5x) and the
    // pixels a projective map (1.15x); grid steps are not snapped (no classes). The table path
    // splats every coefficient with a table kernel: 8x.
    if (this->PerspectiveSlices(j, screen))
      return FrameCost(1.9 * coefficients, 2.2 * slices, step, 1.5 * nodes, 1.15 * pixels, 1);
    return FrameCost(8.0 * coefficients, slices, step, nodes, pixels, 1);
  }
  // Steps P / M with P > 1 split every slice into P^2 classes of coefficients (wsplatSliceGrid.h).
  RationalStep r;
  const int P = SnapStep(step, r) ? r.P : 1;
  return FrameCost(coefficients, slices, step, nodes, pixels, P);
}

double FrameCost(double coefficients, double slices, double step, double nodes, double pixels, int classes)
{
  // Measured (docs/budget.md, "Cost"): 4.7 ns a splat at h >= 1, growing like h^-1.1 below and by
  // 1 + 0.1 (P^2 - 1) for steps P / M; 8 us a slice (the same growth); 14 ns a grid node (Gram
  // filter, display); 6.5 ns a pixel; 0.5 ms set-up.
  const double finer = (step < 1 ? std::pow(1.0 / step, 1.1) : 1.0) * (1.0 + 0.1 * (classes * classes - 1));
  return 4.7e-9 * coefficients * finer + 8e-6 * slices * finer + 14e-9 * nodes + 6.5e-9 * pixels + 5e-4 * finer;
}

namespace
{
FrameChoice Choose(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  const std::vector<double>& steps, const ParallelFor& pf)
{
  minLevel = std::max(0, std::min(minLevel, model.Levels() - 1));
  maxLevel = std::max(minLevel, std::min(maxLevel, model.Levels() - 1));
  // Every (level, h) modelled, the levels side by side.
  const std::size_t levels = static_cast<std::size_t>(maxLevel - minLevel + 1);
  std::vector<FrameChoice> all(levels * steps.size());
  // The truncations first, each over its ray frames in parallel (a cone beam has 16).
  std::vector<double> truncation(levels);
  for (std::size_t l = 0; l < levels; ++l)
    truncation[l] = model.Truncation(minLevel + static_cast<int>(l), screen, pf);
  RunParallel(pf, levels, [&](std::size_t b, std::size_t e) {
    for (std::size_t l = b; l < e; ++l)
    {
      const int j = minLevel + static_cast<int>(l);
      const double t = truncation[l];
      // A perspective screen: the terms of the path the renderer takes (ErrorModel::Predict), the
      // grid's seen by the splats where the X-ray's energy lies at their own magnifications.
      const ErrorModel::PerspectiveTerms p = model.Perspective(j, screen);
      const std::vector<double> g = model.MagnifiedGridErrors(j, screen, ng, steps, !screen.Perspective || p.Slices);
      const std::vector<double> r = model.PerspectiveResampleErrors(j, screen, ng, steps);
      for (std::size_t k = 0; k < steps.size(); ++k)
      {
        FrameChoice& c = all[l * steps.size() + k];
        c.Level = j;
        c.Step = steps[k];
        const double floor2 = ErrorModel::RoundingFloor * ErrorModel::RoundingFloor + p.Floor * p.Floor;
        c.PredictedError = std::sqrt(t * t + g[k] * g[k] + r[k] * r[k] + p.Neglected * p.Neglected + floor2);
        c.Cost = model.Cost(j, screen, steps[k]);
      }
    }
  });
  // The budget holds for the image's pixels: where few pixels carry the error, their sampled error
  // strays from the modelled one, so the modelled error must meet the budget with a margin.
  const double margin = model.SamplingMargin(screen);
  FrameChoice best, accurate;
  best.Cost = std::numeric_limits<double>::infinity();
  accurate.PredictedError = std::numeric_limits<double>::infinity();
  for (FrameChoice& c : all)
  {
    c.SamplingMargin = margin;
    if (c.PredictedError * margin <= budget && c.Cost < best.Cost)
      best = c;
    if (c.PredictedError < accurate.PredictedError)
      accurate = c;
  }
  if (std::isfinite(best.Cost))
  {
    best.BudgetMet = true;
    return best;
  }
  // No configuration meets the budget: the most accurate one, marked so (callers warn).
  accurate.BudgetMet = false;
  return accurate;
}
} // namespace

FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  const ParallelFor& pf)
{
  // Steps P / M with both P > 1 and M > 1 (2/3, 3/4, 4/3, 3/2) are left out: measured, each is
  // slower than the next finer of 1/2 and 1, which is also more accurate (docs/budget.md).
  return Choose(model, screen, ng, minLevel, maxLevel, budget, { 0.25, 1.0 / 3, 0.5, 1.0, 2.0 }, pf);
}

FrameChoice ChooseFrame(const ErrorModel& model, const Screen& screen, int ng, int minLevel, int maxLevel, double budget,
  double step, const ParallelFor& pf)
{
  return Choose(model, screen, ng, minLevel, maxLevel, budget, { step }, pf);
}
int FootprintLevel(const VolumeGeometry& g, double pixel)
{
  const glm::dmat3 A0 = LatticeMatrix(g, { { 0, 0, 0 } });
  const double voxel = std::min({ glm::length(A0[0]), glm::length(A0[1]), glm::length(A0[2]) });
  return pixel > voxel ? static_cast<int>(std::floor(std::log2(pixel / voxel))) : 0;
}
} // namespace wsplat
