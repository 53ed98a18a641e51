// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file vtkWaveletSplatProjectorView.h
 * @brief Internal to vtkWaveletSplatProjector and vtkWaveletSplatBackProjector (not installed):
 * the screen and render options their parameters stand for, so that the X-ray and its adjoint
 * are the same linear map.
 */
#ifndef vtkWaveletSplatProjectorView_h
#define vtkWaveletSplatProjectorView_h

#include "vtkWaveletSplatProjector.h"
#include "wsplatDeviceGeometry.h"
#include "wsplatRenderer.h"

#include <string>

namespace wsplat
{
/// One view's parameters, as the projector's Set/Get groups state them.
struct ProjectorView
{
  double Direction[3] = { 0, 0, 1 };
  double ViewUp[3] = { 0, 1, 0 };
  int Size[2] = { 512, 512 };
  double PixelSpacing[2] = { 0.0, 0.0 };
  double CameraDistance = 0.0;
  double ViewAngle = 30.0;
  double SourceToDetectorDistance = 0.0;
  bool UseIsocenter = false;
  double Isocenter[3] = { 0, 0, 0 };
  bool UsePrincipalPoint = false;
  double PrincipalPoint[2] = { 0, 0 };
  bool UseProjectionMatrix = false;
  ProjectionMatrix Matrix{};
};
/// The device view of a projector view (wsplatDeviceGeometry.h; throws on a bad direction).
DeviceView DeviceViewOf(const ProjectorView& view);
/// The pixel spacing of the projector's output image: the detector's (du, dv at the
/// SourceToDetectorDistance), else the screen's pixel at the isocentre's depth.
std::array<double, 2> ProjectorDetectorPixel(const ProjectorView& view, const Screen& screen);
/// The projector's own view.
ProjectorView ProjectorOwnView(vtkWaveletSplatProjector* p);
/// The screen of `wsplat render` for a view of a volume (throws on a bad view).
Screen ProjectorScreen(const ProjectorView& view, const VolumeGeometry& geometry, const pyramid::Dims& size);
Screen ProjectorScreen(vtkWaveletSplatProjector* p, const VolumeGeometry& geometry, const pyramid::Dims& size);
/// What is wrong with the projector's parameters and its view (empty when nothing).
std::string ProjectorParameterError(vtkWaveletSplatProjector* p, const ProjectorView& view);
std::string ProjectorParameterError(vtkWaveletSplatProjector* p);
/// Method 2 on slice stencils with the projector's step, degrees and skip, threaded by vtkSMPTools.
RenderOptions ProjectorOptions(vtkWaveletSplatProjector* p);
} // namespace wsplat
#endif
