// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render`: the JSON report, the output routine that every path shares, and the dispatch to the paths.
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
int CoarsestWithin(int levels, double budget, const std::function<double(int)>& predict, bool& met)
{
  for (int j = levels - 1; j >= 0; --j)
  {
    if (predict(j) <= budget)
    {
      met = true;
      return j;
    }
  }
  met = false;
  return 0;
}

namespace
{
/// N for an N x N image, [W, H] otherwise (as --size and "size" take it).
Json::Value SizeJson(int w, int h)
{
  if (w == h)
  {
    return Json::Value(w);
  }
  Json::Value a(Json::arrayValue);
  a.append(w);
  a.append(h);
  return a;
}

Json::Value Vec3Json(const glm::dvec3& v)
{
  Json::Value a(Json::arrayValue);
  for (int i = 0; i < 3; ++i)
  {
    a.append(JsonNumber(v[i]));
  }
  return a;
}
} // namespace

Json::Value GeometryJson(const RenderRequest& q, const RenderOutcome& out)
{
  const wsplat::Screen& s = out.Screen;
  Json::Value g(Json::objectValue);
  g["projection"] = s.Perspective ? "cone_beam" : "parallel";
  g["center"] = Vec3Json(s.Center);
  g["direction"] = Vec3Json(s.Frame.Direction);
  g["screen_x"] = Vec3Json(s.Frame.X);
  g["screen_y"] = Vec3Json(s.Frame.Y);
  g["pixel"] = JsonNumber(s.Pixel);
  g["pixel_size"].append(JsonNumber(s.Pixel));
  g["pixel_size"].append(JsonNumber(wsplat::PixelHeight(s)));
  g["size"] = SizeJson(s.Width, s.Height);
  g["width"] = s.Width;
  g["height"] = s.Height;
  const wsplat::ProjectionMatrix P = wsplat::ProjectionMatrixOf(s);
  for (double m : P)
  {
    g["projection_matrix"].append(JsonNumber(m));
  }
  // The device: the written pixel spacing, the principal point, the isocentre's distances.
  Json::Value d(Json::objectValue);
  const std::array<double, 2> du = DetectorPixel(q, s);
  d["pixel"].append(JsonNumber(du[0]));
  d["pixel"].append(JsonNumber(du[1]));
  glm::dvec2 pp(0.5 * (s.Width - 1), 0.5 * (s.Height - 1));
  if (s.Perspective)
  {
    pp = glm::dvec2(glm::dot(glm::dvec3(P[0], P[1], P[2]), s.Frame.Direction),
      glm::dot(glm::dvec3(P[4], P[5], P[6]), s.Frame.Direction));
  }
  else if (q.HasPrincipalPoint)
  {
    pp = q.PrincipalPoint;
  }
  d["principal_point"].append(JsonNumber(pp.x));
  d["principal_point"].append(JsonNumber(pp.y));
  if (q.HasIsocenter)
  {
    d["isocenter"] = Vec3Json(q.Isocenter);
  }
  if (q.SourceToDetector > 0)
  {
    d["source_to_detector"] = JsonNumber(q.SourceToDetector);
  }
  g["detector"] = d;
  if (s.Perspective)
  {
    const double depth = glm::dot(s.Center - s.Camera, s.Frame.Direction);
    g["camera"] = Vec3Json(s.Camera);
    g["camera_distance"] = JsonNumber(q.HasProjectionMatrix ? depth : q.CameraDistance);
    g["view_angle"] = JsonNumber(q.HasProjectionMatrix || q.SourceToDetector > 0
        ? 2.0 * std::atan(0.5 * s.Height * wsplat::PixelHeight(s) / depth) * 180.0 / wsplat::Pi
        : q.ViewAngle);
    g["magnification"].append(JsonNumber(out.Result.MagnificationMin));
    g["magnification"].append(JsonNumber(out.Result.MagnificationMax));
  }
  return g;
}

void WriteOutcome(const RenderRequest& q, RenderOutcome& out)
{
  if (!out.Writer)
  {
    return;
  }
  std::string text;
  const Json::Value d = WriteAndReport(q, out, text);
  if (q.Json)
  {
    PrintJson(std::cout, d);
  }
  else
  {
    std::cout << text << "\n";
  }
}

Json::Value WriteAndReport(const RenderRequest& q, RenderOutcome& out, std::string& text)
{
  const wsplat::RenderResult& r = out.Result;
  const std::array<double, 2> spacing = DetectorPixel(q, out.Screen);
  if (q.Transmission)
  {
    std::vector<float> radiograph(r.Image.size());
    for (std::size_t i = 0; i < radiograph.size(); ++i)
      radiograph[i] = static_cast<float>(q.I0 * std::exp(-static_cast<double>(r.Image[i])));
    WriteImage(q.Output, radiograph, r.Width, r.Height, spacing[0], spacing[1], q.Display);
  }
  else
  {
    WriteImage(q.Output, r.Image, r.Width, r.Height, spacing[0], spacing[1], q.Display);
  }
  const double refError = q.Reference ? ReferenceError(q.Input, r.Image, out.Screen) : -1;
  const double frame = r.TablesSeconds + r.SplatSeconds + r.FiltersSeconds;
  std::ostringstream line;
  line << out.Summary;
  if (refError >= 0)
  {
    line << ", error vs closed form " << refError;
  }
  line << " -> " << q.Output;
  text = line.str();
  Json::Value d(Json::objectValue);
  d["level"] = r.Level;
  d["step"] = JsonNumber(r.Step);
  d["grid_step"] = JsonNumber(r.GridStep);
  d["grid_degree"] = r.GridDegree;
  d["method"] = q.Method;
  d["predicted_error"] = JsonNumber(out.Predicted);
  // Where predicted_error comes from: the error model's e(j, h) (Method 2 on a dense volume, any
  // --level, also under mpirun), or the per-level estimate, which overstates it (docs/budget.md):
  // the sparse bricks; Method 1's is its truncation error.
  d["predicted_error_source"] = out.ModelError >= 0 ? "model" : "estimate";
  d["splat_error"] = JsonNumber(r.PredictedError);
  d["truncation_error"] = JsonNumber(out.Truncation);
  if (out.ModelError >= 0)
  {
    d["model_error"] = JsonNumber(out.ModelError); // the same value as predicted_error (kept for scripts)
  }
  if (out.SamplingMargin > 0)
  {
    d["sampling_margin"] = JsonNumber(out.SamplingMargin);
  }
  if (out.BudgetMet >= 0)
  {
    d["budget_met"] = out.BudgetMet == 1;
  }
  d["size"] = SizeJson(r.Width, r.Height);
  d["pixel"] = JsonNumber(out.Screen.Pixel);
  d["geometry"] = GeometryJson(q, out);
  d["splats"] = static_cast<Json::UInt64>(r.Splats);
  d["skipped"] = static_cast<Json::UInt64>(r.Skipped);
  d["skip_error_bound"] = JsonNumber(r.SkipErrorBound());
  d["skip_fraction"] = JsonNumber(q.Options.SkipFraction);
  d["skip_threshold"] = JsonNumber(r.SkipThreshold);
  d["skip_budget"] = JsonNumber(r.SkipBudget);
  d["skip_l2_bound"] = JsonNumber(r.SkipL2Bound);
  d["grid"].append(r.GridNu);
  d["grid"].append(r.GridNv);
  d["kernel"] = r.SliceGrid ? "slices" : "table";
  if (r.SliceGrid)
  {
    d["slice_axis"] = r.SliceAxis;
    d["grid_steps"].append(JsonNumber(r.GridSteps[0]));
    d["grid_steps"].append(JsonNumber(r.GridSteps[1]));
  }
  d["projected_mass"] = JsonNumber(r.GridMass);
  // What the volume's values are and what the file holds (the JSON's numbers are line integrals).
  d["units"] = q.Hounsfield ? "attenuation" : "input";
  if (q.Hounsfield)
  {
    d["mu_water"] = JsonNumber(q.MuWater);
  }
  d["output_values"] = q.Transmission ? "transmission" : "line_integral";
  if (q.Transmission)
  {
    d["i0"] = JsonNumber(q.I0);
  }
  d["levels"] = out.Levels;
  if (refError >= 0)
  {
    d["reference_error"] = JsonNumber(refError);
  }
  Json::Value& t = out.Times;
  t["tables"] = JsonNumber(r.TablesSeconds);
  t["splat"] = JsonNumber(r.SplatSeconds);
  t["filters"] = JsonNumber(r.FiltersSeconds);
  t["frame"] = JsonNumber(frame);
  if (!t.isMember("total"))
  {
    t["total"] = JsonNumber(t.get("load", 0.0).asDouble() + t.get("pyramid", 0.0).asDouble() + frame);
  }
  d["time_s"] = t;
  for (const std::string& k : out.Extra.getMemberNames())
  {
    d[k] = out.Extra[k];
  }
  d["output"] = q.Output;
  return d;
}

int CmdRender(int argc, char** argv)
{
  RenderRequest q;
  if (!ParseRenderRequest(argc, argv, q))
  {
    return 0;
  }
  const int ranks = LaunchedRanks();

  if (EndsWith(q.Input, ".vtm") && ranks > 1)
  {
    Fail("wsplat render: a .vtm pyramid renders in one process (mpirun reads slabs of a volume)", 2);
  }
  if (!q.Poses.empty() || !q.RtkGeometry.empty())
  {
    if (q.Sparse || ranks > 1)
    {
      Fail(std::string("wsplat render: ") + (q.Poses.empty() ? "--rtk-geometry" : "--poses") +
          " renders a dense INPUT in one process", 2);
    }
    return q.Poses.empty() ? RenderPoseList(argc, argv, q, RtkGeometryPoses(q), q.RtkGeometry)
                           : RenderPoses(argc, argv, q);
  }
  RenderOutcome out = q.Sparse ? (ranks > 1 ? RenderSparseDistributed(argc, argv, q) : RenderSparse(q))
    : ranks > 1 ? RenderDistributed(argc, argv, q)
                : RenderDense(q);
  WriteOutcome(q, out);
  return 0;
}
} // namespace wsplatcli
