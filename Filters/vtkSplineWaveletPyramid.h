// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkSplineWaveletPyramid
 * @brief   L2-optimal polynomial spline pyramid of a volume (B-spline coefficients per level)
 *
 * vtkSplineWaveletPyramid turns a single-component vtkImageData of any scalar
 * type into the spline wavelet pyramid that vtkWaveletSplatVolumeMapper
 * splats from: level 0 holds the B-spline coefficients of the interpolating
 * spline of the input (direct B-spline transform, mirror boundaries), level
 * j+1 the orthogonal L2 projection of level j onto splines of twice the step
 * (REDUCE), and detail j the residual, so that EXPAND(level j+1) + detail j
 * reconstructs level j exactly (Unser, Aldroubi, Eden, "The L2 polynomial
 * spline pyramid", IEEE TPAMI 15(4), 1993). The numerics live in
 * wsplatPyramid.h and wsplatBSpline.h, free of VTK types.
 *
 * Input: a vtkImageData, or a pyramid this filter wrote (IsPyramid: e.g. a
 * .vtm file read back), which is passed through with its energies.
 *
 * Output: a vtkMultiBlockDataSet whose blocks are vtkImageData named
 * "approx_<j>" (j = 0..L) and "detail_<j>" (j = 0..L-1, when details are
 * computed). Each keeps the input's origin and direction matrix; its spacing
 * is the input spacing times 2^j along every reduced axis, so that
 * coefficient k sits at the world position of its basis function's centre.
 * Field data "Level", "Degree" and "Role" (0 approximation, 1 detail) tag
 * each block, "SplineEnergy" holds its spline's squared L2 norm (world units), so the output can be written with vtkXMLMultiBlockDataWriter
 * (or each block with vtkXMLImageDataWriter) and inspected in ParaView.
 *
 * This is the standard pyramid (odd degrees, coarse node l on fine node 2l),
 * not the centred one. Axes with fewer than 3 samples are not reduced.
 * Even-length levels are padded by one mirrored coefficient (see
 * wsplatPyramid.h), so level sizes go 256 -> 129 -> 65 -> ... -> 2.
 *
 * Input that is empty, has more than one component, or holds NaN or Inf
 * is refused with an error (no output). Threaded with vtkSMPTools (results
 * do not depend on the number of threads); reports progress; honours
 * AbortExecute between levels. Does not stream: the whole extent is used.
 * In a parallel pipeline (pieces, as ParaView asks for them) the pyramid of a piece would not be
 * a piece of the pyramid, so piece 0 builds the whole image's pyramid and the other pieces are
 * empty, without error (vtkWaveletSplatVolumeMapper distributes the splatting itself).
 * Memory: the build peaks at about 8 bytes per input voxel beside the input
 * itself (float levels: level 0 and its detail; the coarser levels add 1/7;
 * the coefficient arrays are handed to the output without a copy), measured
 * 12.8-14.5 bytes per voxel for a whole `wsplat render` of a float input of
 * 384^3-1024^3 (docs/performance.md); about 25-40 ns per voxel on 2 cores.
 *
 * @sa vtkImageBSplineCoefficients vtkWaveletSplatVolumeMapper
 */
#ifndef vtkSplineWaveletPyramid_h
#define vtkSplineWaveletPyramid_h

#include "WaveletSplatModule.h" // for export macro
#include "vtkImageAlgorithm.h"

class vtkImageData;
class vtkMultiBlockDataSet;

class WAVELETSPLAT_EXPORT vtkSplineWaveletPyramid : public vtkImageAlgorithm
{
public:
  static vtkSplineWaveletPyramid* New();
  vtkTypeMacro(vtkSplineWaveletPyramid, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Spline degree: 1, 3 (default) or 5.
   */
  vtkSetClampMacro(SplineDegree, int, 1, 5);
  vtkGetMacro(SplineDegree, int);
  ///@}

  ///@{
  /**
   * Number of REDUCE steps; -1 (default) builds every level down to 1-2
   * coefficients per axis. Larger values are clamped to that maximum.
   */
  vtkSetClampMacro(NumberOfLevels, int, -1, 64);
  vtkGetMacro(NumberOfLevels, int);
  ///@}

  ///@{
  /**
   * Compute and output the detail (wavelet) images. Default on; off halves the
   * memory when only the approximations are rendered.
   */
  vtkSetMacro(ComputeDetails, vtkTypeBool);
  vtkGetMacro(ComputeDetails, vtkTypeBool);
  vtkBooleanMacro(ComputeDetails, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Coefficient type of the output: VTK_FLOAT (default) or VTK_DOUBLE. Lines
   * are always filtered in double.
   */
  vtkSetMacro(OutputScalarType, int);
  vtkGetMacro(OutputScalarType, int);
  void SetOutputScalarTypeToFloat() { this->SetOutputScalarType(VTK_FLOAT); }
  void SetOutputScalarTypeToDouble() { this->SetOutputScalarType(VTK_DOUBLE); }
  ///@}

  ///@{
  /**
   * Hounsfield input (default off): the input holds a CT in Hounsfield units and the pyramid is
   * built from the attenuation mu = MuWater (1 + HU / 1000), clamped at 0 (wsplatHounsfield.h),
   * the values `wsplat render --hu` renders. MuWater: the attenuation of water per world unit of
   * the input's spacing (default 0.0193, per mm; > 0). Off, the input's values are the spline's.
   */
  vtkSetMacro(HounsfieldInput, vtkTypeBool);
  vtkGetMacro(HounsfieldInput, vtkTypeBool);
  vtkBooleanMacro(HounsfieldInput, vtkTypeBool);
  vtkSetClampMacro(MuWater, double, 1e-30, VTK_DOUBLE_MAX);
  vtkGetMacro(MuWater, double);
  ///@}

  /// The smallest input value of the last build (before any Hounsfield conversion; +inf before
  /// a build or for a pyramid input): wsplat::LooksLikeHounsfield(GetInputMinimum()) tells the
  /// mapper and the projector to warn about raw Hounsfield units.
  vtkGetMacro(InputMinimum, double);

  /// The output of the last update (GetOutput() is vtkImageAlgorithm's image output and returns
  /// nullptr here: the output is this multiblock).
  vtkMultiBlockDataSet* GetPyramid();

  /**
   * True when `data` is a pyramid this filter wrote: a vtkMultiBlockDataSet with a block named
   * "approx_0" tagged with Role, Level and Degree (e.g. read back from a .vtm file). Such an input
   * is passed through (no rebuild): its energies come from the blocks' "SplineEnergy" field data,
   * or are computed from the coefficients when absent; its degree must equal SplineDegree.
   */
  static bool IsPyramid(vtkDataObject* data);

  /// Number of approximation levels of the last update (REDUCE steps + 1), 0 before.
  int GetNumberOfOutputLevels();

  /// Approximation (role 0) or detail (role 1) image of level j of the last update, or nullptr.
  vtkImageData* GetLevelImage(int level, int role = 0);

  /// Relative L2 energy of the details dropped by rendering level j: sqrt(sum_{i<j} |d_i|^2)/|f_0|.
  double GetTruncationError(int level);

  /// Squared L2 norm (world units) of the level-j spline of the last update; 0 if there is none.
  double GetApproximationEnergy(int level);

  /**
   * Squared L2 norm (world units) of the level-j approximation (role 0) or detail (role 1) spline
   * restricted to its coefficient slices [firstSlice, endSlice) along the third axis (mirror-
   * extended at the ends of the range; clamped to the slices there are). Distributed renders add
   * these over the slices each process owns to get the energies of the whole volume.
   */
  double ComputeSliceEnergy(int level, int role, int firstSlice, int endSlice);

  /**
   * Relative energy of the top octave of level j: sqrt(|d_j|^2 / |c_j|^2) (1 on the coarsest
   * level, which has no detail). Scales the per-splat grid error of eq. (10) into an estimate of
   * the image error: the grid error falls on the highest frequencies of the level.
   */
  double GetDetailRatio(int level);

  /**
   * Predicted relative L2 error of rendering level j with a grid whose per-splat error (eq. (10))
   * is splatError: sqrt(truncation^2 + (splatError * detail ratio)^2).
   */
  double PredictError(int level, double splatError);

  /// Wall time of the last update, in seconds.
  vtkGetMacro(LastBuildSeconds, double);

protected:
  vtkSplineWaveletPyramid();
  ~vtkSplineWaveletPyramid() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int AdoptPyramid(vtkMultiBlockDataSet* input, vtkMultiBlockDataSet* output);
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int SplineDegree = 3;
  int NumberOfLevels = -1;
  vtkTypeBool ComputeDetails = 1;
  int OutputScalarType = VTK_FLOAT;
  vtkTypeBool HounsfieldInput = 0;
  double MuWater = 0.0193;
  double InputMinimum = VTK_DOUBLE_MAX;
  double LastBuildSeconds = 0.0;

private:
  vtkSplineWaveletPyramid(const vtkSplineWaveletPyramid&) = delete;
  void operator=(const vtkSplineWaveletPyramid&) = delete;
  struct Internals;
  Internals* Internal;
};

#endif
