// SPDX-License-Identifier: BSD-3-Clause
// wsplat bench: run time against error for this mapper (Method 2 at levels, steps and grid degrees;
// Method 1) and the quantitative X-rays a VTK user can assemble today (vtkImageReslice thick-slab
// SUM with linear, cubic and B-spline interpolation; vtkGPUVolumeRayCastMapper ADDITIVE), on the
// same Gaussian-blob scene, against its closed-form X-ray.
#ifndef wsplatBench_h
#define wsplatBench_h

#include <string>
#include <vector>

namespace wsplatcli
{
struct BenchOptions
{
  int Size = 128;      ///< M: volume M^3 (when Sizes is empty)
  int Screen = 512;    ///< N: image N^2 (when Screens is empty)
  std::vector<int> Sizes, Screens;   ///< every combination is one scene (--size 64,128 --screen 256,512)
  std::vector<std::string> Phantoms; ///< "blobs" (default) and/or "ellipsoid"
  /// Cone-beam scenes besides the parallel ones: camera distances in volume widths (view angle 30
  /// degrees; the scene is named <phantom>-cone<D>).
  std::vector<double> ConeBeam;
  std::string Output = "wsplat-bench";
  bool Quick = false;  ///< fewer configurations (for the tests)
  int Repeats = 3;     ///< frames timed per configuration (median)
};

/// wsplat bench --rotate: a camera turned every frame, through the mapper in a render window.
struct RotateOptions
{
  std::vector<int> Sizes{ 128, 256 };  ///< Gaussian-blob volumes M^3
  std::vector<std::string> Inputs;     ///< volume files (--input), e.g. the MNI template
  std::vector<int> Levels{ 0, 1, 2, 3 };
  int Screen = 512;
  int Frames = 24;         ///< timed frames per configuration (after two warm-up frames)
  double MaxSeconds = 20;  ///< stop a configuration after this long (at least 5 frames)
  bool GPU = true;         ///< also vtkGPUVolumeRayCastMapper ADDITIVE
  double Perspective = 0;  ///< > 0: a perspective camera that many volume widths away (30 degrees)
  /// VTK's default camera (ResetCamera: perspective, 30 degrees, the bounding sphere in view), every
  /// level once perspective and once with ParallelProjectionOn on the same camera path.
  bool VtkCamera = false;
  /// Write each row's first frame (the mapper's float projection) as OUTPUT/first_<row>.vti, to
  /// compare the still frames of two builds.
  bool SaveFirst = false;
  std::string Output = "wsplat-bench";
};

/// Frames per second while rotating, per level, beside the GPU ADDITIVE mapper; writes
/// OUTPUT/rotate.csv and rotate.md. Needs an X display. Returns 0 on success.
int RunRotateBench(const RotateOptions& options);

/// Run the benchmark on every scene (phantom x size x screen); writes OUTPUT/bench.csv, bench.md
/// and (with an X display) pareto.png and ops.png for the first scene and
/// pareto_<phantom>_<M>_<N>.png for every scene. Returns 0 on success.
int RunBench(const BenchOptions& options);
} // namespace wsplatcli
#endif
