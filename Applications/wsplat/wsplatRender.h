// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatRender.h
 * @brief `wsplat render`: one option parser, one request, three sources of a frame (the dense
 * volume, the sparse OpenVDB bricks, the distributed slabs under mpirun) and one output routine.
 *
 * Every option is validated once, in ParseRenderRequest, and means the same on every path, or the
 * path refuses it with an error that names the option (the sparse path renders level 0 only and
 * has no error model; --reference needs a phantom with a closed form).
 */
#ifndef wsplatRender_h
#define wsplatRender_h

#include "wsplatCommandLine.h"
#include "wsplatJson.h"
#include "wsplatCommon.h"
#include "wsplatDeviceGeometry.h"
#include "wsplatErrorModel.h"
#include "wsplatLevelView.h"
#include "wsplatRenderer.h"

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace wsplatcli
{
/// Everything `wsplat render` was asked, validated.
struct RenderRequest
{
  std::string Input, Output, Grid, Method;
  wsplat::ScreenFrame Frame;
  int Width = 512, Height = 512; ///< --size N or W,H
  double Pixel = 0, PixelV = 0; ///< --pixel P or du,dv (the detector's); 0: the whole volume fits
  double CameraDistance = 0; ///< > 0: cone beam from isocentre - D t (--camera-distance: the SID)
  double ViewAngle = 30;     ///< the cone beam's full view angle, degrees (--view-angle)
  bool HasIsocenter = false; ///< --isocenter x,y,z (default: the centre of the volume's box)
  glm::dvec3 Isocenter{ 0.0 };
  double SourceToDetector = 0; ///< --source-to-detector S (0: the detector at the isocentre's depth)
  bool HasPrincipalPoint = false; ///< --principal-point i,j (default ((W-1)/2, (H-1)/2))
  glm::dvec2 PrincipalPoint{ 0.0 };
  bool HasProjectionMatrix = false; ///< --projection-matrix m00,...,m23 (replaces the view options)
  wsplat::ProjectionMatrix Matrix{};
  std::string RtkGeometry; ///< --rtk-geometry FILE.xml (Output is then a pattern with one %d)
  wsplat::RenderOptions Options;
  int Level = 0;
  bool AutoLevel = false;
  bool StepGiven = false; ///< --step given: --level auto keeps h
  double Budget = 0.02;
  double SkipBelow = 0; ///< --skip-below R (relative to max |c|)
  bool Json = false, Reference = false, ModelError = false, Sparse = false;
  /// --hu: INPUT is in Hounsfield units, rendered as mu = MuWater (1 + HU / 1000) clamped at 0.
  bool Hounsfield = false;
  double MuWater = 0.0193; ///< --mu-water: per world unit (0.0193 per mm: water near 70 keV)
  /// --transmission: the file holds I0 exp(-line integral) instead of the line integral.
  bool Transmission = false;
  double I0 = 1.0;
  DisplayOptions Display; ///< --png-bits, --window, --invert
  std::string Poses;      ///< --poses POSES.json (Output is then a pattern with one %d)
};

/// What a path rendered, for the output routine (only the writing rank fills it all).
struct RenderOutcome
{
  bool Writer = true;         ///< this process writes the image and the report
  wsplat::RenderResult Result; ///< image, grid, skip and timing of the frame (sums over ranks)
  wsplat::Screen Screen;
  int Levels = 1;
  double Predicted = 0, Truncation = 0, ModelError = -1;
  int BudgetMet = -1; ///< --level auto: 1 when a configuration meets --error-budget, 0 when none does
  double SamplingMargin = -1; ///< --level auto (Method 2): the decision's margin (ErrorModel::SamplingMargin)
  Json::Value Times{ Json::objectValue }; ///< load, pyramid, ... (the frame's stages are added)
  Json::Value Extra{ Json::objectValue }; ///< path-specific keys: "sparse", "ranks", "per_rank"
  std::string Summary;        ///< the text line without --json
};

/// Parse and validate `wsplat render` (argv[2..]); false after --help.
bool ParseRenderRequest(int argc, char** argv, RenderRequest& request);

/// The request's device view (wsplatDeviceGeometry.h): frame, detector, distances, isocentre,
/// principal point or projection matrix.
wsplat::DeviceView RequestView(const RenderRequest& request);
/// The screen for a volume's geometry and size: fitted, or the request's --pixel (DeviceScreen);
/// Fail naming the options when the geometry cannot be rendered.
wsplat::Screen RequestScreen(const RenderRequest& request, const wsplat::VolumeGeometry& g, const wsplat::pyramid::Dims& size);
/// The pixel spacing of the written image: the detector's (du, dv at --source-to-detector), else
/// the screen's pixel at the isocentre's depth.
std::array<double, 2> DetectorPixel(const RenderRequest& request, const wsplat::Screen& screen);

/// The values the request renders: --hu's attenuation, or the input itself (with a warning on
/// standard error when `warn` and its minimum looks like air in Hounsfield units).
vtkSmartPointer<vtkImageData> RenderedValues(const RenderRequest& request, vtkImageData* input, bool warn);

/// What every pose of one dense INPUT shares: the rendered values, the pyramid, the error models
/// (by number of levels modelled) and the line summaries (by level), each built once.
struct DenseScene
{
  vtkSmartPointer<vtkImageData> Image;
  PyramidData Pyramid;
  wsplat::LevelView View0;
  wsplat::VolumeGeometry Geometry;
  double LoadSeconds = 0;
  std::map<int, std::shared_ptr<wsplat::ErrorModel>> Models;
  std::map<int, std::shared_ptr<wsplat::LineSummary>> Lines;
};

/// Load INPUT (RenderedValues) and build its pyramid with `levels` REDUCE steps (-1: all).
DenseScene LoadDenseScene(const RenderRequest& request, int levels);
/// The REDUCE steps one request needs (-1: all, for --level auto).
int DensePyramidLevels(const RenderRequest& request);
/// One render of a loaded scene: what RenderDense does after the pyramid.
RenderOutcome RenderDensePose(const RenderRequest& request, DenseScene& scene);
RenderOutcome RenderDense(const RenderRequest& request);
/// One rank's share of a collective render (mpirun): its part of the work and the reductions
/// over all ranks, which every rank calls in the same order.
struct RankShare
{
  int Rank = 0, Ranks = 1;
  std::function<void(std::vector<double>&)> Sum, Min, Max;
};
/// `--sparse`: bricks around the active voxels (wsplatRenderSparse.cxx). With a share, this rank
/// builds and splats its part of the bricks, with the skip of the whole volume; its Result holds
/// its partial image and counts, which the caller sums (RenderSparseDistributed).
RenderOutcome RenderSparse(const RenderRequest& request, const RankShare* share = nullptr);
/// `mpirun -np K wsplat render X.vdb --sparse`: every rank reads the blocks, builds and splats 1/K
/// of the bricks; the images are summed on rank 0 (wsplatRenderDistributed.cxx).
RenderOutcome RenderSparseDistributed(int& argc, char**& argv, const RenderRequest& request);
/// Ranks of an MPI launch (OpenMPI, MPICH/PMI); 1 otherwise or when built without MPI.
int LaunchedRanks();
RenderOutcome RenderDistributed(int& argc, char**& argv, const RenderRequest& request);

/// --level auto's rule where no grid model applies (Method 1): the coarsest of levels
/// 0..levels-1 whose predicted error meets the budget; level 0 and `met` false when none does.
int CoarsestWithin(int levels, double budget, const std::function<double(int)>& predict, bool& met);

/// The "geometry" object of the JSON report: projection, centre, axes, pixel; camera for a cone beam.
Json::Value GeometryJson(const RenderRequest& request, const RenderOutcome& outcome);

/// Write the image and print the report (JSON or one line) of an outcome.
void WriteOutcome(const RenderRequest& request, RenderOutcome& outcome);

/// --poses: pattern with one printf %d conversion (flag 0 and a width allowed; %% for a percent
/// sign) filled with `index`; Fail(..., 2) on any other pattern.
std::string PoseFileName(const std::string& pattern, int index);
/// `wsplat render INPUT --poses POSES.json ...` (wsplatRenderPoses.cxx): every pose rendered as
/// its own `wsplat render` would render it, from one scene; returns the exit code.
int RenderPoses(int argc, char** argv, const RenderRequest& request);
/// The same for a list of poses already read (`--rtk-geometry`: one "projection_matrix" pose per
/// projection); `source` names where they came from in messages.
int RenderPoseList(int argc, char** argv, const RenderRequest& request, const Json::Value& poses, const std::string& source);
/// `--rtk-geometry FILE.xml` (wsplatRtkGeometry.cxx): the poses of an RTK
/// ThreeDCircularProjectionGeometry file on the request's detector (--size W,H, --pixel du,dv,
/// its centre at the detector's origin 0, 0); Fail on a bad file.
Json::Value RtkGeometryPoses(const RenderRequest& request);
/// Write the outcome's image and return the JSON report (`text`: the line printed without --json).
Json::Value WriteAndReport(const RenderRequest& request, RenderOutcome& outcome, std::string& text);

int CmdRender(int argc, char** argv);
} // namespace wsplatcli
#endif
