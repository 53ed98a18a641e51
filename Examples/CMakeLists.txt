add_executable(wsplat wsplat.cxx wsplatIO.cxx)
target_compile_definitions(wsplat PRIVATE WSPLAT_VERSION="${PROJECT_VERSION}")
target_include_directories(wsplat PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}" "${CMAKE_SOURCE_DIR}/Filters")
target_link_libraries(wsplat PRIVATE WaveletSplat::WaveletSplat glm::glm
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::CommonMath
  VTK::IOImage VTK::IOXML VTK::IOLegacy VTK::ImagingCore VTK::RenderingCore)
