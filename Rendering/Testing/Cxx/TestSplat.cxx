// SPDX-License-Identifier: BSD-3-Clause
// The exact X-ray of a tensor B-spline against brute-force adaptive quadrature of the 3D function
// along the ray, closed forms for axis-aligned views, and the Fourier slice form of eqs. (6)-(7).
#include "wsplatBSpline.h"
#include "wsplatSplat.h"
#include "wsplatTestQuadrature.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace wsplat;

namespace
{
std::vector<glm::dvec3> Directions()
{
  std::vector<glm::dvec3> d;
  const int n = 120;
  for (int i = 0; i < n; ++i) // Fibonacci sphere
  {
    const double z = 1 - 2 * (i + 0.5) / n, r = std::sqrt(1 - z * z), phi = i * 2.39996322972865332;
    d.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  for (int a = 0; a < 3; ++a)
  {
    for (double s : { 1.0, -1.0 })
    {
      glm::dvec3 e(0.0);
      e[a] = s;
      d.push_back(e);
      for (double eps : { 1e-15, 1e-12, 1e-9, 1e-6 })
      {
        glm::dvec3 p = e;
        p[(a + 1) % 3] = eps;
        d.push_back(glm::normalize(p));
        p[(a + 2) % 3] = -eps;
        d.push_back(glm::normalize(p));
      }
      // inside a coordinate plane, and just off it
      glm::dvec3 q = e;
      q[(a + 1) % 3] = 0.7;
      d.push_back(glm::normalize(q));
      q[(a + 2) % 3] = 1e-12;
      d.push_back(glm::normalize(q));
    }
  }
  return d;
}

glm::dvec3 Up(const glm::dvec3& t)
{
  return std::fabs(t.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
}

// Brute force: adaptive Gauss-Kronrod of phi(x_k + y + s t) on 200 equal pieces of a range that
// covers the support (no knowledge of the knots; pieces short enough not to miss a short chord;
// bisection until halves agree, robust at the kinks of low degrees).
double BruteForce(int n, const glm::dmat3& M, const ScreenFrame& f, double u, double v, double L,
  int pieces = 200)
{
  const glm::dvec3 y = u * f.X + v * f.Y;
  auto phi = [&](double s) {
    const glm::dvec3 w = M * (y + s * f.Direction);
    return bspline::Value(n, w.x) * bspline::Value(n, w.y) * bspline::Value(n, w.z);
  };
  double sum = 0;
  for (int p = 0; p < pieces; ++p)
  {
    const double a = -L + 2 * L * p / pieces, b = -L + 2 * L * (p + 1) / pieces;
    sum += wsplat::test::AdaptiveBisection(phi, a, b, 1e-15, wsplat::test::Kronrod15(phi, a, b));
  }
  return sum;
}
} // namespace

TEST(Splat, AxisAlignedIsTheTensorProduct)
{
  const ScreenFrame f = FrameFromDirectionUp({ 0, 0, 1 }, { 0, 1, 0 }); // X = -x, Y = y
  for (int n = 0; n <= 3; ++n)
  {
    const BoxSplineSplat s(n, glm::dmat3(1.0), f);
    for (double u = -2.3; u < 2.3; u += 0.17)
      for (double v = -2.1; v < 2.1; v += 0.23)
        EXPECT_NEAR(s.Evaluate(u, v), bspline::Value(n, -u) * bspline::Value(n, v), 1e-15);
  }
}

TEST(Splat, ExactAgainstQuadratureOnADenseSphereAndDegenerateViews)
{
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1);
  // A sheared, anisotropic lattice besides the identity.
  glm::dmat3 A(1.0);
  A[0] = glm::dvec3(1.0, 0.0, 0.0);
  A[1] = glm::dvec3(0.2, 0.7, 0.0);
  A[2] = glm::dvec3(0.0, 0.1, 2.0);
  for (const glm::dmat3& lattice : { glm::dmat3(1.0), A })
  {
    const glm::dmat3 M = glm::inverse(lattice);
    for (int n : { 1, 2, 3 })
    {
      double maxErr = 0, maxRefSpread = 0;
      for (const glm::dvec3& t : Directions())
      {
        const ScreenFrame f = FrameFromDirectionUp(t, Up(t));
        const BoxSplineSplat s(n, M, f);
        for (int k = 0; k < 2; ++k)
        {
          const double u = U(rng) * s.HalfExtentU(), v = U(rng) * s.HalfExtentV();
          const double ref = BruteForce(n, M, f, u, v, 12.0);
          // The reference's own uncertainty: the same quadrature on 333 staggered pieces. Kinks
          // of the degree-1 integrand keep it near 1e-9 there; for n >= 2 it is at rounding.
          const double ref2 = BruteForce(n, M, f, u, v, 12.0, 333);
          const double spread = std::fabs(ref - ref2);
          const double e = s.Evaluate(u, v);
          double err = std::min(std::fabs(e - ref), std::fabs(e - ref2));
          if (err > 1e-10)
          {
            // Rare: both adaptive rules stopped early at a kink. A uniform composite rule on
            // 2e5 pieces settles it (its error is below 1e-12 for these integrands).
            const glm::dvec3 y = u * f.X + v * f.Y;
            auto phi = [&](double q) {
              const glm::dvec3 w = M * (y + q * f.Direction);
              return bspline::Value(n, w.x) * bspline::Value(n, w.y) * bspline::Value(n, w.z);
            };
            double ref3 = 0;
            const int P = 200000;
            for (int p = 0; p < P; ++p)
            {
              ref3 += wsplat::test::Kronrod15(phi, -12.0 + 24.0 * p / P, -12.0 + 24.0 * (p + 1) / P);
            }
            err = std::min(err, std::fabs(e - ref3));
          }
          maxErr = std::max(maxErr, err);
          maxRefSpread = std::max(maxRefSpread, spread);
          EXPECT_LE(err, 1e-10) << "degree " << n << " t=" << t.x << "," << t.y << "," << t.z << " u,v=" << u << "," << v;
        }
      }
      std::printf("degree %d: max |exact - quadrature| = %.2e (quadrature spread %.2e)\n", n, maxErr, maxRefSpread);
      EXPECT_LE(maxErr, 1e-10) << "degree " << n;
    }
  }
}

TEST(Splat, BoxDegreeIsTheChordLength)
{
  // beta^0 tensor: the line integral is the length of the chord through the unit cube.
  for (const glm::dvec3& t : Directions())
  {
    const ScreenFrame f = FrameFromDirectionUp(t, Up(t));
    const BoxSplineSplat s(0, glm::dmat3(1.0), f);
    for (double u : { -0.4, 0.05, 0.3 })
    {
      const glm::dvec3 y = u * f.X + 0.1 * f.Y;
      // Slab method, independent of the splat code.
      double lo = -1e300, hi = 1e300;
      bool empty = false;
      for (int i = 0; i < 3; ++i)
      {
        if (t[i] == 0)
        {
          empty = empty || std::fabs(y[i]) >= 0.5;
          continue;
        }
        const double a = (-0.5 - y[i]) / t[i], b = (0.5 - y[i]) / t[i];
        lo = std::max(lo, std::min(a, b));
        hi = std::min(hi, std::max(a, b));
      }
      const double ref = (empty || hi <= lo) ? 0.0 : hi - lo;
      EXPECT_NEAR(s.Evaluate(u, 0.1), ref, 1e-12);
    }
  }
}

TEST(Splat, FourierSliceAndMass)
{
  // chi^(w) = |det A| prod_i beta^(a_i . (wu X + wv Y)) (eqs. (6)-(7)); quadrature of chi.
  glm::dmat3 A(1.0);
  A[1] = glm::dvec3(0.3, 0.9, 0.0);
  const ScreenFrame f = FrameFromDirectionUp({ 0.3, -0.5, 0.8 }, { 0, 1, 0 });
  const BoxSplineSplat s(3, glm::inverse(A), f);
  const auto rule = wsplat::test::GaussLegendre(6);
  const int cells = 120;
  const double Lu = s.HalfExtentU(), Lv = s.HalfExtentV();
  const double hu = 2 * Lu / cells, hv = 2 * Lv / cells;
  std::vector<double> us, vs, wu, wv;
  for (int c = 0; c < cells; ++c)
  {
    for (const auto& r : rule)
    {
      us.push_back(-Lu + (c + 0.5 + 0.5 * r.first) * hu);
      wu.push_back(0.5 * hu * r.second);
      vs.push_back(-Lv + (c + 0.5 + 0.5 * r.first) * hv);
      wv.push_back(0.5 * hv * r.second);
    }
  }
  std::vector<double> chi(us.size() * vs.size());
  for (std::size_t j = 0; j < vs.size(); ++j)
    for (std::size_t i = 0; i < us.size(); ++i)
      chi[j * us.size() + i] = s.Evaluate(us[i], vs[j]);
  double mass = 0;
  for (std::size_t j = 0; j < vs.size(); ++j)
    for (std::size_t i = 0; i < us.size(); ++i)
      mass += wu[i] * wv[j] * chi[j * us.size() + i];
  EXPECT_NEAR(mass, std::fabs(glm::determinant(A)), 1e-7);
  EXPECT_NEAR(s.Mass(), std::fabs(glm::determinant(A)), 1e-15);
  for (const glm::dvec2 w : { glm::dvec2(0.7, 0.0), glm::dvec2(1.1, -0.8), glm::dvec2(0.0, 2.5), glm::dvec2(3.0, 1.0) })
  {
    double q = 0;
    for (std::size_t j = 0; j < vs.size(); ++j)
      for (std::size_t i = 0; i < us.size(); ++i)
        q += wu[i] * wv[j] * chi[j * us.size() + i] * std::cos(w.x * us[i] + w.y * vs[j]);
    const glm::dvec3 xi = w.x * f.X + w.y * f.Y;
    double ref = std::fabs(glm::determinant(A));
    for (int i = 0; i < 3; ++i)
      ref *= bspline::FourierTransform(3, glm::dot(A[i], xi));
    EXPECT_NEAR(q, ref, 1e-7) << w.x << "," << w.y;
  }
}

TEST(Splat, BadLattice)
{
  const ScreenFrame f;
  EXPECT_THROW(BoxSplineSplat(3, glm::dmat3(0.0), f), std::invalid_argument);
  EXPECT_THROW(BoxSplineSplat(6, glm::dmat3(1.0), f), std::invalid_argument);
}
