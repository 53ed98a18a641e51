// SPDX-License-Identifier: BSD-3-Clause
// wsplat pyramid, table1, demo, stress and bench.
#include "wsplatCommands.h"

#include "vtkImageData.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkSMPTools.h"
#include "vtkXMLImageDataWriter.h"
#include "vtkXMLMultiBlockDataWriter.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatBench.h"
#include "wsplatBenchPeers.h"
#include "wsplatCommon.h"
#include "wsplatApproximationError.h"
#include "wsplatJson.h"
#include "wsplatStress.h"
#include "wsplatVTKBridge.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace wsplatcli
{
int CmdPyramid(int argc, char** argv)
{
  CommandLine c("pyramid", "wsplat pyramid INPUT --levels J [--degree n] [--double] --output DIR|P.vtm",
    "Builds the L2-optimal spline pyramid and writes DIR/approx_<j>.vti (B-spline coefficients of\n"
    "level j; j = 0 holds the coefficients of the input's interpolating spline) and DIR/detail_<j>.vti\n"
    "(the residual between level j and the expansion of level j+1). Coefficient k of level j sits\n"
    "at the world position of its basis function's centre (origin, spacing 2^j, direction kept).\n"
    "--output P.vtm writes the whole pyramid as one multiblock file (P.vtm and its folder P/), with\n"
    "the levels' energies: `wsplat render P.vtm` renders it without rebuilding.\n");
  c.Value("--levels", "J", "number of REDUCE steps (levels 0..J are written; clamped to the maximum)")
    .Value("--degree", "n", "spline degree 1, 3 (default) or 5")
    .Flag("--double", "double-precision coefficients (default float)")
    .Value("--output", "DIR|P.vtm", "output directory (created), or one .vtm file")
    .Value("--grid", "NAME", "grid of a .vdb INPUT (default: the first)");
  if (!c.Parse(argc, argv, 2))
  {
    return 0;
  }
  if (c.Positional().size() != 1)
  {
    Fail("wsplat pyramid: exactly one INPUT is needed (see 'wsplat pyramid --help')", 2);
  }
  if (!c.Has("--levels") || !c.Has("--output"))
  {
    Fail("wsplat pyramid: --levels and --output are required", 2);
  }
  const int levels = c.Int("--levels", 0);
  const int degree = c.Int("--degree", 3);
  if (levels < 0)
  {
    Fail("--levels must be >= 0", 2);
  }
  if (degree != 1 && degree != 3 && degree != 5)
  {
    Fail("--degree must be 1, 3 or 5", 2);
  }
  const std::string dir = c.Get("--output");
  auto img = Load(c.Positional()[0], c.Get("--grid"));
  PyramidData p = BuildPyramid(img, degree, levels, true, c.Has("--double"), c.Positional()[0]);
  const int n = p.Filter->GetNumberOfOutputLevels();
  if (EndsWith(dir, ".vtm"))
  {
    vtkNew<vtkXMLMultiBlockDataWriter> w;
    w->SetFileName(dir.c_str());
    w->SetInputData(p.Filter->GetPyramid());
    if (w->Write() != 1)
    {
      Fail("cannot write '" + dir + "'");
    }
    for (int j = 0; j < n; ++j)
    {
      std::cout << "level " << j << ": truncation error " << p.Filter->GetTruncationError(j) << "\n";
    }
    std::cout << "pyramid of " << n << " levels in " << p.Seconds << " s -> " << dir << "\n";
    return 0;
  }
  MakeDirs(dir);
  for (int j = 0; j < n; ++j)
  {
    for (int role = 0; role < 2; ++role)
    {
      vtkImageData* lvl = p.Filter->GetLevelImage(j, role);
      if (!lvl)
      {
        continue;
      }
      const std::string path = dir + "/" + (role == 0 ? "approx_" : "detail_") + std::to_string(j) + ".vti";
      vtkNew<vtkXMLImageDataWriter> w;
      w->SetFileName(path.c_str());
      w->SetInputData(lvl);
      if (w->Write() != 1)
      {
        Fail("cannot write '" + path + "'");
      }
    }
    int d[3];
    p.Filter->GetLevelImage(j)->GetDimensions(d);
    std::cout << "level " << j << ": " << d[0] << " x " << d[1] << " x " << d[2]
              << " coefficients, truncation error " << p.Filter->GetTruncationError(j) << "\n";
  }
  std::cout << "pyramid of " << n << " levels in " << p.Seconds << " s -> " << dir << "\n";
  return 0;
}

namespace
{
// Table 1 as printed in the paper (percent), rows h = 1, 0.75, 0.5, 0.25; columns n = 0, 1, 3, 5.
const double PrintedTable1[4][4] = { { 32.6, 15.6, 11.0, 10.1 }, { 25.2, 7.8, 3.4, 2.6 },
  { 17.2, 2.8, 0.34, 0.1 }, { 8.7, 0.62, 0.010, 0.001 } };
} // namespace

int CmdTable1(int argc, char** argv)
{
  CommandLine c("table1", "wsplat table1 [--alpha A --beta B] [--json]",
    "Relative L2 error of the least-squares approximation (eqs. (10)-(11)) of a cubic B-spline splat\n"
    "on grids of B-splines of degree 0, 1, 3, 5 and steps h = 1, 0.75, 0.5, 0.25. Without angles: the\n"
    "1D cubic B-spline (the paper's Table 1); with angles: the 2D splat of the 3D tensor cubic B-spline\n"
    "seen along e_t(alpha, beta).\n");
  c.Value("--alpha", "A", "Euler angle alpha (radians; with --beta)")
    .Value("--beta", "B", "Euler angle beta (radians; with --alpha)")
    .Flag("--json", "print {\"h\": [...], \"degrees\": [...], \"error_percent\": [[...]]}")
    .Value("--cut", "G",
      "(with angles) the 1D error of the cut of that splat along the screen\n"
      "direction at angle G (radians) from e_u, the reading that explains the\n"
      "printed Table 1 best")
    .Value("--band", "W",
      "cut the frequency integrals of the 1D table at |w| <= W (e.g. 6.2832), the\n"
      "reading that explains the printed table's small-h entries (docs/table1.md)");
  if (!c.Parse(argc, argv, 2))
  {
    return 0;
  }
  if (!c.Positional().empty())
  {
    Fail("wsplat table1 takes no positional arguments", 2);
  }
  if (c.Has("--alpha") != c.Has("--beta"))
  {
    Fail("wsplat table1: give both --alpha and --beta, or neither", 2);
  }
  const bool view = c.Has("--alpha");
  const double band = c.Double("--band", 0.0);
  const bool cut = c.Has("--cut");
  const double cutAngle = c.Double("--cut", 0.0);
  if (cut && !view)
  {
    Fail("wsplat table1: --cut needs --alpha and --beta", 2);
  }
  if (c.Has("--band") && (!(band > 0) || view))
  {
    Fail("wsplat table1: --band needs a positive frequency and applies to the 1D table only", 2);
  }
  const double alpha = c.Double("--alpha", 0), beta = c.Double("--beta", 0);
  const double hs[4] = { 1, 0.75, 0.5, 0.25 };
  const int degrees[4] = { 0, 1, 3, 5 };
  double table[4][4];
  const wsplat::ScreenFrame frame = wsplat::FrameFromAngles(alpha, beta);
  for (int i = 0; i < 4; ++i)
  {
    for (int k = 0; k < 4; ++k)
    {
      table[i][k] = 100 *
        (view ? (cut ? wsplat::error::RelativeCut(3, glm::dmat3(1.0), frame, cutAngle, degrees[k], hs[i])
                     : wsplat::error::RelativeSplat(3, glm::dmat3(1.0), frame, degrees[k], hs[i]))
              : (band > 0 ? wsplat::error::Relative1DBandLimited(3, degrees[k], hs[i], band)
                          : wsplat::error::Relative1D(3, degrees[k], hs[i])));
    }
  }
  if (c.Has("--json"))
  {
    Json::Value d(Json::objectValue);
    for (int i = 0; i < 4; ++i)
    {
      d["h"].append(hs[i]);
      d["degrees"].append(degrees[i]);
      Json::Value row(Json::arrayValue);
      for (int k = 0; k < 4; ++k)
      {
        row.append(JsonNumber(table[i][k]));
      }
      d["error_percent"].append(row);
    }
    if (view)
    {
      d["alpha"] = alpha;
      d["beta"] = beta;
    }
    if (cut)
    {
      d["cut"] = cutAngle;
    }
    PrintJson(std::cout, d);
    return 0;
  }
  std::printf("Relative approximation error (%%) of a cubic B-spline splat, eqs. (10)-(11)%s\n",
    cut ? " (1D cut of the 2D splat at the given view)" : (view ? " (2D splat at the given view)" : " (1D)"));
  if (view)
  {
    std::printf("alpha = %g, beta = %g\n", alpha, beta);
  }
  std::printf("%6s | %21s | %21s | %21s | %21s\n", "h", "n=0 ours / paper", "n=1 ours / paper",
    "n=3 ours / paper", "n=5 ours / paper");
  for (int i = 0; i < 4; ++i)
  {
    std::printf("%6.2f", hs[i]);
    for (int k = 0; k < 4; ++k)
    {
      std::printf(" | %10.4g / %8.3g", table[i][k], PrintedTable1[i][k]);
    }
    std::printf("\n");
  }
  return 0;
}

int CmdStress(int argc, char** argv)
{
  CommandLine c("stress", "wsplat stress [--scale K] [--output FILE.md]",
    "Runs the stress classes (directions on a dense sphere and near-degenerate ones, awkward shapes and\n"
    "spacings, extreme and cancelling values, every grid step/degree/level/method, linearity and shift)\n"
    "against closed forms and invariants, prints the worst relative error of each class next to its\n"
    "tolerance, and exits 1 if one exceeds it.\n");
  c.Value("--scale", "K", "enlarge volumes and sweeps (default 2, range [1, 16])")
    .Value("--output", "FILE.md", "also write the table as Markdown");
  if (!c.Parse(argc, argv, 2))
  {
    return 0;
  }
  wsplat::stress::Options o;
  o.Scale = c.Int("--scale", 2);
  if (o.Scale < 1 || o.Scale > 16)
  {
    Fail("wsplat stress: --scale must be in [1, 16]", 2);
  }
  o.Parallel = wsplat::SMPParallelFor();
  std::ostringstream md;
  md << "| class | cases | worst relative error | tolerance | worst case | check |\n|---|---|---|---|---|---|\n";
  bool ok = true;
  typedef wsplat::stress::Result (*Runner)(const wsplat::stress::Options&);
  const Runner runners[] = { wsplat::stress::Directions, wsplat::stress::Shapes, wsplat::stress::Values,
    wsplat::stress::Parameters, wsplat::stress::Linearity, wsplat::stress::Accumulation };
  for (Runner run : runners)
  {
    const auto t = Clock::now();
    const wsplat::stress::Result r = run(o);
    const bool pass = r.Worst <= r.Tolerance;
    ok = ok && pass;
    std::fprintf(stdout, "%-10s %4d cases  worst %.3e  (tolerance %.0e) %s  [%s]  %.1f s\n", r.Class.c_str(), r.Count,
      r.Worst, r.Tolerance, pass ? "ok" : "EXCEEDED", r.Case.c_str(), Since(t));
    if (r.LeftOut > 0)
    {
      std::fprintf(stdout, "%-10s %4d cases left out (no screen resolves them): %s\n", "", r.LeftOut,
        r.LeftOutCases.c_str());
    }
    std::fflush(stdout);
    char line[512];
    std::snprintf(line, sizeof(line), "| %s | %d | %.2e | %.0e | %s | %s |\n", r.Class.c_str(), r.Count, r.Worst,
      r.Tolerance, r.Case.c_str(), r.Check.c_str());
    md << line;
  }
  if (c.Has("--output"))
  {
    std::ofstream out(c.Get("--output"));
    out << md.str();
    if (!out)
    {
      Fail("cannot write '" + c.Get("--output") + "'");
    }
  }
  return ok ? 0 : 1;
}

int CmdBench(int argc, char** argv)
{
  CommandLine c("bench",
    "wsplat bench [--size M[,M...]] [--screen N[,N...]] [--phantom blobs,ellipsoid]\n"
    "                    [--cone-beam D[,D...]] [--output DIR] [--quick] [--repeats K]\n"
    "       wsplat bench --rotate [--size M[,M...]] [--input FILE[,FILE...]] [--levels J[,J...]]\n"
    "                    [--screen N] [--frames F] [--no-gpu] [--perspective D | --vtk-camera] [--save-first] [--output DIR]\n"
    "       wsplat bench --input VOLUME [--hu] [--mu-water W] [--cone-beam D | --camera-distance D] [--views LIST]\n"
    "                    [--screen N] [--repeats K] [--pixels K] [--output DIR]",
    "Renders a Gaussian-blob scene (M^3, default 128, oblique view, N^2 screen, default 512) with this\n"
    "mapper's Method 2 at levels 0-4, h in {0.25, 0.5, 1, 2}, n_g in {0, 1, 3}, with Method 1, with\n"
    "vtkImageReslice thick-slab SUM (trapezoid; linear, cubic, B-spline interpolation; sample distances\n"
    "0.5, 1, 2) and with vtkGPUVolumeRayCastMapper ADDITIVE (8-bit, one fitted gain; needs X). Errors\n"
    "are relative L2 against the closed-form X-ray; frame times are medians (pyramid and B-spline\n"
    "coefficients excluded, reported once). Writes DIR/bench.csv, bench.md, pareto.png, ops.png.\n"
    "About 2 minutes at the defaults. Lists run every combination as one scene each (--phantom\n"
    "ellipsoid: a constant ellipsoid, whose X-ray is the chord length); the CSV adds phantom,\n"
    "volume_size, screen_size and peak_memory_mib (resident memory a method's frames added at their\n"
    "peak) and pareto_<phantom>_<M>_<N>.png is written per scene.\n"
    "--cone-beam D: also cone-beam scenes, named <phantom>-cone<D>: the camera D volume widths before\n"
    "the centre, view angle 30 degrees (wsplat render --camera-distance D M --view-angle 30), with\n"
    "Method 2 and the peers' cone-beam geometries (RTK's Joseph projector, plastimatch drr with its\n"
    "source at that distance); the parallel-only methods are left out of those scenes.\n"
    "\n"
    "--rotate: the mapper in an offscreen render window with a parallel camera turned 7.5 degrees\n"
    "every frame (a new view each frame: nothing that depends on the view is re-used), one row per\n"
    "volume and level (default Gaussian blobs 128^3 and 256^3, levels 0-3, 512^2, 24 frames after two\n"
    "warm-up frames, at most 20 s each), beside vtkGPUVolumeRayCastMapper ADDITIVE on the same camera\n"
    "path. Columns: frames/s of the render window, the mapper's GetLastFrameSeconds() and its stages\n"
    "(per-view set-up, splat, filters, display), medians, the last frame's error against the closed\n"
    "form (blobs) and the first frame of the fresh pipeline (pyramid included). --perspective D: a\n"
    "perspective camera D volume widths away; --vtk-camera: VTK's default camera (ResetCamera,\n"
    "perspective, 30 degrees), every level once perspective and once with ParallelProjectionOn.\n"
    "Writes DIR/rotate.csv and rotate.md (--save-first: also DIR/first_<scene>_level<J>.vti, the first\n"
    "frame's float line integrals, to compare two builds). Needs X (xvfb-run).\n"
    "\n"
    "--input VOLUME without --rotate: a real volume (a CT: --hu) in three views (ap, lateral, oblique:\n"
    "rays along +y, +x and (1, 1, 0.3), up +z in its world frame) on an N^2 cone beam (--cone-beam D volume\n"
    "widths or --camera-distance D world units; parallel without either): wsplat at levels 0-3, h 1 and\n"
    "1/2 (the predicted_error it reports by default and with --model-error), --level auto at budgets\n"
    "1e-2, 1e-3, 1e-4 beside the fastest configuration that meets each, RTK's Joseph projector and\n"
    "plastimatch (when installed), every error against one independent reference: the X-ray of the\n"
    "samples' cubic-spline interpolant by quadrature on --pixels random pixels (default 3000;\n"
    "bench/peers/spline_quadrature.py, no WaveletSplat code); with RTK, level 0 h 1 against it head to\n"
    "head ($WSPLAT_BENCH_ROUNDS alternating rounds, default 5). Writes DIR/volume_bench.md, .csv,\n"
    "volume_bench_budget.csv (with the model's time per frame) and volume_bench_paired.csv. Needs NumPy\n"
    "(/usr/bin/python3 or $WSPLAT_PYTHON); about 7 minutes for a 512 x 512 x 133 CT.\n");
  c.Value("--size", "M[,M...]", "volume sizes (default 128; --rotate: 128,256)")
    .Value("--screen", "N[,N...]", "screen sizes (default 512; --rotate: one)")
    .Value("--phantom", "LIST", "blobs and/or ellipsoid (default blobs)")
    .Value("--cone-beam", "D[,D...]", "also cone-beam scenes, camera distances in volume widths")
    .Value("--output", "DIR", "output directory (default wsplat-bench)")
    .Flag("--quick", "a few configurations")
    .Value("--repeats", "K", "frames per configuration, median taken (default 3, range [1, 20])")
    .Flag("--rotate", "the rotating-camera scene")
    .Value("--input", "FILE[,FILE...]", "--rotate: volumes to rotate instead of the phantom; alone: a real volume's bench")
    .Flag("--hu", "--input: the volume is in Hounsfield units (as wsplat render --hu)")
    .Value("--mu-water", "W", "--input --hu: attenuation of water per world unit (default 0.0193)")
    .Value("--camera-distance", "D", "--input: cone beam from D world units (instead of --cone-beam widths)")
    .Value("--views", "LIST", "--input: ap, lateral and/or oblique (default all three)")
    .Value("--pixels", "K", "--input: reference pixels (default 3000, range [100, 100000])")
    .Value("--levels", "J[,J...]", "--rotate: levels (default 0,1,2,3)")
    .Value("--frames", "F", "--rotate: timed frames (default 24)")
    .Flag("--no-gpu", "--rotate: leave out the GPU mapper")
    .Value("--perspective", "D", "--rotate: a perspective camera D volume widths away, 30 degrees (default parallel)")
    .Flag("--vtk-camera", "--rotate: VTK's default camera, perspective and ParallelProjectionOn rows per level")
    .Flag("--save-first", "--rotate: also write each row's first frame (float line integrals) as DIR/first_<row>.vti");
  if (!c.Parse(argc, argv, 2))
  {
    return 0;
  }
  if (c.Has("--rotate"))
  {
    c.Excludes("--rotate", { "--phantom", "--quick", "--repeats", "--cone-beam", "--hu", "--mu-water", "--camera-distance", "--views", "--pixels" },
      "those set the time-against-error benches");
    RotateOptions r;
    r.Sizes = c.IntList("--size", "128,256");
    r.Levels = c.IntList("--levels", "0,1,2,3");
    r.Screen = c.Int("--screen", 512);
    r.Frames = c.Int("--frames", 24);
    r.GPU = !c.Has("--no-gpu");
    r.Perspective = c.Double("--perspective", 0);
    r.VtkCamera = c.Has("--vtk-camera");
    r.SaveFirst = c.Has("--save-first");
    c.Excludes("--vtk-camera", { "--perspective" }, "it sets its own camera");
    if (c.Has("--perspective") && !(r.Perspective >= 1 && r.Perspective <= 1000))
    {
      Fail("wsplat bench --rotate: --perspective must be in [1, 1000] volume widths", 2);
    }
    r.Output = c.Get("--output", "wsplat-bench");
    if (c.Has("--input"))
    {
      r.Inputs = c.StringList("--input", "");
    }
    bool ok = r.Screen >= 16 && r.Screen <= 4096 && r.Frames >= 1 && r.Frames <= 1000 && !r.Levels.empty();
    for (int m : r.Sizes)
      ok = ok && m >= 16 && m <= 1024;
    for (int l : r.Levels)
      ok = ok && l >= 0 && l <= 16;
    if (!ok)
    {
      Fail("wsplat bench --rotate: --size values in [16, 1024], --screen in [16, 4096], --frames in [1, 1000], "
           "--levels in [0, 16]",
        2);
    }
    return RunRotateBench(r);
  }
  if (c.Has("--input"))
  {
    c.Excludes("--input", { "--phantom", "--quick", "--size" }, "it benches the given volume");
    VolumeBenchOptions v;
    const std::vector<std::string> inputs = c.StringList("--input", "");
    if (inputs.size() != 1)
      Fail("wsplat bench --input: one volume (several need --rotate)", 2);
    v.Input = inputs[0];
    if (!std::ifstream(v.Input))
      Fail("wsplat bench --input: cannot read " + v.Input, 2);
    v.Output = c.Get("--output", "wsplat-bench");
    v.Hounsfield = c.Has("--hu");
    v.MuWater = c.Double("--mu-water", 0.0193);
    v.CameraDistance = c.Double("--camera-distance", 0);
    v.Views = c.Get("--views", "ap,lateral,oblique");
    v.Screen = c.Int("--screen", 512);
    v.Repeats = c.Int("--repeats", 3);
    v.Pixels = c.Int("--pixels", 3000);
    c.Excludes("--camera-distance", { "--cone-beam" }, "both set the cone beam");
    if (c.Has("--cone-beam"))
    {
      const std::vector<std::string> d = c.StringList("--cone-beam", "");
      v.ConeBeam = d.size() == 1 ? ToDouble(d[0], "--cone-beam") : -1;
      if (!(v.ConeBeam >= 1 && v.ConeBeam <= 1000))
        Fail("wsplat bench --input: one --cone-beam distance in [1, 1000] volume widths", 2);
    }
    if (!(v.MuWater > 0) || !(v.CameraDistance >= 0) || !std::isfinite(v.CameraDistance) || v.Screen < 16 || v.Screen > 4096 ||
      v.Repeats < 1 || v.Repeats > 20 || v.Pixels < 100 || v.Pixels > 100000)
    {
      Fail("wsplat bench --input: --mu-water > 0, --camera-distance >= 0, --screen in [16, 4096], --repeats in [1, 20], "
           "--pixels in [100, 100000]",
        2);
    }
    for (const std::string& view : c.StringList("--views", "ap,lateral,oblique"))
      if (view != "ap" && view != "lateral" && view != "oblique")
        Fail("wsplat bench --input: --views takes ap, lateral and/or oblique", 2);
    return RunVolumeBench(v);
  }
  for (const char* only : { "--hu", "--mu-water", "--camera-distance", "--views", "--pixels" })
  {
    if (c.Has(only))
    {
      Fail(std::string("wsplat bench: ") + only + " needs --input", 2);
    }
  }
  for (const char* only : { "--input", "--levels", "--frames", "--no-gpu", "--perspective", "--vtk-camera", "--save-first" })
  {
    if (c.Has(only))
    {
      Fail(std::string("wsplat bench: ") + only + " needs --rotate", 2);
    }
  }
  BenchOptions o;
  o.Sizes = c.IntList("--size", "128");
  o.Screens = c.IntList("--screen", "512");
  for (const std::string& item : c.StringList("--phantom", "blobs"))
  {
    if (item != "blobs" && item != "ellipsoid")
    {
      Fail("wsplat bench: --phantom takes blobs and/or ellipsoid", 2);
    }
    o.Phantoms.push_back(item);
  }
  if (c.Has("--cone-beam"))
  {
    for (const std::string& item : c.StringList("--cone-beam", ""))
    {
      const double d = ToDouble(item, "--cone-beam");
      if (!(d >= 1 && d <= 1000))
      {
        Fail("wsplat bench: --cone-beam distances must be in [1, 1000] volume widths (the camera outside the box)", 2);
      }
      o.ConeBeam.push_back(d);
    }
  }
  o.Size = o.Sizes.empty() ? 128 : o.Sizes[0];
  o.Screen = o.Screens.empty() ? 512 : o.Screens[0];
  o.Output = c.Get("--output", "wsplat-bench");
  o.Quick = c.Has("--quick");
  o.Repeats = c.Int("--repeats", 3);
  bool ok = !o.Sizes.empty() && !o.Screens.empty() && !o.Phantoms.empty() && o.Repeats >= 1 && o.Repeats <= 20;
  for (int m : o.Sizes)
    ok = ok && m >= 16 && m <= 1024;
  for (int n : o.Screens)
    ok = ok && n >= 16 && n <= 4096;
  if (!ok)
  {
    Fail("wsplat bench: --size values in [16, 1024], --screen values in [16, 4096], --repeats in [1, 20]", 2);
  }
  return RunBench(o);
}
} // namespace wsplatcli
