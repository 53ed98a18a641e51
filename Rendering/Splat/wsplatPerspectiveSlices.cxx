// SPDX-License-Identifier: BSD-3-Clause
// The perspective slice grid: its geometry, the resampling cross-Gram tau_rho, the stencils of
// its slices and the ray-direction step (H) (wsplatPerspectiveSlices.h).
#include "wsplatPerspectiveSlices.h"

#include "wsplatBSpline.h"
#include "wsplatLineKernels.h"
#include "wsplatMath.h"
#include "wsplatSliceCorrelate.h"
#include "wsplatSliceGrid.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace wsplat
{
namespace
{
double Binomial(int n, int k)
{
  double r = 1.0;
  for (int i = 1; i <= k; ++i)
  {
    r = r * (n - k + i) / i;
  }
  return r;
}

/// The truncated-power terms of tau_rho: tau(x) = sum_i W_i (x + O_i)_+^(2n+1) for x <= 0.
void GramTerms(int n, double rho, std::vector<double>& offsets, std::vector<double>& weights)
{
  if (n < 1 || n > 5 || n % 2 == 0)
  {
    throw std::invalid_argument("ScaledGram: the spline degree must be 1, 3 or 5");
  }
  if (!(rho > 0) || !std::isfinite(rho))
  {
    throw std::invalid_argument("ScaledGram: the scale must be positive and finite");
  }
  double factorial = 1.0;
  for (int i = 2; i <= 2 * n + 1; ++i)
  {
    factorial *= i;
  }
  const double scale = 1.0 / (std::pow(rho, n) * factorial);
  offsets.clear();
  weights.clear();
  for (int i = 0; i <= n + 1; ++i)
  {
    for (int j = 0; j <= n + 1; ++j)
    {
      offsets.push_back(0.5 * (n + 1) * (1.0 + rho) - i - rho * j);
      weights.push_back(((i + j) % 2 ? -1.0 : 1.0) * Binomial(n + 1, i) * Binomial(n + 1, j) * scale);
    }
  }
}

} // namespace

double ScaledGram(int n, double rho, double d)
{
  std::vector<double> o, w;
  GramTerms(n, rho, o, w);
  const double x = -std::fabs(d);
  double sum = 0.0;
  for (std::size_t i = 0; i < o.size(); ++i)
  {
    const double t = x + o[i];
    if (t > 0)
    {
      sum += w[i] * std::pow(t, 2 * n + 1);
    }
  }
  return sum;
}

ScaledGramPolynomial::ScaledGramPolynomial(int n, double rho)
{
  std::vector<double> o, w;
  GramTerms(n, rho, o, w);
  this->R = 0.5 * (n + 1) * (1.0 + rho);
  this->Terms = 2 * n + 2;
  // Breakpoints of the left half [-R, 0]: -O_i where O_i >= 0.
  std::vector<double> knots{ 0.0 };
  for (double oi : o)
  {
    if (oi > 0)
    {
      knots.push_back(-oi);
    }
  }
  std::sort(knots.begin(), knots.end());
  std::vector<double> unique;
  for (double k : knots)
  {
    if (unique.empty() || k - unique.back() > 1e-12 * this->R)
    {
      unique.push_back(k);
    }
  }
  const int degree = 2 * n + 1;
  double binomial[12];
  for (int q = 0; q <= degree; ++q)
  {
    binomial[q] = Binomial(degree, q);
  }
  std::vector<double> c(this->Terms);
  for (std::size_t p = 0; p + 1 < unique.size(); ++p)
  {
    const double a = unique[p], mid = 0.5 * (unique[p] + unique[p + 1]);
    std::fill(c.begin(), c.end(), 0.0);
    for (std::size_t i = 0; i < o.size(); ++i)
    {
      if (mid + o[i] <= 0)
      {
        continue; // inactive on this piece
      }
      // (t + a + o)^degree = sum_q C(degree, q) (a + o)^(degree - q) t^q.
      const double base = a + o[i];
      double power = w[i];
      for (int q = degree; q >= 0; --q)
      {
        c[q] += binomial[q] * power;
        power *= base;
      }
    }
    this->Left.push_back(a);
    this->Coefficients.insert(this->Coefficients.end(), c.begin(), c.end());
  }
}

double ScaledGramPolynomial::Evaluate(double d) const
{
  const double x = -std::fabs(d);
  if (!(x > -this->R) || this->Left.empty())
  {
    return 0.0;
  }
  // The last piece whose left end is at or below x.
  std::size_t p = static_cast<std::size_t>(std::upper_bound(this->Left.begin(), this->Left.end(), x) - this->Left.begin());
  p = p == 0 ? 0 : p - 1;
  const double t = x - this->Left[p];
  const double* c = this->Coefficients.data() + p * this->Terms;
  double v = c[this->Terms - 1];
  for (int q = this->Terms - 2; q >= 0; --q)
  {
    v = v * t + c[q];
  }
  return v;
}

void ScaledGramPolynomial::EvaluateAscending(const double* d, int n, double* out) const
{
  const std::size_t pieces = this->Left.size();
  std::size_t p = 0;
  for (int i = 0; i < n; ++i)
  {
    const double x = -std::fabs(d[i]);
    if (!(x > -this->R) || pieces == 0)
    {
      out[i] = 0.0;
      continue;
    }
    // x rises to 0 and falls again: walk to the last piece whose left end is at or below x.
    while (p + 1 < pieces && this->Left[p + 1] <= x)
      ++p;
    while (p > 0 && this->Left[p] > x)
      --p;
    const double t = x - this->Left[p];
    const double* c = this->Coefficients.data() + p * this->Terms;
    double v = c[this->Terms - 1];
    for (int q = this->Terms - 2; q >= 0; --q)
    {
      v = v * t + c[q];
    }
    out[i] = v;
  }
}

GramPreconditioner GramPreconditioner::For(int n)
{
  // q0 + 2 q1 = 1, q0 - 2 q1 = b^(pi)^(-3/4): three quarters of the Nyquist amplification (in log)
  // move before the float sums, and 1 / Q's pole stays faster than b^(2n+1)'s (0.50 against 0.535
  // for n = 3), so the grid needs no wider margin. The roots r, 1/r of q1 z^2 + q0 z + q1 are real
  // (q0 > 2 |q1|): 1 / Q is a symmetric IIR of one pole r in (0, 1).
  GramPreconditioner g;
  const double inverse = std::pow(bspline::SampledKernelFourier(2 * n + 1, Pi), -0.75);
  g.Q0 = 0.5 * (1.0 + inverse);
  g.Q1 = 0.25 * (1.0 - inverse);
  const double b = g.Q0 / g.Q1; // z^2 + b z + 1 = 0
  g.Pole = 0.5 * (-b - std::sqrt(b * b - 4.0));
  if (std::fabs(g.Pole) > 1.0)
    g.Pole = 1.0 / g.Pole;
  return g;
}

std::vector<double> GramPreconditioner::Poles(int n) const
{
  std::vector<double> p = bspline::Poles(2 * n + 1);
  if (this->Q1 != 0.0)
    p.push_back(this->Pole);
  return p;
}

void LineResample::Build(const ScaledGramPolynomial& tau, double rho, double y0, int count, const GramPreconditioner* pq)
{
  const double R = tau.Radius();
  // The integers of the open interval (y - R, y + R): at most ceil(2 R).
  this->Width = std::max(1, static_cast<int>(std::ceil(2 * R)));
  this->Offset.assign(std::max(0, count), 0);
  this->Weights.assign(static_cast<std::size_t>(std::max(0, count)) * this->Width, 0.0);
  if (count <= 0)
  {
    this->First = 0;
    this->Outputs = 0;
    return;
  }
  this->First = static_cast<long long>(std::floor(y0 - R)) + 1;
  long long last = this->First;
  for (int k = 0; k < count; ++k)
  {
    const double y = y0 + rho * k;
    const long long m0 = static_cast<long long>(std::floor(y - R)) + 1;
    this->Offset[k] = static_cast<int>(m0 - this->First);
    double* w = this->Weights.data() + static_cast<std::size_t>(k) * this->Width;
    double d[64];
    for (int q = 0; q < this->Width && q < 64; ++q)
    {
      d[q] = static_cast<double>(m0 + q) - y;
    }
    if (this->Width <= 64)
    {
      tau.EvaluateAscending(d, this->Width, w);
    }
    else
    {
      for (int q = 0; q < this->Width; ++q)
        w[q] = tau.Evaluate(static_cast<double>(m0 + q) - y);
    }
    last = std::max(last, m0 + this->Width - 1);
  }
  this->Outputs = static_cast<int>(last - this->First + 1);
  if (pq && pq->Q1 != 0.0)
  {
    // T' = Q * T: every input's weights convolved with [q1, q0, q1], one output earlier.
    const int W = this->Width, W2 = W + 2;
    std::vector<double> out(static_cast<std::size_t>(count) * W2);
    for (int k = 0; k < count; ++k)
    {
      const double* w = this->Weights.data() + static_cast<std::size_t>(k) * W;
      double* o = out.data() + static_cast<std::size_t>(k) * W2;
      for (int p = 0; p < W2; ++p)
      {
        const double a = p < W ? w[p] : 0.0, b = p >= 1 && p - 1 < W ? w[p - 1] : 0.0, c = p >= 2 ? w[p - 2] : 0.0;
        o[p] = pq->Q1 * a + pq->Q0 * b + pq->Q1 * c;
      }
    }
    this->Weights.swap(out);
    this->Width = W2;
    this->First -= 1;
    this->Outputs += 2;
  }
}

glm::dvec2 PerspectiveSliceGrid::Phase(long long kS) const
{
  const glm::dvec2 z = this->Position(this->Reference, static_cast<double>(kS));
  return z - glm::floor(z);
}

bool MakePerspectiveSliceGrid(const glm::dmat3& A, const glm::dvec3& origin, const PerspectiveCamera& camera,
  const glm::dvec3& center, const std::array<double, 3>& targets, const glm::dvec3& lo, const glm::dvec3& hi,
  int degree, PerspectiveSliceGrid& g, const std::vector<glm::dvec3>& screenCorners, double maxSlope, double maxTurn)
{
  if (!(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z))
  {
    return false;
  }
  const glm::dmat3 Ainv = glm::inverse(A);
  const glm::dvec3 c = Ainv * (camera.Position - origin);
  const glm::dvec3 ctr = Ainv * (center - origin);
  const glm::dvec3 t = center - camera.Position;
  if (!std::isfinite(c.x + c.y + c.z + ctr.x + ctr.y + ctr.z) || !(glm::length(t) > 0))
  {
    return false;
  }
  // Every basis function of a slice lies within the support's reach of its slice (plus slack).
  const double reach = 0.5 * (degree + 1) + 1e-6;
  // Grid axis 0 is the lattice's contiguous axis x where it can be (the splat reads its rows).
  static const int choices[3][3] = { { 2, 0, 1 }, { 1, 0, 2 }, { 0, 1, 2 } };
  double best = 0.0;
  int pick = -1;
  for (int k = 0; k < 3; ++k)
  {
    const int S = choices[k][0], U = choices[k][1], V = choices[k][2];
    const bool outside = c[S] < lo[S] - reach || c[S] > hi[S] + reach;
    // The centre must lie on the slices' side of the camera (the base plane through it).
    const bool sameSide = (ctr[S] - c[S]) * (0.5 * (lo[S] + hi[S]) - c[S]) > 0;
    if (!outside || !sameSide)
    {
      continue;
    }
    // The reference ray's slope sets the stencils' smear; how far the rays through the box turn
    // from it, the ray-direction step (H).
    const glm::dvec2 s0 = (glm::dvec2(ctr[U], ctr[V]) - glm::dvec2(c[U], c[V])) / (ctr[S] - c[S]);
    // Only rays on the screen count: the box corners' slopes clamped to the screen's slope range.
    glm::dvec2 slo(-std::numeric_limits<double>::infinity()), shi(std::numeric_limits<double>::infinity());
    if (screenCorners.size() == 4)
    {
      glm::dvec2 a(std::numeric_limits<double>::infinity()), b(-std::numeric_limits<double>::infinity());
      bool all = true;
      for (const glm::dvec3& p : screenCorners)
      {
        const glm::dvec3 r = Ainv * (p - camera.Position);
        const double side = r[S] * (ctr[S] - c[S]);
        all = all && side > 0;
        const glm::dvec2 s(r[U] / r[S], r[V] / r[S]);
        a = glm::min(a, s);
        b = glm::max(b, s);
      }
      if (all)
      {
        slo = a;
        shi = b;
      }
    }
    double turn = 0.0;
    for (int corner = 0; corner < 8; ++corner)
    {
      glm::dvec3 k3;
      for (int a = 0; a < 3; ++a)
      {
        k3[a] = ((corner >> a) & 1) ? hi[a] : lo[a];
      }
      const glm::dvec2 s = glm::clamp((glm::dvec2(k3[U], k3[V]) - glm::dvec2(c[U], c[V])) / (k3[S] - c[S]), slo, shi);
      turn = std::max({ turn, std::fabs(s.x - s0.x), std::fabs(s.y - s0.y) });
    }
    if (!(std::max(std::fabs(s0.x), std::fabs(s0.y)) <= maxSlope) || !(turn <= maxTurn))
    {
      continue;
    }
    const double area = std::fabs(glm::dot(glm::cross(A[U], A[V]), t));
    if (area > best * (1.0 + 1e-12))
    {
      best = area;
      pick = k;
    }
  }
  if (pick < 0)
  {
    return false;
  }
  g.SliceAxis = choices[pick][0];
  g.Axes = { { choices[pick][1], choices[pick][2] } };
  g.Steps = glm::dvec2(targets[g.Axes[0]], targets[g.Axes[1]]);
  if (!(g.Steps.x > 0) || !(g.Steps.y > 0) || !std::isfinite(g.Steps.x + g.Steps.y))
  {
    return false;
  }
  g.Camera = c;
  g.BaseDepth = ctr[g.SliceAxis];
  const glm::dvec2 cuv(ctr[g.Axes[0]], ctr[g.Axes[1]]);
  g.Reference = glm::floor(cuv + 0.5);
  g.Slope = (cuv - g.CameraUV()) / (g.BaseDepth - c[g.SliceAxis]);
  return std::isfinite(g.Slope.x + g.Slope.y);
}

void PerspectiveSliceStencils::Build(const PerspectiveSliceGrid& grid, int n, int ng, long long firstSlice,
  long long lastSlice, const ParallelFor& pf, double separableTolerance)
{
  if (lastSlice < firstSlice)
  {
    throw std::invalid_argument("perspective slice stencils: empty slice range");
  }
  this->Grid = grid;
  this->FirstSlice = firstSlice;
  this->LastSlice = lastSlice;
  this->Degree = n;
  this->Q = GramPreconditioner::For(n);
  const UniformPiecewisePolynomial& K = CachedScaledCorrelation(n, ng, 1, 1);
  const std::size_t slices = static_cast<std::size_t>(lastSlice - firstSlice + 1);
  // xi vanishes for |x_a| >= R_a = -Begin(K) + (n + 1) / 2 |c_a|; for a phase in [0, 1) the offsets
  // d - phase lie in (-R_a, R_a). Every slice its own window; the common one holds them all.
  this->SliceD0.assign(2 * slices, 0);
  this->SliceW.assign(2 * slices, 0);
  this->Offsets.assign(slices, 0);
  this->D0 = { { 1 << 30, 1 << 30 } };
  std::array<int, 2> end{ { -(1 << 30), -(1 << 30) } };
  std::size_t total = 0;
  for (std::size_t s = 0; s < slices; ++s)
  {
    const glm::dvec2 c = grid.Smear(firstSlice + static_cast<long long>(s));
    for (int a = 0; a < 2; ++a)
    {
      const double R = -K.GetBegin() + 0.5 * (n + 1) * std::fabs(c[a]);
      const int d0 = static_cast<int>(std::floor(-R)) + 1;
      this->SliceD0[2 * s + a] = d0;
      this->SliceW[2 * s + a] = static_cast<int>(std::ceil(R + 1.0)) - d0;
      this->D0[a] = std::min(this->D0[a], d0);
      end[a] = std::max(end[a], d0 + this->SliceW[2 * s + a]);
    }
    this->Offsets[s] = total;
    total += static_cast<std::size_t>(this->SliceW[2 * s]) * this->SliceW[2 * s + 1];
  }
  for (int a = 0; a < 2; ++a)
  {
    this->W[a] = end[a] - this->D0[a];
  }
  this->Values.assign(total, 0.0f);
  this->Tau.assign(2 * slices, ScaledGramPolynomial());
  this->Terms.assign(slices, SeparableStencil());
  RunParallel(pf, slices, [&](std::size_t s0, std::size_t s1) {
    std::vector<double> G;
    for (std::size_t s = s0; s < s1; ++s)
    {
      const long long kS = firstSlice + static_cast<long long>(s);
      const glm::dvec2 c = grid.Smear(kS), phase = grid.Phase(kS);
      const int w0 = this->SliceW[2 * s], w1 = this->SliceW[2 * s + 1];
      const std::size_t per = static_cast<std::size_t>(w0) * w1;
      G.assign(per, 0.0);
      AccumulateLineIntegral(n, K, K, c.x, c.y, phase.x, phase.y, this->SliceD0[2 * s], w0, this->SliceD0[2 * s + 1], w1,
        1.0, G.data());
      RoundPreservingSum(G.data(), per, 1.0, this->Values.data() + this->Offsets[s]);
      if (separableTolerance > 0.0)
      {
        // Separable where at most two terms do (more were measured no faster on a real CT's
        // oblique view: the moments' double updates, ~12 taps a node, stay) and their rank (w0 +
        // w1) taps, the row passes repeated at each band's first rows, beat w0 w1.
        SeparableStencil terms = SeparateStencil(G.data(), w0, w1, separableTolerance, 2);
        if (terms.Rank > 0 && terms.Rank * (1.25 * w0 + w1) + 12 < 0.75 * (w0 * w1 + 12))
          this->Terms[s] = std::move(terms);
      }
      const double mu = grid.Magnification(static_cast<double>(kS));
      for (int a = 0; a < 2; ++a)
      {
        this->Tau[2 * s + a] = ScaledGramPolynomial(n, mu / grid.Steps[a]);
      }
    }
  });
}

namespace
{
/// The nodes of a window with two rows and columns of zeros around it (the differences read them).
std::vector<double> Padded(const std::vector<double>& g, long long nu, long long nv)
{
  const long long w = nu + 4;
  std::vector<double> p(static_cast<std::size_t>(w * (nv + 4)), 0.0);
  for (long long j = 0; j < nv; ++j)
    std::copy(g.begin() + j * nu, g.begin() + (j + 1) * nu, p.begin() + (j + 2) * w + 2);
  return p;
}

/// Eq. (H) on nodes [i0, i1) of one row of the window: a (that row of the padded G_2), b (of the
/// padded G_4, or null), s the ray's slope at node i0.
WSPLAT_TARGET_CLONES
void RayDirectionRow(double* g0, const double* a, const double* b, std::ptrdiff_t w, long long i0, long long i1,
  glm::dvec2 s, const glm::dvec2& ds, const glm::dvec2& s0, double variance, double k4)
{
  const double q00 = s0.x * s0.x, q01 = s0.x * s0.y, q11 = s0.y * s0.y;
  const double p40 = q00 * q00, p31 = q00 * q01, p22 = q00 * q11, p13 = q01 * q11, p04 = q11 * q11;
  for (long long i = i0; i < i1; ++i, s += ds)
  {
    const double D00 = s.x * s.x - q00, D01 = s.x * s.y - q01, D11 = s.y * s.y - q11;
    const double* c = a + i;
    // Fourth-order central differences of G_2.
    const double uu = (-c[-2] + 16.0 * c[-1] - 30.0 * c[0] + 16.0 * c[1] - c[2]) / 12.0;
    const double vv = (-c[-2 * w] + 16.0 * c[-w] - 30.0 * c[0] + 16.0 * c[w] - c[2 * w]) / 12.0;
    auto du = [&](const double* r) { return (r[-2] - 8.0 * r[-1] + 8.0 * r[1] - r[2]) / 12.0; };
    const double uv = (du(c - 2 * w) - 8.0 * du(c - w) + 8.0 * du(c + w) - du(c + 2 * w)) / 12.0;
    double step = 0.5 * variance * (D00 * uu + 2.0 * D01 * uv + D11 * vv);
    if (b)
    {
      // Second-order central differences of G_4: d_u^4, d_u^3 d_v, d_u^2 d_v^2, d_u d_v^3, d_v^4.
      const double* e = b + i;
      auto d1 = [](const double* r, std::ptrdiff_t k) { return 0.5 * (r[k] - r[-k]); };
      auto d2 = [](const double* r, std::ptrdiff_t k) { return r[k] - 2.0 * r[0] + r[-k]; };
      auto d3 = [](const double* r, std::ptrdiff_t k) { return 0.5 * (r[2 * k] - 2.0 * r[k] + 2.0 * r[-k] - r[-2 * k]); };
      auto d4 = [](const double* r, std::ptrdiff_t k) { return r[2 * k] - 4.0 * r[k] + 6.0 * r[0] - 4.0 * r[-k] + r[-2 * k]; };
      const double d40 = d4(e, 1), d04 = d4(e, w);
      const double d31 = 0.5 * (d3(e + w, 1) - d3(e - w, 1));
      const double d13 = 0.5 * (d3(e + 1, w) - d3(e - 1, w));
      const double d22 = d2(e + w, 1) - 2.0 * d2(e, 1) + d2(e - w, 1);
      (void)d1;
      const double quartic =
        D00 * D00 * d40 + 4 * D00 * D01 * d31 + (2 * D00 * D11 + 4 * D01 * D01) * d22 + 4 * D01 * D11 * d13 + D11 * D11 * d04;
      // The smear's fourth cumulant: k4 / 24 ((s . grad)^4 - (s_0 . grad)^4).
      const double x2 = s.x * s.x, y2 = s.y * s.y;
      const double cumulant = (x2 * x2 - p40) * d40 + 4 * (x2 * s.x * s.y - p31) * d31 + 6 * (x2 * y2 - p22) * d22 +
        4 * (s.x * s.y * y2 - p13) * d13 + (y2 * y2 - p04) * d04;
      step += 0.125 * variance * variance * quartic + k4 / 24.0 * cumulant;
    }
    g0[i] += step;
  }
}
} // namespace

void CorrectRayDirections(std::vector<double>& g0, const std::vector<double>& g2, const std::vector<double>* g4,
  const std::array<long long, 2>& lo, const std::array<int, 2>& count, const PerspectiveSliceGrid& grid, int n,
  const ParallelFor& pf, const std::array<int, 4>* region)
{
  const long long Nu = count[0], Nv = count[1];
  const std::size_t nodes = static_cast<std::size_t>(Nu) * static_cast<std::size_t>(Nv);
  if (nodes == 0 || g0.size() != nodes || g2.size() != nodes || (g4 && g4->size() != nodes))
  {
    return;
  }
  const double variance = (n + 1) / 12.0, k4 = -(n + 1) / 120.0;
  const glm::dvec2 s0 = grid.Slope / grid.Steps;
  const std::vector<double> a = Padded(g2, Nu, Nv);
  const std::vector<double> b = g4 ? Padded(*g4, Nu, Nv) : std::vector<double>();
  const std::ptrdiff_t w = Nu + 4;
  // The nonzero columns of every padded row of G_2 (G_4 has the same support): nodes whose
  // differences read only zeros are left as they are.
  std::vector<long long> first(static_cast<std::size_t>(Nv + 4), Nu + 4), last(static_cast<std::size_t>(Nv + 4), -1);
  for (long long r = 0; r < Nv + 4; ++r)
  {
    const double* row = a.data() + r * w;
    long long f = 0, l = w - 1;
    while (f < w && row[f] == 0.0)
      ++f;
    while (l >= f && row[l] == 0.0)
      --l;
    first[r] = f;
    last[r] = l;
  }
  // The ray's slope is affine in the node: s(lo + (i, j)) = s(lo) + i du + j dv.
  const glm::dvec2 sLo = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]), static_cast<double>(lo[1])));
  const glm::dvec2 du = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]) + 1, static_cast<double>(lo[1]))) - sLo;
  const glm::dvec2 dv = grid.SlopeAt(glm::dvec2(static_cast<double>(lo[0]), static_cast<double>(lo[1]) + 1)) - sLo;
  const long long rowLo = region ? std::max(0, (*region)[2]) : 0;
  const long long rowHi = region ? std::min<long long>(Nv - 1, (*region)[3]) : Nv - 1;
  const long long colLo = region ? std::max(0, (*region)[0]) : 0;
  const long long colHi = region ? std::min<long long>(Nu - 1, (*region)[1]) : Nu - 1;
  if (rowHi < rowLo || colHi < colLo)
  {
    return;
  }
  RunParallel(pf, static_cast<std::size_t>(rowHi - rowLo + 1), [&](std::size_t b0, std::size_t b1) {
    for (std::size_t j = static_cast<std::size_t>(rowLo) + b0; j < static_cast<std::size_t>(rowLo) + b1; ++j)
    {
      // Padded rows j .. j + 4 are read; their nonzero columns, widened by the differences' reach.
      long long f = w, l = -1;
      for (std::size_t r = j; r <= j + 4; ++r)
      {
        f = std::min(f, first[r]);
        l = std::max(l, last[r]);
      }
      if (l < f)
        continue;
      const long long i0 = std::max(colLo, f - 4), i1 = std::min(colHi + 1, l + 1); // padded column c is node c - 2
      if (i1 <= i0)
        continue;
      const std::size_t off = (j + 2) * static_cast<std::size_t>(w) + 2;
      RayDirectionRow(g0.data() + j * Nu, a.data() + off, g4 ? b.data() + off : nullptr, w, i0, i1,
        sLo + static_cast<double>(j) * dv + static_cast<double>(i0) * du, du, s0, variance, k4);
    }
  });
}
} // namespace wsplat
