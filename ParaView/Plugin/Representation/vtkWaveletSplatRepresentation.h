// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWaveletSplatRepresentation
 * @brief   ParaView's volume representation of image data drawn by vtkWaveletSplatVolumeMapper.
 *
 * The "Wavelet Splat X-ray" representation type: everything of ParaView's image volume
 * representation (delivery, colour map of the coloured array, outline LOD), with the float X-ray
 * of vtkWaveletSplatVolumeMapper in place of the ray caster. Interactive renders (camera
 * dragging) use InteractiveLevel or InteractiveErrorBudget, still renders SplatLevel or
 * ErrorBudget, as in `wsplat view`.
 *
 * Parallel (pvbatch, pvserver with several ranks): each rank asks its input for the slab the
 * mapper renders (vtkWaveletSplatVolumeMapper::ComputePieceExtent: owned slices plus ghost
 * slices), and in REQUEST_RENDER, which ParaView sends to every rendering rank, the mapper
 * prepares the frame collectively: every rank splats the coefficients it owns, a rank with an
 * empty piece contributes zero, and the float images are summed. IceT then composites: rank 0
 * alone draws the summed image (with the whole volume's bounds), so no collective call waits
 * inside IceT's draw, which skips ranks with nothing visible. A reader without piece support
 * (its whole image on rank 0, nothing elsewhere) is rendered by rank 0 alone.
 *
 * Sparse input: the image blocks of vtkOpenVDBSparseReader (a partitioned dataset), which
 * ParaView's image volume representation renders only through vtkMultiBlockVolumeMapper, go to
 * the mapper as they are (its brick path); in parallel the rank holding them renders them.
 *
 * ProjectionFileName (empty by default): when set, rank 0 writes the float X-ray of every
 * render there (.vti), for regression tests and scripts that want the line integrals.
 *
 * @sa vtkWaveletSplatVolumeMapper vtkImageVolumeRepresentation
 */
#ifndef vtkWaveletSplatRepresentation_h
#define vtkWaveletSplatRepresentation_h

#include "vtkImageVolumeRepresentation.h"
#include "WaveletSplatParaViewRepresentationModule.h" // for export macro

class vtkWaveletSplatVolumeMapper;

class WAVELETSPLATPARAVIEWREPRESENTATION_EXPORT vtkWaveletSplatRepresentation : public vtkImageVolumeRepresentation
{
public:
  static vtkWaveletSplatRepresentation* New();
  vtkTypeMacro(vtkWaveletSplatRepresentation, vtkImageVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Forwarded to vtkWaveletSplatVolumeMapper (its defaults and ranges): the still level, the grid
  /// step h, the grid degree, the error budgets, the interactive level (-1: from the frame time)
  /// and the exact cone beam of perspective cameras (ExactPerspective).
  void SetSplatLevel(int level);
  void SetSplatStep(double h);
  void SetGridDegree(int degree);
  void SetErrorBudget(double e);
  void SetInteractiveErrorBudget(double e);
  void SetInteractiveLevel(int level);
  void SetExactPerspective(int exact);
  ///@}

  ///@{
  /// The mapper's HounsfieldInput (default off) and MuWater (default 0.0193 per mm): a CT in
  /// Hounsfield units drawn as its attenuation mu = W (1 + HU / 1000), as `wsplat render --hu`.
  void SetHounsfieldInput(int on);
  void SetMuWater(double w);
  ///@}

  /// Where rank 0 writes the float X-ray of each render (.vti); empty (default): nowhere.
  vtkSetStringMacro(ProjectionFileName);
  vtkGetStringMacro(ProjectionFileName);

  int ProcessViewRequest(vtkInformationRequestKey* request_type, vtkInformation* inInfo, vtkInformation* outInfo) override;

  vtkWaveletSplatVolumeMapper* GetSplatMapper();
  /// The last frame's level and whether it was interactive (information properties of the panel).
  int GetLastLevel();
  int GetLastInteractive();

protected:
  vtkWaveletSplatRepresentation();
  ~vtkWaveletSplatRepresentation() override;
  /// Image blocks (OpenVDBSparseReader's partitioned dataset) go to the mapper as they are.
  int RequestData(vtkInformation* request, vtkInformationVector** inputVector, vtkInformationVector* outputVector) override;
  /// Asks the input for this rank's slab (image input in a parallel session).
  int RequestUpdateExtent(vtkInformation* request, vtkInformationVector** inputVector,
    vtkInformationVector* outputVector) override;

  char* ProjectionFileName = nullptr;
  int InputWholeExtent[6] = { 0, -1, 0, -1, 0, -1 };

private:
  vtkWaveletSplatRepresentation(const vtkWaveletSplatRepresentation&) = delete;
  void operator=(const vtkWaveletSplatRepresentation&) = delete;
};

#endif
