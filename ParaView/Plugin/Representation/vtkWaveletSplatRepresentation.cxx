// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatRepresentation.h"

#include "vtkObjectFactory.h"
#include "vtkWaveletSplatVolumeMapper.h"

vtkStandardNewMacro(vtkWaveletSplatRepresentation);

vtkWaveletSplatRepresentation::vtkWaveletSplatRepresentation()
{
  // ParaView 5.11's image volume representation holds its mapper as a vtkVolumeMapper and only
  // talks to it through that interface (input, scalar array, cropping): ours takes its place.
  this->VolumeMapper = vtkSmartPointer<vtkWaveletSplatVolumeMapper>::New();
}

vtkWaveletSplatRepresentation::~vtkWaveletSplatRepresentation() = default;

vtkWaveletSplatVolumeMapper* vtkWaveletSplatRepresentation::GetSplatMapper()
{
  return vtkWaveletSplatVolumeMapper::SafeDownCast(this->VolumeMapper);
}

int vtkWaveletSplatRepresentation::GetLastLevel()
{
  return this->GetSplatMapper()->GetLastLevel();
}

int vtkWaveletSplatRepresentation::GetLastInteractive()
{
  return this->GetSplatMapper()->GetLastInteractive() ? 1 : 0;
}

void vtkWaveletSplatRepresentation::SetSplatLevel(int level)
{
  this->GetSplatMapper()->SetRequestedLevel(level);
}

void vtkWaveletSplatRepresentation::SetSplatStep(double h)
{
  this->GetSplatMapper()->SetStep(h);
}

void vtkWaveletSplatRepresentation::SetGridDegree(int degree)
{
  this->GetSplatMapper()->SetGridDegree(degree);
}

void vtkWaveletSplatRepresentation::SetErrorBudget(double e)
{
  this->GetSplatMapper()->SetErrorBudget(e);
}

void vtkWaveletSplatRepresentation::SetInteractiveErrorBudget(double e)
{
  this->GetSplatMapper()->SetInteractiveErrorBudget(e);
}

void vtkWaveletSplatRepresentation::SetInteractiveLevel(int level)
{
  this->GetSplatMapper()->SetInteractiveLevel(level);
}

void vtkWaveletSplatRepresentation::SetExactPerspective(int exact)
{
  this->GetSplatMapper()->SetExactPerspective(exact);
}

void vtkWaveletSplatRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SplatMapper: " << this->VolumeMapper << "\n";
}
