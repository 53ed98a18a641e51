// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatVTKBridge.h
 * @brief Views of vtkSplineWaveletPyramid output images for the splat engine.
 *
 * A level image of vtkSplineWaveletPyramid (float or double "Coefficients",
 * field data "Log2Step") becomes a wsplat::LevelView over its memory (no
 * copy) and a wsplat::VolumeGeometry of its level-0 lattice. The image must
 * outlive the view.
 */
#ifndef wsplatVTKBridge_h
#define wsplatVTKBridge_h

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkPointData.h"

#include "vtkSplineWaveletPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatSlabs.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace wsplat
{
/// Fill a LevelView and the level-0 geometry from a pyramid level image; false if it is not one.
inline bool LevelFromImage(vtkImageData* img, LevelView& view, VolumeGeometry& geometry)
{
  if (!img || !img->GetPointData()->GetScalars())
  {
    return false;
  }
  vtkDataArray* a = img->GetPointData()->GetScalars();
  int dims[3];
  img->GetDimensions(dims);
  view = LevelView();
  if (a->GetDataType() == VTK_FLOAT)
  {
    view.Float = static_cast<const float*>(a->GetVoidPointer(0));
  }
  else if (a->GetDataType() == VTK_DOUBLE)
  {
    view.Double = static_cast<const double*>(a->GetVoidPointer(0));
  }
  else
  {
    return false;
  }
  vtkDataArray* steps = img->GetFieldData()->GetArray("Log2Step");
  for (int k = 0; k < 3; ++k)
  {
    view.Size[k] = static_cast<std::size_t>(dims[k]);
    view.Log2Step[k] = (steps && steps->GetNumberOfTuples() == 3) ? static_cast<int>(steps->GetTuple1(k)) : 0;
  }
  double o[3], s[3];
  img->GetOrigin(o);
  img->GetSpacing(s);
  vtkMatrix3x3* d = img->GetDirectionMatrix();
  for (int r = 0; r < 3; ++r)
  {
    geometry.Origin[r] = o[r];
    geometry.Spacing[r] = s[r] / std::ldexp(1.0, view.Log2Step[r]);
    for (int c = 0; c < 3; ++c)
    {
      geometry.Direction[c][r] = d->GetElement(r, c); // glm is column-major
    }
  }
  return true;
}

/// Apply a prop's 4x4 matrix (world <- data) to a geometry: the lattice stays affine.
inline VolumeGeometry TransformGeometry(const VolumeGeometry& g, vtkMatrix4x4* m)
{
  if (!m)
  {
    return g;
  }
  glm::dmat3 L(0.0);
  glm::dvec3 t(0.0);
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      L[c][r] = m->GetElement(r, c);
    }
    t[r] = m->GetElement(r, 3);
  }
  VolumeGeometry out;
  out.Origin = L * g.Origin + t;
  out.Spacing = g.Spacing;
  out.Direction = L * g.Direction;
  return out;
}
/**
 * What the error prediction of level j needs, over the slices a piece owns: {E(c_0),
 * sum_{i<j} E(d_i), E(c_j), E(d_j), 1 if level j has no detail}, E the spline energy in world
 * units. Summed over the processes of a distributed render they give the whole volume's
 * energies (up to the coupling of neighbouring slices across piece boundaries).
 */
inline std::array<double, 5> OwnedEnergies(vtkSplineWaveletPyramid* p, const SlabPiece& piece, int level)
{
  std::array<double, 5> e{ { 0, 0, 0, 0, 0 } };
  if (piece.Empty())
  {
    return e;
  }
  auto energy = [&](int j, int role) {
    vtkImageData* img = p->GetLevelImage(j, role);
    if (!img)
    {
      return -1.0;
    }
    LevelView v;
    VolumeGeometry g;
    int d[3];
    img->GetDimensions(d);
    vtkDataArray* steps = img->GetFieldData()->GetArray("Log2Step");
    const int log2z = (steps && steps->GetNumberOfTuples() == 3) ? static_cast<int>(steps->GetTuple1(2)) : 0;
    int first = 0, end = 0;
    OwnedSliceRange(piece, log2z, d[2], first, end);
    return p->ComputeSliceEnergy(j, role, first, end);
  };
  e[0] = std::max(0.0, energy(0, 0));
  for (int i = 0; i < level; ++i)
  {
    e[1] += std::max(0.0, energy(i, 1));
  }
  e[2] = std::max(0.0, energy(level, 0));
  const double dj = energy(level, 1);
  e[3] = std::max(0.0, dj);
  e[4] = dj < 0 ? 1.0 : 0.0;
  return e;
}

/// vtkSplineWaveletPyramid::PredictError (or the truncation error alone) from summed OwnedEnergies.
inline double ErrorFromEnergies(const std::array<double, 5>& e, double splatError, bool truncationOnly)
{
  const double t = e[0] > 0 ? std::min(1.0, std::sqrt(e[1] / e[0])) : 0.0;
  if (truncationOnly)
  {
    return t;
  }
  const double ratio = (e[4] > 0 || !(e[2] > 0)) ? 1.0 : std::min(1.0, std::sqrt(e[3] / e[2]));
  const double g = splatError * ratio;
  return std::sqrt(t * t + g * g);
}
} // namespace wsplat
#endif
