// SPDX-License-Identifier: BSD-3-Clause
// wsplat bench: run time against error for this mapper (Method 2 at levels, steps and grid degrees;
// Method 1) and the quantitative X-rays a VTK user can assemble today (vtkImageReslice thick-slab
// SUM with linear, cubic and B-spline interpolation; vtkGPUVolumeRayCastMapper ADDITIVE), on the
// same Gaussian-blob scene, against its closed-form X-ray.
#ifndef wsplatBench_h
#define wsplatBench_h

#include <string>

namespace wsplatcli
{
struct BenchOptions
{
  int Size = 128;      ///< M: volume M^3
  int Screen = 512;    ///< N: image N^2
  std::string Output = "wsplat-bench";
  bool Quick = false;  ///< fewer configurations (for the tests)
  int Repeats = 3;     ///< frames timed per configuration (median)
};

/// Run the benchmark; writes OUTPUT/bench.csv, bench.md and (with an X display) pareto.png and
/// ops.png. Returns 0 on success.
int RunBench(const BenchOptions& options);
} // namespace wsplatcli
#endif
