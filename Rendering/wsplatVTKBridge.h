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

#include "vtkCallbackCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include "vtkSplineWaveletPyramid.h"
#include "wsplatErrorModel.h"
#include "wsplatRenderer.h"
#include "wsplatSlabs.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

namespace wsplat
{
/// `to` reports the progress of `from` (an internal filter, e.g. its pyramid) as its own
/// ProgressEvent; `to` must outlive `from`'s updates.
inline void RelayProgress(vtkAlgorithm* from, vtkAlgorithm* to)
{
  vtkNew<vtkCallbackCommand> relay;
  relay->SetClientData(to);
  relay->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
    static_cast<vtkAlgorithm*>(self)->UpdateProgress(static_cast<vtkAlgorithm*>(caller)->GetProgress());
  });
  from->AddObserver(vtkCommand::ProgressEvent, relay);
}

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
  vtkDataArray* first = img->GetFieldData()->GetArray("LatticeFirst");
  for (int k = 0; k < 3; ++k)
  {
    view.Size[k] = static_cast<std::size_t>(dims[k]);
    view.Log2Step[k] = (steps && steps->GetNumberOfTuples() == 3) ? static_cast<int>(steps->GetTuple1(k)) : 0;
    view.First[k] = (first && first->GetNumberOfTuples() == 3) ? static_cast<long long>(first->GetTuple1(k)) : 0;
    // The share of each basis function's mass inside the object's domain (coarse pyramid levels).
    vtkDoubleArray* share =
      vtkDoubleArray::SafeDownCast(img->GetFieldData()->GetArray(("DomainFraction" + std::to_string(k)).c_str()));
    view.Fraction[k] = share && share->GetNumberOfTuples() == dims[k]
      ? wsplat::DomainShare(share->GetPointer(0), static_cast<std::size_t>(dims[k]))
      : nullptr;
  }
  double o[3], s[3];
  img->GetOrigin(o);
  img->GetSpacing(s);
  vtkMatrix3x3* d = img->GetDirectionMatrix();
  for (int r = 0; r < 3; ++r)
  {
    // The geometry is the level-0 lattice's: the image origin is that of lattice index First.
    geometry.Origin[r] = o[r];
    for (int c = 0; c < 3; ++c)
    {
      geometry.Origin[r] -= d->GetElement(r, c) * s[c] * static_cast<double>(view.First[c]);
    }
    geometry.Spacing[r] = s[r] / std::ldexp(1.0, view.Log2Step[r]);
    for (int c = 0; c < 3; ++c)
    {
      geometry.Direction[c][r] = d->GetElement(r, c); // glm is column-major
    }
  }
  return true;
}

/**
 * The levels 0 .. n - 1 of a built pyramid that its error model reads (wsplatErrorModel.h), as views
 * over the pyramid's images (which must outlive them): the `levels` asked for, at least three where
 * the pyramid has them (the model's low band of the spectrum comes from level 2).
 */
inline std::vector<LevelView> ErrorModelLevels(vtkSplineWaveletPyramid* p, int levels)
{
  const int n = std::min(std::max(levels, 3), p->GetNumberOfOutputLevels());
  std::vector<LevelView> views(static_cast<std::size_t>(std::max(n, 0)));
  for (std::size_t j = 0; j < views.size(); ++j)
  {
    VolumeGeometry unused;
    LevelFromImage(p->GetLevelImage(static_cast<int>(j)), views[j], unused);
  }
  return views;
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
 * Spline energies (world units) of the slices a piece owns, for levels 0..maxLevel:
 * {E(c_0), E(d_0), E(c_1), E(d_1), ...}, with E(d_j) = NaN where level j has no detail. Each is
 * the owned rows of the quadratic form c^T G c with all its columns: with L and R the `band`
 * slices on either side of the owned ones O (ghosts of the piece), (E(L+O) + E(O+R) - E(L) - E(R)) / 2
 * = E(O) + the cross terms of O with its neighbours. Summed over the processes of a distributed
 * render they give the whole volume's energies (to the ghosts' 1e-7); an empty piece gives zeros.
 */
inline std::vector<double> OwnedLevelEnergies(vtkSplineWaveletPyramid* p, const SlabPiece& piece, int maxLevel)
{
  std::vector<double> e(2 * static_cast<std::size_t>(maxLevel + 1), 0.0);
  if (piece.Empty())
  {
    return e;
  }
  for (int j = 0; j <= maxLevel; ++j)
  {
    for (int role = 0; role < 2; ++role)
    {
      vtkImageData* img = p->GetLevelImage(j, role);
      double& out = e[2 * j + role];
      if (!img)
      {
        out = role == 1 ? std::nan("") : 0.0;
        continue;
      }
      int d[3];
      img->GetDimensions(d);
      vtkDataArray* steps = img->GetFieldData()->GetArray("Log2Step");
      vtkDataArray* lattice = img->GetFieldData()->GetArray("LatticeFirst");
      const int log2z = (steps && steps->GetNumberOfTuples() == 3) ? static_cast<int>(steps->GetTuple1(2)) : 0;
      const long long firstZ = (lattice && lattice->GetNumberOfTuples() == 3) ? static_cast<long long>(lattice->GetTuple1(2)) : 0;
      int first = 0, end = 0;
      OwnedSliceRange(piece, log2z, firstZ, d[2], first, end);
      if (end <= first)
      {
        continue;
      }
      // Basis functions of degree n couple slices less than n + 1 apart.
      const int band = p->GetSplineDegree() + 1;
      out = 0.5 *
        (p->ComputeSliceEnergy(j, role, first - band, end) + p->ComputeSliceEnergy(j, role, first, end + band) -
          p->ComputeSliceEnergy(j, role, first - band, first) - p->ComputeSliceEnergy(j, role, end, end + band));
    }
  }
  return e;
}

/// What ErrorFromEnergies needs for level j: {E(c_0), sum_{i<j} E(d_i), E(c_j), E(d_j), no detail}.
inline std::array<double, 5> EnergiesForLevel(const std::vector<double>& levelEnergies, int j)
{
  std::array<double, 5> e{ { levelEnergies[0], 0.0, levelEnergies[2 * j], levelEnergies[2 * j + 1], 0.0 } };
  for (int i = 0; i < j; ++i)
  {
    e[1] += levelEnergies[2 * i + 1];
  }
  e[4] = std::isnan(e[3]) ? 1.0 : 0.0;
  return e;
}

/// vtkSplineWaveletPyramid::GetDetailRatio from EnergiesForLevel.
inline double DetailRatioFromEnergies(const std::array<double, 5>& e)
{
  return (e[4] > 0 || !(e[2] > 0)) ? 1.0 : std::min(1.0, std::sqrt(e[3] / e[2]));
}

/// vtkSplineWaveletPyramid::PredictError (or the truncation error alone) from EnergiesForLevel.
inline double ErrorFromEnergies(const std::array<double, 5>& e, double splatError, bool truncationOnly)
{
  const double t = e[0] > 0 ? std::min(1.0, std::sqrt(e[1] / e[0])) : 0.0;
  if (truncationOnly)
  {
    return t;
  }
  const double g = splatError * DetailRatioFromEnergies(e);
  return std::sqrt(t * t + g * g);
}
} // namespace wsplat
#endif
