// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatApproximationError.h"

#include "wsplatBSpline.h"
#include "wsplatLineKernels.h"
#include "wsplatMath.h"
#include "wsplatSplat.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace wsplat
{
namespace error
{
namespace
{

// 16-point Gauss-Legendre on [-1, 1] (positive half; symmetric).
const double GX[8] = { 0.09501250983763744, 0.28160355077925891, 0.45801677765722739,
  0.61787624440264375, 0.75540440835500303, 0.86563120238783174, 0.94457502307323258,
  0.98940093499164993 };
const double GW[8] = { 0.18945061045506850, 0.18260341504492359, 0.16915651939500254,
  0.14959598881657673, 0.12462897125553387, 0.09515851168249278, 0.06225352393864789,
  0.02715245941175409 };

template <class F>
double Integrate(F f, double a, double b, int panels)
{
  double s = 0;
  const double w = (b - a) / panels;
  for (int p = 0; p < panels; ++p)
  {
    const double c = a + (p + 0.5) * w, r = 0.5 * w;
    for (int k = 0; k < 8; ++k)
    {
      s += r * GW[k] * (f(c - r * GX[k]) + f(c + r * GX[k]));
    }
  }
  return s;
}
} // namespace

double Kernel(int gridDegree, double w)
{
  const double b = bspline::FourierTransform(gridDegree, w);
  const double a = bspline::SampledKernelFourier(2 * gridDegree + 1, w);
  return std::max(0.0, 1.0 - b * b / a);
}

double Relative1D(int nv, int ng, double h)
{
  // f^ = beta^nv^ decays like w^-(nv+1); integrate up to w = 400 pi for nv = 1 (|f^|^2 < 1e-20
  // relative beyond), 40 pi for nv >= 3 (the tail of w^-8 is below 1e-16 of the whole there);
  // panels of width pi/4 resolve both E(h w) and f^.
  const double W = (nv <= 1 ? 400 : 40) * Pi;
  const int panels = nv <= 1 ? 1600 : 160;
  const std::vector<double> gram = bspline::SampledKernel(2 * ng + 1);
  auto f2 = [&](double w) {
    const double f = bspline::FourierTransform(nv, w);
    return f * f;
  };
  const double num = Integrate([&](double w) { return Kernel(ng, h * w) * f2(w); }, 0, W, panels);
  const double den = Integrate(f2, 0, W, panels);
  return std::sqrt(num / den);
}

double Relative1DBandLimited(int nv, int ng, double h, double band)
{
  auto f2 = [&](double w) {
    const double f = bspline::FourierTransform(nv, w);
    return f * f;
  };
  const int panels = std::max(16, static_cast<int>(std::ceil(4 * band / Pi)));
  const double num = Integrate([&](double w) { return Kernel(ng, h * w) * f2(w); }, 0, band, panels);
  const double den = Integrate(f2, 0, band, panels);
  return std::sqrt(num / den);
}

double RelativeCut(int nv, const glm::dmat3& A, const ScreenFrame& frame, double angle, int ng, double h)
{
  const BoxSplineSplat splat(nv, glm::inverse(A), frame);
  const double L = std::hypot(splat.HalfExtentU(), splat.HalfExtentV());
  // Samples of the cut on a fine midpoint grid (the cut is at least C^1 for nv >= 2).
  const int N = 1200;
  const double ds = 2 * L / N;
  std::vector<double> f(N), x(N);
  for (int i = 0; i < N; ++i)
  {
    x[i] = -L + (i + 0.5) * ds;
    f[i] = splat.Evaluate(x[i] * std::cos(angle), x[i] * std::sin(angle));
  }
  // f is even: f^(w) = sum f cos(w x) ds; |f^|^2 decays at least like w^-4.
  // Up to 40 pi / h, but below the Nyquist frequency of the samples (no aliasing).
  const double W = std::min(40 * Pi / std::max(1e-12, std::min(1.0, h)), 0.8 * Pi / ds);
  const int P = 3000;
  const double dw = W / P;
  double num = 0, den = 0;
  for (int k = 0; k < P; ++k)
  {
    const double w = (k + 0.5) * dw;
    double re = 0;
    for (int i = 0; i < N; ++i)
    {
      re += f[i] * std::cos(w * x[i]);
    }
    re *= ds;
    num += Kernel(ng, h * w) * re * re;
    den += re * re;
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double RelativeSplat(int nv, const glm::dmat3& A, const ScreenFrame& frame, int ng, double step)
{
  // |chi^(wu, wv)|^2 = prod_i beta^(a_i . (wu X + wv Y))^2 (up to |det A|^2, which cancels).
  glm::dvec2 a[3];
  double amax = 0;
  for (int i = 0; i < 3; ++i)
  {
    a[i] = glm::dvec2(glm::dot(A[i], frame.X), glm::dot(A[i], frame.Y));
    amax = std::max(amax, glm::length(a[i]));
  }
  // The slowest decay of |chi^| is at least that of one factor along a projected axis; the
  // shortest projected axis limits it: cut where every factor's argument can reach 24 pi.
  double amin = amax;
  for (int i = 0; i < 3; ++i)
  {
    const double l = glm::length(a[i]);
    if (l > 1e-3 * amax)
    {
      amin = std::min(amin, l);
    }
  }
  const double W = 24 * Pi / amin;
  const int panels = std::min(240, std::max(32, static_cast<int>(std::ceil(W * amax / Pi))));
  // Nodes of a composite 16-point Gauss rule; R(w) = |phi^(h w)|^2 / sum_n |phi^(h w + 2 pi n)|^2.
  struct Node
  {
    double W, G, R;
  };
  std::vector<Node> nu, nvh;
  const double wpan = W / panels;
  for (int p = -panels; p < panels; ++p)
  {
    const double c = (p + 0.5) * wpan, r = 0.5 * wpan;
    for (int k = 0; k < 16; ++k)
    {
      Node node;
      node.W = k < 8 ? c - r * GX[k] : c + r * GX[k - 8];
      node.G = r * GW[k % 8];
      const double b = bspline::FourierTransform(ng, step * node.W);
      node.R = b * b / bspline::SampledKernelFourier(2 * ng + 1, step * node.W);
      nu.push_back(node);
      if (p >= 0)
      {
        nvh.push_back(node); // half plane wv >= 0: chi^ is even
      }
    }
  }
  double num = 0, den = 0;
  for (const Node& v : nvh)
  {
    double rowNum = 0, rowDen = 0;
    for (const Node& u : nu)
    {
      double c2 = 1;
      for (int i = 0; i < 3; ++i)
      {
        const double x = 0.5 * (a[i].x * u.W + a[i].y * v.W);
        const double sinc = std::fabs(x) < 1e-8 ? 1.0 : std::sin(x) / x;
        c2 *= std::pow(sinc, 2 * (nv + 1));
      }
      rowNum += u.G * std::max(0.0, 1.0 - u.R * v.R) * c2;
      rowDen += u.G * c2;
    }
    num += v.G * rowNum;
    den += v.G * rowDen;
  }
  return den > 0 ? std::sqrt(num / den) : 0.0;
}

double RelativeSplatOnSliceGrid(int n, int ng, const SliceGrid& g)
{
  const int N2 = 2 * n + 1, G2 = 2 * ng + 1;
  const UniformPiecewisePolynomial& F0 = CachedScaledBSpline(N2, g.Steps[0].P, g.Steps[0].M);
  const UniformPiecewisePolynomial& F1 = CachedScaledBSpline(N2, g.Steps[1].P, g.Steps[1].M);
  const UniformPiecewisePolynomial& K0 = CachedScaledCorrelation(N2, G2, g.Steps[0].P, g.Steps[0].M);
  const UniformPiecewisePolynomial& K1 = CachedScaledCorrelation(N2, G2, g.Steps[1].P, g.Steps[1].M);
  const double chi2 = LineIntegral(N2, F0, F1, g.Shear.x, g.Shear.y, 0.0, 0.0); // ||chi||^2
  // Lags where the autocorrelation of xi does not vanish.
  const int L0 = static_cast<int>(std::ceil(-K0.GetBegin() + 0.5 * (N2 + 1) * std::fabs(g.Shear.x)));
  const int L1 = static_cast<int>(std::ceil(-K1.GetBegin() + 0.5 * (N2 + 1) * std::fabs(g.Shear.y)));
  std::vector<double> a(static_cast<std::size_t>(2 * L0 + 1) * (2 * L1 + 1), 0.0);
  AccumulateLineIntegral(N2, K0, K1, g.Shear.x, g.Shear.y, 0.0, 0.0, -L0, 2 * L0 + 1, -L1, 2 * L1 + 1, 1.0, a.data());
  // Inverse Gram sequence: the direct transform of an impulse far from the line's ends.
  const int L = std::max(L0, L1), pad = 80;
  std::vector<double> ginv(static_cast<std::size_t>(2 * (L + pad) + 1), 0.0);
  ginv[L + pad] = 1.0;
  bspline::DirectTransformLine(ginv.data(), ginv.size(), bspline::Poles(G2));
  double proj = 0.0;
  for (int d1 = -L1; d1 <= L1; ++d1)
  {
    double row = 0.0;
    for (int d0 = -L0; d0 <= L0; ++d0)
    {
      row += ginv[L + pad + d0] * a[static_cast<std::size_t>(d1 + L1) * (2 * L0 + 1) + (d0 + L0)];
    }
    proj += ginv[L + pad + d1] * row;
  }
  return chi2 > 0 ? std::sqrt(std::max(0.0, 1.0 - proj / chi2)) : 0.0;
}
} // namespace error
} // namespace wsplat
