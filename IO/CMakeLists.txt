# vtkOpenVDBReader and vtkOpenVDBSparseReader, a module of its own so that the renderer does not depend on OpenVDB.
list(APPEND CMAKE_MODULE_PATH "/usr/lib/x86_64-linux-gnu/cmake/OpenVDB" "/usr/local/lib/cmake/OpenVDB")
vtk_module_add_module(WaveletSplat::IOOpenVDB
  SOURCES "${CMAKE_CURRENT_LIST_DIR}/vtkOpenVDBReader.cxx" "${CMAKE_CURRENT_LIST_DIR}/vtkOpenVDBSparseReader.cxx"
  HEADERS "${CMAKE_CURRENT_LIST_DIR}/vtkOpenVDBReader.h" "${CMAKE_CURRENT_LIST_DIR}/vtkOpenVDBSparseReader.h"
  PRIVATE_HEADERS "${CMAKE_CURRENT_LIST_DIR}/vtkOpenVDBInternals.h")
vtk_module_include(WaveletSplat::IOOpenVDB PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}>")
vtk_module_find_package(PACKAGE OpenVDB)
vtk_module_link(WaveletSplat::IOOpenVDB PRIVATE OpenVDB::openvdb)
