// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatCommon.h
 * @brief What the wsplat subcommands share: VTK error capture, the pyramid with a progress line,
 * loading INPUT, writing a projection as .vti or .png, and errors against the phantoms' closed
 * forms.
 */
#ifndef wsplatCommon_h
#define wsplatCommon_h

#include "vtkCommand.h"
#include "vtkImageData.h"
#include "vtkSmartPointer.h"

#include "vtkSplineWaveletPyramid.h"
#include "wsplatCommandLine.h"
#include "wsplatRenderer.h"

#include <string>
#include <vector>

namespace wsplatcli
{
/// Collects VTK error messages so that the CLI can report them and fail.
class ErrorObserver : public vtkCommand
{
public:
  static ErrorObserver* New() { return new ErrorObserver; }
  void Execute(vtkObject*, unsigned long, void* data) override;
  bool Failed = false;
  std::string Message; ///< the first message: the algorithm's own, not the executive's summary
};

struct PyramidData
{
  vtkSmartPointer<vtkSplineWaveletPyramid> Filter;
  double Seconds = 0;
};

/// The pyramid of `img` (levels < 0: as many as the size allows), with a progress line on a
/// terminal; Fail on error, the message prefixed with `source` (the input's name) when given.
PyramidData BuildPyramid(
  vtkImageData* img, int degree, int levels, bool details, bool dbl, const std::string& source = std::string());

/// ReadVolume (wsplatIO.h) or Fail.
vtkSmartPointer<vtkImageData> Load(const std::string& input, const std::string& grid = std::string());

/// Write the float projection as .vti (line integrals) or as a windowed 8-bit .png; Fail on error.
void WriteImage(const std::string& path, const std::vector<float>& image, int w, int h, double pixel);

/// Relative L2 error of `image` on `screen` against the closed-form X-ray of phantom INPUT
/// (blobs: Gaussian integrals; ellipsoid: chord length); -1 when INPUT has no closed form.
double ReferenceError(const std::string& input, const std::vector<float>& image, const wsplat::Screen& screen);

/// True when INPUT is a phantom with a closed-form X-ray (what --reference needs).
bool HasClosedForm(const std::string& input);

/// Fail unless DISPLAY is set (Debian's VTK renders through GLX).
void RequireDisplay(const char* what);
} // namespace wsplatcli
#endif
