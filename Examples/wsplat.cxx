// SPDX-License-Identifier: BSD-3-Clause
// wsplat: the command-line front door of WaveletSplat.
//
//   wsplat demo     [--output DIR]                       built-in phantom, levels 0..4, images + table
//   wsplat pyramid  INPUT --levels J [--degree n] [--double] --output DIR
//   wsplat render   INPUT [view, level, grid options] --output OUT.vti|OUT.png [--json]
//   wsplat table1   [--alpha A --beta B] [--json]
//   wsplat view     INPUT                                 interactive window
//
// Every subcommand has --help. Errors go to stderr with a non-zero exit status.
#include "vtkAxis.h"
#include "vtkCamera.h"
#include "vtkChartLegend.h"
#include "vtkChartXY.h"
#include "vtkContextScene.h"
#include "vtkContextView.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkPen.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlot.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkTable.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"
#include "vtkWaveletSplatVolumeMapper.h"
#include "vtkCommand.h"
#include "vtkCompositeDataSet.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkObject.h"
#include "vtkOutputWindow.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLImageDataWriter.h"
#ifdef WSPLAT_HAVE_MPI
#include "vtkCommunicator.h"
#include "vtkMPIController.h"
#endif

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatErrorModel.h"
#include "wsplatBench.h"
#include "wsplatIO.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatBudget.h"
#include "wsplatSlabs.h"
#include "wsplatBricks.h"
#include "wsplatImageBlocks.h"
#ifdef WSPLAT_HAVE_OPENVDB
#include "vtkExecutive.h"
#include "vtkOpenVDBSparseReader.h"
#include "vtkPartitionedDataSet.h"
#endif
#include "wsplatStress.h"
#include "wsplatVTKBridge.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#ifndef WSPLAT_VERSION
#define WSPLAT_VERSION "0.1.0"
#endif

namespace
{
using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t)
{
  return std::chrono::duration<double>(Clock::now() - t).count();
}

/// Parsed command line of one subcommand: positional arguments and --flag [value] options.
struct Args
{
  std::vector<std::string> Positional;
  std::map<std::string, std::string> Options;
  bool Has(const std::string& k) const { return this->Options.count(k) != 0; }
  std::string Get(const std::string& k, const std::string& d = "") const
  {
    auto it = this->Options.find(k);
    return it == this->Options.end() ? d : it->second;
  }
};

struct Failure
{
  std::string Message;
  int Code;
};

[[noreturn]] void Fail(const std::string& msg, int code = 1)
{
  throw Failure{ msg, code };
}

/// flags: name -> takes a value.
Args Parse(int argc, char** argv, int first, const std::map<std::string, bool>& flags, const char* sub)
{
  Args a;
  for (int i = first; i < argc; ++i)
  {
    std::string s = argv[i];
    if (s.size() > 2 && s.compare(0, 2, "--") == 0)
    {
      std::string value;
      bool inlineValue = false;
      const auto eq = s.find('=');
      if (eq != std::string::npos)
      {
        value = s.substr(eq + 1);
        s = s.substr(0, eq);
        inlineValue = true;
      }
      auto it = flags.find(s);
      if (it == flags.end())
      {
        Fail(std::string("wsplat ") + sub + ": unknown option '" + s + "' (see 'wsplat " + sub + " --help')", 2);
      }
      if (it->second && !inlineValue)
      {
        if (i + 1 >= argc)
        {
          Fail(std::string("wsplat ") + sub + ": option '" + s + "' needs a value", 2);
        }
        value = argv[++i];
      }
      else if (!it->second && inlineValue)
      {
        Fail(std::string("wsplat ") + sub + ": option '" + s + "' takes no value", 2);
      }
      a.Options[s] = value;
    }
    else
    {
      a.Positional.push_back(s);
    }
  }
  return a;
}

double ToDouble(const std::string& s, const std::string& what)
{
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
  {
    Fail("invalid number for " + what + ": '" + s + "'", 2);
  }
  return v;
}

int ToInt(const std::string& s, const std::string& what)
{
  const double v = ToDouble(s, what);
  if (v != std::floor(v) || std::fabs(v) > 1e9)
  {
    Fail("invalid integer for " + what + ": '" + s + "'", 2);
  }
  return static_cast<int>(v);
}

glm::dvec3 ToVec3(const std::string& s, const std::string& what)
{
  std::vector<double> v;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ','))
  {
    v.push_back(ToDouble(item, what));
  }
  if (v.size() != 3)
  {
    Fail(what + " needs three comma-separated numbers, got '" + s + "'", 2);
  }
  return glm::dvec3(v[0], v[1], v[2]);
}

void MakeDirs(const std::string& dir)
{
  std::string cur;
  std::stringstream ss(dir);
  std::string part;
  if (!dir.empty() && dir[0] == '/')
  {
    cur = "/";
  }
  while (std::getline(ss, part, '/'))
  {
    if (part.empty())
    {
      continue;
    }
    cur += part + "/";
    mkdir(cur.c_str(), 0755);
  }
  struct stat st;
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    Fail("cannot create output directory '" + dir + "'");
  }
}

bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Collects VTK error messages so that the CLI can report them and fail.
class ErrorObserver : public vtkCommand
{
public:
  static ErrorObserver* New() { return new ErrorObserver; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    // Keep the first message: the algorithm's own, not the executive's summary that follows it.
    if (!this->Failed)
    {
      this->Message = data ? static_cast<const char*>(data) : "unknown VTK error";
    }
    this->Failed = true;
  }
  bool Failed = false;
  std::string Message;
};

std::string Json(double v)
{
  if (!std::isfinite(v))
  {
    return "null";
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.9g", v);
  return buf;
}

/// The grid of a render: kernel (slices/table), slice axis and steps, projected mass.
std::string GridJson(const wsplat::RenderResult& r)
{
  std::string s = std::string(", \"kernel\": \"") + (r.SliceGrid ? "slices" : "table") + "\"";
  if (r.SliceGrid)
  {
    s += ", \"slice_axis\": " + std::to_string(r.SliceAxis) + ", \"grid_steps\": [" + Json(r.GridSteps[0]) + ", " +
      Json(r.GridSteps[1]) + "]";
  }
  return s + ", \"projected_mass\": " + Json(r.GridMass);
}

/// What a render skipped: the fraction of the budget, the threshold, the budget and the L2 bound.
std::string SkipJson(const wsplat::RenderResult& r, double fraction)
{
  return ", \"skip_fraction\": " + Json(fraction) + ", \"skip_threshold\": " + Json(r.SkipThreshold) +
    ", \"skip_budget\": " + Json(r.SkipBudget) + ", \"skip_l2_bound\": " + Json(r.SkipL2Bound);
}

// ---------------------------------------------------------------------------------------------
const char* MainHelp = R"(wsplat - progressive, error-controlled X-ray volume rendering with wavelet splats

Usage: wsplat <command> [options]

Commands:
  demo      render the built-in phantom at several levels; write images and a time/error table
  pyramid   build the spline wavelet pyramid of a volume and write its levels as .vti files
  render    render the X-ray (line integrals) of a volume from one view
  table1    the paper's Table 1: relative error of least-squares splats per grid degree and step
  figure2   the paper's Figure 2: error against the grid step per grid degree, as a PNG plot
  view      interactive viewer (coarse while dragging, refined when still)
  stress    numerical stress sweep: worst relative error per case class
  bench     run time against error: this mapper beside vtkImageReslice SUM and the GPU mapper

Options:
  --help     this help (also 'wsplat <command> --help')
  --version  print the version

INPUT is a .vti, .mha/.mhd, .nii/.nii.gz, .nrrd, .vdb file, a DICOM directory, or a built-in
phantom: phantom:blobs[:M] (Gaussian blobs with closed-form X-ray), phantom:ellipsoid[:M],
         phantom:sparse[:M] (40 small blobs in air), phantom:blob[:M] (one small blob in air) or
         phantom:noise[:M] (smooth noise filling the box).
)";

const char* PyramidHelp = R"(Usage: wsplat pyramid INPUT --levels J [--degree n] [--double] --output DIR

Builds the L2-optimal spline pyramid and writes DIR/approx_<j>.vti (B-spline coefficients of
level j; j = 0 holds the coefficients of the input's interpolating spline) and DIR/detail_<j>.vti
(the residual between level j and the expansion of level j+1). Coefficient k of level j sits
at the world position of its basis function's centre (origin, spacing 2^j, direction kept).

  --levels J    number of REDUCE steps (levels 0..J are written; clamped to the maximum)
  --degree n    spline degree 1, 3 (default) or 5
  --double      double-precision coefficients (default float)
  --output DIR  output directory (created)
  --grid NAME   grid of a .vdb INPUT (default: the first)
)";

const char* RenderHelp = R"(Usage: wsplat render INPUT [options] --output OUT.vti|OUT.png [--json]

Geometry: rays run along t = the normalised --direction (or e_t of eq. (2) from --angles, with
e_u, e_v as screen axes); otherwise screen x = t x v and y = v, v = --up made orthogonal to t.
The N x N screen is centred on the centre of the volume's world bounding box; pixel (i, j) is at
centre + (i - (N-1)/2) P x + (j - (N-1)/2) P y.

  --direction x,y,z   view direction (default 0,0,1)
  --angles a,b        Euler angles alpha, beta in radians (instead of --direction/--up)
  --up x,y,z          view up (default 0,1,0)
  --size N            image size in pixels (default 512)
  --pixel P           pixel size in world units (default: the whole volume fits)
  --level J|auto      pyramid level (default 0); auto picks the cheapest level (0-3) and grid
                      step h whose modelled error meets --error-budget, never finer than the
                      screen footprint (--step fixes h; under mpirun: the level only)
  --error-budget E    relative error budget for --level auto (default 0.02)
  --step H            grid step h of level 0, in voxels (default 1; grid step 2^J h)
  --grid-degree n     grid B-spline degree 0, 1, 3 (default) or 5
  --method lsq|full   lsq: least-squares splats on the adaptive grid (Method 2, default);
                      full: full-resolution point splats (Method 1)
  --degree n          volume spline degree 1, 3 (default) or 5
  --kernel K          Method 2's kernels: slices (default: the grid on the projected lattice,
                      exact stencils per slice) or table (the screen-aligned grid with a kernel
                      table, bilinear in the phase)
  --oversampling Q    kernel-table points per grid step (default 32; table kernels, Method 1)
  --output FILE       .vti: float line integrals (world units); .png: displayed image
  --json              print one JSON object with level, step, grid_degree, predicted_error, time_s
  --reference         also print the relative L2 error against the closed form (phantoms only)
  --grid NAME         grid of a .vdb INPUT (default: the first; level sets become densities)
  --skip-below R      skip coefficients with |c| <= R max|c| (sparse scenes); the JSON reports the
                      bound skip_error_bound = sum of skipped |c| / sum |c| on the relative L1 error
  --model-error       add the error model's prediction for this level and h (model_error)
  --skip-fraction F   skip, by default, the smallest coefficients whose splats together cannot
                      change the image by more than F x the error budget in relative L2 (default
                      0.1; 0: off; budget: --error-budget with --level auto, else the predicted
                      error); the JSON reports skip_threshold, skip_budget and skip_l2_bound
  --sparse            .vdb INPUT: read only the 32^3 blocks around active voxels and build level-0
                      coefficients in bricks near them, never the dense box (level 0 only; the
                      JSON adds "sparse": blocks, voxels, bricks, coefficients, box_voxels)
)";

const char* Table1Help = R"(Usage: wsplat table1 [--alpha A --beta B] [--json]

Relative L2 error of the least-squares approximation (eqs. (10)-(11)) of a cubic B-spline splat
on grids of B-splines of degree 0, 1, 3, 5 and steps h = 1, 0.75, 0.5, 0.25. Without angles: the
1D cubic B-spline (the paper's Table 1); with angles: the 2D splat of the 3D tensor cubic B-spline
seen along e_t(alpha, beta). --json prints {"h": [...], "degrees": [...], "error_percent": [[...]]}.
--cut G (with angles) gives instead the 1D error of the cut of that splat along the screen
direction at angle G (radians) from e_u, the reading that explains the printed Table 1 best.
--band W cuts the frequency integrals of the 1D table at |w| <= W (e.g. 6.2832), the reading that
explains the printed table's small-h entries (docs/table1.md).
)";

const char* DemoHelp = R"(Usage: wsplat demo [--output DIR] [--size M] [--screen N]

Renders the built-in Gaussian-blob phantom (M^3, default 128) from an oblique view at levels 0-4
on an N x N screen (default 512), writes DIR/level_<j>.png (default DIR = wsplat-demo), and a
table of per-frame time and relative L2 error against the closed-form X-ray (DIR/table.md,
DIR/table.csv), also printed.
)";

const char* ViewHelp = R"(Usage: wsplat view INPUT [--size N] [--degree n] [--level J] [--snapshot OUT.png]

Opens a window with a trackball camera. While you drag, the mapper renders a coarse level that
fits the interactive frame time; when you let go it renders the requested quality (--level,
default 0). The text line shows level, frame time and predicted error. Press q to quit.
--snapshot renders one interactive and one still frame, writes the still one and exits.
)";

const char* StressHelp = R"(Usage: wsplat stress [--scale K] [--output FILE.md]

Runs the stress classes (directions on a dense sphere and near-degenerate ones, awkward shapes and
spacings, extreme and cancelling values, every grid step/degree/level/method, linearity and shift)
against closed forms and invariants, prints the worst relative error of each class next to its
tolerance, and exits 1 if one exceeds it. --scale K (default 2) enlarges volumes and sweeps.
)";

const char* BenchHelp = R"(Usage: wsplat bench [--size M[,M...]] [--screen N[,N...]] [--phantom blobs,ellipsoid]
                    [--output DIR] [--quick] [--repeats K]

Renders a Gaussian-blob scene (M^3, default 128, oblique view, N^2 screen, default 512) with this
mapper's Method 2 at levels 0-4, h in {0.25, 0.5, 1, 2}, n_g in {0, 1, 3}, with Method 1, with
vtkImageReslice thick-slab SUM (trapezoid; linear, cubic, B-spline interpolation; sample distances
0.5, 1, 2) and with vtkGPUVolumeRayCastMapper ADDITIVE (8-bit, one fitted gain; needs X). Errors
are relative L2 against the closed-form X-ray; frame times are medians (pyramid and B-spline
coefficients excluded, reported once). Writes DIR/bench.csv, bench.md, pareto.png, ops.png
(default DIR = wsplat-bench). About 2 minutes at the defaults; --quick runs a few configurations.
Lists run every combination as one scene each (--phantom ellipsoid: a constant ellipsoid, whose
X-ray is the chord length); the CSV adds phantom, volume_size, screen_size and peak_memory_mib
(resident memory a method's frames added at their peak) and pareto_<phantom>_<M>_<N>.png is
written per scene.

       wsplat bench --rotate [--size M[,M...]] [--input FILE[,FILE...]] [--levels J[,J...]]
                    [--screen N] [--frames F] [--no-gpu] [--output DIR]

The rotating-camera scene: the mapper in an offscreen render window with a parallel camera turned
7.5 degrees every frame (a new view each frame: nothing that depends on the view is re-used), one
row per volume and level (default Gaussian blobs 128^3 and 256^3, levels 0-3, 512^2, 24 frames
after two warm-up frames, at most 20 s each), beside vtkGPUVolumeRayCastMapper ADDITIVE on the
same camera path. Columns: frames/s of the render window, the mapper's GetLastFrameSeconds() and
its stages (per-view set-up, splat, filters, display), medians, and the last frame's error against
the closed form (blobs). Writes DIR/rotate.csv and rotate.md. Needs X (xvfb-run).
)";

const char* Figure2Help = R"(Usage: wsplat figure2 --output fig.png [--alpha A --beta B] [--size WxH]

Plots eq. (10) against the grid step h in [0.2, 1.5] for grid degrees 0, 1, 3, 5: the 1D cubic
B-spline (solid); with angles, also the shortest and longest 1D cuts of the 2D splat at that view
(dashed), as in the paper's Figure 2. Needs an X display (run under xvfb-run on a server).
)";

// ---------------------------------------------------------------------------------------------
struct PyramidData
{
  vtkSmartPointer<vtkSplineWaveletPyramid> Filter;
  double Seconds = 0;
};

PyramidData BuildPyramid(vtkImageData* img, int degree, int levels, bool details, bool dbl)
{
  PyramidData p;
  p.Filter = vtkSmartPointer<vtkSplineWaveletPyramid>::New();
  vtkNew<ErrorObserver> obs;
  p.Filter->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->SetInputData(img);
  p.Filter->SetSplineDegree(degree);
  p.Filter->SetNumberOfLevels(levels);
  p.Filter->SetComputeDetails(details);
  if (dbl)
  {
    p.Filter->SetOutputScalarTypeToDouble();
  }
  const bool tty = isatty(fileno(stderr));
  struct Progress : public vtkCommand
  {
    static Progress* New() { return new Progress; }
    bool Tty = false;
    void Execute(vtkObject*, unsigned long, void* data) override
    {
      if (this->Tty)
      {
        std::fprintf(stderr, "\rpyramid %3.0f%%", 100.0 * *static_cast<double*>(data));
      }
    }
  };
  vtkNew<Progress> prog;
  prog->Tty = tty;
  p.Filter->AddObserver(vtkCommand::ProgressEvent, prog);
  const auto t = Clock::now();
  p.Filter->Update();
  p.Seconds = Since(t);
  if (tty)
  {
    std::fprintf(stderr, "\r              \r");
  }
  if (obs->Failed || p.Filter->GetNumberOfOutputLevels() == 0)
  {
    Fail(obs->Failed ? obs->Message : std::string("pyramid build produced no output"));
  }
  return p;
}

vtkSmartPointer<vtkImageData> Load(const std::string& input, const std::string& grid = std::string())
{
  std::string err;
  vtkSmartPointer<vtkImageData> img = wsplatcli::ReadVolume(input, err, grid);
  if (!img)
  {
    Fail(err);
  }
  return img;
}

/// Write the float projection as .vti or as a windowed 8-bit .png.
void WriteImage(const std::string& path, const std::vector<float>& image, int w, int h, double pixel)
{
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(w, h, 1);
  out->SetSpacing(pixel, pixel, 1);
  out->SetOrigin(-0.5 * (w - 1) * pixel, -0.5 * (h - 1) * pixel, 0);
  if (EndsWith(path, ".vti"))
  {
    vtkNew<vtkFloatArray> a;
    a->SetName("LineIntegral");
    a->SetNumberOfTuples(static_cast<vtkIdType>(w) * h);
    std::copy(image.begin(), image.end(), a->GetPointer(0));
    out->GetPointData()->SetScalars(a);
    vtkNew<vtkXMLImageDataWriter> wr;
    wr->SetFileName(path.c_str());
    wr->SetInputData(out);
    if (wr->Write() != 1)
    {
      Fail("cannot write '" + path + "'");
    }
  }
  else if (EndsWith(path, ".png"))
  {
    float lo = 0, hi = 0;
    for (float v : image)
    {
      hi = std::max(hi, v);
      lo = std::min(lo, v);
    }
    if (!(hi > lo))
    {
      hi = lo + 1;
    }
    vtkNew<vtkUnsignedCharArray> a;
    a->SetNumberOfTuples(static_cast<vtkIdType>(w) * h);
    for (std::size_t i = 0; i < image.size(); ++i)
    {
      const double t = std::max(0.0, static_cast<double>(image[i])) / hi;
      a->SetValue(static_cast<vtkIdType>(i), static_cast<unsigned char>(std::lround(255 * std::min(1.0, t))));
    }
    out->GetPointData()->SetScalars(a);
    vtkNew<vtkPNGWriter> wr;
    wr->SetFileName(path.c_str());
    wr->SetInputData(out);
    wr->Write();
    if (wr->GetErrorCode() != 0)
    {
      Fail("cannot write '" + path + "'");
    }
  }
  else
  {
    Fail("output must end in .vti or .png: '" + path + "'", 2);
  }
}

/// Relative L2 error of an image against a reference function of the pixel's world position.
template <class F>
double RelativeError(const std::vector<float>& img, const wsplat::Screen& s, F ref)
{
  double num = 0, den = 0;
  for (int j = 0; j < s.Height; ++j)
  {
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 p = s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * s.Frame.X +
        (j - 0.5 * (s.Height - 1)) * s.Pixel * s.Frame.Y;
      const double r = ref(p);
      const double e = img[static_cast<std::size_t>(j) * s.Width + i] - r;
      num += e * e;
      den += r * r;
    }
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}

// ---------------------------------------------------------------------------------------------
int CmdPyramid(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2,
    { { "--help", false }, { "--levels", true }, { "--degree", true }, { "--double", false },
      { "--output", true }, { "--grid", true } },
    "pyramid");
  if (a.Has("--help"))
  {
    std::cout << PyramidHelp;
    return 0;
  }
  if (a.Positional.size() != 1)
  {
    Fail("wsplat pyramid: exactly one INPUT is needed (see 'wsplat pyramid --help')", 2);
  }
  if (!a.Has("--levels") || !a.Has("--output"))
  {
    Fail("wsplat pyramid: --levels and --output are required", 2);
  }
  const int levels = ToInt(a.Get("--levels"), "--levels");
  const int degree = ToInt(a.Get("--degree", "3"), "--degree");
  if (levels < 0)
  {
    Fail("--levels must be >= 0", 2);
  }
  if (degree != 1 && degree != 3 && degree != 5)
  {
    Fail("--degree must be 1, 3 or 5", 2);
  }
  const std::string dir = a.Get("--output");
  auto img = Load(a.Positional[0], a.Get("--grid"));
  PyramidData p = BuildPyramid(img, degree, levels, true, a.Has("--double"));
  MakeDirs(dir);
  const int n = p.Filter->GetNumberOfOutputLevels();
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

struct RenderSetup
{
  wsplat::Screen Screen;
  wsplat::RenderOptions Options;
  int Level = 0;
  bool AutoLevel = false;
  double Budget = 0.02;
};

#ifdef WSPLAT_HAVE_MPI
/// Ranks of an MPI launch (OpenMPI, MPICH/PMI), 1 otherwise.
int LaunchedRanks()
{
  for (const char* v : { "OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS" })
  {
    const char* s = std::getenv(v);
    if (s && std::atoi(s) > 1)
    {
      return std::atoi(s);
    }
  }
  return 1;
}

/// Per-splat grid error of --level auto's model: the 1D error of eq. (10) in both screen axes.
double AutoGridError(const wsplat::RenderOptions& opt)
{
  const double e1 = wsplat::error::Relative1D(opt.SplatDegree, opt.GridDegree, opt.Step);
  return std::sqrt(std::max(0.0, 2 * e1 * e1 - e1 * e1 * e1 * e1));
}

/// Screen footprint: the finest level the pixel still resolves, floor(log2(pixel / voxel)).
int FootprintLevel(const wsplat::VolumeGeometry& g, double pixel)
{
  const double sMin = std::min({ g.Spacing[0], g.Spacing[1], g.Spacing[2] });
  return std::max(0, static_cast<int>(std::floor(std::log2(pixel / sMin))));
}

/// --level auto: the coarsest of levels 0..levels-1 whose predicted error stays within the
/// budget, never finer than the footprint.
int AutoLevel(int levels, int footprint, double budget, const std::function<double(int)>& predict)
{
  int best = 0;
  for (int j = levels - 1; j >= 0; --j)
  {
    if (predict(j) <= budget)
    {
      best = j;
      break;
    }
  }
  return std::min(levels - 1, std::max(best, footprint));
}

/// Coarsest level `--level auto` considers under mpirun (ghosts 24 + 26 2^3 slices).
constexpr int DistributedAutoCoarsest = 3;

/**
 * `mpirun -np K wsplat render ...`: rank r reads the slab of slices it owns plus ghost slices,
 * builds the pyramid of that piece, splats the level-J coefficients it owns onto the same screen,
 * and the float images are summed (in double) on rank 0. Ghosts: 24 + 26 2^J slices on each
 * side, where the prefilter's pole (|z| = 0.27) and the REDUCE poles (|z| <= 0.54 per coarse
 * sample) have decayed below 1e-13 and 1e-7; piece starts are aligned to 2^J slices so that coarse
 * coefficient k of the piece is global coefficient k + start / 2^J. With --level auto the pieces
 * are cut for levels up to DistributedAutoCoarsest, the level energies are summed over the owned
 * slices of all ranks, and every rank picks the same level by the single-process rule.
 */
int RenderDistributed(int& argc, char**& argv, const Args& a, wsplat::RenderOptions opt,
  const wsplat::ScreenFrame& frame, int N, int level, bool autoLevel, double budget, const std::string& outPath,
  const std::string& method)
{
  vtkNew<vtkMPIController> mpi;
  mpi->Initialize(&argc, &argv);
  struct Finalizer
  {
    vtkMPIController* C;
    ~Finalizer() { this->C->Finalize(); }
  } finalizer{ mpi };
  const int rank = mpi->GetLocalProcessId(), K = mpi->GetNumberOfProcesses();
  std::string error;
  // Every rank agrees before each collective step, so a failing rank never leaves others waiting.
  auto allOk = [&](bool ok) {
    int mine = ok ? 1 : 0, all = 0;
    mpi->AllReduce(&mine, &all, 1, vtkCommunicator::MIN_OP);
    if (!all)
    {
      std::fprintf(stderr, "wsplat: error (rank %d of %d): %s\n", rank, K,
        ok ? "another rank failed, see its message" : error.c_str());
    }
    return all != 0;
  };
  const auto tStart = Clock::now();
  int dims[3] = { 0, 0, 0 };
  bool ok = wsplatcli::VolumeDimensions(a.Positional[0], error, a.Get("--grid"), dims);
  if (!allOk(ok))
  {
    return 1;
  }
  int J = level;
  const int nz = dims[2];
  const int coarsest = autoLevel ? DistributedAutoCoarsest : std::min(J, 20);
  const wsplat::SlabPiece slab = wsplat::SlabForRank(nz, rank, K, coarsest);
  const int z0 = slab.OwnedBegin, z1 = slab.OwnedEnd, zs = slab.ReadBegin, ze = slab.ReadEnd;
  const auto tLoad = Clock::now();
  vtkSmartPointer<vtkImageData> piece;
  const char* failRank = std::getenv("WSPLAT_TEST_FAIL_RANK");
  if (failRank && std::atoi(failRank) == rank)
  {
    error = "cannot read '" + a.Positional[0] + "' (failure injected by WSPLAT_TEST_FAIL_RANK)";
  }
  else if (z1 > z0)
  {
    piece = wsplatcli::ReadVolumePiece(a.Positional[0], error, a.Get("--grid"), zs, ze, dims);
  }
  const double loadSeconds = Since(tLoad);
  if (!allOk(z1 <= z0 || piece))
  {
    return 1;
  }
  // Pyramid of the piece.
  PyramidData p;
  double splatError = 0;
  wsplat::RenderResult r;
  wsplat::Screen screen;
  ok = true;
  try
  {
    if (piece)
    {
      p = BuildPyramid(piece, opt.SplatDegree, coarsest + 1, true, false);
      if (!autoLevel && p.Filter->GetNumberOfOutputLevels() <= J)
      {
        throw std::runtime_error("level " + std::to_string(J) + " does not exist for this volume");
      }
    }
  }
  catch (const Failure& f)
  {
    error = f.Message;
    ok = false;
  }
  catch (const std::exception& e)
  {
    error = e.what();
    ok = false;
  }
  if (!allOk(ok))
  {
    return 1;
  }
  // Global geometry and the single-process screen.
  wsplat::VolumeGeometry global;
  if (piece)
  {
    wsplat::LevelView v0;
    wsplat::VolumeGeometry g0;
    wsplat::LevelFromImage(p.Filter->GetLevelImage(0), v0, g0);
    global = g0;
    global.Origin = g0.Origin - wsplat::SplatRenderer::LatticeMatrix(g0, { { 0, 0, 0 } }) * glm::dvec3(0, 0, zs);
    screen = wsplat::SplatRenderer::FitScreen(
      global, { { std::size_t(dims[0]), std::size_t(dims[1]), std::size_t(dims[2]) } }, frame, N, N);
    if (a.Has("--pixel"))
    {
      screen.Pixel = ToDouble(a.Get("--pixel"), "--pixel");
    }
  }
  // Whole-volume energies of levels 0..coarsest, summed over the owned slices.
  std::vector<double> levelEnergies = piece ? wsplat::OwnedLevelEnergies(p.Filter, slab, coarsest)
                                            : std::vector<double>(2 * static_cast<std::size_t>(coarsest + 1), 0.0);
  {
    std::vector<double> sum(levelEnergies.size(), 0.0);
    mpi->AllReduce(levelEnergies.data(), sum.data(), static_cast<vtkIdType>(sum.size()), vtkCommunicator::SUM_OP);
    levelEnergies.swap(sum);
  }
  if (autoLevel)
  {
    int mine[2] = { piece ? p.Filter->GetNumberOfOutputLevels() : 1 << 30, piece ? FootprintLevel(global, screen.Pixel) : 0 };
    int levels = 0, footprint = 0;
    mpi->AllReduce(mine, &levels, 1, vtkCommunicator::MIN_OP);
    mpi->AllReduce(mine + 1, &footprint, 1, vtkCommunicator::MAX_OP);
    const double grid = AutoGridError(opt);
    J = AutoLevel(std::min(levels, coarsest + 1), footprint, budget, [&](int j) {
      return wsplat::ErrorFromEnergies(wsplat::EnergiesForLevel(levelEnergies, j), grid, false);
    });
  }
  // The automatic skip's budget: --error-budget with --level auto, else the frame's own error from
  // the whole volume's energies (the same on every rank).
  const std::array<double, 5> levelJ = wsplat::EnergiesForLevel(levelEnergies, J);
  opt.SkipBudget = autoLevel ? budget : 0.0;
  opt.LevelError = wsplat::ErrorFromEnergies(levelJ, 0.0, true);
  opt.DetailRatio = wsplat::DetailRatioFromEnergies(levelJ);
  wsplat::LineSummary ownedLines;
  wsplat::RenderOptions::SkipScene skipScene;
  const wsplat::Reduction sumAll = [&](std::vector<double>& v) {
    std::vector<double> out(v.size());
    mpi->AllReduce(v.data(), out.data(), static_cast<vtkIdType>(v.size()), vtkCommunicator::SUM_OP);
    v.swap(out);
  };
  const wsplat::Reduction minAll = [&](std::vector<double>& v) {
    std::vector<double> out(v.size());
    mpi->AllReduce(v.data(), out.data(), static_cast<vtkIdType>(v.size()), vtkCommunicator::MIN_OP);
    v.swap(out);
  };
  if (!piece && opt.SkipFraction > 0)
  {
    wsplat::LevelView none;
    wsplat::SkipSceneOfSlabs(none, slab, sumAll, minAll); // nothing owned: join the reductions
  }
  // The owned coefficients of level J.
  std::vector<double> partial(static_cast<std::size_t>(N) * N, 0.0);
  double tables = 0, splat = 0, filters = 0;
  std::size_t splats = 0;
  if (piece)
  {
    wsplat::LevelView v0, v;
    wsplat::VolumeGeometry g0, gJ;
    wsplat::LevelFromImage(p.Filter->GetLevelImage(0), v0, g0);
    wsplat::LevelFromImage(p.Filter->GetLevelImage(J), v, gJ);
    // Owned level-J slices: global k with 2^J k in [z0, z1), all remaining ones on the last rank.
    wsplat::VolumeGeometry go = g0;
    wsplat::LevelView owned = wsplat::OwnedSlices(v, slab, go);
    if (opt.SkipFraction > 0)
    {
      ownedLines = wsplat::SummarizeLines(owned, opt.Parallel);
      owned.Lines = &ownedLines;
    }
    // The automatic skip of the whole level (collective: every rank joins the reductions).
    if (opt.SkipFraction > 0)
    {
      skipScene = wsplat::SkipSceneOfSlabs(owned, slab, sumAll, minAll);
      opt.Scene = &skipScene;
    }
    try
    {
      if (owned.Size[2] > 0)
      {
        wsplat::SplatRenderer renderer;
        r = renderer.Render(owned, J, go, screen, opt);
        for (std::size_t i = 0; i < partial.size(); ++i)
        {
          partial[i] = r.Image[i];
        }
        tables = r.TablesSeconds;
        splat = r.SplatSeconds;
        filters = r.FiltersSeconds;
        splats = r.Splats;
        splatError = r.PredictedError;
      }
    }
    catch (const std::exception& e)
    {
      error = std::string("wsplat render: ") + e.what();
      ok = false;
    }
  }
  if (!allOk(ok))
  {
    return 1;
  }
  // Sum the images on rank 0 (double), gather per-rank times.
  const auto tReduce = Clock::now();
  std::vector<double> sum(partial.size(), 0.0);
  mpi->Reduce(partial.data(), sum.data(), static_cast<vtkIdType>(partial.size()), vtkCommunicator::SUM_OP, 0);
  const double reduceSeconds = Since(tReduce);
  double mine[7] = { loadSeconds, p.Seconds, tables, splat, filters, static_cast<double>(splats),
    static_cast<double>(z1 - z0) };
  std::vector<double> all(7 * static_cast<std::size_t>(K), 0.0);
  mpi->Gather(mine, all.data(), 7, 0);
  // Predicted error: the single-process formulas on the energies summed over the owned slices.
  double maxSplatError = 0, screenPixel = screen.Pixel;
  const std::array<double, 5> volumeEnergies = wsplat::EnergiesForLevel(levelEnergies, J);
  mpi->Reduce(&splatError, &maxSplatError, 1, vtkCommunicator::MAX_OP, 0);
  const double maxPred = wsplat::ErrorFromEnergies(
    volumeEnergies, maxSplatError, opt.Method != wsplat::SplatMethod::LeastSquares);
  const double maxTrunc = wsplat::ErrorFromEnergies(volumeEnergies, 0.0, true);
  mpi->Broadcast(&screenPixel, 1, 0);
  if (rank == 0)
  {
    std::vector<float> image(sum.begin(), sum.end());
    WriteImage(outPath, image, N, N, screenPixel);
    if (a.Has("--json"))
    {
      double maxPyr = 0, maxTab = 0, maxSplat = 0, maxFilt = 0;
      std::ostringstream per;
      for (int k = 0; k < K; ++k)
      {
        const double* t = all.data() + 7 * k;
        maxPyr = std::max(maxPyr, t[1]);
        maxTab = std::max(maxTab, t[2]);
        maxSplat = std::max(maxSplat, t[3]);
        maxFilt = std::max(maxFilt, t[4]);
        per << (k ? ", " : "") << "{\"rank\": " << k << ", \"slices\": " << static_cast<long long>(t[6])
            << ", \"splats\": " << static_cast<long long>(t[5]) << ", \"load\": " << Json(t[0])
            << ", \"pyramid\": " << Json(t[1]) << ", \"tables\": " << Json(t[2]) << ", \"splat\": " << Json(t[3])
            << ", \"filters\": " << Json(t[4]) << "}";
      }
      std::cout << "{\"level\": " << J << ", \"step\": " << Json(opt.Step) << ", \"grid_degree\": "
                << (opt.Method == wsplat::SplatMethod::LeastSquares ? opt.GridDegree : 0) << ", \"method\": \""
                << method << "\", \"predicted_error\": " << Json(maxPred) << ", \"truncation_error\": " << Json(maxTrunc)
                << ", \"size\": " << N << ", \"pixel\": " << Json(screenPixel) << ", \"ranks\": " << K
                << ", \"time_s\": {\"pyramid\": " << Json(maxPyr) << ", \"tables\": " << Json(maxTab)
                << ", \"splat\": " << Json(maxSplat) << ", \"filters\": " << Json(maxFilt)
                << ", \"reduce\": " << Json(reduceSeconds) << ", \"total\": " << Json(Since(tStart)) << "}"
                << ", \"per_rank\": [" << per.str() << "], \"output\": \"" << outPath << "\"}\n";
    }
    else
    {
      std::cout << "level " << J << " on " << K << " ranks, reduce " << reduceSeconds << " s -> " << outPath << "\n";
    }
  }
  return 0;
}
#endif

/**
 * `wsplat render cloud.vdb --sparse`: vtkOpenVDBSparseReader's blocks around the active voxels,
 * level-0 coefficients in bricks near them (wsplatBricks.h), one render of all bricks. Memory
 * follows the occupied blocks, not the active bounding box.
 */
int RenderSparse(const Args& a, wsplat::RenderOptions opt, const wsplat::ScreenFrame& frame, int N,
  const std::string& outPath, const std::string& method)
{
#ifdef WSPLAT_HAVE_OPENVDB
  const std::string input = a.Positional[0];
  if (!EndsWith(input, ".vdb"))
  {
    Fail("wsplat render: --sparse needs a .vdb INPUT", 2);
  }
  const auto tLoad = Clock::now();
  vtkNew<vtkOpenVDBSparseReader> reader;
  vtkNew<ErrorObserver> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(input.c_str());
  if (a.Has("--grid"))
  {
    reader->SetGridName(a.Get("--grid").c_str());
  }
  reader->LevelSetToDensityOn();
  reader->Update();
  if (errors->Failed)
  {
    Fail("cannot read '" + input + "': " + errors->Message);
  }
  const double loadSeconds = Since(tLoad);
  wsplat::ImageBlockSamples samples;
  std::string error;
  if (!samples.Set(reader->GetOutput(), error))
  {
    Fail("'" + input + "': " + error);
  }
  const auto tBricks = Clock::now();
  wsplat::BrickOptions bo;
  bo.Degree = opt.SplatDegree;
  bo.Parallel = opt.Parallel;
  wsplat::BrickStats st;
  std::vector<wsplat::CoefficientBrick> bricks;
  try
  {
    bricks = wsplat::BuildBricks(samples.Samples(), bo, &st);
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  const double brickSeconds = Since(tBricks);
  // The screen fits the blocks' bounding box, as the dense path fits the active box.
  const wsplat::SparseSamples box = samples.Samples();
  wsplat::VolumeGeometry fit = samples.GetGeometry();
  fit.Origin += wsplat::SplatRenderer::LatticeMatrix(fit, { { 0, 0, 0 } }) *
    glm::dvec3(static_cast<double>(box.Begin[0]), static_cast<double>(box.Begin[1]), static_cast<double>(box.Begin[2]));
  wsplat::Screen screen = wsplat::SplatRenderer::FitScreen(fit,
    { { static_cast<std::size_t>(box.End[0] - box.Begin[0]), static_cast<std::size_t>(box.End[1] - box.Begin[1]),
      static_cast<std::size_t>(box.End[2] - box.Begin[2]) } },
    frame, N, N);
  if (a.Has("--pixel"))
  {
    screen.Pixel = ToDouble(a.Get("--pixel"), "--pixel");
    if (!(screen.Pixel > 0))
    {
      Fail("--pixel must be positive", 2);
    }
  }
  const double skipRel = ToDouble(a.Get("--skip-below", "0"), "--skip-below");
  if (skipRel < 0 || skipRel >= 1)
  {
    Fail("--skip-below must be in [0, 1)", 2);
  }
  // With a threshold, line summaries give it and let the splat pass over empty lines.
  std::vector<wsplat::LineSummary> lines;
  if (skipRel > 0)
  {
    lines = wsplat::SummarizeBricks(bricks, opt.Parallel);
    double cmax = 0;
    for (const auto& l : lines)
      for (float m : l.MaxAbs)
        cmax = std::max(cmax, static_cast<double>(m));
    opt.SkipBelow = skipRel * cmax;
  }
  wsplat::SplatRenderer renderer;
  wsplat::RenderResult r;
  try
  {
    r = renderer.Render(wsplat::BrickBlocks(bricks, skipRel > 0 ? &lines : nullptr), 0, samples.GetGeometry(), screen, opt);
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  WriteImage(outPath, r.Image, r.Width, r.Height, screen.Pixel);
  const double frameSeconds = r.TablesSeconds + r.SplatSeconds + r.FiltersSeconds;
  const double boxVoxels = static_cast<double>(box.End[0] - box.Begin[0]) * (box.End[1] - box.Begin[1]) *
    (box.End[2] - box.Begin[2]);
  if (a.Has("--json"))
  {
    std::cout << "{\"level\": 0, \"step\": " << Json(r.Step) << ", \"grid_step\": " << Json(r.GridStep)
              << ", \"grid_degree\": " << r.GridDegree << ", \"method\": \"" << method
              << "\", \"predicted_error\": " << Json(r.PredictedError) << ", \"splat_error\": " << Json(r.PredictedError)
              << ", \"truncation_error\": 0, \"size\": " << N << ", \"pixel\": " << Json(screen.Pixel)
              << ", \"splats\": " << r.Splats << ", \"skipped\": " << r.Skipped
              << ", \"skip_error_bound\": " << Json(r.SkipErrorBound()) << ", \"grid\": [" << r.GridNu << ", "
              << r.GridNv << "]" << GridJson(r) << ", \"levels\": 1"
              << ", \"sparse\": {\"blocks\": " << samples.GetNumberOfBlocks() << ", \"voxels\": "
              << samples.GetNumberOfSamples() << ", \"bricks\": " << st.Built << ", \"brick_candidates\": "
              << st.Candidates << ", \"coefficients\": " << st.Coefficients << ", \"ghost\": " << st.Ghost
              << ", \"box_voxels\": " << Json(boxVoxels) << "}"
              << ", \"time_s\": {\"load\": " << Json(loadSeconds) << ", \"pyramid\": " << Json(brickSeconds)
              << ", \"tables\": " << Json(r.TablesSeconds) << ", \"splat\": " << Json(r.SplatSeconds)
              << ", \"filters\": " << Json(r.FiltersSeconds) << ", \"frame\": " << Json(frameSeconds)
              << ", \"total\": " << Json(loadSeconds + brickSeconds + frameSeconds) << "}"
              << ", \"output\": \"" << outPath << "\"}\n";
  }
  else
  {
    std::cout << "level 0 (sparse: " << samples.GetNumberOfBlocks() << " blocks, " << st.Built << " bricks of "
              << st.Candidates << "), predicted error " << r.PredictedError << ", frame " << frameSeconds
              << " s (bricks " << brickSeconds << " s) -> " << outPath << "\n";
  }
  return 0;
#else
  (void)a;
  (void)opt;
  (void)frame;
  (void)N;
  (void)outPath;
  (void)method;
  Fail("wsplat render: --sparse needs the OpenVDB module (built without it)", 2);
#endif
}

int CmdRender(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2,
    { { "--help", false }, { "--direction", true }, { "--angles", true }, { "--up", true },
      { "--size", true }, { "--pixel", true }, { "--level", true }, { "--error-budget", true },
      { "--step", true }, { "--grid-degree", true }, { "--method", true }, { "--output", true },
      { "--json", false }, { "--degree", true }, { "--oversampling", true }, { "--kernel", true }, { "--reference", false },
      { "--grid", true }, { "--skip-below", true }, { "--skip-fraction", true }, { "--sparse", false }, { "--model-error", false } },
    "render");
  if (a.Has("--help"))
  {
    std::cout << RenderHelp;
    return 0;
  }
  if (a.Positional.size() != 1)
  {
    Fail("wsplat render: exactly one INPUT is needed (see 'wsplat render --help')", 2);
  }
  if (!a.Has("--output"))
  {
    Fail("wsplat render: --output OUT.vti|OUT.png is required", 2);
  }
  const std::string outPath = a.Get("--output");
  if (!EndsWith(outPath, ".vti") && !EndsWith(outPath, ".png"))
  {
    Fail("wsplat render: --output must end in .vti or .png", 2);
  }
  if (a.Has("--angles") && (a.Has("--direction") || a.Has("--up")))
  {
    Fail("wsplat render: --angles excludes --direction and --up", 2);
  }
  wsplat::ScreenFrame frame;
  try
  {
    if (a.Has("--angles"))
    {
      std::vector<double> ang;
      std::stringstream ss(a.Get("--angles"));
      std::string item;
      while (std::getline(ss, item, ','))
      {
        ang.push_back(ToDouble(item, "--angles"));
      }
      if (ang.size() != 2)
      {
        Fail("--angles needs alpha,beta", 2);
      }
      frame = wsplat::FrameFromAngles(ang[0], ang[1]);
    }
    else
    {
      frame = wsplat::FrameFromDirectionUp(
        ToVec3(a.Get("--direction", "0,0,1"), "--direction"), ToVec3(a.Get("--up", "0,1,0"), "--up"));
    }
  }
  catch (const std::invalid_argument& e)
  {
    Fail(std::string("wsplat render: ") + e.what(), 2);
  }
  const int N = ToInt(a.Get("--size", "512"), "--size");
  if (N < 1 || N > 16384)
  {
    Fail("--size must be in [1, 16384]", 2);
  }
  wsplat::RenderOptions opt;
  opt.Step = ToDouble(a.Get("--step", "1"), "--step");
  if (!(opt.Step >= 1.0 / 64) || opt.Step > 64)
  {
    Fail("--step must be in [1/64, 64]", 2);
  }
  opt.GridDegree = ToInt(a.Get("--grid-degree", "3"), "--grid-degree");
  if (opt.GridDegree != 0 && opt.GridDegree != 1 && opt.GridDegree != 3 && opt.GridDegree != 5)
  {
    Fail("--grid-degree must be 0, 1, 3 or 5", 2);
  }
  const std::string method = a.Get("--method", "lsq");
  if (method != "lsq" && method != "full")
  {
    Fail("--method must be lsq or full", 2);
  }
  opt.Method = method == "lsq" ? wsplat::SplatMethod::LeastSquares : wsplat::SplatMethod::FullResolution;
  opt.SplatDegree = ToInt(a.Get("--degree", "3"), "--degree");
  if (opt.SplatDegree != 1 && opt.SplatDegree != 3 && opt.SplatDegree != 5)
  {
    Fail("--degree must be 1, 3 or 5", 2);
  }
  opt.Oversampling = ToInt(a.Get("--oversampling", "32"), "--oversampling");
  if (opt.Oversampling < 1 || opt.Oversampling > 256)
  {
    Fail("--oversampling must be in [1, 256]", 2);
  }
  const std::string kernel = a.Get("--kernel", "slices");
  if (kernel != "slices" && kernel != "table")
  {
    Fail("--kernel must be slices or table", 2);
  }
  opt.Kernel = kernel == "table" ? wsplat::SplatKernel::Table : wsplat::SplatKernel::SliceStencils;
  opt.SkipFraction = ToDouble(a.Get("--skip-fraction", "0.1"), "--skip-fraction");
  if (!(opt.SkipFraction >= 0) || opt.SkipFraction >= 1)
  {
    Fail("--skip-fraction must be in [0, 1)", 2);
  }
  opt.Parallel = wsplat::SMPParallelFor();
  const std::string levelArg = a.Get("--level", "0");
  const bool autoLevel = levelArg == "auto";
  int level = autoLevel ? 0 : ToInt(levelArg, "--level");
  if (level < 0)
  {
    Fail("--level must be >= 0 or auto", 2);
  }
  const double budget = ToDouble(a.Get("--error-budget", "0.02"), "--error-budget");
  if (!(budget > 0))
  {
    Fail("--error-budget must be positive", 2);
  }

  if (a.Has("--sparse"))
  {
    if (autoLevel || level != 0)
    {
      Fail("wsplat render: --sparse renders level 0 only", 2);
    }
    return RenderSparse(a, opt, frame, N, outPath, method);
  }
#ifdef WSPLAT_HAVE_MPI
  if (LaunchedRanks() > 1)
  {
    return RenderDistributed(argc, argv, a, opt, frame, N, level, autoLevel, budget, outPath, method);
  }
#endif
  const auto tLoad = Clock::now();
  auto img = Load(a.Positional[0], a.Get("--grid"));
  const double loadSeconds = Since(tLoad);
  PyramidData p = BuildPyramid(img, opt.SplatDegree, autoLevel ? -1 : level + 1, true, false);
  const int levels = p.Filter->GetNumberOfOutputLevels();
  if (level >= levels)
  {
    Fail("--level " + std::to_string(level) + " does not exist: this volume has levels 0.." +
      std::to_string(levels - 1));
  }
  wsplat::LevelView view0;
  wsplat::VolumeGeometry geom;
  wsplat::LevelFromImage(p.Filter->GetLevelImage(0), view0, geom);
  wsplat::Screen screen = wsplat::SplatRenderer::FitScreen(geom, view0.Size, frame, N, N);
  if (a.Has("--pixel"))
  {
    screen.Pixel = ToDouble(a.Get("--pixel"), "--pixel");
    if (!(screen.Pixel > 0))
    {
      Fail("--pixel must be positive", 2);
    }
  }
  double truncation = 0;
  double modelSeconds = 0, modelError = -1;
  const bool lsq = opt.Method == wsplat::SplatMethod::LeastSquares;
  if (a.Has("--model-error") && !lsq)
  {
    Fail("--model-error models Method 2 (--method lsq) only", 2);
  }
  if (autoLevel && !lsq)
  {
    // Method 1 samples the exact splats: only the dropped details err; never finer than the footprint.
    level = AutoLevel(levels, FootprintLevel(geom, screen.Pixel), budget,
      [&](int j) { return p.Filter->GetTruncationError(j); });
  }
  else if (autoLevel || a.Has("--model-error"))
  {
    // The error model of the pyramid (wsplatBudget.h): with --level auto the cheapest level and
    // grid step h whose modelled error meets the budget, never finer than the screen footprint
    // (--step fixes h); with --model-error the model's value for the given level and h.
    const auto tModel = Clock::now();
    std::vector<wsplat::LevelView> all(static_cast<std::size_t>(std::min(levels, 4)));
    for (std::size_t j = 0; j < all.size(); ++j)
    {
      wsplat::VolumeGeometry unused;
      wsplat::LevelFromImage(p.Filter->GetLevelImage(static_cast<int>(j)), all[j], unused);
    }
    wsplat::ErrorModel model;
    model.Build(all, geom, opt.SplatDegree, opt.Parallel);
    if (autoLevel)
    {
      const int footprint = std::min(static_cast<int>(all.size()) - 1, FootprintLevel(geom, screen.Pixel));
      const int coarsest = static_cast<int>(all.size()) - 1;
      const wsplat::FrameChoice c = a.Has("--step")
        ? wsplat::ChooseFrame(model, screen, opt.GridDegree, footprint, coarsest, budget, opt.Step, opt.Parallel)
        : wsplat::ChooseFrame(model, screen, opt.GridDegree, footprint, coarsest, budget, opt.Parallel);
      level = c.Level;
      opt.Step = c.Step;
      modelError = c.PredictedError;
    }
    else if (level < model.Levels())
    {
      modelError = model.Predict(level, screen.Frame, opt.GridDegree, opt.Step, true);
    }
    modelSeconds = Since(tModel);
  }
  truncation = p.Filter->GetTruncationError(level);
  wsplat::LevelView view;
  wsplat::VolumeGeometry g2;
  wsplat::LevelFromImage(p.Filter->GetLevelImage(level), view, g2);
  const double skipRel = ToDouble(a.Get("--skip-below", "0"), "--skip-below");
  if (skipRel < 0 || skipRel >= 1)
  {
    Fail("--skip-below must be in [0, 1)", 2);
  }
  wsplat::LineSummary lines;
  double summarySeconds = 0;
  if (skipRel > 0 || opt.SkipFraction > 0)
  {
    // One pass per volume: line maxima and the mass by exponent give the thresholds and let the
    // splat pass over empty lines.
    const auto tSummary = Clock::now();
    lines = wsplat::SummarizeLines(view, opt.Parallel);
    summarySeconds = Since(tSummary);
    view.Lines = &lines;
    double cmax = 0;
    for (float m : lines.MaxAbs)
    {
      cmax = std::max(cmax, static_cast<double>(m));
    }
    opt.SkipBelow = skipRel * cmax;
  }
  // The automatic skip's budget: --error-budget with --level auto, else the frame's own error.
  opt.SkipBudget = autoLevel ? budget : 0.0;
  opt.LevelError = truncation;
  opt.DetailRatio = p.Filter->GetDetailRatio(level);
  wsplat::SplatRenderer renderer;
  wsplat::RenderResult r;
  try
  {
    r = renderer.Render(view, level, geom, screen, opt);
  }
  catch (const std::exception& e)
  {
    Fail(std::string("wsplat render: ") + e.what());
  }
  WriteImage(outPath, r.Image, r.Width, r.Height, screen.Pixel);

  double refError = -1;
  std::string kind;
  int M = 0;
  if (a.Has("--reference") && wsplatcli::ParsePhantom(a.Positional[0], kind, M))
  {
    const auto blobs = wsplatcli::PhantomBlobs(kind, M);
    if (!blobs.empty())
    {
      refError = RelativeError(r.Image, screen,
        [&](const glm::dvec3& q) { return wsplat::BlobProjection(blobs, q, screen.Frame.Direction); });
    }
    else if (kind == "ellipsoid")
    {
      const double c = 0.5 * (M - 1);
      const wsplat::Ellipsoid e{ glm::dvec3(c), glm::dvec3(0.35 * M, 0.25 * M, 0.3 * M), 1.0 };
      refError = RelativeError(r.Image, screen,
        [&](const glm::dvec3& q) { return wsplat::EllipsoidProjection(e, q, screen.Frame.Direction); });
    }
  }
  const double frameSeconds = r.TablesSeconds + r.SplatSeconds + r.FiltersSeconds;
  // Method 1 samples the exact splats: only the dropped details (and the table) err.
  const double predicted = opt.Method == wsplat::SplatMethod::LeastSquares
    ? p.Filter->PredictError(level, r.PredictedError)
    : truncation;
  if (a.Has("--json"))
  {
    std::cout << "{\"level\": " << r.Level << ", \"step\": " << Json(r.Step)
              << ", \"grid_step\": " << Json(r.GridStep) << ", \"grid_degree\": " << r.GridDegree
              << ", \"method\": \"" << method << "\", \"predicted_error\": " << Json(predicted)
              << ", \"splat_error\": " << Json(r.PredictedError)
              << ", \"truncation_error\": " << Json(truncation) << ", \"size\": " << N
              << (modelError >= 0 ? ", \"model_error\": " + Json(modelError) : std::string())
              << ", \"pixel\": " << Json(screen.Pixel) << ", \"splats\": " << r.Splats
              << ", \"skipped\": " << r.Skipped << ", \"skip_error_bound\": " << Json(r.SkipErrorBound())
              << SkipJson(r, opt.SkipFraction) << ", \"grid\": [" << r.GridNu << ", " << r.GridNv << "]" << GridJson(r)
              << ", \"levels\": " << levels;
    if (refError >= 0)
    {
      std::cout << ", \"reference_error\": " << Json(refError);
    }
    std::cout << ", \"time_s\": {\"load\": " << Json(loadSeconds) << ", \"pyramid\": " << Json(p.Seconds)
              << ", \"summary\": " << Json(summarySeconds) << ", \"model\": " << Json(modelSeconds)
              << ", \"tables\": " << Json(r.TablesSeconds) << ", \"splat\": " << Json(r.SplatSeconds)
              << ", \"filters\": " << Json(r.FiltersSeconds) << ", \"frame\": " << Json(frameSeconds)
              << ", \"total\": " << Json(loadSeconds + p.Seconds + frameSeconds) << "}"
              << ", \"output\": \"" << outPath << "\"}\n";
  }
  else
  {
    std::cout << "level " << r.Level << ", h = " << r.Step << ", grid degree " << r.GridDegree
              << ", predicted error " << predicted << ", frame " << frameSeconds
              << " s (pyramid " << p.Seconds << " s)";
    if (refError >= 0)
    {
      std::cout << ", error vs closed form " << refError;
    }
    std::cout << " -> " << outPath << "\n";
  }
  return 0;
}

// Table 1 as printed in the paper (percent), rows h = 1, 0.75, 0.5, 0.25; columns n = 0, 1, 3, 5.
const double PrintedTable1[4][4] = { { 32.6, 15.6, 11.0, 10.1 }, { 25.2, 7.8, 3.4, 2.6 },
  { 17.2, 2.8, 0.34, 0.1 }, { 8.7, 0.62, 0.010, 0.001 } };

int CmdTable1(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2,
    { { "--help", false }, { "--alpha", true }, { "--beta", true }, { "--json", false }, { "--band", true },
      { "--cut", true } },
    "table1");
  if (a.Has("--help"))
  {
    std::cout << Table1Help;
    return 0;
  }
  if (!a.Positional.empty())
  {
    Fail("wsplat table1 takes no positional arguments", 2);
  }
  if (a.Has("--alpha") != a.Has("--beta"))
  {
    Fail("wsplat table1: give both --alpha and --beta, or neither", 2);
  }
  const bool view = a.Has("--alpha");
  const double band = a.Has("--band") ? ToDouble(a.Get("--band"), "--band") : 0.0;
  const bool cut = a.Has("--cut");
  const double cutAngle = cut ? ToDouble(a.Get("--cut"), "--cut") : 0.0;
  if (cut && !view)
  {
    Fail("wsplat table1: --cut needs --alpha and --beta", 2);
  }
  if (a.Has("--band") && (!(band > 0) || view))
  {
    Fail("wsplat table1: --band needs a positive frequency and applies to the 1D table only", 2);
  }
  const double alpha = view ? ToDouble(a.Get("--alpha"), "--alpha") : 0;
  const double beta = view ? ToDouble(a.Get("--beta"), "--beta") : 0;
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
  if (a.Has("--json"))
  {
    std::cout << "{\"h\": [1, 0.75, 0.5, 0.25], \"degrees\": [0, 1, 3, 5], \"error_percent\": [";
    for (int i = 0; i < 4; ++i)
    {
      std::cout << (i ? ", " : "") << "[";
      for (int k = 0; k < 4; ++k)
      {
        std::cout << (k ? ", " : "") << Json(table[i][k]);
      }
      std::cout << "]";
    }
    std::cout << "]";
    if (view)
    {
      std::cout << ", \"alpha\": " << Json(alpha) << ", \"beta\": " << Json(beta);
    }
    if (cut)
    {
      std::cout << ", \"cut\": " << Json(cutAngle);
    }
    std::cout << "}\n";
    return 0;
  }
  std::printf("Relative approximation error (%%) of a cubic B-spline splat, eqs. (10)-(11)%s\n",
    cut ? " (1D cut of the 2D splat at the given view)"
        : (view ? " (2D splat at the given view)" : " (1D)"));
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

int CmdDemo(int argc, char** argv)
{
  const Args a = Parse(
    argc, argv, 2, { { "--help", false }, { "--output", true }, { "--size", true }, { "--screen", true } }, "demo");
  if (a.Has("--help"))
  {
    std::cout << DemoHelp;
    return 0;
  }
  const std::string dir = a.Get("--output", "wsplat-demo");
  const int M = ToInt(a.Get("--size", "128"), "--size");
  const int N = ToInt(a.Get("--screen", "512"), "--screen");
  if (M < 8 || M > 1024 || N < 8 || N > 8192)
  {
    Fail("wsplat demo: --size must be in [8, 1024] and --screen in [8, 8192]", 2);
  }
  MakeDirs(dir);
  std::cout << "WaveletSplat demo: Gaussian-blob phantom " << M << "^3 -> " << N << "^2, "
            << vtkSMPTools::GetEstimatedNumberOfThreads() << " threads\n";
  auto img = Load("phantom:blobs:" + std::to_string(M));
  PyramidData p = BuildPyramid(img, 3, 4, true, false);
  const auto blobs = wsplat::DefaultBlobs(M);
  wsplat::LevelView v0;
  wsplat::VolumeGeometry geom;
  wsplat::LevelFromImage(p.Filter->GetLevelImage(0), v0, geom);
  const wsplat::ScreenFrame frame = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  const wsplat::Screen screen = wsplat::SplatRenderer::FitScreen(geom, v0.Size, frame, N, N);
  std::ofstream md(dir + "/table.md"), csv(dir + "/table.csv");
  csv << "method,level,h,grid_degree,splats,tables_s,splat_s,filters_s,frame_s,predicted_error,splat_error,truncation_error,error_vs_closed_form\n";
  md << "| method | level | h | n_g | splats | frame (s) | tables (s) | splat (s) | filters (s) | predicted error | splat error eq. (10) | truncation error | error vs closed form |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::printf("pyramid: %d levels in %.3f s\n", p.Filter->GetNumberOfOutputLevels(), p.Seconds);
  std::printf("%-6s %5s %5s %4s %9s %9s %10s %10s %10s %10s\n", "method", "level", "h", "n_g", "splats",
    "frame_s", "predicted", "splat_err", "trunc_err", "error");
  wsplat::SplatRenderer renderer;
  struct Row
  {
    wsplat::SplatMethod Method;
    int Level;
    double Step;
  };
  std::vector<Row> rows;
  for (int j = 0; j < p.Filter->GetNumberOfOutputLevels(); ++j)
  {
    rows.push_back({ wsplat::SplatMethod::LeastSquares, j, 1.0 });
  }
  rows.push_back({ wsplat::SplatMethod::LeastSquares, 0, 0.5 });
  rows.push_back({ wsplat::SplatMethod::FullResolution, 0, 1.0 });
  rows.push_back({ wsplat::SplatMethod::FullResolution, 2, 1.0 });
  for (const Row& row : rows)
  {
    wsplat::LevelView v;
    wsplat::VolumeGeometry g;
    wsplat::LevelFromImage(p.Filter->GetLevelImage(row.Level), v, g);
    wsplat::RenderOptions opt;
    opt.Method = row.Method;
    opt.Step = row.Step;
    opt.Parallel = wsplat::SMPParallelFor();
    const auto r = renderer.Render(v, row.Level, geom, screen, opt);
    const double err = RelativeError(r.Image, screen,
      [&](const glm::dvec3& q) { return wsplat::BlobProjection(blobs, q, frame.Direction); });
    const double frameS = r.TablesSeconds + r.SplatSeconds + r.FiltersSeconds;
    const bool lsq = row.Method == wsplat::SplatMethod::LeastSquares;
    const char* m = lsq ? "lsq" : "full";
    const double trunc = p.Filter->GetTruncationError(row.Level);
    const double predicted = lsq ? p.Filter->PredictError(row.Level, r.PredictedError) : trunc;
    std::printf("%-6s %5d %5.2f %4d %9zu %9.4f %10.3e %10.3e %10.3e %10.3e\n", m, row.Level, row.Step,
      r.GridDegree, r.Splats, frameS, predicted, r.PredictedError, trunc, err);
    csv << m << "," << row.Level << "," << row.Step << "," << r.GridDegree << "," << r.Splats << ","
        << r.TablesSeconds << "," << r.SplatSeconds << "," << r.FiltersSeconds << "," << frameS << ","
        << predicted << "," << r.PredictedError << "," << trunc << "," << err << "\n";
    char line[512];
    std::snprintf(line, sizeof(line),
      "| %s | %d | %.2f | %d | %zu | %.4f | %.4f | %.4f | %.4f | %.2e | %.2e | %.2e | %.2e |\n", m,
      row.Level, row.Step, r.GridDegree, r.Splats, frameS, r.TablesSeconds, r.SplatSeconds,
      r.FiltersSeconds, predicted, r.PredictedError, trunc, err);
    md << line;
    if (lsq && row.Step == 1.0)
    {
      WriteImage(dir + "/level_" + std::to_string(row.Level) + ".png", r.Image, r.Width, r.Height, screen.Pixel);
    }
  }
  std::cout << "wrote " << dir << "/level_<j>.png, " << dir << "/table.md, " << dir << "/table.csv\n";
  return 0;
}

int CmdView(int argc, char** argv);
int CmdFigure2(int argc, char** argv);
int CmdStress(int argc, char** argv);
} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::cerr << MainHelp;
    return 2;
  }
  const std::string cmd = argv[1];
  try
  {
    if (cmd == "--help" || cmd == "-h" || cmd == "help")
    {
      std::cout << MainHelp;
      return 0;
    }
    if (cmd == "--version")
    {
      std::cout << "wsplat " << WSPLAT_VERSION << "\n";
      return 0;
    }
    if (cmd == "demo")
    {
      return CmdDemo(argc, argv);
    }
    if (cmd == "pyramid")
    {
      return CmdPyramid(argc, argv);
    }
    if (cmd == "render")
    {
      return CmdRender(argc, argv);
    }
    if (cmd == "table1")
    {
      return CmdTable1(argc, argv);
    }
    if (cmd == "view")
    {
      return CmdView(argc, argv);
    }
    if (cmd == "figure2")
    {
      return CmdFigure2(argc, argv);
    }
    if (cmd == "stress")
    {
      return CmdStress(argc, argv);
    }
    if (cmd == "bench")
    {
      const Args a = Parse(argc, argv, 2,
        { { "--help", false }, { "--size", true }, { "--screen", true }, { "--output", true }, { "--quick", false },
          { "--repeats", true }, { "--phantom", true }, { "--rotate", false }, { "--input", true },
          { "--levels", true }, { "--frames", true }, { "--no-gpu", false } },
        "bench");
      if (a.Has("--help"))
      {
        std::cout << BenchHelp;
        return 0;
      }
      wsplatcli::BenchOptions o;
      // --size and --screen take one value or a comma-separated list (every combination runs).
      auto list = [&](const char* flag, const char* def) {
        std::vector<int> v;
        std::stringstream ss(a.Get(flag, def));
        std::string item;
        while (std::getline(ss, item, ','))
        {
          v.push_back(ToInt(item, flag));
        }
        return v;
      };
      if (a.Has("--rotate"))
      {
        wsplatcli::RotateOptions r;
        r.Sizes = list("--size", "128,256");
        r.Levels = list("--levels", "0,1,2,3");
        r.Screen = ToInt(a.Get("--screen", "512"), "--screen");
        r.Frames = ToInt(a.Get("--frames", "24"), "--frames");
        r.GPU = !a.Has("--no-gpu");
        r.Output = a.Get("--output", "wsplat-bench");
        if (a.Has("--input"))
        {
          std::stringstream ss(a.Get("--input", ""));
          std::string item;
          while (std::getline(ss, item, ','))
            r.Inputs.push_back(item);
        }
        bool ok = r.Screen >= 16 && r.Screen <= 4096 && r.Frames >= 1 && r.Frames <= 1000 && !r.Levels.empty();
        for (int m : r.Sizes)
          ok = ok && m >= 16 && m <= 1024;
        for (int l : r.Levels)
          ok = ok && l >= 0 && l <= 16;
        if (!ok)
        {
          Fail("wsplat bench --rotate: --size values in [16, 1024], --screen in [16, 4096], --frames in [1, 1000], "
               "--levels in [0, 16]", 2);
        }
        return wsplatcli::RunRotateBench(r);
      }
      o.Sizes = list("--size", "128");
      o.Screens = list("--screen", "512");
      {
        std::stringstream ss(a.Get("--phantom", "blobs"));
        std::string item;
        while (std::getline(ss, item, ','))
        {
          if (item != "blobs" && item != "ellipsoid")
          {
            Fail("wsplat bench: --phantom takes blobs and/or ellipsoid", 2);
          }
          o.Phantoms.push_back(item);
        }
      }
      o.Size = o.Sizes.empty() ? 128 : o.Sizes[0];
      o.Screen = o.Screens.empty() ? 512 : o.Screens[0];
      o.Output = a.Get("--output", "wsplat-bench");
      o.Quick = a.Has("--quick");
      o.Repeats = ToInt(a.Get("--repeats", "3"), "--repeats");
      bool ok = !o.Sizes.empty() && !o.Screens.empty() && !o.Phantoms.empty() && o.Repeats >= 1 && o.Repeats <= 20;
      for (int m : o.Sizes)
        ok = ok && m >= 16 && m <= 1024;
      for (int n : o.Screens)
        ok = ok && n >= 16 && n <= 4096;
      if (!ok)
      {
        Fail("wsplat bench: --size values in [16, 1024], --screen values in [16, 4096], --repeats in [1, 20]", 2);
      }
      return wsplatcli::RunBench(o);
    }
    std::cerr << "wsplat: unknown command '" << cmd << "' (see 'wsplat --help')\n";
    return 2;
  }
  catch (const Failure& f)
  {
    std::cerr << "wsplat: error: " << f.Message << "\n";
    return f.Code;
  }
  catch (const std::exception& e)
  {
    std::cerr << "wsplat: error: " << e.what() << "\n";
    return 1;
  }
}

namespace
{
void RequireDisplay(const char* what)
{
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d)
  {
    Fail(std::string(what) + " needs an X display (Debian's VTK renders through GLX): run it under "
      "xvfb-run -a -s \"-screen 0 1280x1024x24\"");
  }
}

int CmdView(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2,
    { { "--help", false }, { "--size", true }, { "--degree", true }, { "--level", true }, { "--snapshot", true } },
    "view");
  if (a.Has("--help"))
  {
    std::cout << ViewHelp;
    return 0;
  }
  if (a.Positional.size() != 1)
  {
    Fail("wsplat view: exactly one INPUT is needed", 2);
  }
  const int N = ToInt(a.Get("--size", "600"), "--size");
  const int degree = ToInt(a.Get("--degree", "3"), "--degree");
  const int level = ToInt(a.Get("--level", "0"), "--level");
  if (N < 16 || N > 8192 || (degree != 1 && degree != 3 && degree != 5) || level < 0)
  {
    Fail("wsplat view: --size in [16, 8192], --degree 1, 3 or 5, --level >= 0", 2);
  }
  RequireDisplay("wsplat view");
  auto img = Load(a.Positional[0]);
  vtkNew<vtkWaveletSplatVolumeMapper> mapper;
  vtkNew<ErrorObserver> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  mapper->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  mapper->SetInputData(img);
  mapper->SetSplineDegree(degree);
  mapper->SetRequestedLevel(level);
  if (mapper->GetNumberOfLevels() == 0 || errors->Failed)
  {
    Fail(errors->Failed ? errors->Message : std::string("cannot build the pyramid of ") + a.Positional[0]);
  }
  vtkNew<vtkVolumeProperty> prop;
  vtkNew<vtkPiecewiseFunction> gray;
  gray->AddPoint(0, 0);
  gray->AddPoint(1, 1);
  prop->SetColor(gray);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(prop);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(volume);
  vtkNew<vtkTextActor> text;
  text->GetTextProperty()->SetFontSize(16);
  text->GetTextProperty()->SetColor(1, 1, 0.3);
  text->SetPosition(8, 8);
  ren->AddActor2D(text);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(N, N);
  win->AddRenderer(ren);
  win->SetWindowName("wsplat view");
  ren->ResetCamera();
  ren->GetActiveCamera()->ParallelProjectionOn();
  ren->ResetCamera();
  // The status line of the last frame (shown on the next one).
  struct Status : public vtkCommand
  {
    static Status* New() { return new Status; }
    vtkWaveletSplatVolumeMapper* Mapper = nullptr;
    vtkTextActor* Text = nullptr;
    void Execute(vtkObject*, unsigned long, void*) override
    {
      char line[256];
      std::snprintf(line, sizeof(line), "%s  level %d  %.1f ms  predicted error %.2e",
        this->Mapper->GetLastInteractive() ? "interactive" : "still", this->Mapper->GetLastLevel(),
        1000 * this->Mapper->GetLastFrameSeconds(), this->Mapper->GetLastPredictedError());
      this->Text->SetInput(line);
    }
  };
  vtkNew<Status> status;
  status->Mapper = mapper;
  status->Text = text;
  ren->AddObserver(vtkCommand::EndEvent, status);
  if (a.Has("--snapshot"))
  {
    win->SetOffScreenRendering(1);
    win->SetDesiredUpdateRate(30.0);
    win->Render();
    std::cout << "interactive: level " << mapper->GetLastLevel() << ", " << mapper->GetLastFrameSeconds()
              << " s, predicted error " << mapper->GetLastPredictedError() << "\n";
    win->SetDesiredUpdateRate(0.0001);
    win->Render();
    win->Render(); // the status line of the still frame
    std::cout << "still: level " << mapper->GetLastLevel() << ", " << mapper->GetLastFrameSeconds()
              << " s, predicted error " << mapper->GetLastPredictedError() << "\n";
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(win);
    grab->Update();
    vtkNew<vtkPNGWriter> w;
    w->SetFileName(a.Get("--snapshot").c_str());
    w->SetInputConnection(grab->GetOutputPort());
    w->Write();
    return errors->Failed ? 1 : 0;
  }
  vtkNew<vtkRenderWindowInteractor> iren;
  vtkNew<vtkInteractorStyleTrackballCamera> style;
  iren->SetInteractorStyle(style);
  iren->SetRenderWindow(win);
  iren->SetDesiredUpdateRate(15.0);
  iren->SetStillUpdateRate(0.0001);
  win->Render();
  iren->Start();
  return 0;
}

int CmdStress(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2, { { "--help", false }, { "--scale", true }, { "--output", true } }, "stress");
  if (a.Has("--help"))
  {
    std::cout << StressHelp;
    return 0;
  }
  wsplat::stress::Options o;
  o.Scale = ToInt(a.Get("--scale", "2"), "--scale");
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
    std::fflush(stdout);
    char line[512];
    std::snprintf(line, sizeof(line), "| %s | %d | %.2e | %.0e | %s | %s |\n", r.Class.c_str(), r.Count, r.Worst,
      r.Tolerance, r.Case.c_str(), r.Check.c_str());
    md << line;
  }
  if (a.Has("--output"))
  {
    std::ofstream out(a.Get("--output"));
    out << md.str();
    if (!out)
    {
      Fail("cannot write '" + a.Get("--output") + "'");
    }
  }
  return ok ? 0 : 1;
}

int CmdFigure2(int argc, char** argv)
{
  const Args a = Parse(argc, argv, 2,
    { { "--help", false }, { "--output", true }, { "--alpha", true }, { "--beta", true }, { "--size", true } },
    "figure2");
  if (a.Has("--help"))
  {
    std::cout << Figure2Help;
    return 0;
  }
  if (!a.Has("--output") || !EndsWith(a.Get("--output"), ".png"))
  {
    Fail("wsplat figure2: --output fig.png is required", 2);
  }
  if (a.Has("--alpha") != a.Has("--beta"))
  {
    Fail("wsplat figure2: give both --alpha and --beta, or neither", 2);
  }
  RequireDisplay("wsplat figure2");
  const bool view = a.Has("--alpha");
  const double alpha = view ? ToDouble(a.Get("--alpha"), "--alpha") : 0.0;
  const double beta = view ? ToDouble(a.Get("--beta"), "--beta") : 0.0;
  const int degrees[4] = { 0, 1, 3, 5 };
  const int points = 29;
  vtkNew<vtkTable> table;
  vtkNew<vtkFloatArray> hs;
  hs->SetName("h");
  table->AddColumn(hs);
  std::vector<std::string> names;
  for (int n : degrees)
  {
    names.push_back("n=" + std::to_string(n) + " (1D)");
    if (view)
    {
      names.push_back("n=" + std::to_string(n) + " shortest cut");
      names.push_back("n=" + std::to_string(n) + " longest cut");
    }
  }
  for (const auto& nm : names)
  {
    vtkNew<vtkFloatArray> col;
    col->SetName(nm.c_str());
    table->AddColumn(col);
  }
  table->SetNumberOfRows(points);
  // Shortest and longest cut directions from the second moment of the splat's profile.
  const wsplat::ScreenFrame frame = wsplat::FrameFromAngles(alpha, beta);
  double shortest = 0, longest = 0;
  if (view)
  {
    const wsplat::BoxSplineSplat chi(3, glm::dmat3(1.0), frame);
    double best = 1e300, worst = -1;
    for (int k = 0; k < 36; ++k)
    {
      const double g = k * 3.14159265358979323846 / 36;
      double m0 = 0, m2 = 0;
      for (int i = 0; i < 400; ++i)
      {
        const double t = -4 + (i + 0.5) * 0.02, v = chi.Evaluate(t * std::cos(g), t * std::sin(g));
        m0 += v;
        m2 += v * t * t;
      }
      if (m2 / m0 < best)
      {
        best = m2 / m0;
        shortest = g;
      }
      if (m2 / m0 > worst)
      {
        worst = m2 / m0;
        longest = g;
      }
    }
  }
  for (int i = 0; i < points; ++i)
  {
    const double h = 0.2 + 1.3 * i / (points - 1);
    table->SetValue(i, 0, h);
    int c = 1;
    for (int n : degrees)
    {
      table->SetValue(i, c++, 100 * wsplat::error::Relative1D(3, n, h));
      if (view)
      {
        table->SetValue(i, c++, 100 * wsplat::error::RelativeCut(3, glm::dmat3(1.0), frame, shortest, n, h));
        table->SetValue(i, c++, 100 * wsplat::error::RelativeCut(3, glm::dmat3(1.0), frame, longest, n, h));
      }
    }
  }
  vtkNew<vtkContextView> cv;
  cv->GetRenderWindow()->SetOffScreenRendering(1);
  cv->GetRenderWindow()->SetSize(800, 560);
  cv->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartXY> chart;
  cv->GetScene()->AddItem(chart);
  chart->SetTitle("Relative error of a cubic B-spline splat on a grid of step h (eq. (10))");
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle("grid step h (voxels)");
  chart->GetAxis(vtkAxis::LEFT)->SetTitle("relative L2 error (%)");
  chart->GetAxis(vtkAxis::LEFT)->SetLogScale(true);
  chart->SetShowLegend(true);
  const unsigned char colors[4][3] = { { 200, 30, 30 }, { 30, 120, 200 }, { 20, 150, 60 }, { 120, 60, 160 } };
  int c = 1;
  for (int k = 0; k < 4; ++k)
  {
    for (int v = 0; v < (view ? 3 : 1); ++v, ++c)
    {
      vtkPlot* line = chart->AddPlot(vtkChart::LINE);
      line->SetInputData(table, 0, c);
      line->SetColor(colors[k][0], colors[k][1], colors[k][2], 255);
      line->SetWidth(v == 0 ? 2.0f : 1.5f);
      if (v > 0)
      {
        line->GetPen()->SetLineType(v == 1 ? vtkPen::DASH_LINE : vtkPen::DOT_LINE);
      }
    }
  }
  cv->GetRenderWindow()->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(cv->GetRenderWindow());
  grab->Update();
  vtkNew<vtkPNGWriter> w;
  w->SetFileName(a.Get("--output").c_str());
  w->SetInputConnection(grab->GetOutputPort());
  w->Write();
  if (w->GetErrorCode() != 0)
  {
    Fail("cannot write '" + a.Get("--output") + "'");
  }
  std::cout << "wrote " << a.Get("--output") << "\n";
  return 0;
}
} // namespace
