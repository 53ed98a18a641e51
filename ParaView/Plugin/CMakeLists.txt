paraview_add_plugin(WaveletSplatPlugin
  VERSION "0.1"
  MODULES WaveletSplat::WaveletSplat WaveletSplat::IOOpenVDB WaveletSplat::ParaViewRepresentation
  MODULE_FILES "${CMAKE_BINARY_DIR}/_modules/WaveletSplat/vtk.module" "${CMAKE_BINARY_DIR}/_modules/IOOpenVDB/vtk.module"
    "${CMAKE_CURRENT_SOURCE_DIR}/Representation/vtk.module"
  SERVER_MANAGER_XML "${CMAKE_CURRENT_SOURCE_DIR}/WaveletSplat.xml")
