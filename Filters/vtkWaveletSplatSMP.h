// SPDX-License-Identifier: BSD-3-Clause
// The kernels' ParallelFor hook backed by vtkSMPTools (a VTK bridge: installed, not wrapped).
#ifndef vtkWaveletSplatSMP_h
#define vtkWaveletSplatSMP_h

#include "vtkSMPTools.h"
#include "wsplatParallel.h"

namespace wsplat
{
/// A ParallelFor that runs the chunks through vtkSMPTools (grain 1: chunks are already coarse).
inline ParallelFor SMPParallelFor()
{
  return [](std::size_t n, const ParallelBody& body) {
    vtkSMPTools::For(0, static_cast<vtkIdType>(n), 1, [&body](vtkIdType b, vtkIdType e) {
      body(static_cast<std::size_t>(b), static_cast<std::size_t>(e));
    });
  };
}
} // namespace wsplat
#endif
