// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWaveletSplatBackProjector
 * @brief   The exact adjoint of vtkWaveletSplatProjector: an image back to a volume
 *
 * vtkWaveletSplatProjector is a linear map A from a volume's samples to an X-ray (with its
 * SkipFraction at 0; the automatic skip drops coefficients by their size). This filter computes
 * A^T y for an image y (its input: a W x H x 1 vtkImageData, W x H the DetectorSize, one float or double
 * component) as a volume of VolumeDimensions samples with VolumeSpacing and VolumeOrigin (the
 * geometry the projector's input would have, axis-aligned), double "Adjoint": <A x, y> =
 * <x, A^T y> to rounding for every x, the matched backprojector of iterative reconstruction and
 * the gradient of image losses (`waveletsplat.xray_adjoint`).
 *
 * It takes the projector's view parameters (Direction, ViewUp, DetectorSize, PixelSpacing,
 * CameraDistance, ViewAngle, SourceToDetectorDistance, Isocenter, PrincipalPoint,
 * ProjectionMatrix, Level, Step, GridDegree, SplineDegree; it derives from it for them;
 * SkipFraction is not used) and runs the forward's stages transposed in reverse order: the pixels' sampling, the
 * grid's Gram inverse, the splats (parallel or cone-beam slice grid, or the kernel table's
 * screen-aligned grid for parallel views beyond the slice grid's range), the REDUCE steps and the
 * interpolation prefilter (SplatRenderer::Adjoint, wsplat::pyramid::LevelAdjoint). Cone beams
 * that the projector renders with the kernel table (no slice axis suits them, as for slices 20
 * times thicker than the pixels seen from the side) are refused with an error.
 *
 * Thread safety: one Update at a time per object; threaded with vtkSMPTools inside.
 *
 * @sa vtkWaveletSplatProjector vtkSplineWaveletPyramid
 */
#ifndef vtkWaveletSplatBackProjector_h
#define vtkWaveletSplatBackProjector_h

#include "WaveletSplatModule.h" // for export macro
#include "vtkWaveletSplatProjector.h"



class WAVELETSPLAT_EXPORT vtkWaveletSplatBackProjector : public vtkWaveletSplatProjector
{
public:
  static vtkWaveletSplatBackProjector* New();
  vtkTypeMacro(vtkWaveletSplatBackProjector, vtkWaveletSplatProjector);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The volume's samples per axis (default 1, 1, 1), spacing (default 1, 1, 1) and the world
  /// position of sample (0, 0, 0) (default 0, 0, 0).
  vtkSetVector3Macro(VolumeDimensions, int);
  vtkGetVector3Macro(VolumeDimensions, int);
  vtkSetVector3Macro(VolumeSpacing, double);
  vtkGetVector3Macro(VolumeSpacing, double);
  vtkSetVector3Macro(VolumeOrigin, double);
  vtkGetVector3Macro(VolumeOrigin, double);
  ///@}

  ///@{
  /**
   * The views of a many-view adjoint (default none: the one view of the inherited parameters).
   * Each view: direction t and up (not parallel), camera distance (0: parallel rays), full view
   * angle in degrees (cone beams) and pixel size (0: the whole volume fits; parallel rays only),
   * as the projector's Set/Get groups of the same names. With K views the input has K slices.
   */
  void AddView(const double direction[3], const double viewUp[3], double cameraDistance, double viewAngle,
    double pixelSize);
  /// Add the current view parameters (every Set/Get group of the projector's view: isocentre,
  /// source-to-detector distance, pixel spacing, principal point, projection matrix) as a view.
  void AddCurrentView();
  void RemoveAllViews();
  int GetNumberOfViews();
  ///@}

protected:
  vtkWaveletSplatBackProjector();
  ~vtkWaveletSplatBackProjector() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int VolumeDimensions[3] = { 1, 1, 1 };
  double VolumeSpacing[3] = { 1, 1, 1 };
  double VolumeOrigin[3] = { 0, 0, 0 };

private:
  struct ViewList; // the added views
  ViewList* Views;
  vtkWaveletSplatBackProjector(const vtkWaveletSplatBackProjector&) = delete;
  void operator=(const vtkWaveletSplatBackProjector&) = delete;
};
#endif
