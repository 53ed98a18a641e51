// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWaveletSplatProjector
 * @brief   X-ray (line integrals) of a volume as a float image, without a render window
 *
 * vtkWaveletSplatProjector renders the X-ray of its input with least-squares wavelet splats
 * (Method 2 of Horbelt, Vetterli and Unser on the slice grid, as vtkWaveletSplatVolumeMapper and
 * `wsplat render` do) into a vtkImageData of W x H x 1 float line integrals in world units
 * ("LineIntegral", W x H = DetectorSize), with the detector's geometry: spacing = its pixel
 * (du, dv), origin -(W-1)/2 du, -(H-1)/2 dv so that the detector's centre is at 0; row j is
 * screen y. No OpenGL, no display: for scripts, DRR generation and NumPy (`waveletsplat.xray`).
 *
 * Geometry, as `wsplat render` (its --help; wsplatDeviceGeometry.h): rays along t = the
 * normalised Direction; screen x = t x v and y = v, v = ViewUp made orthogonal to t; the
 * principal ray passes through the Isocenter (default: the centre of the volume's world bounding
 * box) and hits the PrincipalPoint (default: the detector's centre). PixelSpacing 0 fits the
 * whole volume. CameraDistance D > 0: the cone beam from isocentre - D t with the full vertical
 * ViewAngle A, pixel 2 D tan(A/2) / H, or with SourceToDetectorDistance S the detector's
 * PixelSpacing at S. A ProjectionMatrix (UseProjectionMatrixOn) replaces all of these but the
 * DetectorSize. The output equals `wsplat render` of the same volume and options (no --level
 * auto) to float rounding.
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
  /// The detector: W x H pixels (default 512 x 512, range [1, 16384] each; SetSize(N) sets
  /// N x N, GetSize returns W) and its pixel spacing du, dv in world units (default 0, 0: the
  /// whole volume fits; parallel rays, or a cone beam with SourceToDetectorDistance; SetPixelSize(P)
  /// sets P x P, GetPixelSize returns du).
  void SetSize(int n);
  int GetSize() { return this->DetectorSize[0]; }
  vtkSetVector2Macro(DetectorSize, int);
  vtkGetVector2Macro(DetectorSize, int);
  void SetPixelSize(double p);
  double GetPixelSize() { return this->PixelSpacing[0]; }
  vtkSetVector2Macro(PixelSpacing, double);
  vtkGetVector2Macro(PixelSpacing, double);
  ///@}

  ///@{
  /// Cone beam: source-to-isocentre distance D (CameraDistance, default 0: parallel rays), full
  /// vertical view angle in degrees (default 30, range (0, 170); when no PixelSpacing is given) and
  /// the source-to-detector distance S (default 0: the pixels are measured at the isocentre's
  /// depth; > 0: PixelSpacing is the detector's, seen at the isocentre as du D / S).
  vtkSetClampMacro(CameraDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(CameraDistance, double);
  vtkSetClampMacro(ViewAngle, double, 0.01, 169.99);
  vtkGetMacro(ViewAngle, double);
  vtkSetClampMacro(SourceToDetectorDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(SourceToDetectorDistance, double);
  ///@}

  ///@{
  /// The world point the principal ray passes through (used when UseIsocenter is on; default
  /// off: the centre of the volume's world bounding box) and the (fractional) pixel it hits (used
  /// when UsePrincipalPoint is on; default off: ((W-1)/2, (H-1)/2)).
  vtkSetVector3Macro(Isocenter, double);
  vtkGetVector3Macro(Isocenter, double);
  vtkSetMacro(UseIsocenter, vtkTypeBool);
  vtkGetMacro(UseIsocenter, vtkTypeBool);
  vtkBooleanMacro(UseIsocenter, vtkTypeBool);
  vtkSetVector2Macro(PrincipalPoint, double);
  vtkGetVector2Macro(PrincipalPoint, double);
  vtkSetMacro(UsePrincipalPoint, vtkTypeBool);
  vtkGetMacro(UsePrincipalPoint, vtkTypeBool);
  vtkBooleanMacro(UsePrincipalPoint, vtkTypeBool);
  ///@}

  ///@{
  /// A calibrated pinhole (used when UseProjectionMatrix is on; default off): 3 x 4, row major,
  /// world point -> homogeneous pixel (i, j, 1). It replaces Direction, ViewUp, the distances,
  /// the view angle, Isocenter and PrincipalPoint; skewed pixel axes are refused. PixelSpacing is
  /// then only the output's spacing (default: the pixel at the depth of the volume's centre).
  vtkSetVectorMacro(ProjectionMatrix, double, 12);
  vtkGetVectorMacro(ProjectionMatrix, double, 12);
  vtkSetMacro(UseProjectionMatrix, vtkTypeBool);
  vtkGetMacro(UseProjectionMatrix, vtkTypeBool);
  vtkBooleanMacro(UseProjectionMatrix, vtkTypeBool);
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
  /// Hounsfield input (default off), as `wsplat render --hu`: the input is a CT in Hounsfield units
  /// and the X-ray integrates the attenuation mu = MuWater (1 + HU / 1000), clamped at 0
  /// (wsplatHounsfield.h); MuWater per world unit of the spacing (default 0.0193, per mm). Off, an
  /// input that looks like raw Hounsfield units (smallest value in [-3100, -900]) gets one warning.
  vtkSetMacro(HounsfieldInput, vtkTypeBool);
  vtkGetMacro(HounsfieldInput, vtkTypeBool);
  vtkBooleanMacro(HounsfieldInput, vtkTypeBool);
  vtkSetClampMacro(MuWater, double, 1e-30, VTK_DOUBLE_MAX);
  vtkGetMacro(MuWater, double);
  ///@}

  ///@{
  /// The last update: level rendered, predicted relative L2 error against the level-0 X-ray (the
  /// error model's e(j, h) of wsplatErrorModel.h, built once per pyramid; as `wsplat render` reports
  /// it), seconds of the frame (splat and filters, the pyramid and the model excluded) and of the
  /// pyramid (0 when it was re-used).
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
  int DetectorSize[2] = { 512, 512 };
  double PixelSpacing[2] = { 0, 0 };
  double CameraDistance = 0;
  double ViewAngle = 30;
  double SourceToDetectorDistance = 0;
  double Isocenter[3] = { 0, 0, 0 };
  vtkTypeBool UseIsocenter = 0;
  double PrincipalPoint[2] = { 0, 0 };
  vtkTypeBool UsePrincipalPoint = 0;
  double ProjectionMatrix[12] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  vtkTypeBool UseProjectionMatrix = 0;
  int Level = 0;
  double Step = 1;
  int GridDegree = 3;
  int SplineDegree = 3;
  double SkipFraction = 0.1;
  vtkTypeBool HounsfieldInput = 0;
  double MuWater = 0.0193;
  bool HounsfieldWarned = false;
  int LastLevel = -1;
  double LastPredictedError = 0, LastFrameSeconds = 0, LastPyramidSeconds = 0;

private:
  vtkWaveletSplatProjector(const vtkWaveletSplatProjector&) = delete;
  void operator=(const vtkWaveletSplatProjector&) = delete;
  struct Internals;
  Internals* Internal;
};
#endif
