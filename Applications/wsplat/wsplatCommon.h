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
#include "wsplatHounsfield.h"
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

/// A pyramid written by `wsplat pyramid --output P.vtm`, passed through the filter (no rebuild);
/// Fail when it is not one or its degree is not `degree`.
PyramidData LoadPyramidFile(const std::string& path, int degree);

/// ReadVolume (wsplatIO.h) or Fail.
vtkSmartPointer<vtkImageData> Load(const std::string& input, const std::string& grid = std::string());

/// How a projection becomes a displayed PNG (the float formats ignore it).
struct DisplayOptions
{
  int PngBits = 8;      ///< 8 or 16 (--png-bits)
  bool Window = false;  ///< --window LO,HI given: LO -> black, HI -> white; else [0, max]
  double Low = 0, High = 1;
  bool Invert = false;  ///< --invert: white at LO, black at HI
};

/// The extensions WriteImage writes: float32 images (.vti, .mha, .mhd, .nii, .nii.gz, .tif, .tiff)
/// and the displayed .png.
bool IsImageOutput(const std::string& path);
/// The extensions list for messages: ".vti, .mha, .mhd, .nii, .nii.gz, .tif, .tiff or .png".
const char* ImageOutputTypes();

/**
 * Write the float projection (w x h, row j = screen y) with the detector's geometry (spacing
 * du, dv; origin -(w-1)/2 du, -(h-1)/2 dv: the detector's centre at 0): float32 values in .vti (XML),
 * .mha/.mhd (MetaImage), .nii/.nii.gz (NIfTI-1) and .tif/.tiff; .png is the displayed image
 * (`display`). Fail on error.
 */
void WriteImage(const std::string& path, const std::vector<float>& image, int w, int h, double du, double dv,
  const DisplayOptions& display = DisplayOptions());

/// --hu: the attenuation mu = muWater (1 + HU / 1000) of Hounsfield units, clamped at 0 (air and
/// below), as a float image with the input's geometry.
vtkSmartPointer<vtkImageData> HounsfieldToAttenuation(vtkImageData* hu, double muWater);

/// The smallest scalar of `img` (+inf when it has none).
double SmallestValue(vtkImageData* img);

/// A minimum in [-3100, -900] looks like air in Hounsfield units (CT padding reaches -3024).
using wsplat::LooksLikeHounsfield;

/// Relative L2 error of `image` on `screen` against the closed-form X-ray of phantom INPUT
/// (blobs: Gaussian integrals; ellipsoid: chord length); -1 when INPUT has no closed form.
double ReferenceError(const std::string& input, const std::vector<float>& image, const wsplat::Screen& screen);

/// True when INPUT is a phantom with a closed-form X-ray (what --reference needs).
bool HasClosedForm(const std::string& input);

/// Fail unless DISPLAY is set (Debian's VTK renders through GLX).
void RequireDisplay(const char* what);
} // namespace wsplatcli
#endif
