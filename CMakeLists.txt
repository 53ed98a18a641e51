# WaveletSplat: progressive, error-controlled X-ray volume rendering for VTK.
#
# Two ways in:
#  * standalone (this file is the top project): `cmake -S . -B build` against an
#    installed VTK 9.1. VTK 9.1's vtk_module_build() add_subdirectory()s the folder
#    of every scanned vtk.module, and that folder is this one, so the root
#    vtk.module is copied into build/_module/ beside a one-line CMakeLists.txt that
#    includes CMake/module.cmake; that copy is scanned and built.
#  * remote module: inside a VTK source tree, VTK's own vtk_module_build() adds
#    this folder, and this file just includes CMake/module.cmake.
cmake_minimum_required(VERSION 3.16)

if(NOT CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  include("${CMAKE_CURRENT_SOURCE_DIR}/CMake/module.cmake")
  return()
endif()

project(WaveletSplat VERSION 0.1.0 LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

option(WSPLAT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WSPLAT_KERNEL_TESTS_ONLY "Build only the VTK-free kernels and their unit tests" OFF)
option(WSPLAT_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(WSPLAT_BUILD_TESTING "Build the tests (needs GoogleTest); scripts/demo.sh turns it off" ON)
if(WSPLAT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(glm REQUIRED)
if(WSPLAT_BUILD_TESTING OR WSPLAT_KERNEL_TESTS_ONLY)
  enable_testing()
  find_package(GTest REQUIRED)
endif()

if(WSPLAT_KERNEL_TESTS_ONLY)
  # The kernels' objects linked straight into their unit tests: no VTK anywhere in this build.
  include(CMake/kernels.cmake)
  set(WSPLAT_KERNEL_TARGET WaveletSplatKernels)
  include(CMake/testing.cmake)
  add_subdirectory(Filters/Testing/Cxx)
  add_subdirectory(Rendering/Testing/Cxx)
  return()
endif()

find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonMath CommonMisc CommonSystem
  CommonTransforms ImagingCore ParallelCore RenderingCore RenderingVolume RenderingOpenGL2
  RenderingVolumeOpenGL2 InteractionStyle TestingRendering IOImage IOXML IOXMLParser IOLegacy
  ImagingGeneral ImagingStatistics RenderingFreeType FiltersSources ChartsCore ViewsContext2D
  RenderingContextOpenGL2 CommonColor jsoncpp)

# Optional parts; each can be turned off, and the tests that need it are then reported as skipped.
#  WSPLAT_MPI          distributed rendering (mpirun -np K wsplat render ...), needs VTK's ParallelMPI
#  WSPLAT_OPENVDB      vtkOpenVDBReader / vtkOpenVDBSparseReader (IO/), needs libopenvdb-dev
#  WSPLAT_WRAP_PYTHON  the waveletsplat Python package, needs VTK's Python wrapping
option(WSPLAT_MPI "Distributed rendering under mpirun (needs VTK's ParallelMPI module)" ON)
set(WSPLAT_HAVE_MPI OFF)
if(WSPLAT_MPI)
  find_package(VTK QUIET COMPONENTS ParallelMPI ParallelCore)
  if(TARGET VTK::ParallelMPI)
    set(WSPLAT_HAVE_MPI ON)
  else()
    message(STATUS "WSPLAT_MPI: VTK has no ParallelMPI module; distributed rendering left out")
  endif()
endif()
set(_wsplat_module_dir "${CMAKE_BINARY_DIR}/_module")
configure_file("${CMAKE_SOURCE_DIR}/vtk.module" "${_wsplat_module_dir}/vtk.module" COPYONLY)
file(WRITE "${_wsplat_module_dir}/CMakeLists.txt"
  "include(\"${CMAKE_SOURCE_DIR}/CMake/module.cmake\")\n")
option(WSPLAT_OPENVDB "Build vtkOpenVDBReader and vtkOpenVDBSparseReader (IO/, needs libopenvdb-dev)" ON)
set(_wsplat_module_files "${_wsplat_module_dir}/vtk.module")
set(_wsplat_requested WaveletSplat::WaveletSplat)
if(WSPLAT_OPENVDB)
  list(APPEND _wsplat_module_files "${CMAKE_SOURCE_DIR}/IO/vtk.module")
  list(APPEND _wsplat_requested WaveletSplat::IOOpenVDB)
endif()
vtk_module_scan(
  MODULE_FILES ${_wsplat_module_files}
  REQUEST_MODULES ${_wsplat_requested}
  PROVIDES_MODULES _wsplat_modules
  ENABLE_TESTS OFF)
set(BUILD_SHARED_LIBS ON)
vtk_module_build(
  MODULES ${_wsplat_modules}
  INSTALL_EXPORT WaveletSplat
  CMAKE_DESTINATION "lib/cmake/WaveletSplat"
  HEADERS_DESTINATION "include/WaveletSplat"
  LICENSE_DESTINATION "share/licenses/WaveletSplat"
  ARCHIVE_DESTINATION "lib"
  LIBRARY_DESTINATION "lib"
  RUNTIME_DESTINATION "bin"
  VERSION "${PROJECT_VERSION}")
set(WSPLAT_KERNEL_TARGET WaveletSplat::WaveletSplat)

# The package configuration of the install tree: find_package(WaveletSplat) in an outside project
# (Testing/install/test_install.sh builds Applications/wsplat and Examples/ that way).
include(CMakePackageConfigHelpers)
set(WSPLAT_VTK_DEPENDENCIES "CommonCore CommonDataModel CommonExecutionModel CommonMath CommonMisc CommonSystem
  CommonTransforms ImagingCore ParallelCore RenderingCore RenderingVolume")
string(REPLACE "\n" " " WSPLAT_VTK_DEPENDENCIES "${WSPLAT_VTK_DEPENDENCIES}")
configure_package_config_file("${CMAKE_SOURCE_DIR}/CMake/WaveletSplatConfig.cmake.in"
  "${CMAKE_BINARY_DIR}/WaveletSplatConfig.cmake" INSTALL_DESTINATION "lib/cmake/WaveletSplat")
write_basic_package_version_file("${CMAKE_BINARY_DIR}/WaveletSplatConfigVersion.cmake"
  VERSION "${PROJECT_VERSION}" COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_BINARY_DIR}/WaveletSplatConfig.cmake" "${CMAKE_BINARY_DIR}/WaveletSplatConfigVersion.cmake"
  DESTINATION "lib/cmake/WaveletSplat")

# Python wrapping: `import waveletsplat` with Debian's /usr/bin/python3 and its VTK.
option(WSPLAT_WRAP_PYTHON "Wrap the VTK classes for Python" ON)
if(WSPLAT_WRAP_PYTHON)
  find_package(Python3 3.7 QUIET COMPONENTS Interpreter Development)
  find_package(VTK QUIET COMPONENTS Python)
  if(Python3_FOUND AND TARGET VTK::Python)

    vtk_module_wrap_python(
      MODULES ${_wsplat_modules}
      TARGET WaveletSplat::WaveletSplatPythonModules
      WRAPPED_MODULES _wsplat_wrapped
      PYTHON_PACKAGE "waveletsplat"
      MODULE_DESTINATION "python"
      LIBRARY_DESTINATION "lib"
      CMAKE_DESTINATION "lib/cmake/WaveletSplat"
      INSTALL_HEADERS OFF
      BUILD_STATIC OFF)
    file(WRITE "${CMAKE_BINARY_DIR}/python/waveletsplat/__init__.py"
      "\"\"\"WaveletSplat: progressive X-ray volume rendering with wavelet splats (VTK module).\"\"\"\n"
      "# Load the dependencies and the OpenGL overrides the mapper draws through.\n"
      "from vtkmodules import vtkCommonCore, vtkRenderingVolume, vtkRenderingOpenGL2, vtkRenderingVolumeOpenGL2\n"
      "from .WaveletSplat import *\n"
      "try:\n    from .WaveletSplatIOOpenVDB import *\nexcept ImportError:\n    pass\n"
      "# NumPy entry points (no render window): xray(), xray_adjoint(), xray_adjoint_sum(), Pyramid.\n"
      "try:\n    from .xray import xray, xray_adjoint, xray_adjoint_sum, Pyramid\nexcept ImportError:  # numpy missing\n    pass\n")
    configure_file("${CMAKE_SOURCE_DIR}/Wrapping/Python/xray.py" "${CMAKE_BINARY_DIR}/python/waveletsplat/xray.py" COPYONLY)
    # waveletsplat._unlocked: Update() with the GIL released (VTK 9.1's wrapping holds it).
    add_library(wsplat_unlocked MODULE Wrapping/Python/wsplatUnlocked.cxx)
    target_link_libraries(wsplat_unlocked PRIVATE VTK::WrappingPythonCore VTK::CommonExecutionModel VTK::Python)
    set_target_properties(wsplat_unlocked PROPERTIES PREFIX "" OUTPUT_NAME "_unlocked"
      LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/python/waveletsplat")
    set(WSPLAT_PYTHON_PATH "${CMAKE_BINARY_DIR}/python")
  else()
    message(STATUS "VTK Python wrapping not available: waveletsplat Python package skipped")
  endif()
endif()

add_subdirectory(Applications/wsplat)
add_subdirectory(Examples)
# The tests: beside each module (Filters/Testing, Rendering/Testing, IO/Testing), and those across
# modules (Testing/: the application, Python, MPI, the installed package, ParaView).
if(WSPLAT_BUILD_TESTING)
  include(CMake/testing.cmake)
  add_subdirectory(Filters/Testing/Cxx)
  add_subdirectory(Rendering/Testing/Cxx)
  if(TARGET WaveletSplat::IOOpenVDB)
    add_subdirectory(IO/Testing/Cxx)
  endif()
  add_subdirectory(Testing)
endif()
if(WSPLAT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
