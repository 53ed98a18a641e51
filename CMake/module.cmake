# The WaveletSplat VTK module: thin VTK classes on top of the VTK-free kernels (CMake/kernels.cmake).
# Included from the generated module folder of a standalone build (see the root CMakeLists.txt), or
# from the root CMakeLists.txt when this repository sits in a VTK source tree as a remote module.
include("${CMAKE_CURRENT_LIST_DIR}/kernels.cmake")
set(_wsplat_root "${CMAKE_CURRENT_LIST_DIR}/..")
# VTK classes of the module (pipeline plumbing only).
set(_wsplat_vtk_classes
  Filters/vtkSplineWaveletPyramid
  Rendering/vtkWaveletSplatBackProjector
  Rendering/vtkWaveletSplatProjector
  Rendering/vtkWaveletSplatVolumeMapper
  )
# Private headers and implementation files of the VTK classes.
set(_wsplat_vtk_private_headers
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperInternals.h"
  "${_wsplat_root}/Rendering/vtkWaveletSplatProjectorView.h"
  )
set(_wsplat_vtk_private_sources
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperCamera.cxx"
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperInput.cxx"
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperInternals.cxx"
  "${_wsplat_root}/Rendering/vtkWaveletSplatVolumeMapperSamples.cxx"
  )
# Headers that bridge VTK objects and the kernels (installed, not wrapped).
set(_wsplat_bridge_headers
  "${_wsplat_root}/Rendering/wsplatVTKBridge.h"
  "${_wsplat_root}/Rendering/wsplatCollective.h"
  "${_wsplat_root}/Rendering/wsplatImageBlocks.h"
  "${_wsplat_root}/Filters/vtkWaveletSplatSMP.h"
  )
set(_wsplat_vtk_sources)
set(_wsplat_vtk_headers)
foreach(_cls IN LISTS _wsplat_vtk_classes)
  list(APPEND _wsplat_vtk_sources "${_wsplat_root}/${_cls}.cxx")
  list(APPEND _wsplat_vtk_headers "${_wsplat_root}/${_cls}.h")
endforeach()
vtk_module_add_module(WaveletSplat::WaveletSplat
  SOURCES $<TARGET_OBJECTS:WaveletSplatKernels> ${_wsplat_vtk_sources} ${_wsplat_vtk_private_sources}
  HEADERS ${_wsplat_vtk_headers}
  NOWRAP_HEADERS ${WSPLAT_KERNEL_HEADERS} ${_wsplat_bridge_headers}
  PRIVATE_HEADERS ${_wsplat_vtk_private_headers}
  )
foreach(_dir "${_wsplat_root}/Filters" "${_wsplat_root}/Rendering" ${WSPLAT_KERNEL_INCLUDE_DIRS})
  vtk_module_include(WaveletSplat::WaveletSplat PUBLIC "$<BUILD_INTERFACE:${_dir}>")
endforeach()
vtk_module_find_package(PACKAGE glm)
# The kernels' headers use glm types, so their users need glm too.
vtk_module_link(WaveletSplat::WaveletSplat PUBLIC glm::glm)
