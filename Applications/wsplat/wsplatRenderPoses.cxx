// SPDX-License-Identifier: BSD-3-Clause
// `wsplat render INPUT --poses POSES.json --output 'out_%03d.EXT'`: many views of one volume in one
// process. Each pose is parsed as the command line it stands for (the user's options, the pose's
// direction, up and overrides), so it renders exactly as its own `wsplat render` would; the
// values, the pyramid, the error models and the line summaries are built once (DenseScene).
#include "wsplatRender.h"

#include "wsplatCommon.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

namespace wsplatcli
{
std::string PoseFileName(const std::string& pattern, int index)
{
  std::string out;
  int conversions = 0;
  for (std::size_t i = 0; i < pattern.size(); ++i)
  {
    if (pattern[i] != '%')
    {
      out += pattern[i];
      continue;
    }
    if (i + 1 < pattern.size() && pattern[i + 1] == '%')
    {
      out += '%';
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    const bool zero = j < pattern.size() && pattern[j] == '0';
    if (zero)
      ++j;
    int width = 0;
    while (j < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[j])) && width < 100)
      width = 10 * width + (pattern[j++] - '0');
    if (j >= pattern.size() || pattern[j] != 'd' || width > 20)
    {
      Fail("wsplat render: --poses and --rtk-geometry need --output with one %d (e.g. 'out_%03d.png'), not '" + pattern + "'", 2);
    }
    std::string number = std::to_string(index);
    while (static_cast<int>(number.size()) < width)
      number = (zero ? "0" : " ") + number;
    out += number;
    ++conversions;
    i = j;
  }
  if (conversions != 1)
  {
    Fail("wsplat render: --poses and --rtk-geometry need --output with exactly one %d (e.g. 'out_%03d.png'), not '" + pattern + "'", 2);
  }
  return out;
}

namespace
{
std::string Number(const Json::Value& v, const std::string& what)
{
  if (!v.isNumeric())
  {
    Fail("wsplat render: --poses: " + what + " must be a number", 2);
  }
  std::ostringstream s;
  s.precision(17);
  s << v.asDouble();
  return s.str();
}

std::string Triple(const Json::Value& v, const std::string& what)
{
  if (!v.isArray() || v.size() != 3)
  {
    Fail("wsplat render: --poses: " + what + " must be a list of 3 numbers", 2);
  }
  return Number(v[0], what) + "," + Number(v[1], what) + "," + Number(v[2], what);
}

/// A number, or a list of `counts` numbers, as the option's comma-separated text.
std::string Numbers(const Json::Value& v, const std::string& what, const std::vector<unsigned>& counts)
{
  if (v.isString())
  {
    return v.asString(); // "auto" (level); the option's own check applies
  }
  if (!v.isArray())
  {
    if (std::find(counts.begin(), counts.end(), 1u) == counts.end())
    {
      Fail("wsplat render: --poses: " + what + " must be a list", 2);
    }
    return Number(v, what);
  }
  // A 3 x 4 matrix may be given as three rows.
  Json::Value flat(Json::arrayValue);
  for (const Json::Value& e : v)
  {
    if (e.isArray())
      for (const Json::Value& x : e)
        flat.append(x);
    else
      flat.append(e);
  }
  if (std::find(counts.begin(), counts.end(), flat.size()) == counts.end())
  {
    std::string n;
    for (unsigned c : counts)
      n += (n.empty() ? "" : " or ") + std::to_string(c);
    Fail("wsplat render: --poses: " + what + " must hold " + n + " numbers", 2);
  }
  std::string out;
  for (Json::ArrayIndex i = 0; i < flat.size(); ++i)
    out += (i ? "," : "") + Number(flat[i], what);
  return out;
}

/// The options a pose's view replaces on the command line.
const std::vector<std::string>& ViewOptions()
{
  static const std::vector<std::string> v = { "--camera-distance", "--view-angle", "--pixel", "--isocenter",
    "--source-to-detector", "--principal-point" };
  return v;
}

/// The user's arguments (argv[2..]) without --poses and without the options a pose sets.
std::vector<std::string> BaseArguments(int argc, char** argv, const std::vector<std::string>& dropped)
{
  static const std::vector<std::string> valued = { "--poses", "--output", "--size", "--pixel", "--camera-distance",
    "--view-angle", "--level", "--isocenter", "--source-to-detector", "--principal-point", "--projection-matrix",
    "--rtk-geometry" };
  std::vector<std::string> out;
  for (int i = 2; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (std::find(dropped.begin(), dropped.end(), a) != dropped.end())
    {
      if (std::find(valued.begin(), valued.end(), a) != valued.end())
        ++i; // and its value
      continue;
    }
    out.push_back(a);
  }
  return out;
}

/// The command line a pose stands for: the user's options, the pose's view and overrides.
RenderRequest PoseRequest(int argc, char** argv, const Json::Value& pose, int index, const std::string& pattern,
  const std::string& source)
{
  const std::string where = (source.empty() ? "" : source + ": ") + "pose " + std::to_string(index);
  const bool matrix = pose.isObject() && pose.isMember("projection_matrix");
  if (!pose.isObject() || (!matrix && (!pose.isMember("direction") || !pose.isMember("up"))))
  {
    Fail("wsplat render: --poses: " + where + " needs \"direction\" and \"up\" (or \"projection_matrix\")", 2);
  }
  for (const std::string& k : pose.getMemberNames())
  {
    static const std::vector<std::string> known = { "direction", "up", "camera_distance", "view_angle", "pixel", "size",
      "level", "isocenter", "source_to_detector", "principal_point", "projection_matrix" };
    if (std::find(known.begin(), known.end(), k) == known.end())
    {
      Fail("wsplat render: --poses: " + where + " has an unknown key \"" + k + "\"", 2);
    }
    if (matrix && k != "projection_matrix" && k != "size" && k != "level" && k != "pixel")
    {
      Fail("wsplat render: --poses: " + where + ": \"projection_matrix\" gives the whole view, not \"" + k + "\"", 2);
    }
  }
  std::vector<std::string> dropped = { "--poses", "--output", "--rtk-geometry" };
  std::vector<std::string> extra = { "--output", PoseFileName(pattern, index) };
  if (matrix)
  {
    dropped.insert(dropped.end(), ViewOptions().begin(), ViewOptions().end());
    if (!pose.isMember("pixel"))
    {
      // The command line's --pixel stays the output's spacing.
      dropped.erase(std::find(dropped.begin(), dropped.end(), "--pixel"));
    }
    extra.insert(extra.end(), { "--projection-matrix", Numbers(pose["projection_matrix"], where + " projection_matrix", { 12 }) });
  }
  else
  {
    extra.insert(extra.end(), { "--direction", Triple(pose["direction"], where + " direction"), "--up",
      Triple(pose["up"], where + " up") });
  }
  if (pose.isMember("camera_distance"))
  {
    dropped.push_back("--camera-distance");
    dropped.push_back("--view-angle");
    const std::string d = Number(pose["camera_distance"], where + " camera_distance");
    if (pose["camera_distance"].asDouble() != 0)
    {
      extra.insert(extra.end(), { "--camera-distance", d });
      if (!pose.isMember("view_angle"))
      {
        // The command line's view angle still applies to this pose's cone beam.
        for (int i = 2; i + 1 < argc; ++i)
          if (std::string(argv[i]) == "--view-angle")
            extra.insert(extra.end(), { "--view-angle", argv[i + 1] });
      }
    }
    else
    {
      dropped.push_back("--source-to-detector"); // a parallel pose has no detector distance
    }
  }
  auto override = [&](const char* key, const char* option, const std::vector<unsigned>& counts) {
    if (!pose.isMember(key))
      return;
    dropped.push_back(option);
    extra.insert(extra.end(), { option, Numbers(pose[key], where + " " + key, counts) });
  };
  override("view_angle", "--view-angle", { 1 });
  override("pixel", "--pixel", { 1, 2 });
  override("size", "--size", { 1, 2 });
  override("level", "--level", { 1 });
  override("isocenter", "--isocenter", { 3 });
  override("source_to_detector", "--source-to-detector", { 1 });
  override("principal_point", "--principal-point", { 2 });
  std::vector<std::string> args = { argv[0], "render" };
  for (const std::string& a : BaseArguments(argc, argv, dropped))
    args.push_back(a);
  args.insert(args.end(), extra.begin(), extra.end());
  std::vector<char*> av;
  for (std::string& a : args)
    av.push_back(&a[0]);
  av.push_back(nullptr);
  RenderRequest q;
  ParseRenderRequest(static_cast<int>(args.size()), av.data(), q);
  return q;
}
} // namespace

int RenderPoses(int argc, char** argv, const RenderRequest& base)
{
  std::ifstream in(base.Poses);
  if (!in)
  {
    Fail("'" + base.Poses + "': cannot open the poses file");
  }
  Json::CharReaderBuilder reader;
  Json::Value list;
  std::string parseError;
  if (!Json::parseFromStream(reader, in, &list, &parseError))
  {
    Fail("'" + base.Poses + "': not JSON: " + parseError, 2);
  }
  if (!list.isArray() || list.empty())
  {
    Fail("'" + base.Poses + "': the poses must be a non-empty JSON list of objects", 2);
  }
  return RenderPoseList(argc, argv, base, list, "");
}

int RenderPoseList(int argc, char** argv, const RenderRequest& base, const Json::Value& list, const std::string& source)
{
  const auto t0 = Clock::now();
  // Every pose is checked before any work.
  std::vector<RenderRequest> poses;
  int levels = 0;
  for (Json::ArrayIndex i = 0; i < list.size(); ++i)
  {
    poses.push_back(PoseRequest(argc, argv, list[i], static_cast<int>(i), base.Output, source));
    const int need = DensePyramidLevels(poses.back());
    levels = (levels < 0 || need < 0) ? -1 : std::max(levels, need);
  }
  DenseScene scene = LoadDenseScene(poses[0], levels);
  Json::Value all(Json::arrayValue);
  double frames = 0;
  for (std::size_t i = 0; i < poses.size(); ++i)
  {
    if (isatty(2)) // the progress line, on a terminal
    {
      std::cerr << "\rwsplat: pose " << i + 1 << "/" << poses.size() << std::flush;
    }
    RenderOutcome out = RenderDensePose(poses[i], scene);
    frames += out.Result.TablesSeconds + out.Result.SplatSeconds + out.Result.FiltersSeconds;
    std::string text;
    Json::Value d = WriteAndReport(poses[i], out, text);
    d["pose"] = static_cast<Json::UInt>(i);
    if (base.Json)
      all.append(d);
    else
      std::cout << "pose " << i << ": " << text << "\n";
  }
  if (isatty(2))
  {
    std::cerr << "\n";
  }
  if (base.Json)
  {
    Json::Value d(Json::objectValue);
    d["poses"] = all;
    d["pose_count"] = static_cast<Json::UInt>(poses.size());
    d["output"] = base.Output;
    Json::Value t(Json::objectValue);
    t["load"] = JsonNumber(scene.LoadSeconds);
    t["pyramid"] = JsonNumber(scene.Pyramid.Seconds);
    t["frames"] = JsonNumber(frames);
    t["total"] = JsonNumber(Since(t0));
    d["time_s"] = t;
    PrintJson(std::cout, d);
  }
  return 0;
}
} // namespace wsplatcli
