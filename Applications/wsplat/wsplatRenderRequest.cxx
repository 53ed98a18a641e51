// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render`'s request: the options (one table, their help), their validation and the
// screen they stand for (ParseRenderRequest, RequestView, RequestScreen, DetectorPixel).
#include "wsplatRender.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatErrorModel.h"
#include "wsplatCommon.h"
#include "wsplatFileCheck.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

namespace wsplatcli
{
namespace
{
CommandLine RenderCommandLine()
{
  CommandLine c("render", "wsplat render INPUT [options] --output OUT.vti|.mha|.nii.gz|.tif|.png [--json]",
    "Geometry: rays run along t = the normalised --direction (or e_t of eq. (2) from --angles, with\n"
    "e_u, e_v as screen axes); otherwise screen x = t x v and y = v, v = --up made orthogonal to t.\n"
    "The N x N screen is centred on the centre of the volume's world bounding box; pixel (i, j) is at\n"
    "centre + (i - (N-1)/2) P x + (j - (N-1)/2) P y.\n"
    "Cone beam (--camera-distance D): the camera sits at centre - D t and the ray of pixel (i, j) runs\n"
    "from it through that point, with P = 2 D tan(A/2) / N (A: --view-angle); values are line\n"
    "integrals along each ray in world units.\n"
    "A device (docs/drr.md): --isocenter c replaces the centre; a W x H detector (--size W,H) of\n"
    "pixels du x dv (--pixel du,dv) at --source-to-detector S from the source has pixel (i, j) at\n"
    "c + (i - i0) du D/S x + (j - j0) dv D/S y on the plane through c, (i0, j0) = --principal-point\n"
    "(default ((W-1)/2, (H-1)/2)); --projection-matrix P (3 x 4) gives pixel (i, j) = P (x, 1) up to\n"
    "scale; --rtk-geometry renders an RTK geometry file's projections.\n"
    "\n"
    "Dense inputs render in this process; .vdb inputs with --sparse from their blocks; under mpirun\n"
    "every rank renders a slab of the volume (with --sparse: a share of the bricks) and rank 0 writes\n"
    "the sum. Every option below means the same on every path, or the path refuses it with an error.\n");
  c.Value("--direction", "x,y,z", "view direction (default 0,0,1)")
    .Value("--angles", "a,b", "Euler angles alpha, beta in radians (instead of --direction/--up)")
    .Value("--up", "x,y,z", "view up (default 0,1,0)")
    .Value("--size", "N|W,H", "image size in pixels: N x N, or a W x H detector (default 512)")
    .Value("--pixel", "P|du,dv",
      "pixel size in world units, square or du,dv (default: the whole volume\n"
      "fits; parallel rays, or with --source-to-detector the detector's pixel;\n"
      "with --projection-matrix or --rtk-geometry only the spacing the output\n"
      "records)")
    .Value("--camera-distance", "D",
      "cone-beam X-ray from a source at distance D (world units, the SID) before\n"
      "the isocentre, along the direction (default: parallel rays)")
    .Value("--view-angle", "A", "full view angle in degrees of the cone beam, in (0, 170) (default 30)")
    .Value("--isocenter", "x,y,z",
      "the world point the principal ray passes through (default: the centre of\n"
      "the volume's world bounding box)")
    .Value("--source-to-detector", "S",
      "with --camera-distance D: the detector plane lies S from the source (the\n"
      "SDD); --pixel du,dv is then the detector's pixel, seen at the isocentre as\n"
      "du D / S (default: the pixels are measured at the isocentre's depth)")
    .Value("--principal-point", "i,j",
      "the (fractional) pixel the principal ray hits (default: the detector's\n"
      "centre ((W-1)/2, (H-1)/2))")
    .Value("--projection-matrix", "m00,...,m23",
      "a calibrated pinhole, 3 x 4 row major: world point -> homogeneous pixel\n"
      "(i, j, 1); replaces --direction, --up, the distances, the isocentre and the\n"
      "principal point (skewed pixel axes are refused); the output's spacing is\n"
      "--pixel's, else the pixel at the depth of the volume's centre")
    .Value("--rtk-geometry", "FILE.xml",
      "every projection of an RTK ThreeDCircularProjectionGeometry file (SID,\n"
      "SDD, gantry, out-of-plane and in-plane angles, source and detector\n"
      "offsets; the isocentre at the world origin) on a --size W,H detector of\n"
      "--pixel du,dv (required) centred on the detector's origin, one output per\n"
      "projection (--output holds one %d), the pyramid built once")
    .Value("--level", "J|auto",
      "pyramid level (default 0); auto picks the cheapest level (0-3) and grid\n"
      "step h whose modelled error meets --error-budget (a zoomed-out screen's\n"
      "coarse levels win only where they meet it too); when none does, the most\n"
      "accurate one, a warning and \"budget_met\": false (--step fixes h; the same\n"
      "choice under mpirun)")
    .Value("--error-budget", "E", "relative error budget for --level auto (default 0.02)")
    .Value("--step", "H", "grid step h of level 0, in the shortest voxels (default 1; grid step 2^J h; across voxels up\n                      to twice as long as those, as long as they, beyond that twice)")
    .Value("--grid-degree", "n", "grid B-spline degree 0, 1, 3 (default) or 5")
    .Value("--method", "lsq|full",
      "lsq: least-squares splats on the adaptive grid (Method 2, default);\n"
      "full: full-resolution point splats (Method 1)")
    .Value("--degree", "n", "volume spline degree 1, 3 (default) or 5")
    .Value("--kernel", "K",
      "Method 2's kernels: slices (default: the grid on the projected lattice,\n"
      "exact stencils per slice) or table (the screen-aligned grid with a kernel\n"
      "table, bilinear in the phase)")
    .Value("--oversampling", "Q", "kernel-table points per grid step (default 32; table kernels, Method 1)")
    .Value("--output", "FILE",
      ".vti, .mha, .mhd, .nii, .nii.gz, .tif, .tiff: float32 line integrals\n"
      "(world units) with the screen's geometry (spacing = pixel, the screen\n"
      "centre at 0; .tif and .png rows run from screen +y down, as images do);\n"
      ".png: the displayed image (8-bit, or --png-bits 16)")
    .Value("--png-bits", "B", ".png: 8 (default) or 16 bits per pixel")
    .Value("--window", "LO,HI", ".png: LO black, HI white (default 0 and the image's maximum)")
    .Flag("--invert", ".png: white at LO, black at HI (a radiograph's look)")
    .Flag("--hu",
      "INPUT is in Hounsfield units: render the attenuation mu = W (1 + HU / 1000),\n"
      "clamped at 0 (air), W = --mu-water; the JSON says \"units\": \"attenuation\".\n"
      "Without it, INPUT whose minimum lies in [-3100, -900] gets a warning")
    .Value("--mu-water", "W",
      "--hu: attenuation of water per world unit (default 0.0193, per mm: water\n"
      "near 70 keV; 0.193 for volumes in cm)")
    .Flag("--transmission", "write I0 exp(-line integral) (a radiograph) instead of the line integral")
    .Value("--i0", "I", "--transmission: the unattenuated intensity (default 1)")
    .Value("--poses", "POSES.json",
      "render many poses of INPUT in one process, the pyramid and error model\n"
      "built once: a JSON list of objects with \"direction\" and \"up\" (x,y,z) and\n"
      "optionally \"camera_distance\" (0: parallel), \"view_angle\", \"pixel\",\n"
      "\"size\", \"level\" (J or \"auto\"), each over the command line's value;\n"
      "--output holds one %d (e.g. 'out_%03d.mha'), numbered from 0; --json\n"
      "prints {\"poses\": [one render's object per pose], \"time_s\": ...}")
    .Flag("--json", "print one JSON object with level, step, grid_degree, predicted_error, time_s")
    .Flag("--reference", "also print the relative L2 error against the closed form (phantoms only)")
    .Value("--grid", "NAME", "grid of a .vdb INPUT (default: the first; level sets become densities)")
    .Value("--skip-below", "R",
      "skip coefficients with |c| <= R max|c| (sparse scenes); the JSON reports the\n"
      "bound skip_error_bound = sum of skipped |c| / sum |c| on the relative L1 error")
    .Flag("--model-error", "the error model's prediction for this level and h as predicted_error and\n"
      "model_error (the default of --method lsq on a dense volume, also under mpirun;\n"
      "kept for scripts)")
    .Value("--skip-fraction", "F",
      "skip, by default, the smallest coefficients whose splats together cannot\n"
      "change the image by more than F x the error budget in relative L2 (default\n"
      "0.1; 0: off; budget: --error-budget with --level auto, else the predicted\n"
      "error); the JSON reports skip_threshold, skip_budget and skip_l2_bound")
    .Flag("--sparse",
      ".vdb INPUT: read only the 32^3 blocks around active voxels and build level-0\n"
      "coefficients in bricks near them, never the dense box; --level J > 0 reduces\n"
      "the bricks J times on the unbounded lattice (the L2 projection, J <= 6);\n"
      "--level auto: the coarsest of levels 0-3 whose truncation error (Pythagoras on\n"
      "the bricks' energies) meets --error-budget. The JSON adds \"sparse\": blocks,\n"
      "voxels, bricks, coefficients, box_voxels and per level \"levels\"; under mpirun\n"
      "every rank builds the bricks of the level and splats 1/K of them");
  return c;
}

std::string Text(const std::string& s)
{
  return s;
}
std::string Text(int v)
{
  return std::to_string(v);
}

/// `value` (of option `name`) is one of `allowed`, or Fail naming the option and the choices.
template <class T>
T OneOf(const std::string& name, const T& value, const std::vector<T>& allowed)
{
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end())
  {
    std::string list;
    for (std::size_t i = 0; i < allowed.size(); ++i)
    {
      list += (i ? (i + 1 == allowed.size() ? " or " : ", ") : "") + Text(allowed[i]);
    }
    Fail(name + " must be " + list + ", got '" + Text(value) + "'", 2);
  }
  return value;
}
/// The values rendered and written: --png-bits, --window, --invert (.png only), --hu and
/// --mu-water, --transmission and --i0.
void ParseValueOptions(const CommandLine& c, RenderRequest& q)
{
  for (const char* pngOnly : { "--png-bits", "--window", "--invert" })
  {
    if (c.Has(pngOnly) && !EndsWith(q.Output, ".png"))
    {
      Fail(std::string("wsplat render: ") + pngOnly + " sets the displayed .png, not '" + q.Output + "'", 2);
    }
  }
  q.Display.PngBits = OneOf<int>("--png-bits", c.Int("--png-bits", 8), { 8, 16 });
  if (c.Has("--window"))
  {
    const std::vector<std::string> w = c.StringList("--window", "");
    if (w.size() != 2)
    {
      Fail("--window needs LO,HI", 2);
    }
    q.Display.Window = true;
    q.Display.Low = ToDouble(w[0], "--window");
    q.Display.High = ToDouble(w[1], "--window");
    if (!(q.Display.High > q.Display.Low) || !std::isfinite(q.Display.Low) || !std::isfinite(q.Display.High))
    {
      Fail("--window needs finite LO < HI", 2);
    }
  }
  q.Display.Invert = c.Has("--invert");
  c.Requires("--mu-water", "--hu");
  c.Requires("--i0", "--transmission");
  q.Hounsfield = c.Has("--hu");
  q.MuWater = c.Double("--mu-water", 0.0193);
  if (!(q.MuWater > 0) || !std::isfinite(q.MuWater))
  {
    Fail("--mu-water must be positive and finite", 2);
  }
  q.Transmission = c.Has("--transmission");
  q.I0 = c.Double("--i0", 1.0);
  if (!(q.I0 > 0) || !std::isfinite(q.I0))
  {
    Fail("--i0 must be positive and finite", 2);
  }
}
/// INPUT, --output and --poses; the first output file must be writable before any work.
void ParseInputOutput(CommandLine& c, RenderRequest& q)
{
  if (c.Positional().size() != 1)
  {
    Fail("wsplat render: exactly one INPUT is needed (see 'wsplat render --help')", 2);
  }
  q.Input = c.Positional()[0];
  if (!c.Has("--output"))
  {
    Fail(std::string("wsplat render: --output FILE is required (") + ImageOutputTypes() + ")", 2);
  }
  q.Output = c.Get("--output");
  if (!IsImageOutput(q.Output))
  {
    Fail(std::string("wsplat render: --output must end in ") + ImageOutputTypes(), 2);
  }
  q.Poses = c.Get("--poses");
  if (c.Has("--poses"))
  {
    c.Excludes("--poses", { "--direction", "--up", "--angles", "--projection-matrix" },
      "every pose gives its direction and up (or its projection_matrix)");
  }
  const bool many = c.Has("--poses") || c.Has("--rtk-geometry");
  const std::string first = many ? PoseFileName(q.Output, 0) : q.Output;
  std::string unwritable;
  if (!CheckWritable(first, unwritable))
  {
    Fail(first + ": " + unwritable); // before any work
  }
}

/// One or two numbers ("N" or "a,b") of an option; Fail naming it otherwise.
std::vector<double> OneOrTwo(const CommandLine& c, const std::string& name)
{
  const std::vector<std::string> v = c.StringList(name, "");
  if (v.size() != 1 && v.size() != 2)
  {
    Fail(name + " needs one value or two separated by a comma, got '" + c.Get(name) + "'", 2);
  }
  std::vector<double> out;
  for (const std::string& x : v)
  {
    out.push_back(ToDouble(x, name));
  }
  return out;
}

/// --size N or W,H.
void ParseDetectorSize(const CommandLine& c, RenderRequest& q)
{
  if (!c.Has("--size"))
  {
    return;
  }
  const std::vector<double> n = OneOrTwo(c, "--size");
  for (double v : n)
  {
    if (!(v >= 1 && v <= 16384) || v != std::floor(v))
    {
      Fail("--size must be N or W,H, integers in [1, 16384], got '" + c.Get("--size") + "'", 2);
    }
  }
  q.Width = static_cast<int>(n[0]);
  q.Height = static_cast<int>(n.back());
}

/// --projection-matrix: 12 finite numbers, row major.
void ParseProjectionMatrix(const CommandLine& c, RenderRequest& q)
{
  const std::vector<std::string> m = c.StringList("--projection-matrix", "");
  if (m.size() != 12)
  {
    Fail("--projection-matrix needs 12 numbers m00,...,m23 (3 x 4, row major), got " + std::to_string(m.size()), 2);
  }
  for (int k = 0; k < 12; ++k)
  {
    q.Matrix[k] = ToDouble(m[k], "--projection-matrix");
    if (!std::isfinite(q.Matrix[k]))
    {
      Fail("--projection-matrix must be finite", 2);
    }
  }
  q.HasProjectionMatrix = true;
}

/// The device's geometry: --isocenter, --source-to-detector, --principal-point,
/// --projection-matrix, --rtk-geometry (wsplatDeviceGeometry.h).
void ParseDevice(CommandLine& c, RenderRequest& q)
{
  const std::vector<std::string> views = { "--direction", "--up", "--angles", "--camera-distance", "--view-angle",
    "--pixel", "--isocenter", "--source-to-detector", "--principal-point" };
  // With a matrix or an RTK file, --pixel is only the detector's pixel spacing the output records.
  std::vector<std::string> rays = views;
  rays.erase(std::find(rays.begin(), rays.end(), "--pixel"));
  c.Excludes("--projection-matrix", rays, "the matrix gives the whole view");
  c.Excludes("--rtk-geometry", rays, "the file gives every projection's view");
  c.Excludes("--rtk-geometry", { "--projection-matrix", "--poses" }, "the file gives every projection's view");
  if (c.Has("--isocenter"))
  {
    q.HasIsocenter = true;
    q.Isocenter = c.Vec3("--isocenter", glm::dvec3(0.0));
    if (!std::isfinite(q.Isocenter.x) || !std::isfinite(q.Isocenter.y) || !std::isfinite(q.Isocenter.z))
    {
      Fail("--isocenter must be finite", 2);
    }
  }
  c.Requires("--source-to-detector", "--camera-distance");
  c.Requires("--source-to-detector", "--pixel"); // the detector's pixel: the view angle follows
  q.SourceToDetector = c.Double("--source-to-detector", 0);
  if (c.Has("--source-to-detector") && !(q.SourceToDetector > 0 && std::isfinite(q.SourceToDetector)))
  {
    Fail("--source-to-detector must be positive and finite", 2);
  }
  if (c.Has("--principal-point"))
  {
    const std::vector<std::string> p = c.StringList("--principal-point", "");
    if (p.size() != 2)
    {
      Fail("--principal-point needs i,j (the pixel the principal ray hits)", 2);
    }
    q.HasPrincipalPoint = true;
    q.PrincipalPoint = glm::dvec2(ToDouble(p[0], "--principal-point"), ToDouble(p[1], "--principal-point"));
    if (!std::isfinite(q.PrincipalPoint.x) || !std::isfinite(q.PrincipalPoint.y))
    {
      Fail("--principal-point must be finite", 2);
    }
  }
  if (c.Has("--projection-matrix"))
  {
    ParseProjectionMatrix(c, q);
  }
  q.RtkGeometry = c.Get("--rtk-geometry");
}

/// The view: --angles or --direction/--up, --size, --pixel, the cone beam's distance and angle.
void ParseView(CommandLine& c, RenderRequest& q)
{
  c.Excludes("--angles", { "--direction", "--up" }, "the angles give both");
  try
  {
    if (c.Has("--angles"))
    {
      const std::vector<std::string> ang = c.StringList("--angles", "");
      if (ang.size() != 2)
      {
        Fail("--angles needs alpha,beta", 2);
      }
      q.Frame = wsplat::FrameFromAngles(ToDouble(ang[0], "--angles"), ToDouble(ang[1], "--angles"));
    }
    else
    {
      q.Frame = wsplat::FrameFromDirectionUp(
        c.Vec3("--direction", glm::dvec3(0, 0, 1)), c.Vec3("--up", glm::dvec3(0, 1, 0)));
    }
  }
  catch (const std::invalid_argument& e)
  {
    Fail(std::string("wsplat render: ") + e.what(), 2);
  }
  ParseDetectorSize(c, q);
  if (c.Has("--pixel"))
  {
    const std::vector<double> p = OneOrTwo(c, "--pixel");
    q.Pixel = p[0];
    q.PixelV = p.back();
    if (!(q.Pixel > 0 && q.PixelV > 0) || !std::isfinite(q.Pixel) || !std::isfinite(q.PixelV))
    {
      Fail("--pixel must be positive and finite (P, or du,dv)", 2);
    }
  }
  c.Requires("--view-angle", "--camera-distance");
  if (!c.Has("--source-to-detector"))
  {
    c.Excludes("--camera-distance", { "--pixel" },
      "the view angle sets the pixel of a cone beam (with --source-to-detector, --pixel is the detector's)");
  }
  c.Excludes("--source-to-detector", { "--view-angle" }, "--pixel gives the detector's pixel");
  q.CameraDistance = c.Double("--camera-distance", 0);
  if (c.Has("--camera-distance") && !(q.CameraDistance > 0 && std::isfinite(q.CameraDistance)))
  {
    Fail("--camera-distance must be positive and finite", 2);
  }
  q.ViewAngle = c.Double("--view-angle", 30);
  if (!(q.ViewAngle > 0 && q.ViewAngle < 170))
  {
    Fail("--view-angle must be in (0, 170) degrees", 2);
  }
  ParseDevice(c, q);
}

/// How to splat: grid step, degrees, method, kernel, skipping, level and error budget.
void ParseSplatOptions(CommandLine& c, RenderRequest& q)
{
  wsplat::RenderOptions& opt = q.Options;
  opt.Step = c.Double("--step", 1);
  q.StepGiven = c.Has("--step");
  if (!(opt.Step >= 1.0 / 64) || opt.Step > 64)
  {
    Fail("--step must be in [1/64, 64]", 2);
  }
  opt.GridDegree = OneOf<int>("--grid-degree", c.Int("--grid-degree", 3), { 0, 1, 3, 5 });
  q.Method = OneOf<std::string>("--method", c.Get("--method", "lsq"), { "lsq", "full" });
  opt.Method = q.Method == "lsq" ? wsplat::SplatMethod::LeastSquares : wsplat::SplatMethod::FullResolution;
  opt.SplatDegree = OneOf<int>("--degree", c.Int("--degree", 3), { 1, 3, 5 });
  opt.Oversampling = c.Int("--oversampling", 32);
  if (opt.Oversampling < 1 || opt.Oversampling > 256)
  {
    Fail("--oversampling must be in [1, 256]", 2);
  }
  opt.Kernel = OneOf<std::string>("--kernel", c.Get("--kernel", "slices"), { "slices", "table" }) == "table"
    ? wsplat::SplatKernel::Table
    : wsplat::SplatKernel::SliceStencils;
  opt.SkipFraction = c.Double("--skip-fraction", 0.1);
  if (!(opt.SkipFraction >= 0) || opt.SkipFraction >= 1)
  {
    Fail("--skip-fraction must be in [0, 1)", 2);
  }
  q.SkipBelow = c.Double("--skip-below", 0);
  if (!(q.SkipBelow >= 0) || q.SkipBelow >= 1)
  {
    Fail("--skip-below must be in [0, 1)", 2);
  }
  opt.Parallel = wsplat::SMPParallelFor();
  q.AutoLevel = c.Get("--level") == "auto";
  q.Level = q.AutoLevel ? 0 : c.Int("--level", 0);
  if (q.Level < 0)
  {
    Fail("--level must be >= 0 or auto", 2);
  }
  q.Budget = c.Double("--error-budget", 0.02);
  if (!(q.Budget > 0))
  {
    Fail("--error-budget must be positive", 2);
  }
}

/// Options that contradict each other or the input (exit 2 with the reason).
void CheckContradictions(CommandLine& c, RenderRequest& q)
{
  if (q.CameraDistance > 0 && q.Options.Method != wsplat::SplatMethod::LeastSquares)
  {
    Fail("--camera-distance renders with Method 2 (--method lsq) only", 2);
  }
  for (const char* cone : { "--projection-matrix", "--rtk-geometry" })
  {
    if (c.Has(cone) && q.Options.Method != wsplat::SplatMethod::LeastSquares)
    {
      Fail(std::string(cone) + " renders cone beams with Method 2 (--method lsq) only", 2);
    }
  }
  if (q.Options.Method != wsplat::SplatMethod::LeastSquares && q.Pixel != q.PixelV)
  {
    Fail("--pixel du,dv: rectangular pixels render with Method 2 (--method lsq) only", 2);
  }
  if (!q.RtkGeometry.empty() && !c.Has("--pixel"))
  {
    Fail("--rtk-geometry needs --pixel du[,dv]: the detector's pixel spacing (RTK's files do not hold it)", 2);
  }
  if (q.ModelError && q.Options.Method != wsplat::SplatMethod::LeastSquares)
  {
    Fail("--model-error models Method 2 (--method lsq) only", 2);
  }
  if (q.Reference && !HasClosedForm(q.Input))
  {
    Fail("--reference needs a phantom with a closed-form X-ray (phantom:blobs, blob, sparse or ellipsoid), "
         "not '" + q.Input + "'", 2);
  }
  if (EndsWith(q.Input, ".vtm") && (q.Hounsfield || q.Sparse))
  {
    Fail("wsplat render: a .vtm pyramid holds coefficients: build it from the values you want rendered "
         "(--hu and --sparse apply to volumes)", 2);
  }
  if (q.Reference && q.Hounsfield)
  {
    Fail("--reference compares with the phantom's own values, which --hu changes", 2);
  }
  if (q.Sparse)
  {
    if (q.Level > 6)
    {
      Fail("wsplat render: --sparse renders levels 0 to 6 (--level " + c.Get("--level") + ")", 2);
    }
    if (q.ModelError)
    {
      Fail("wsplat render: --model-error models the dense pyramid, not --sparse bricks", 2);
    }
    if (q.Hounsfield)
    {
      Fail("wsplat render: --hu needs a dense INPUT (an OpenVDB grid's background is 0, not air)", 2);
    }
  }
}
} // namespace

bool ParseRenderRequest(int argc, char** argv, RenderRequest& q)
{
  CommandLine c = RenderCommandLine();
  if (!c.Parse(argc, argv, 2))
  {
    return false;
  }
  ParseInputOutput(c, q);
  ParseView(c, q);
  ParseSplatOptions(c, q);
  ParseValueOptions(c, q);
  q.Grid = c.Get("--grid");
  q.Json = c.Has("--json");
  q.Reference = c.Has("--reference");
  q.ModelError = c.Has("--model-error");
  q.Sparse = c.Has("--sparse");
  CheckContradictions(c, q);
  return true;
}

wsplat::DeviceView RequestView(const RenderRequest& q)
{
  wsplat::DeviceView v;
  v.Frame = q.Frame;
  v.Width = q.Width;
  v.Height = q.Height;
  v.PixelU = q.Pixel;
  v.PixelV = q.PixelV;
  v.HasIsocenter = q.HasIsocenter;
  v.Isocenter = q.Isocenter;
  v.SourceToIsocenter = q.CameraDistance;
  v.SourceToDetector = q.SourceToDetector;
  v.ViewAngle = q.ViewAngle;
  v.HasPrincipalPoint = q.HasPrincipalPoint;
  v.PrincipalPoint = q.PrincipalPoint;
  v.HasProjectionMatrix = q.HasProjectionMatrix;
  v.Matrix = q.Matrix;
  return v;
}

wsplat::Screen RequestScreen(const RenderRequest& q, const wsplat::VolumeGeometry& g, const wsplat::pyramid::Dims& size)
{
  // The contract (wsplatDeviceGeometry.h): source at isocentre - D t; the view angle's pixel
  // 2 D tan(A / 2) / H, or the detector's du D / S; the principal point's offset.
  try
  {
    return wsplat::DeviceScreen(RequestView(q), g, size);
  }
  catch (const std::invalid_argument& e)
  {
    Fail(std::string("wsplat render: ") + (q.HasProjectionMatrix ? "--projection-matrix: " : "") + e.what(), 1);
  }
}

std::array<double, 2> DetectorPixel(const RenderRequest& q, const wsplat::Screen& s)
{
  return wsplat::DetectorPixel(RequestView(q), s);
}
} // namespace wsplatcli
