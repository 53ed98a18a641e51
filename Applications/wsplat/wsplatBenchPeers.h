// SPDX-License-Identifier: BSD-3-Clause
// wsplat bench internals: the rows of the table and the peers (plastimatch, RTK) run beside us.
#ifndef wsplatBenchPeers_h
#define wsplatBenchPeers_h

#include "wsplatBench.h"
#include "wsplatRenderer.h"

#include "vtkImageData.h"

#include <cmath>
#include <string>
#include <vector>

namespace wsplatcli
{
struct Row
{
  std::string Method, Params;
  double Seconds = 0, FirstSeconds = 0, Error = 0;
  double Level = -1, Step = 0, GridDegree = -1;
  std::size_t Ops = 0;
  std::string Phantom;
  int M = 0, N = 0;
  double PeakMB = -1; ///< resident memory the method's frames added at their peak (MiB), -1 unknown
};

/// Relative L2 error of gain x img against ref.
inline double RelL2(const float* img, const std::vector<double>& ref, double gain = 1.0)
{
  double num = 0, den = 0;
  for (std::size_t i = 0; i < ref.size(); ++i)
  {
    const double e = gain * img[i] - ref[i];
    num += e * e;
    den += ref[i] * ref[i];
  }
  return std::sqrt(num / den);
}

/// A Python with itk-rtk: $WSPLAT_RTK_PYTHON, else a .venv-peers (scripts/setup-peers.sh) in the
/// current folder or above the build tree's bin/; empty if none.
std::string RtkPython();

/// plastimatch's DRR on the scene, when plastimatch is on the PATH: appends a row.
void RunPlastimatch(const BenchOptions& o, vtkImageData* img, const wsplat::Screen& screen,
  const std::vector<double>& ref, std::vector<Row>& rows);

/// RTK's Joseph projector on the scene (bench/peers/rtk_joseph.py in its own process): appends a
/// row when RTK is installed.
void RunRtk(const BenchOptions& o, vtkImageData* img, const wsplat::Screen& screen, const std::vector<double>& ref,
  std::vector<Row>& rows);
/// wsplat bench --input VOLUME: run time against error on a real volume (bench/peers/volume_bench.py).
struct VolumeBenchOptions
{
  std::string Input, Output = "wsplat-bench", Views = "ap,lateral,oblique";
  bool Hounsfield = false;
  double MuWater = 0.0193;
  double CameraDistance = 0; ///< world units (0: ConeBeam, else parallel)
  double ConeBeam = 0;       ///< volume widths
  int Screen = 512, Repeats = 3, Pixels = 3000;
};

/// Runs bench/peers/volume_bench.py (installed beside rtk_joseph.py) with a Python that has NumPy;
/// returns its exit code.
int RunVolumeBench(const VolumeBenchOptions& o);
} // namespace wsplatcli
#endif
