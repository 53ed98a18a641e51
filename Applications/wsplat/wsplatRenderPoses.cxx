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
      Fail("wsplat render: --poses needs --output with one %d (e.g. 'out_%03d.png'), not '" + pattern + "'", 2);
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
    Fail("wsplat render: --poses needs --output with exactly one %d (e.g. 'out_%03d.png'), not '" + pattern + "'", 2);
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

/// The user's arguments (argv[2..]) without --poses and without the options a pose sets.
std::vector<std::string> BaseArguments(int argc, char** argv, const std::vector<std::string>& dropped)
{
  static const std::vector<std::string> valued = { "--poses", "--output", "--size", "--pixel", "--camera-distance",
    "--view-angle", "--level" };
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

RenderRequest PoseRequest(int argc, char** argv, const Json::Value& pose, int index, const std::string& pattern)
{
  const std::string where = "pose " + std::to_string(index);
  if (!pose.isObject() || !pose.isMember("direction") || !pose.isMember("up"))
  {
    Fail("wsplat render: --poses: " + where + " needs \"direction\" and \"up\"", 2);
  }
  for (const std::string& k : pose.getMemberNames())
  {
    static const std::vector<std::string> known = { "direction", "up", "camera_distance", "view_angle", "pixel", "size",
      "level" };
    if (std::find(known.begin(), known.end(), k) == known.end())
    {
      Fail("wsplat render: --poses: " + where + " has an unknown key \"" + k + "\"", 2);
    }
  }
  std::vector<std::string> dropped = { "--poses", "--output" };
  std::vector<std::string> extra = { "--direction", Triple(pose["direction"], where + " direction"), "--up",
    Triple(pose["up"], where + " up"), "--output", PoseFileName(pattern, index) };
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
  }
  auto override = [&](const char* key, const char* option) {
    if (!pose.isMember(key))
      return;
    dropped.push_back(option);
    const Json::Value& v = pose[key];
    extra.insert(extra.end(), { option, v.isString() ? v.asString() : Number(v, where + " " + key) });
  };
  override("view_angle", "--view-angle");
  override("pixel", "--pixel");
  override("size", "--size");
  override("level", "--level");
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
  const auto t0 = Clock::now();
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
  // Every pose is checked before any work.
  std::vector<RenderRequest> poses;
  int levels = 0;
  for (Json::ArrayIndex i = 0; i < list.size(); ++i)
  {
    poses.push_back(PoseRequest(argc, argv, list[i], static_cast<int>(i), base.Output));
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
