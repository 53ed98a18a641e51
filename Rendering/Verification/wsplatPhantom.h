// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatPhantom.h
 * @brief Analytic phantoms with closed-form X-rays (no VTK types).
 *
 * Gaussian blobs f(x) = sum a exp(-|x - mu|^2 / (2 sigma^2)) project along any
 * unit direction t to sum a sqrt(2 pi) sigma exp(-|y - P mu|^2 / (2 sigma^2)) (clipped to a
 * half-space: times an erfc);
 * an ellipsoid of constant density projects to density x chord length.
 * Used by the CLI's built-in volumes, the tests and the benchmarks.
 */
#ifndef wsplatPhantom_h
#define wsplatPhantom_h

#include "wsplatMath.h"

#include <glm/glm.hpp>

#include <cmath>
#include <vector>

namespace wsplat
{
struct GaussianBlob
{
  glm::dvec3 Center;
  double Sigma;
  double Amplitude;
};

/// Three blobs inside an M^3 unit-spacing volume, each at least 6 sigma from every face.
inline std::vector<GaussianBlob> DefaultBlobs(int M)
{
  const double s = M / 16.0;
  const double c = 0.5 * (M - 1);
  return { { glm::dvec3(c - 0.5 * s, c + 0.3 * s, c), 1.0 * s, 1.0 },
    { glm::dvec3(c + 0.7 * s, c - 0.4 * s, c + 0.5 * s), 0.8 * s, 0.7 },
    { glm::dvec3(c + 0.1 * s, c + 0.9 * s, c - 0.8 * s), 0.6 * s, 1.3 } };
}

inline double BlobValue(const std::vector<GaussianBlob>& blobs, const glm::dvec3& x)
{
  double v = 0;
  for (const auto& b : blobs)
  {
    const glm::dvec3 d = x - b.Center;
    v += b.Amplitude * std::exp(-glm::dot(d, d) / (2 * b.Sigma * b.Sigma));
  }
  return v;
}

/// The blobs sampled at the integer points of an nx x ny x nz box, x fastest.
inline std::vector<float> SampledBlobs(const std::vector<GaussianBlob>& blobs, int nx, int ny, int nz)
{
  std::vector<float> v(static_cast<std::size_t>(nx) * ny * nz);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x)
        v[x + static_cast<std::size_t>(nx) * (y + static_cast<std::size_t>(ny) * z)] =
          static_cast<float>(BlobValue(blobs, glm::dvec3(x, y, z)));
  return v;
}

/// Closed-form line integral along unit t through the point p.
inline double BlobProjection(const std::vector<GaussianBlob>& blobs, const glm::dvec3& p, const glm::dvec3& t)
{
  double v = 0;
  for (const auto& b : blobs)
  {
    glm::dvec3 d = p - b.Center;
    d -= glm::dot(d, t) * t;
    v += b.Amplitude * std::sqrt(2 * Pi) * b.Sigma *
      std::exp(-glm::dot(d, d) / (2 * b.Sigma * b.Sigma));
  }
  return v;
}

/// Closed-form line integral along unit t through p of the blobs clipped to the half-space
/// n . x + d >= 0: along the ray p + s t each blob is a 1D Gaussian in s, cut where the ray crosses
/// the plane (erfc).
inline double ClippedBlobProjection(const std::vector<GaussianBlob>& blobs, const glm::dvec3& p, const glm::dvec3& t,
  const glm::dvec3& n, double d)
{
  double v = 0;
  const double nt = glm::dot(n, t), np = glm::dot(n, p) + d;
  for (const auto& b : blobs)
  {
    const double sc = glm::dot(b.Center - p, t);
    const glm::dvec3 q = p + sc * t - b.Center;
    const double full = b.Amplitude * std::sqrt(2 * Pi) * b.Sigma * std::exp(-glm::dot(q, q) / (2 * b.Sigma * b.Sigma));
    double frac;
    if (std::fabs(nt) < 1e-15)
    {
      frac = np >= 0 ? 1.0 : 0.0;
    }
    else
    {
      const double s0 = -np / nt; // kept: s >= s0 if nt > 0, s <= s0 otherwise
      const double z = (sc - s0) / (std::sqrt(2.0) * b.Sigma);
      frac = nt > 0 ? 0.5 * std::erfc(-z) : 0.5 * std::erfc(z);
    }
    v += full * frac;
  }
  return v;
}

struct Ellipsoid
{
  glm::dvec3 Center;
  glm::dvec3 Radii;
  double Density;
};

inline double EllipsoidValue(const Ellipsoid& e, const glm::dvec3& x)
{
  const glm::dvec3 q = (x - e.Center) / e.Radii;
  return glm::dot(q, q) <= 1.0 ? e.Density : 0.0;
}

/// Density x chord length of the line p + s t through the (axis-aligned) ellipsoid.
inline double EllipsoidProjection(const Ellipsoid& e, const glm::dvec3& p, const glm::dvec3& t)
{
  const glm::dvec3 o = (p - e.Center) / e.Radii, d = t / e.Radii;
  const double a = glm::dot(d, d), b = glm::dot(o, d), c = glm::dot(o, o) - 1.0;
  const double disc = b * b - a * c;
  return disc > 0 ? e.Density * 2.0 * std::sqrt(disc) / a * glm::length(t) : 0.0;
}
} // namespace wsplat
#endif
