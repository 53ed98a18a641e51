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
#include "wsplatRenderer.h"

#include <string>

namespace wsplat
{
/// The screen of `wsplat render` for the projector's view of a volume (throws on a bad view).
Screen ProjectorScreen(vtkWaveletSplatProjector* p, const VolumeGeometry& geometry, const pyramid::Dims& size);
/// What is wrong with the projector's parameters (empty when nothing).
std::string ProjectorParameterError(vtkWaveletSplatProjector* p);
/// Method 2 on slice stencils with the projector's step, degrees and skip, threaded by vtkSMPTools.
RenderOptions ProjectorOptions(vtkWaveletSplatProjector* p);
} // namespace wsplat
#endif
