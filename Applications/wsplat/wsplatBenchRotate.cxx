// SPDX-License-Identifier: BSD-3-Clause
// wsplat bench --rotate: frames per second while the camera turns every frame (a new view each
// frame, so nothing that depends on the view is re-used), through the mapper in a real render
// window, per level, beside vtkGPUVolumeRayCastMapper ADDITIVE on the same scene and camera path.
#include "wsplatBench.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkGPUVolumeRayCastMapper.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLImageDataWriter.h"

#include "vtkWaveletSplatVolumeMapper.h"
#include "wsplatIO.h"
#include "wsplatPhantom.h"
#include "wsplatViewGeometry.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace wsplatcli
{
namespace
{
using Clock = std::chrono::steady_clock;

struct RotateRow
{
  std::string Scene, Method, Camera;
  int Level = -1;
  double FirstFrame = 0;    ///< seconds of the first render of a fresh pipeline (pyramid included)
  int Frames = 0;
  double WallMedian = 0;    ///< seconds per win->Render() (+ glFinish), median
  double MapperMedian = 0;  ///< GetLastFrameSeconds(), median
  double SetupMedian = 0, SplatMedian = 0, FiltersMedian = 0, DisplayMedian = 0;
  double Error = -1;        ///< relative L2 error of the last frame against the closed form (blobs)
};

double MedianOf(std::vector<double> v)
{
  if (v.empty())
    return 0.0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Scene
{
  std::string Name;
  vtkSmartPointer<vtkImageData> Image;
  std::vector<wsplat::GaussianBlob> Blobs; // empty: no closed form
};

Scene BlobScene(int M)
{
  // The CLI's phantom:blobs:M (wsplatIO.cxx), whose blobs are DefaultBlobs(M).
  Scene s;
  std::string error;
  s.Name = "blobs " + std::to_string(M) + "^3";
  s.Image = ReadVolume("phantom:blobs:" + std::to_string(M), error);
  s.Blobs = wsplat::DefaultBlobs(M);
  return s;
}

/// Relative L2 error of the mapper's last float image against the closed-form X-ray of the blobs,
/// with the mapper's screen convention (vtkWaveletSplatVolumeMapper.cxx): parallel rays, or a
/// perspective camera's rays through the focal plane at the focal point.
double ErrorOfLastFrame(vtkWaveletSplatVolumeMapper* m, vtkCamera* cam, const Scene& s)
{
  vtkImageData* img = m->GetLastProjection();
  if (s.Blobs.empty() || !img || img->GetNumberOfPoints() == 0)
    return -1;
  int d[3];
  img->GetDimensions(d);
  double dop[3], up[3], fp[3], pos[3];
  cam->GetDirectionOfProjection(dop);
  cam->GetViewUp(up);
  cam->GetFocalPoint(fp);
  cam->GetPosition(pos);
  const bool perspective = !cam->GetParallelProjection();
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ dop[0], dop[1], dop[2] }, { up[0], up[1], up[2] });
  const double pixel = img->GetSpacing()[0];
  const float* v = static_cast<float*>(img->GetPointData()->GetScalars()->GetVoidPointer(0));
  double num = 0, den = 0;
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      const glm::dvec3 q = glm::dvec3(fp[0], fp[1], fp[2]) + (i - 0.5 * (d[0] - 1)) * pixel * f.X +
        (j - 0.5 * (d[1] - 1)) * pixel * f.Y;
      // Perspective: the focal plane is the volume centre's (the focal point here), rays from the eye.
      const glm::dvec3 t = perspective ? glm::normalize(q - glm::dvec3(pos[0], pos[1], pos[2])) : f.Direction;
      const double r = wsplat::BlobProjection(s.Blobs, q, t);
      const double e = v[static_cast<std::size_t>(j) * d[0] + i] - r;
      num += e * e;
      den += r * r;
    }
  return den > 0 ? std::sqrt(num / den) : -1;
}

/// Turn the camera by `degrees` per frame and time `frames` renders (after two warm-up frames).
template <class AfterFrame>
std::vector<double> Rotate(vtkRenderWindow* win, vtkRenderer* ren, int frames, double maxSeconds, AfterFrame after)
{
  std::vector<double> wall;
  const auto start = Clock::now();
  for (int f = 0; f < frames + 2; ++f)
  {
    ren->GetActiveCamera()->Azimuth(7.5);
    ren->GetActiveCamera()->OrthogonalizeViewUp();
    ren->ResetCameraClippingRange();
    const auto a = Clock::now();
    win->Render();
    win->WaitForCompletion();
    const double s = std::chrono::duration<double>(Clock::now() - a).count();
    if (f >= 2)
    {
      wall.push_back(s);
      after();
      if (std::chrono::duration<double>(Clock::now() - start).count() > maxSeconds && wall.size() >= 5)
        break;
    }
  }
  return wall;
}

void SetUpCamera(vtkRenderer* ren, vtkImageData* img, double perspective, int defaultCamera)
{
  double b[6];
  img->GetBounds(b);
  const double c[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  const double r = 0.5 * std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
  vtkCamera* cam = ren->GetActiveCamera();
  // Perspective: the camera `perspective` volume widths (along x) before the centre, 30 degrees.
  const double distance = perspective > 0 ? perspective * (b[1] - b[0]) : 4 * r;
  cam->SetParallelProjection(perspective > 0 ? 0 : 1);
  cam->SetViewAngle(30);
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] - distance * 0.48, c[1] + distance * 0.36, c[2] - distance * 0.8);
  cam->SetViewUp(0, 1, 0);
  cam->OrthogonalizeViewUp();
  cam->SetParallelScale(1.02 * r);
  if (defaultCamera >= 0)
  {
    // VTK's default camera: ResetCamera puts the bounding sphere in the 30-degree view (perspective),
    // defaultCamera = 1 then switches to ParallelProjectionOn (ResetCamera set its parallel scale too).
    cam->SetParallelProjection(0);
    ren->ResetCamera();
    cam->SetParallelProjection(defaultCamera);
  }
  ren->ResetCameraClippingRange();
}

/// An offscreen N x N window showing `vol`, the camera as SetUpCamera puts it.
void SetUpWindow(const RotateOptions& o, const Scene& s, vtkVolume* vol, vtkRenderer* ren, vtkRenderWindow* win,
  int defaultCamera = -1)
{
  ren->AddVolume(vol);
  win->SetOffScreenRendering(1);
  win->SetSize(o.Screen, o.Screen);
  win->SetMultiSamples(0);
  win->AddRenderer(ren);
  SetUpCamera(ren, s.Image, o.Perspective, defaultCamera);
}

/// The camera of a row: "parallel", "perspective D" or VTK's default camera.
std::string CameraName(const RotateOptions& o, int defaultCamera)
{
  if (defaultCamera >= 0)
    return defaultCamera ? "VTK default, ParallelProjectionOn" : "VTK default (perspective)";
  if (o.Perspective > 0)
  {
    char b[64];
    std::snprintf(b, sizeof(b), "perspective %g widths", o.Perspective);
    return b;
  }
  return "parallel";
}

void RunOurs(const RotateOptions& o, const Scene& s, int level, std::vector<RotateRow>& rows, int defaultCamera = -1)
{
  vtkNew<vtkWaveletSplatVolumeMapper> m;
  m->SetInputData(s.Image);
  m->SetRequestedLevel(level);
  m->InteractiveAdjustLevelOff();
  m->FootprintLevelOff();
  vtkNew<vtkVolume> vol;
  vol->SetMapper(m);
  vtkNew<vtkVolumeProperty> vp;
  vol->SetProperty(vp);
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkRenderWindow> win;
  SetUpWindow(o, s, vol, ren, win, defaultCamera);
  const auto first = Clock::now();
  win->Render(); // the pyramid is built here (once per volume; reported as the first frame)
  win->WaitForCompletion();
  const double firstFrame = std::chrono::duration<double>(Clock::now() - first).count();
  if (o.SaveFirst && m->GetLastProjection())
  {
    std::string name = s.Name + "_level" + std::to_string(level) + (defaultCamera >= 0 ? "_cam" + std::to_string(defaultCamera) : "");
    for (char& ch : name)
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '_' && ch != '.')
        ch = '_';
    vtkNew<vtkXMLImageDataWriter> w;
    w->SetFileName((o.Output + "/first_" + name + ".vti").c_str());
    w->SetInputData(m->GetLastProjection());
    w->Write();
  }
  std::vector<double> mapper, setup, splat, filters, display;
  const std::vector<double> wall = Rotate(win, ren, o.Frames, o.MaxSeconds, [&] {
    mapper.push_back(m->GetLastFrameSeconds());
    setup.push_back(m->GetLastSetupSeconds());
    splat.push_back(m->GetLastSplatSeconds());
    filters.push_back(m->GetLastFiltersSeconds());
    display.push_back(m->GetLastDisplaySeconds());
  });
  RotateRow r;
  r.Scene = s.Name;
  r.Method = "wavelet splat mapper";
  r.Camera = CameraName(o, defaultCamera);
  r.FirstFrame = firstFrame;
  r.Level = m->GetLastLevel();
  r.Frames = static_cast<int>(wall.size());
  r.WallMedian = MedianOf(wall);
  r.MapperMedian = MedianOf(mapper);
  r.SetupMedian = MedianOf(setup);
  r.SplatMedian = MedianOf(splat);
  r.FiltersMedian = MedianOf(filters);
  r.DisplayMedian = MedianOf(display);
  r.Error = ErrorOfLastFrame(m, ren->GetActiveCamera(), s);
  rows.push_back(r);
}

void RunGPU(const RotateOptions& o, const Scene& s, std::vector<RotateRow>& rows)
{
  vtkNew<vtkGPUVolumeRayCastMapper> gm;
  gm->SetInputData(s.Image);
  gm->SetBlendModeToAdditive();
  gm->SetAutoAdjustSampleDistances(0);
  gm->SetSampleDistance(1.0);
  double range[2];
  s.Image->GetScalarRange(range);
  vtkNew<vtkVolumeProperty> vp;
  vtkNew<vtkPiecewiseFunction> op;
  op->AddPoint(range[0], 0.002);
  op->AddPoint(range[1], 0.002);
  vtkNew<vtkColorTransferFunction> ct;
  ct->AddRGBPoint(range[0], 1, 1, 1);
  ct->AddRGBPoint(range[1], 1, 1, 1);
  vp->SetColor(ct);
  vp->SetScalarOpacity(op);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(gm);
  vol->SetProperty(vp);
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkRenderWindow> win;
  SetUpWindow(o, s, vol, ren, win, o.VtkCamera ? 0 : -1);
  win->Render(); // texture upload
  const std::vector<double> wall = Rotate(win, ren, o.Frames, o.MaxSeconds, [] {});
  RotateRow r;
  r.Scene = s.Name;
  r.Method = "vtkGPUVolumeRayCastMapper ADDITIVE (llvmpipe), sample distance 1";
  r.Camera = CameraName(o, o.VtkCamera ? 0 : -1);
  r.Frames = static_cast<int>(wall.size());
  r.WallMedian = MedianOf(wall);
  rows.push_back(r);
}
} // namespace

int RunRotateBench(const RotateOptions& o)
{
  const char* display = std::getenv("DISPLAY");
  if (!display || !*display)
  {
    std::fprintf(stderr, "wsplat bench --rotate: needs an X display (run under xvfb-run)\n");
    return 1;
  }
  mkdir(o.Output.c_str(), 0755);
  std::vector<Scene> scenes;
  for (int M : o.Sizes)
    scenes.push_back(BlobScene(M));
  for (const std::string& input : o.Inputs)
  {
    std::string error;
    Scene s;
    s.Image = ReadVolume(input, error);
    if (!s.Image)
    {
      std::fprintf(stderr, "wsplat bench --rotate: %s\n", error.c_str());
      return 1;
    }
    s.Name = input.substr(input.find_last_of('/') + 1);
    scenes.push_back(s);
  }
  std::vector<RotateRow> rows;
  for (const Scene& s : scenes)
  {
    int d[3];
    s.Image->GetDimensions(d);
    std::printf("wsplat bench --rotate: %s (%d x %d x %d) -> %d^2, %s camera turned 7.5 degrees every frame\n",
      s.Name.c_str(), d[0], d[1], d[2], o.Screen,
      o.VtkCamera ? "VTK's default" : (o.Perspective > 0 ? "perspective (30 degrees)" : "parallel"));
    for (int level : o.Levels)
    {
      for (int cam : o.VtkCamera ? std::vector<int>{ 0, 1 } : std::vector<int>{ -1 })
      {
        RunOurs(o, s, level, rows, cam);
        const RotateRow& r = rows.back();
        std::printf("  level %d, %s: %.1f frames/s (mapper %.4f s: set-up %.4f, splat %.4f, filters %.4f, display "
                    "%.4f; first frame %.3f s)\n",
          r.Level, r.Camera.c_str(), r.WallMedian > 0 ? 1.0 / r.WallMedian : 0.0, r.MapperMedian, r.SetupMedian,
          r.SplatMedian, r.FiltersMedian, r.DisplayMedian, r.FirstFrame);
      }
    }
    if (o.GPU)
    {
      RunGPU(o, s, rows);
      std::printf("  GPU ADDITIVE: %.1f frames/s\n", rows.back().WallMedian > 0 ? 1.0 / rows.back().WallMedian : 0.0);
    }
  }
  std::ofstream csv(o.Output + "/rotate.csv"), md(o.Output + "/rotate.md");
  csv << "scene,method,level,frames,frames_per_s,render_s,mapper_frame_s,setup_s,splat_s,filters_s,display_s,"
         "rel_l2_error,camera,first_frame_s\n";
  md << "| scene | method | camera | level | frames/s | render (s) | mapper frame (s) | per-view set-up (s) | splat (s) | "
        "filters (s) | display (s) | error vs closed form | first frame (s) |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RotateRow& r : rows)
  {
    const double fps = r.WallMedian > 0 ? 1.0 / r.WallMedian : 0.0;
    csv << r.Scene << ",\"" << r.Method << "\"," << r.Level << "," << r.Frames << "," << fps << "," << r.WallMedian << ","
        << r.MapperMedian << "," << r.SetupMedian << "," << r.SplatMedian << "," << r.FiltersMedian << ","
        << r.DisplayMedian << "," << r.Error << ",\"" << r.Camera << "\"," << r.FirstFrame << "\n";
    char line[512];
    char err[32] = "-";
    if (r.Error >= 0)
      std::snprintf(err, sizeof(err), "%.2e", r.Error);
    if (r.Level >= 0)
      std::snprintf(line, sizeof(line), "| %s | %s | %s | %d | %.1f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %s | %.3f |\n",
        r.Scene.c_str(), r.Method.c_str(), r.Camera.c_str(), r.Level, fps, r.WallMedian, r.MapperMedian, r.SetupMedian,
        r.SplatMedian, r.FiltersMedian, r.DisplayMedian, err, r.FirstFrame);
    else
      std::snprintf(line, sizeof(line), "| %s | %s | %s | - | %.1f | %.4f | - | - | - | - | - | - | - |\n", r.Scene.c_str(),
        r.Method.c_str(), r.Camera.c_str(), fps, r.WallMedian);
    md << line;
  }
  std::printf("wrote %s/rotate.csv, %s/rotate.md\n", o.Output.c_str(), o.Output.c_str());
  return 0;
}
} // namespace wsplatcli
