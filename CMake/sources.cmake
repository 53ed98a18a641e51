# Kernel sources: plain C++17, no VTK types. Shared by the VTK module and by the
# VTK-free kernel build used for the sanitizer run (WSPLAT_KERNEL_TESTS_ONLY).
set(_wsplat_root "${CMAKE_CURRENT_LIST_DIR}/..")
set(WSPLAT_KERNEL_SOURCES
  "${_wsplat_root}/Filters/wsplatBSpline.cxx"
  "${_wsplat_root}/Filters/wsplatPyramid.cxx"
  "${_wsplat_root}/Rendering/wsplatViewGeometry.cxx"
  "${_wsplat_root}/Rendering/wsplatSplat.cxx"
  "${_wsplat_root}/Rendering/wsplatErrorModel.cxx"
  "${_wsplat_root}/Rendering/wsplatKernelTable.cxx"
  "${_wsplat_root}/Rendering/wsplatGridFilters.cxx"
  "${_wsplat_root}/Rendering/wsplatLineKernels.cxx"
  "${_wsplat_root}/Rendering/wsplatSliceGrid.cxx"
  "${_wsplat_root}/Rendering/wsplatSliceCorrelate.cxx"
  "${_wsplat_root}/Rendering/wsplatSliceSplat.cxx"
  "${_wsplat_root}/Rendering/wsplatClip.cxx"
  "${_wsplat_root}/Rendering/wsplatSkip.cxx"
  "${_wsplat_root}/Rendering/wsplatBudget.cxx"
  "${_wsplat_root}/Rendering/wsplatTableSplat.cxx"
  "${_wsplat_root}/Rendering/wsplatLevelView.cxx"
  "${_wsplat_root}/Rendering/wsplatRenderer.cxx"
  "${_wsplat_root}/Rendering/wsplatSlabs.cxx"
  "${_wsplat_root}/Rendering/wsplatBricks.cxx"
  )
set(WSPLAT_KERNEL_HEADERS
  "${_wsplat_root}/Filters/wsplatParallel.h"
  "${_wsplat_root}/Filters/wsplatBSpline.h"
  "${_wsplat_root}/Filters/wsplatPyramid.h"
  "${_wsplat_root}/Rendering/wsplatViewGeometry.h"
  "${_wsplat_root}/Rendering/wsplatSplat.h"
  "${_wsplat_root}/Rendering/wsplatErrorModel.h"
  "${_wsplat_root}/Rendering/wsplatKernelTable.h"
  "${_wsplat_root}/Rendering/wsplatGridFilters.h"
  "${_wsplat_root}/Rendering/wsplatLevelView.h"
  "${_wsplat_root}/Rendering/wsplatLineKernels.h"
  "${_wsplat_root}/Rendering/wsplatSliceGrid.h"
  "${_wsplat_root}/Rendering/wsplatSliceCorrelate.h"
  "${_wsplat_root}/Rendering/wsplatSliceSplat.h"
  "${_wsplat_root}/Rendering/wsplatClip.h"
  "${_wsplat_root}/Rendering/wsplatSkip.h"
  "${_wsplat_root}/Rendering/wsplatBudget.h"
  "${_wsplat_root}/Rendering/wsplatTableSplat.h"
  "${_wsplat_root}/Rendering/wsplatRenderer.h"
  "${_wsplat_root}/Rendering/wsplatSlabs.h"
  "${_wsplat_root}/Rendering/wsplatBricks.h"
  )
set(WSPLAT_KERNEL_INCLUDE_DIRS
  "${_wsplat_root}/Filters"
  "${_wsplat_root}/Rendering"
  )
# VTK classes of the module (pipeline plumbing only).
set(WSPLAT_VTK_CLASSES
  Filters/vtkSplineWaveletPyramid
  Rendering/vtkWaveletSplatVolumeMapper
  )
set(WSPLAT_VTK_PRIVATE_HEADERS
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperInternals.h"
  )
# Private implementation files of the VTK classes.
set(WSPLAT_VTK_PRIVATE_SOURCES
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperInternals.cxx"
  )
# Headers that bridge VTK objects and the kernels (installed, not wrapped).
set(WSPLAT_BRIDGE_HEADERS
  "${_wsplat_root}/Rendering/wsplatVTKBridge.h"
  "${_wsplat_root}/Rendering/wsplatImageBlocks.h"
  "${_wsplat_root}/Filters/vtkWaveletSplatSMP.h"
  )
