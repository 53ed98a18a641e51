// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatClip.h
 * @brief Clipping half-spaces applied to basis functions of a lattice (no VTK types).
 *
 * Contract: for planes (n, d) the part of the volume with n . x + d >= 0 (world) is kept. A basis
 * function beta^n(A^{-1}(x - x_k)) cut by a plane keeps the fraction of its mass on the kept side:
 * exact for a plane normal to a lattice axis (a 1D B-spline integral), the normal law of the
 * sum of the uniform steps otherwise; the fractions of several planes multiply, except that two
 * planes with opposite normals (a slab) keep f1 + f2 - 1, the mass between them, so that slabs
 * between consecutive planes add up to the half-space they tile. One wholly outside a plane gets
 * 0, one wholly inside 1.
 *
 * Thread safety: immutable after construction.
 */
#ifndef wsplatClip_h
#define wsplatClip_h

#include <glm/glm.hpp>

#include <array>
#include <vector>

namespace wsplat
{
class ClipSet
{
public:
  /// Planes (n, d) in world coordinates; the lattice x(k) = origin + A k, B-splines of `degree`.
  /// Throws std::invalid_argument for a zero or non-finite normal.
  ClipSet(const std::vector<glm::dvec4>& planes, const glm::dvec3& origin, const glm::dmat3& A, int degree);

  bool Empty() const { return this->Planes.empty(); }

  /// Kept fraction of the basis function at lattice coordinates (x, y, z).
  double KeptFraction(double x, double y, double z) const;
  /// The same at lattice index idx + offset (a block's local index and its offset).
  double KeptFraction(const long long* idx, const std::array<long long, 3>& offset) const
  {
    return this->KeptFraction(static_cast<double>(idx[0] + offset[0]), static_cast<double>(idx[1] + offset[1]),
      static_cast<double>(idx[2] + offset[2]));
  }

  /// Whether every basis function centred in the lattice box [lo, hi] (coordinates as for
  /// KeptFraction) lies wholly outside one plane (kept fraction 0 for all of them).
  bool BoxOutside(const double lo[3], const double hi[3]) const;

private:
  struct Plane
  {
    double D0;
    glm::dvec3 Dk; // n . a_i per lattice axis
    double Sigma, Reach;
    int Axis; // the lattice axis the normal is parallel to, or -1
    int Partner = -1; // the plane with the opposite normal (a slab), or -1
  };
  double Fraction(const Plane& c, double dist) const;
  std::vector<Plane> Planes;
  int Degree;
};
} // namespace wsplat
#endif
