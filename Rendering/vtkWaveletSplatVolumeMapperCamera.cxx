// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatVolumeMapper::Internals: what the scene asks of a frame, the screen of the
// renderer's active camera (parallel or cone beam, the window centre, the horizontal view angle,
// the camera settings it cannot draw) and the clipping planes and cropping planes in world units.
#include "vtkWaveletSplatVolumeMapperInternals.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"
#include "vtkVolumeMapper.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <utility>

using wsplat::Collective;

void vtkWaveletSplatVolumeMapper::Internals::WarnAboutBlendMode(vtkWaveletSplatVolumeMapper* self)
{
  // The X-ray is the line integral of the volume (composite, VTK's default, is drawn as it: the
  // project's quantitative display, docs/mapper.md); Additive and AverageIntensity are drawn as
  // VTK draws them where the samples are at hand; other modes are named once with what is drawn.
  const int mode = self->GetBlendMode();
  const bool emission = mode == vtkVolumeMapper::ADDITIVE_BLEND || mode == vtkVolumeMapper::AVERAGE_INTENSITY_BLEND;
  if (emission && EmissionBlend(self))
  {
    // AverageIntensity's sample range (VTK skips the samples outside it) is not applied.
    double* range = self->GetAverageIPScalarRange();
    const bool all = range[0] <= VTK_FLOAT_MIN && range[1] >= VTK_FLOAT_MAX;
    if (mode == vtkVolumeMapper::AVERAGE_INTENSITY_BLEND && !all && !(this->BlendWarnings & (1u << 31)))
    {
      this->BlendWarnings |= 1u << 31;
      vtkWarningWithObjectMacro(self, "AverageIPScalarRange [" << range[0] << ", " << range[1]
                                      << "] is not applied: every sample along the ray counts in the average.");
    }
    return;
  }
  static const std::pair<int, const char*> undrawn[] = { { vtkVolumeMapper::MAXIMUM_INTENSITY_BLEND, "MaximumIntensity" },
    { vtkVolumeMapper::MINIMUM_INTENSITY_BLEND, "MinimumIntensity" }, { vtkVolumeMapper::ISOSURFACE_BLEND, "IsoSurface" },
    { vtkVolumeMapper::ADDITIVE_BLEND, "Additive" }, { vtkVolumeMapper::AVERAGE_INTENSITY_BLEND, "AverageIntensity" } };
  const auto it = std::find_if(std::begin(undrawn), std::end(undrawn), [mode](const auto& u) { return u.first == mode; });
  if (it == std::end(undrawn))
  {
    return;
  }
  const char* name = it->second;
  if (mode < 0 || mode >= 32 || (this->BlendWarnings & (1u << mode)))
  {
    return;
  }
  this->BlendWarnings |= 1u << mode;
  vtkWarningWithObjectMacro(self, "Blend mode " << name << " is not drawn"
                                  << (emission ? " for a pyramid input, image blocks or a parallel render (it needs "
                                                 "the samples of one process)"
                                               : "")
                                  << ": this mapper draws the X-ray, the line "
                                  "integral of the scalars (the composite mode's display: window/level and the "
                                  "property's colour function over the integrals; PreClassify weights the samples by "
                                  "the opacity function).");
}

void vtkWaveletSplatVolumeMapper::Internals::WarnAboutCamera(vtkWaveletSplatVolumeMapper* self, vtkCamera* cam)
{
  // What the X-ray's screen (rays normal to a focal plane of rectangular pixels) cannot draw: said
  // once per setting, and drawn without it.
  const double* shear = cam->GetViewShear();
  const struct
  {
    bool On;
    const char* Message;
  } unsupported[] = {
    { shear[0] != 0 || shear[1] != 0,
      "The camera's ViewShear (oblique rays against the focal plane) is not supported; the X-ray is drawn "
      "without the shear." },
    { cam->GetUseOffAxisProjection() != 0,
      "The camera's UseOffAxisProjection (a screen off the view axis) is not supported; the X-ray is drawn with "
      "the on-axis projection." },
    { cam->GetUseExplicitProjectionTransformMatrix() != 0,
      "The camera's explicit projection transform matrix is not supported; the X-ray is drawn from the camera's "
      "position, focal point, view up and angle (or parallel scale)." },
  };
  for (unsigned k = 0; k < sizeof(unsupported) / sizeof(unsupported[0]); ++k)
  {
    if (unsupported[k].On && !(this->CameraWarnings & (1u << k)))
    {
      this->CameraWarnings |= 1u << k;
      vtkWarningWithObjectMacro(self, << unsupported[k].Message);
    }
  }
}

bool vtkWaveletSplatVolumeMapper::Internals::MakeScreen(vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren,
  vtkVolume* vol, const Collective& all, wsplat::Screen& screen)
{
  // Screen from the camera. Parallel: the focal point's plane. Perspective: the rays from the
  // camera through the focal plane at the volume centre's depth (cone beam, exact).
  int* size = ren->GetSize();
  if (all.Min(size[0]) != all.Max(size[0]) || all.Min(size[1]) != all.Max(size[1]))
  {
    vtkErrorWithObjectMacro(self, "The processes of a parallel render have different viewport sizes.");
    return false;
  }
  if (size[0] < 1 || size[1] < 1)
  {
    return false;
  }
  vtkCamera* cam = ren->GetActiveCamera();
  this->WarnAboutCamera(self, cam);
  this->WarnAboutBlendMode(self);
  screen.Width = size[0];
  screen.Height = size[1];
  double dop[3], up[3], fp[3], pos[3];
  cam->GetDirectionOfProjection(dop);
  cam->GetViewUp(up);
  cam->GetFocalPoint(fp);
  cam->GetPosition(pos);
  try
  {
    screen.Frame = wsplat::FrameFromDirectionUp(glm::dvec3(dop[0], dop[1], dop[2]), glm::dvec3(up[0], up[1], up[2]));
  }
  catch (const std::exception& e)
  {
    vtkErrorWithObjectMacro(self, "Invalid camera: " << e.what());
    return false;
  }
  const glm::dvec3 t = screen.Frame.Direction;
  if (cam->GetParallelProjection())
  {
    screen.Center = glm::dvec3(fp[0], fp[1], fp[2]);
    screen.Pixel = 2.0 * cam->GetParallelScale() / screen.Height;
  }
  else
  {
    const double* c = vol->GetCenter();
    const glm::dvec3 p(pos[0], pos[1], pos[2]);
    // Rays start at the camera: a camera inside the volume's box (or with part of the box behind
    // it) would draw rays that do not exist.
    const double* b = vol->GetBounds();
    double nearest = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 8; ++k)
    {
      const glm::dvec3 corner(b[k & 1], b[2 + ((k >> 1) & 1)], b[4 + ((k >> 2) & 1)]);
      nearest = std::min(nearest, glm::dot(corner - p, t));
    }
    if (!(nearest > 0))
    {
      vtkErrorWithObjectMacro(self, "The perspective camera at (" << pos[0] << ", " << pos[1] << ", " << pos[2]
        << ") is inside the volume's bounding box or has part of it behind: move the camera out "
           "(Dolly out, or ResetCamera) or use a parallel projection. Frame skipped.");
      return false;
    }
    const double depth = std::max(1e-12, glm::dot(glm::dvec3(c[0], c[1], c[2]) - p, t));
    screen.Center = p + depth * t;
    screen.Perspective = self->GetExactPerspective() != 0;
    screen.Camera = p;
    // VTK's view angle spans the window's height, or its width with UseHorizontalViewAngle.
    screen.Pixel = wsplat::ConeBeamPixel(
      depth, cam->GetViewAngle(), cam->GetUseHorizontalViewAngle() ? screen.Width : screen.Height);
  }
  // A window centre wc (viewport units, [-1, 1]) puts the focal point at wc / 2 of the window left
  // and down of its middle: the middle shows focal point + wc / 2 x the window's world size (what
  // tiled screenshots, e.g. ParaView's magnified ones, render tile by tile).
  double wc[2];
  cam->GetWindowCenter(wc);
  screen.Center += 0.5 * wc[0] * screen.Width * screen.Pixel * screen.Frame.X +
    0.5 * wc[1] * screen.Height * screen.Pixel * screen.Frame.Y;

  return true;
}

void vtkWaveletSplatVolumeMapper::Internals::AddClipPlanes(
  vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, wsplat::RenderOptions& opt)
{
  // Clipping planes (world coordinates, the normal points into the kept half-space) and the
  // cropping sub-volume (data coordinates, mapped through the volume's matrix).
  if (self->ClippingPlanes)
  {
    self->ClippingPlanes->InitTraversal();
    while (vtkPlane* plane = self->ClippingPlanes->GetNextItem())
    {
      double o[3], n[3];
      plane->GetOrigin(o);
      plane->GetNormal(n);
      opt.ClipPlanes.emplace_back(n[0], n[1], n[2], -(n[0] * o[0] + n[1] * o[1] + n[2] * o[2]));
    }
  }
  if (self->Cropping)
  {
    if (self->CroppingRegionFlags != VTK_CROP_SUBVOLUME)
    {
      vtkWarningWithObjectMacro(self, "Only the sub-volume cropping mode (VTK_CROP_SUBVOLUME) is supported; cropping ignored.");
    }
    else
    {
      // Data-space planes x = c (normal +-e_a) -> world: n_w = M^-T n, d_w = d - n_w . t.
      vtkMatrix4x4* m = vol->GetMatrix();
      vtkNew<vtkMatrix4x4> inv;
      vtkMatrix4x4::Invert(m, inv);
      for (int a = 0; a < 3; ++a)
      {
        for (int side = 0; side < 2; ++side)
        {
          const double sign = side == 0 ? 1.0 : -1.0; // keep x >= min and x <= max
          const double c = self->CroppingRegionPlanes[2 * a + side];
          // Data plane: sign (x_a - c) >= 0, i.e. n = sign e_a, d = -sign c; world: x_d = inv x_w.
          double nw[3], dw = -sign * c;
          for (int k = 0; k < 3; ++k)
          {
            nw[k] = sign * inv->GetElement(a, k);
          }
          dw += sign * inv->GetElement(a, 3);
          opt.ClipPlanes.emplace_back(nw[0], nw[1], nw[2], dw);
        }
      }
    }
  }
}
