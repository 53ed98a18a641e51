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

  vtkWaveletSplatVolumeMapper* GetSplatMapper();
  /// The last frame's level and whether it was interactive (information properties of the panel).
  int GetLastLevel();
  int GetLastInteractive();

protected:
  vtkWaveletSplatRepresentation();
  ~vtkWaveletSplatRepresentation() override;

private:
  vtkWaveletSplatRepresentation(const vtkWaveletSplatRepresentation&) = delete;
  void operator=(const vtkWaveletSplatRepresentation&) = delete;
};

#endif
