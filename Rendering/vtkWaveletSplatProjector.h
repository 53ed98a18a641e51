// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWaveletSplatProjector
 * @brief   X-ray (line integrals) of a volume as a float image, without a render window
 *
 * vtkWaveletSplatProjector renders the X-ray of its input with least-squares wavelet splats
 * (Method 2 of Horbelt, Vetterli and Unser on the slice grid, as vtkWaveletSplatVolumeMapper and
 * `wsplat render` do) into a vtkImageData of Size x Size x 1 float line integrals in world units
 * ("LineIntegral"), with the screen's geometry: spacing = the pixel size, origin
 * -(Size-1)/2 pixel so that the screen centre is at 0; row j is screen y. No OpenGL, no display:
 * for scripts, DRR generation and NumPy (`waveletsplat.xray`).
 *
 * Geometry, as `wsplat render` (its --help): rays along t = the normalised Direction; screen
 * x = t x v and y = v, v = ViewUp made orthogonal to t; the screen is centred on the centre of
 * the volume's world bounding box. PixelSize 0 fits the whole volume. CameraDistance D > 0: the
 * cone beam from centre - D t with the full ViewAngle A, pixel 2 D tan(A/2) / Size. The output
 * equals `wsplat render` of the same volume and options (no --level auto) to float rounding.
 *
 * Input: a vtkImageData (its pyramid is built once and kept until the input or SplineDegree
 * changes; a new view only re-splats) or a pyramid (vtkSplineWaveletPyramid::IsPyramid).
 *
 * Thread safety: one Update at a time per object; threaded with vtkSMPTools inside.
 *
 * @sa vtkWaveletSplatVolumeMapper vtkSplineWaveletPyramid
 */
#ifndef vtkWaveletSplatProjector_h
#define vtkWaveletSplatProjector_h

#include "WaveletSplatModule.h" // for export macro
#include "vtkImageAlgorithm.h"

class vtkSplineWaveletPyramid;

class WAVELETSPLAT_EXPORT vtkWaveletSplatProjector : public vtkImageAlgorithm
{
public:
  static vtkWaveletSplatProjector* New();
  vtkTypeMacro(vtkWaveletSplatProjector, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// View direction t (default 0, 0, 1) and up (default 0, 1, 0; not parallel to t).
  vtkSetVector3Macro(Direction, double);
  vtkGetVector3Macro(Direction, double);
  vtkSetVector3Macro(ViewUp, double);
  vtkGetVector3Macro(ViewUp, double);
  ///@}

  ///@{
  /// Screen size in pixels (default 512, range [1, 16384]) and pixel size in world units (default
  /// 0: the whole volume fits; parallel rays only).
  vtkSetClampMacro(Size, int, 1, 16384);
  vtkGetMacro(Size, int);
  vtkSetClampMacro(PixelSize, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(PixelSize, double);
  ///@}

  ///@{
  /// Cone beam: camera distance D before the centre (default 0: parallel rays) and full view
  /// angle in degrees (default 30, range (0, 170)).
  vtkSetClampMacro(CameraDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(CameraDistance, double);
  vtkSetClampMacro(ViewAngle, double, 0.01, 169.99);
  vtkGetMacro(ViewAngle, double);
  ///@}

  ///@{
  /// Pyramid level (default 0), grid step h of level 0 in voxels (default 1, range [1/64, 64];
  /// level j uses 2^j h), grid degree (0, 1, 3 default, 5) and volume spline degree (1, 3, 5).
  vtkSetClampMacro(Level, int, 0, 64);
  vtkGetMacro(Level, int);
  vtkSetClampMacro(Step, double, 1.0 / 64, 64.0);
  vtkGetMacro(Step, double);
  vtkSetMacro(GridDegree, int);
  vtkGetMacro(GridDegree, int);
  vtkSetClampMacro(SplineDegree, int, 1, 5);
  vtkGetMacro(SplineDegree, int);
  ///@}

  ///@{
  /// Skip the smallest coefficients whose splats together cannot change the image by more than
  /// this fraction of the predicted error (default 0.1, as `wsplat render --skip-fraction`; 0: off).
  vtkSetClampMacro(SkipFraction, double, 0.0, 0.999);
  vtkGetMacro(SkipFraction, double);
  ///@}

  ///@{
  /// The last update: level rendered, predicted relative L2 error, seconds of the frame (splat
  /// and filters, the pyramid excluded) and of the pyramid (0 when it was re-used).
  vtkGetMacro(LastLevel, int);
  vtkGetMacro(LastPredictedError, double);
  vtkGetMacro(LastFrameSeconds, double);
  vtkGetMacro(LastPyramidSeconds, double);
  ///@}

  /// The pyramid filter (its output after an update).
  vtkSplineWaveletPyramid* GetPyramidFilter();

protected:
  vtkWaveletSplatProjector();
  ~vtkWaveletSplatProjector() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double Direction[3] = { 0, 0, 1 };
  double ViewUp[3] = { 0, 1, 0 };
  int Size = 512;
  double PixelSize = 0;
  double CameraDistance = 0;
  double ViewAngle = 30;
  int Level = 0;
  double Step = 1;
  int GridDegree = 3;
  int SplineDegree = 3;
  double SkipFraction = 0.1;
  int LastLevel = -1;
  double LastPredictedError = 0, LastFrameSeconds = 0, LastPyramidSeconds = 0;

private:
  vtkWaveletSplatProjector(const vtkWaveletSplatProjector&) = delete;
  void operator=(const vtkWaveletSplatProjector&) = delete;
  struct Internals;
  Internals* Internal;
};
#endif
