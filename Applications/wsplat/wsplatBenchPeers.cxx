// SPDX-License-Identifier: BSD-3-Clause
// The DRR peers of wsplat bench, each in its own process: plastimatch and RTK's Joseph projector.
#include "wsplatBenchPeers.h"

#include "wsplatCommandLine.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkMetaImageReader.h"
#include "vtkMetaImageWriter.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include <vtk_jsoncpp.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace wsplatcli
{

namespace
{
/// The folder of the running wsplat (bin/ of the build or install tree); "." if unknown.
std::string ExecutableFolder()
{
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

/// The peers' scripts: ../share/WaveletSplat/peers beside wsplat's folder (build and install trees).
std::string PeerScriptFolder()
{
  return ExecutableFolder() + "/../share/WaveletSplat/peers";
}
}

/// A Python with itk-rtk: $WSPLAT_RTK_PYTHON, else a .venv-peers (scripts/setup-peers.sh) in the
/// current folder or above the build tree's bin/; empty if none.
std::string RtkPython()
{
  static const std::string found = [] {
    std::vector<std::string> candidates;
    if (const char* env = std::getenv("WSPLAT_RTK_PYTHON"))
      candidates.push_back(env);
    candidates.push_back(".venv-peers/bin/python");
    candidates.push_back(ExecutableFolder() + "/../../.venv-peers/bin/python");
    for (const std::string& c : candidates)
    {
      const std::string probe = "'" + c + "' -c 'from itk import RTK' >/dev/null 2>&1";
      if (std::system(probe.c_str()) == 0)
        return c;
    }
    return std::string();
  }();
  return found;
}

namespace
{
/// The scene's volume as an uncompressed .mha for the peers (written once per scene).
/// vtkMetaImageWriter (VTK 9.1) writes an identity TransformMatrix whatever the image's direction:
/// a volume placed by a direction matrix (NIfTI and DICOM CTs) would reach the peers mirrored or
/// rotated. Rewrite the header's TransformMatrix with the direction (MetaIO stores row a as the
/// world direction of index axis a: the transpose of VTK's column-per-axis matrix).
void WriteDirection(const std::string& path, vtkImageData* img)
{
  vtkMatrix3x3* d = img->GetDirectionMatrix();
  if (d->IsIdentity())
  {
    return;
  }
  std::ifstream in(path, std::ios::binary);
  const std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string identity = "TransformMatrix = 1 0 0 0 1 0 0 0 1\n";
  const std::size_t at = data.find(identity), end = data.find("ElementDataFile = LOCAL\n");
  if (at == std::string::npos || end == std::string::npos || at > end)
  {
    Fail("cannot place the direction matrix in " + path);
  }
  char line[512];
  std::snprintf(line, sizeof(line), "TransformMatrix = %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
    d->GetElement(0, 0), d->GetElement(1, 0), d->GetElement(2, 0), d->GetElement(0, 1), d->GetElement(1, 1),
    d->GetElement(2, 1), d->GetElement(0, 2), d->GetElement(1, 2), d->GetElement(2, 2));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << data.substr(0, at) << line << data.substr(at + identity.size());
  if (!out)
  {
    Fail("cannot write " + path);
  }
}

std::string WritePeerVolume(const BenchOptions& o, vtkImageData* img)
{
  const std::string vol = o.Output + "/peer_volume.mha";
  static vtkImageData* written = nullptr;
  static vtkMTimeType writtenTime = 0;
  if (written != img || writtenTime != img->GetMTime())
  {
    vtkNew<vtkMetaImageWriter> w;
    w->SetInputData(img);
    w->SetFileName(vol.c_str());
    w->SetCompression(false);
    w->Write();
    WriteDirection(vol, img);
    written = img;
    writtenTime = img->GetMTime();
  }
  return vol;
}

} // namespace

namespace
{
/// A shell-quoted argument.
std::string Quoted(const std::string& s)
{
  std::string out = "'";
  for (char c : s)
    out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}
}

int RunVolumeBench(const VolumeBenchOptions& o)
{
  // VTK's and NumPy's Python on Debian is /usr/bin/python3 (the one on the PATH may lack NumPy).
  std::string python = "python3";
  if (const char* env = std::getenv("WSPLAT_PYTHON"))
    python = env;
  else if (std::system("/usr/bin/python3 -c 'import numpy' >/dev/null 2>&1") == 0)
    python = "/usr/bin/python3";
  if (std::system((Quoted(python) + " -c 'import numpy' >/dev/null 2>&1").c_str()) != 0)
  {
    Fail("wsplat bench --input: needs a Python with NumPy (set WSPLAT_PYTHON)");
  }
  std::error_code ec;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe", ec).string();
  char number[64];
  std::string cmd = Quoted(python) + " " + Quoted(PeerScriptFolder() + "/volume_bench.py") + " " + Quoted(ec ? "wsplat" : self) +
    " " + Quoted(o.Input) + " " + Quoted(o.Output) + " --views " + Quoted(o.Views);
  auto add = [&](const char* flag, double v) {
    std::snprintf(number, sizeof(number), " %s %.17g", flag, v);
    cmd += number;
  };
  if (o.Hounsfield)
    cmd += " --hu";
  add("--mu-water", o.MuWater);
  if (o.CameraDistance > 0)
    add("--camera-distance", o.CameraDistance);
  else if (o.ConeBeam > 0)
    add("--cone-beam", o.ConeBeam);
  add("--size", o.Screen);
  add("--repeats", o.Repeats);
  add("--pixels", o.Pixels);
  if (!RtkPython().empty())
    cmd += " --rtk-python " + Quoted(RtkPython());
  const int rc = std::system(cmd.c_str());
  return rc == 0 ? 0 : 1;
}

/// The cone beam's camera distance D of a screen (0 for parallel rays).
double ConeDistance(const wsplat::Screen& screen)
{
  return screen.Perspective ? glm::dot(screen.Center - screen.Camera, screen.Frame.Direction) : 0.0;
}

/**
 * plastimatch's DRR ("exact" voxel ray tracing, CPU) on the scene, when plastimatch is on the
 * PATH. Its source is a point: for parallel screens it is put 1e6 voxels away (magnification
 * varies by 5.5e-5 across a 128^3 volume), for a cone beam at the camera (SAD = D); the detector
 * is scaled by SID / SAD = 2. Its output is in cm for mm input
 * (x 10), with rows and columns reversed against wsplat's screens (rows only with the source on
 * the camera's side, -n = -t: found against the closed form). Times: plastimatch's own "Total time" (median of the repeats).
 */
void RunPlastimatch(const BenchOptions& o, vtkImageData* img, const wsplat::Screen& screen,
  const std::vector<double>& ref, std::vector<Row>& rows)
{
  if (std::system("command -v plastimatch >/dev/null 2>&1") != 0)
    return;
  const std::string vol = WritePeerVolume(o, img), prefix = o.Output + "/plastimatch_",
                    log = o.Output + "/plastimatch.log";
  const int N = screen.Width;
  const double cone = ConeDistance(screen);
  const double sad = cone > 0 ? cone : 1e6, sid = 2 * sad, size = N * screen.Pixel * sid / sad; // 1e7 gives an empty image
  // -n points from the isocentre to the source: -t puts it at the camera (for parallel screens
  // either side gives the same rays; t is kept there).
  const glm::dvec3 normal = cone > 0 ? -screen.Frame.Direction : screen.Frame.Direction;
  char cmd[2048];
  std::snprintf(cmd, sizeof(cmd),
    "plastimatch drr -I '%s' -O '%s' -t pfm -r '%d %d' -z '%.17g %.17g' -c '%.17g %.17g' -o '%.17g %.17g %.17g' "
    "-n '%.17g %.17g %.17g' --vup '%.17g %.17g %.17g' --sad %.17g --sid %.17g -P none -i exact > '%s' 2>&1",
    vol.c_str(), prefix.c_str(), N, N, size, size, 0.5 * (N - 1), 0.5 * (N - 1), screen.Center.x, screen.Center.y,
    screen.Center.z, normal.x, normal.y, normal.z, screen.Frame.Y.x,
    screen.Frame.Y.y, screen.Frame.Y.z, sad, sid, log.c_str());
  std::vector<double> times;
  for (int k = 0; k < std::max(1, o.Repeats); ++k)
  {
    if (std::system(cmd) != 0)
    {
      std::printf("plastimatch drr failed (see %s)\n", log.c_str());
      return;
    }
    std::ifstream in(log);
    std::string line;
    while (std::getline(in, line))
      if (line.compare(0, 11, "Total time:") == 0)
        times.push_back(std::atof(line.c_str() + 11));
  }
  // PFM: "Pf", width height, scale (< 0: little endian), rows bottom to top.
  std::ifstream pfm(prefix + "0000.pfm", std::ios::binary);
  std::string magic;
  int w = 0, h = 0;
  double scale = 0;
  pfm >> magic >> w >> h >> scale;
  pfm.get();
  if (magic != "Pf" || w != N || h != N || times.empty())
  {
    std::printf("plastimatch drr: unexpected output %s0000.pfm\n", prefix.c_str());
    return;
  }
  std::vector<float> raw(static_cast<std::size_t>(N) * N), image(raw.size());
  pfm.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(raw.size() * sizeof(float)));
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
      image[static_cast<std::size_t>(j) * N + i] =
        10.0f * raw[static_cast<std::size_t>(N - 1 - j) * N + (cone > 0 ? i : N - 1 - i)];
  std::sort(times.begin(), times.end());
  Row row;
  row.Method = "plastimatch drr, exact (CPU)";
  row.Params = cone > 0 ? "cone beam, source at D" : "point source at 1e6";
  row.Seconds = times[times.size() / 2];
  row.FirstSeconds = times.front();
  row.Error = RelL2(image.data(), ref);
  rows.push_back(row);
}

/// RTK's Joseph projector on the scene (bench/peers/rtk_joseph.py, installed to share/WaveletSplat/peers, in its own process): appends a
/// row when RTK is installed.
void RunRtk(const BenchOptions& o, vtkImageData* img, const wsplat::Screen& screen, const std::vector<double>& ref,
  std::vector<Row>& rows)
{
  const std::string python = RtkPython();
  if (python.empty())
    return;
  const std::string vol = WritePeerVolume(o, img), out = o.Output + "/rtk_projection.mha",
                    log = o.Output + "/rtk.json";
  char cmd[2048];
  const int N = screen.Width;
  std::snprintf(cmd, sizeof(cmd), "'%s' '%s/rtk_joseph.py' '%s' '%s' %d %.17g %.17g,%.17g,%.17g %.17g,%.17g,%.17g %.17g,%.17g,%.17g %d %.17g > '%s'",
    python.c_str(), PeerScriptFolder().c_str(), vol.c_str(), out.c_str(), N, screen.Pixel, screen.Center.x, screen.Center.y,
    screen.Center.z, screen.Frame.X.x, screen.Frame.X.y, screen.Frame.X.z, screen.Frame.Y.x, screen.Frame.Y.y,
    screen.Frame.Y.z, o.Repeats, ConeDistance(screen), log.c_str());
  if (std::system(cmd) != 0)
  {
    std::printf("RTK Joseph projector failed (see %s)\n", log.c_str());
    return;
  }
  std::ifstream in(log);
  Json::Value report;
  Json::CharReaderBuilder reader;
  std::string parseError;
  if (!Json::parseFromStream(reader, in, &report, &parseError) || !report.isObject())
  {
    std::printf("RTK Joseph projector: unreadable report %s (%s)\n", log.c_str(), parseError.c_str());
    return;
  }
  auto number = [&](const char* key) { return report.get(key, -1.0).asDouble(); };
  vtkNew<vtkMetaImageReader> r;
  r->SetFileName(out.c_str());
  r->Update();
  vtkDataArray* a = r->GetOutput()->GetPointData()->GetScalars();
  if (!a || a->GetNumberOfTuples() != static_cast<vtkIdType>(ref.size()))
  {
    std::printf("RTK Joseph projector: unexpected output %s\n", out.c_str());
    return;
  }
  std::vector<float> img2(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i)
    img2[i] = static_cast<float>(a->GetComponent(static_cast<vtkIdType>(i), 0));
  Row row;
  row.Method = "RTK Joseph forward projector (itk-rtk, CPU)";
  row.Params = screen.Perspective ? "cone-beam geometry" : "parallel geometry";
  row.Seconds = number("seconds");
  row.FirstSeconds = number("first_seconds");
  row.Error = RelL2(img2.data(), ref);
  rows.push_back(row);
}
} // namespace wsplatcli
