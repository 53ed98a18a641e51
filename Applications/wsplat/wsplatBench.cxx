// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatBench.h"
#include "wsplatBenchPeers.h"

#include "vtkCamera.h"
#include "vtkChartLegend.h"
#include "vtkChartXY.h"
#include "vtkColorTransferFunction.h"
#include "vtkContextScene.h"
#include "vtkContextView.h"
#include "vtkAxis.h"
#include "vtkFloatArray.h"
#include "vtkGPUVolumeRayCastMapper.h"
#include "vtkImageBSplineCoefficients.h"
#include "vtkImageBSplineInterpolator.h"
#include "vtkImageData.h"
#include "vtkImageInterpolator.h"
#include "vtkImageReslice.h"
#include "vtkMetaImageReader.h"
#include "vtkMetaImageWriter.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPen.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlot.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTable.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatSMP.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatVTKBridge.h"

#include <malloc.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace
{
using Clock = std::chrono::steady_clock;


/// VmRSS or VmHWM of this process in KiB (-1 when /proc is not readable).
long StatusKiB(const char* key)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string k = std::string(key) + ":";
  while (std::getline(in, line))
  {
    if (line.compare(0, k.size(), k) == 0)
    {
      return std::atol(line.c_str() + k.size());
    }
  }
  return -1;
}

/// Peak resident memory added while it lives: resets the high-water mark (Linux clear_refs 5).
struct PeakMemory
{
  long Base = (malloc_trim(0), StatusKiB("VmRSS")); // freed heap returned first, so it is not counted

  bool Reset = [] {
    std::ofstream c("/proc/self/clear_refs");
    c << "5";
    return static_cast<bool>(c);
  }();
  double MiB() const
  {
    const long hwm = StatusKiB("VmHWM");
    return this->Reset && hwm >= 0 && this->Base >= 0 ? std::max(0L, hwm - this->Base) / 1024.0 : -1.0;
  }
};

/// Median of `reps` timed calls of f (after one untimed warm-up when reps > 1).
double Median(int reps, const std::function<void()>& f, double* first = nullptr)
{
  std::vector<double> t;
  for (int i = 0; i < std::max(1, reps) + 1; ++i)
  {
    const auto a = Clock::now();
    f();
    const double s = std::chrono::duration<double>(Clock::now() - a).count();
    if (i == 0)
    {
      if (first)
      {
        *first = s;
      }
      if (reps > 1)
      {
        continue;
      }
    }
    t.push_back(s);
    if (s > 2.0)
    {
      break; // slow configurations are timed once
    }
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}


bool HaveDisplay()
{
  const char* d = std::getenv("DISPLAY");
  return d && *d;
}

void WritePlot(const std::string& path, const std::string& title, const std::string& xTitle,
  const std::string& yTitle, const std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>>& series,
  bool points, bool logX, bool logY)
{
  vtkNew<vtkContextView> cv;
  cv->GetRenderWindow()->SetOffScreenRendering(1);
  cv->GetRenderWindow()->SetSize(900, 600);
  cv->GetRenderer()->SetBackground(1, 1, 1);
  vtkNew<vtkChartXY> chart;
  cv->GetScene()->AddItem(chart);
  chart->SetTitle(title);
  chart->GetAxis(vtkAxis::BOTTOM)->SetTitle(xTitle);
  chart->GetAxis(vtkAxis::LEFT)->SetTitle(yTitle);
  chart->GetAxis(vtkAxis::BOTTOM)->SetLogScale(logX);
  chart->GetAxis(vtkAxis::LEFT)->SetLogScale(logY);
  chart->SetShowLegend(true);
  const unsigned char colors[8][3] = { { 200, 30, 30 }, { 30, 120, 200 }, { 20, 150, 60 }, { 120, 60, 160 },
    { 230, 140, 0 }, { 90, 90, 90 }, { 0, 170, 170 }, { 170, 0, 120 } };
  int k = 0;
  std::vector<vtkSmartPointer<vtkTable>> tables;
  for (const auto& s : series)
  {
    if (s.second.empty())
    {
      continue;
    }
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkFloatArray> x, y;
    x->SetName("x");
    y->SetName(s.first.c_str());
    table->AddColumn(x);
    table->AddColumn(y);
    table->SetNumberOfRows(static_cast<vtkIdType>(s.second.size()));
    for (std::size_t i = 0; i < s.second.size(); ++i)
    {
      table->SetValue(static_cast<vtkIdType>(i), 0, s.second[i].first);
      table->SetValue(static_cast<vtkIdType>(i), 1, s.second[i].second);
    }
    tables.push_back(table);
    vtkPlot* plot = chart->AddPlot(points ? vtkChart::POINTS : vtkChart::LINE);
    plot->SetInputData(table, 0, 1);
    plot->SetColor(colors[k % 8][0], colors[k % 8][1], colors[k % 8][2], 255);
    plot->SetWidth(points ? 5.0f : 2.0f);
    ++k;
  }
  cv->GetRenderWindow()->Render();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(cv->GetRenderWindow());
  grab->Update();
  vtkNew<vtkPNGWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputConnection(grab->GetOutputPort());
  w->Write();
}
} // namespace

/// "1.6" for 1.6 volume widths (scene names).
static std::string ConeName(double widths)
{
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", widths);
  return buf;
}

/// What a scene builds once: our pyramid, VTK's B-spline coefficients (time, peak memory added).
struct SceneSetup
{
  std::string Phantom;
  int M = 0, N = 0;
  double PyramidSeconds = 0, PyramidMiB = -1, CoefficientSeconds = 0, CoefficientMiB = -1;
};

/**
 * The scene's volume (the blobs, each >= 6 sigma inside, or a constant ellipsoid, whose X-ray is
 * the chord length), its N x N screen along `frame` (with cone > 0 the cone beam from cone M, 30
 * degrees) and the closed-form X-ray of every pixel's ray.
 */
static vtkSmartPointer<vtkImageData> MakeScene(const std::string& phantom, int M, int N, double cone,
  const wsplat::ScreenFrame& frame, wsplat::Screen& screen, std::vector<double>& ref)
{
  const auto blobs = wsplat::DefaultBlobs(M);
  const double c = 0.5 * (M - 1);
  const wsplat::Ellipsoid ellipsoid{ glm::dvec3(c), glm::dvec3(0.35 * M, 0.25 * M, 0.3 * M), 1.0 };
  const bool isBlobs = phantom == "blobs";
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(M, M, M);
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(M) * M * M);
  float* p = a->GetPointer(0);
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
      {
        const glm::dvec3 q(x, y, z);
        *p++ = static_cast<float>(isBlobs ? wsplat::BlobValue(blobs, q) : wsplat::EllipsoidValue(ellipsoid, q));
      }
  img->GetPointData()->SetScalars(a);
  screen = wsplat::SplatRenderer::FitScreen(wsplat::VolumeGeometry(), { { std::size_t(M), std::size_t(M), std::size_t(M) } }, frame, N, N);
  if (cone > 0)
  {
    screen = wsplat::SplatRenderer::ConeBeam(screen, cone * M, 30.0);
  }
  ref.assign(static_cast<std::size_t>(N) * N, 0.0);
  for (int j = 0; j < N; ++j)
    for (int i = 0; i < N; ++i)
    {
      const glm::dvec3 q =
        screen.Center + (i - 0.5 * (N - 1)) * screen.Pixel * frame.X + (j - 0.5 * (N - 1)) * screen.Pixel * frame.Y;
      const glm::dvec3 t = wsplat::RayDirection(screen, q);
      ref[static_cast<std::size_t>(j) * N + i] =
        isBlobs ? wsplat::BlobProjection(blobs, q, t) : wsplat::EllipsoidProjection(ellipsoid, q, t);
    }
  return img;
}

/// vtkImageReslice thick-slab SUM (trapezoid) along the view, linear, cubic and B-spline (on VTK's
/// B-spline coefficients `coeffs`): a float ray sum of a parallel view.
static void AddResliceRows(const BenchOptions& o, vtkImageData* img, vtkImageBSplineCoefficients* coeffs,
  const wsplat::ScreenFrame& frame, const wsplat::Screen& screen, const std::vector<double>& ref, int M,
  std::vector<Row>& rows)
{
  const int N = screen.Width;
  const double halfDepth = 0.5 * std::sqrt(3.0) * M + 2;
  const std::vector<double> dzs = o.Quick ? std::vector<double>{ 1.0 } : std::vector<double>{ 0.5, 1.0, 2.0 };
  for (int interp = 0; interp < 3; ++interp)
  {
    for (double dz : dzs)
    {
      vtkNew<vtkImageReslice> rs;
      vtkSmartPointer<vtkAbstractImageInterpolator> ip;
      const char* name = nullptr;
      if (interp < 2)
      {
        auto li = vtkSmartPointer<vtkImageInterpolator>::New();
        if (interp == 0)
          li->SetInterpolationModeToLinear();
        else
          li->SetInterpolationModeToCubic();
        ip = li;
        rs->SetInputData(img);
        name = interp == 0 ? "vtkImageReslice SUM, linear" : "vtkImageReslice SUM, cubic";
      }
      else
      {
        auto bi = vtkSmartPointer<vtkImageBSplineInterpolator>::New();
        bi->SetSplineDegree(3);
        ip = bi;
        rs->SetInputData(coeffs->GetOutput());
        name = "vtkImageReslice SUM, B-spline";
      }
      ip->SetBorderModeToClamp();
      rs->SetInterpolator(ip);
      if (interp < 2)
      {
        // vtkImageReslice's own mode selects the kernel of its built-in interpolator path.
        if (interp == 0)
          rs->SetInterpolationModeToLinear();
        else
          rs->SetInterpolationModeToCubic();
      }
      rs->SetResliceAxesDirectionCosines(frame.X.x, frame.X.y, frame.X.z, frame.Y.x, frame.Y.y, frame.Y.z,
        frame.Direction.x, frame.Direction.y, frame.Direction.z);
      rs->SetResliceAxesOrigin(screen.Center.x, screen.Center.y, screen.Center.z);
      rs->SetOutputDimensionality(2);
      rs->SetOutputSpacing(screen.Pixel, screen.Pixel, dz);
      rs->SetOutputOrigin(-0.5 * (N - 1) * screen.Pixel, -0.5 * (N - 1) * screen.Pixel, 0);
      rs->SetOutputExtent(0, N - 1, 0, N - 1, 0, 0);
      rs->SetSlabModeToSum();
      rs->SlabTrapezoidIntegrationOn();
      rs->SetSlabNumberOfSlices(2 * static_cast<int>(std::ceil(halfDepth / dz)) + 1);
      rs->SetOutputScalarType(VTK_FLOAT);
      rs->SetBackgroundLevel(0);
      Row row;
      const PeakMemory mem;
      row.Seconds = Median(o.Repeats, [&] {
        rs->Modified();
        rs->Update();
      }, &row.FirstSeconds);
      row.PeakMB = mem.MiB();
      row.Method = name;
      char buf[64];
      std::snprintf(buf, sizeof(buf), "sample distance %.2f", dz);
      row.Params = buf;
      row.Step = dz;
      row.Error = RelL2(static_cast<float*>(rs->GetOutput()->GetPointData()->GetScalars()->GetVoidPointer(0)), ref, dz);
      rows.push_back(row);
    }
  }
}

/// vtkGPUVolumeRayCastMapper ADDITIVE on a parallel camera: 8-bit framebuffer, one fitted gain.
static void AddGpuRows(const BenchOptions& o, vtkImageData* img, const wsplat::ScreenFrame& frame,
  const wsplat::Screen& screen, const std::vector<double>& ref, int M, std::vector<Row>& rows)
{
  const int N = screen.Width;
  double maxRef = 0;
  for (double r : ref)
    maxRef = std::max(maxRef, r);
  for (double sd : o.Quick ? std::vector<double>{ 1.0 } : std::vector<double>{ 0.5, 1.0, 2.0 })
  {
    vtkNew<vtkGPUVolumeRayCastMapper> gm;
    gm->SetInputData(img);
    gm->SetBlendModeToAdditive();
    gm->SetAutoAdjustSampleDistances(0);
    gm->SetSampleDistance(sd);
    vtkNew<vtkVolumeProperty> vp;
    vtkNew<vtkPiecewiseFunction> op;
    vtkNew<vtkColorTransferFunction> ct;
    ct->AddRGBPoint(0, 1, 1, 1);
    ct->AddRGBPoint(2, 1, 1, 1);
    vp->SetColor(ct);
    vp->SetScalarOpacityUnitDistance(1.0);
    vtkNew<vtkVolume> vol;
    vol->SetMapper(gm);
    vol->SetProperty(vp);
    vtkNew<vtkRenderer> ren;
    ren->SetBackground(0, 0, 0);
    ren->AddVolume(vol);
    vtkNew<vtkRenderWindow> win;
    win->SetOffScreenRendering(1);
    win->SetSize(N, N);
    win->SetMultiSamples(0);
    win->AddRenderer(ren);
    vtkCamera* cam = ren->GetActiveCamera();
    cam->ParallelProjectionOn();
    cam->SetFocalPoint(screen.Center.x, screen.Center.y, screen.Center.z);
    const glm::dvec3 pos = screen.Center - 4.0 * M * frame.Direction;
    cam->SetPosition(pos.x, pos.y, pos.z);
    cam->SetViewUp(frame.Y.x, frame.Y.y, frame.Y.z);
    cam->SetParallelScale(0.5 * N * screen.Pixel);
    cam->SetClippingRange(1, 16.0 * M);
    double alpha = 0.9 / maxRef; // brightest ray below 1
    std::vector<float> fb(static_cast<std::size_t>(N) * N);
    double seconds = 0, first = 0;
    const PeakMemory mem;
    for (int attempt = 0; attempt < 6; ++attempt)
    {
      op->RemoveAllPoints();
      op->AddPoint(0, alpha);
      op->AddPoint(2, alpha);
      vp->SetScalarOpacity(op);
      vtkNew<vtkWindowToImageFilter> grab;
      grab->SetInput(win);
      grab->ReadFrontBufferOff();
      seconds = Median(o.Repeats, [&] {
        win->Render();
        grab->Modified();
        grab->Update();
      }, &first);
      vtkDataArray* px = grab->GetOutput()->GetPointData()->GetScalars();
      const int nc = px->GetNumberOfComponents();
      double mx = 0;
      for (vtkIdType i = 0; i < px->GetNumberOfTuples() && i < static_cast<vtkIdType>(fb.size()); ++i)
      {
        fb[i] = static_cast<float>(px->GetComponent(i, 0));
        mx = std::max(mx, static_cast<double>(fb[i]));
        (void)nc;
      }
      if (mx < 254.5)
      {
        break;
      }
      alpha *= 0.5; // saturated: dim and retry
    }
    // One gain by least squares.
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < fb.size(); ++i)
    {
      sxy += fb[i] * ref[i];
      sxx += static_cast<double>(fb[i]) * fb[i];
    }
    Row row;
    row.Method = "vtkGPUVolumeRayCastMapper ADDITIVE (llvmpipe)";
    char buf[64];
    std::snprintf(buf, sizeof(buf), "sample distance %.2f", sd);
    row.Params = buf;
    row.Step = sd;
    row.Seconds = seconds;
    row.FirstSeconds = first;
    row.PeakMB = mem.MiB(); // host memory only (textures live in the GL driver)
    row.Error = sxx > 0 ? RelL2(fb.data(), ref, sxy / sxx) : 1.0;
    rows.push_back(row);
  }
}

/// One scene: every method on the phantom (M^3 -> N^2), rows appended to `rows`. With cone > 0 the
/// cone beam of `wsplat render --camera-distance cone M --view-angle 30`, and only the methods with
/// a cone-beam geometry (ours, RTK, plastimatch) run.
static void RunScene(const BenchOptions& o, const std::string& phantom, int M, int N, double cone,
  std::vector<Row>& rows, std::vector<SceneSetup>& setups)
{
  const std::size_t firstRow = rows.size();
  std::printf("wsplat bench: %d^3 %s -> %d^2, oblique view (0.48, -0.36, 0.8)%s\n", M,
    phantom == "blobs" ? "Gaussian blobs" : "ellipsoid", N,
    cone > 0 ? (", cone beam from " + std::to_string(cone) + " volume widths, 30 degrees").c_str() : "");
  const wsplat::ScreenFrame frame = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  wsplat::VolumeGeometry geom;
  wsplat::Screen screen;
  std::vector<double> ref;
  vtkSmartPointer<vtkImageData> img = MakeScene(phantom, M, N, cone, frame, screen, ref);

  // This mapper's engine (the mapper renders through it; tested to give the same image).
  const auto tp = Clock::now();
  const PeakMemory pyramidMemory;
  vtkNew<vtkSplineWaveletPyramid> pyr;
  pyr->SetInputData(img);
  pyr->SetComputeDetails(false);
  pyr->SetNumberOfLevels(4);
  pyr->Update();
  const double pyramidSeconds = std::chrono::duration<double>(Clock::now() - tp).count();
  SceneSetup setup;
  setup.Phantom = phantom;
  setup.M = M;
  setup.N = N;
  setup.PyramidSeconds = pyramidSeconds;
  setup.PyramidMiB = pyramidMemory.MiB();
  std::printf("pyramid (once per volume, excluded from frame times): %.3f s, %.1f MiB\n", pyramidSeconds,
    setup.PyramidMiB);
  const std::vector<double> steps = o.Quick ? std::vector<double>{ 1.0 } : std::vector<double>{ 0.25, 0.5, 1.0, 2.0 };
  const std::vector<int> degrees = o.Quick ? std::vector<int>{ 3 } : std::vector<int>{ 0, 1, 3 };
  const int levels = o.Quick ? 3 : 5;
  // One engine configuration: median frame, peak memory, error, node updates.
  // Cone-beam scenes also time the parallel projection through the centre on the same pixels (the
  // mapper's ExactPerspective off, and every perspective frame before issue 18) against the cone beam.
  wsplat::Screen central = screen;
  central.Perspective = false;
  auto timeEngine = [&](const wsplat::LevelView& v, int j, wsplat::RenderOptions opt, const std::string& method,
                      const std::string& params, bool centralParallel = false) {
    opt.Parallel = wsplat::SMPParallelFor();
    wsplat::SplatRenderer r;
    wsplat::RenderResult res;
    Row row;
    const PeakMemory mem;
    const wsplat::Screen& view = centralParallel ? central : screen;
    row.Seconds = Median(o.Repeats, [&] { res = r.Render(v, j, geom, view, opt); }, &row.FirstSeconds);
    row.PeakMB = mem.MiB();
    row.Method = method;
    row.Params = params;
    row.Error = RelL2(res.Image.data(), ref);
    row.Level = j;
    row.Ops = res.StencilNodes;
    return row;
  };
  for (int j = 0; j < levels && j < pyr->GetNumberOfOutputLevels(); ++j)
  {
    wsplat::LevelView v;
    wsplat::VolumeGeometry g;
    wsplat::LevelFromImage(pyr->GetLevelImage(j), v, g);
    if (!wsplat::SplatRenderer::InFrontOfCamera(v, geom, screen, 3))
    {
      std::printf("level %d: its basis functions reach behind the camera, left out\n", j);
      continue;
    }
    for (double h : steps)
    {
      for (int ng : degrees)
      {
        wsplat::RenderOptions opt;
        opt.Step = h;
        opt.GridDegree = ng;
        opt.AccurateError = false;
        char buf[96];
        std::snprintf(buf, sizeof(buf), "level %d, h %.2f, n_g %d", j, h, ng);
        Row row = timeEngine(v, j, opt, "wavelet splat (Method 2)", buf);
        row.Step = h;
        row.GridDegree = ng;
        rows.push_back(row);
      }
    }
    if (cone > 0 && j <= 2)
    {
      wsplat::RenderOptions opt;
      opt.AccurateError = false;
      Row row = timeEngine(v, j, opt, "wavelet splat, central parallel approximation", "level " + std::to_string(j) + ", h 1.00, n_g 3", true);
      row.Step = 1;
      rows.push_back(row);
    }
    if (j <= 2 && cone == 0)
    {
      wsplat::RenderOptions opt;
      opt.Method = wsplat::SplatMethod::FullResolution;
      rows.push_back(timeEngine(v, j, opt, "full-resolution splat (Method 1)", "level " + std::to_string(j)));
    }
  }

  // vtkImageReslice thick-slab SUM (trapezoid) along the view: a float ray sum.
  const auto tc = Clock::now();
  const PeakMemory coefficientMemory;
  vtkNew<vtkImageBSplineCoefficients> coeffs;
  coeffs->SetInputData(img);
  coeffs->SetSplineDegree(3);
  coeffs->SetBorderModeToMirror();
  coeffs->Update();
  setup.CoefficientSeconds = std::chrono::duration<double>(Clock::now() - tc).count();
  setup.CoefficientMiB = coefficientMemory.MiB();
  setups.push_back(setup);
  if (cone == 0)
  {
    // Parallel rays only: vtkImageReslice slabs and the parallel GPU camera.
    AddResliceRows(o, img, coeffs, frame, screen, ref, M, rows);
    if (HaveDisplay())
    {
      AddGpuRows(o, img, frame, screen, ref, M, rows);
    }
  }
  if (!HaveDisplay())
  {
    std::printf("no X display: vtkGPUVolumeRayCastMapper and the plots are skipped (run under xvfb-run)\n");
  }
  RunRtk(o, img, screen, ref, rows);
  RunPlastimatch(o, img, screen, ref, rows);
  const std::string scene = cone > 0 ? phantom + "-cone" + ConeName(cone) : phantom;
  for (std::size_t i = firstRow; i < rows.size(); ++i)
  {
    rows[i].Phantom = scene;
    rows[i].M = M;
    rows[i].N = N;
  }
  if (HaveDisplay())
  {
    std::map<std::string, std::vector<std::pair<double, double>>> byMethod;
    for (std::size_t i = firstRow; i < rows.size(); ++i)
    {
      byMethod[rows[i].Method].push_back({ rows[i].Error, rows[i].Seconds });
    }
    std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series(byMethod.begin(), byMethod.end());
    WritePlot(o.Output + "/pareto_" + scene + "_" + std::to_string(M) + "_" + std::to_string(N) + ".png",
      "Frame time against error (" + scene + ", " + std::to_string(M) + "^3 -> " + std::to_string(N) + "^2)",
      "relative L2 error vs closed form", "frame time (s)", series, true, true, true);
  }
}

int RunBench(const BenchOptions& o)
{
  mkdir(o.Output.c_str(), 0755);
  const std::vector<int> sizes = o.Sizes.empty() ? std::vector<int>{ o.Size } : o.Sizes;
  const std::vector<int> screens = o.Screens.empty() ? std::vector<int>{ o.Screen } : o.Screens;
  const std::vector<std::string> phantoms = o.Phantoms.empty() ? std::vector<std::string>{ "blobs" } : o.Phantoms;
  std::vector<Row> rows;
  std::vector<SceneSetup> setups;
  std::vector<double> cones{ 0.0 };
  cones.insert(cones.end(), o.ConeBeam.begin(), o.ConeBeam.end());
  for (double cone : cones)
    for (const std::string& ph : phantoms)
      for (int M : sizes)
        for (int N : screens)
          RunScene(o, ph, M, N, cone, rows, setups);
  const int M = rows.empty() ? o.Size : rows.front().M, N = rows.empty() ? o.Screen : rows.front().N;
  const std::string rtk = RtkPython();
  std::printf("peers: plastimatch %s; RTK (itk-rtk) %s\n",
    std::system("command -v plastimatch >/dev/null 2>&1") == 0 ? "found (plastimatch drr)"
                                                                : "not installed (Debian package plastimatch)",
    rtk.empty() ? "not installed (scripts/setup-peers.sh installs it in .venv-peers)" : ("found: " + rtk).c_str());

  // Outputs.
  std::ofstream csv(o.Output + "/bench.csv"), md(o.Output + "/bench.md");
  csv << "method,params,frame_s,first_frame_s,rel_l2_error,level,step,grid_degree,stencil_node_updates,"
         "phantom,volume_size,screen_size,peak_memory_mib\n";
  md << "Once per volume (excluded from frame times): our pyramid (levels 0-4) and VTK's B-spline coefficients "
        "(for reslice B-spline), time and peak memory added.\n\n"
        "| scene | pyramid (s) | pyramid (MiB) | B-spline coefficients (s) | coefficients (MiB) |\n|---|---|---|---|---|\n";
  for (const SceneSetup& u : setups)
  {
    char line[256];
    std::snprintf(line, sizeof(line), "| %s %d^3->%d^2 | %.3f | %.1f | %.3f | %.1f |\n", u.Phantom.c_str(), u.M, u.N,
      u.PyramidSeconds, u.PyramidMiB, u.CoefficientSeconds, u.CoefficientMiB);
    md << line;
  }
  md << "\n| scene | method | parameters | frame (s) | first frame (s) | rel. L2 error vs closed form | peak memory (MiB) |\n"
        "|---|---|---|---|---|---|---|\n";
  std::printf("%-22s %-46s %-28s %10s %10s %12s %9s\n", "scene", "method", "parameters", "frame_s", "first_s", "error",
    "peak_MiB");
  for (const Row& r : rows)
  {
    csv << '"' << r.Method << "\",\"" << r.Params << "\"," << r.Seconds << "," << r.FirstSeconds << "," << r.Error << ","
        << r.Level << "," << r.Step << "," << r.GridDegree << "," << r.Ops << "," << r.Phantom << "," << r.M << "," << r.N
        << "," << r.PeakMB << "\n";
    const std::string scene = r.Phantom + " " + std::to_string(r.M) + "^3->" + std::to_string(r.N) + "^2";
    char line[320];
    std::snprintf(line, sizeof(line), "| %s | %s | %s | %.4f | %.4f | %.2e | %.1f |\n", scene.c_str(), r.Method.c_str(),
      r.Params.c_str(), r.Seconds, r.FirstSeconds, r.Error, r.PeakMB);
    md << line;
    std::printf("%-22s %-46s %-28s %10.4f %10.4f %12.3e %9.1f\n", scene.c_str(), r.Method.c_str(), r.Params.c_str(),
      r.Seconds, r.FirstSeconds, r.Error, r.PeakMB);
  }
  if (HaveDisplay())
  {
    // pareto.png and ops.png: the first scene (the per-scene Pareto plots are written above).
    std::map<std::string, std::vector<std::pair<double, double>>> byMethod;
    for (const Row& r : rows)
    {
      if (r.M == M && r.N == N && r.Phantom == rows.front().Phantom)
        byMethod[r.Method].push_back({ r.Error, r.Seconds });
    }
    std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> series(byMethod.begin(), byMethod.end());
    WritePlot(o.Output + "/pareto.png", "Frame time against error (" + std::to_string(M) + "^3 -> " + std::to_string(N) + "^2)",
      "relative L2 error vs closed form", "frame time (s)", series, true, true, true);
    // Operation counts: eqs. (13)-(15) (k = 1, h = 1, N = M) and the measured node updates.
    std::vector<std::pair<std::string, std::vector<std::pair<double, double>>>> ops;
    for (double MM : { 512.0, 1024.0, 2048.0 })
    {
      std::vector<std::pair<double, double>> ratio;
      for (int j = 0; j <= 7; ++j)
      {
        const double s1 = 4.0, s2 = 8.0, n = 3, h = 1, NN = MM;
        const double op1 = std::pow(MM / std::ldexp(1.0, j), 3) * std::pow((std::ldexp(1.0, j) * s1 + 1) / h, 2);
        const double op2 = std::pow(MM / std::ldexp(1.0, j), 3) * std::pow((s2 + 1) / h, 2) +
          NN * NN * (std::ldexp(1.0, -2 * j) / (h * h) + 0.5) * (2 * n + 1) * (2 * n + 1);
        ratio.push_back({ static_cast<double>(j), op1 / op2 });
      }
      ops.push_back({ "Op1/Op2, eqs. (13)-(15), M = N = " + std::to_string(static_cast<int>(MM)), ratio });
    }
    std::vector<std::pair<double, double>> measured, measuredT;
    std::map<int, std::pair<double, double>> m1, m2;
    for (const Row& r : rows)
    {
      if (r.M != M || r.N != N || r.Phantom != rows.front().Phantom)
        continue;
      if (r.Method.find("Method 1") != std::string::npos)
        m1[static_cast<int>(r.Level)] = { static_cast<double>(r.Ops), r.Seconds };
      if (r.Method.find("Method 2") != std::string::npos && r.Step == 1.0 && r.GridDegree == 3)
        m2[static_cast<int>(r.Level)] = { static_cast<double>(r.Ops), r.Seconds };
    }
    for (const auto& kv : m1)
    {
      if (m2.count(kv.first) && m2[kv.first].first > 0)
      {
        measured.push_back({ static_cast<double>(kv.first), kv.second.first / m2[kv.first].first });
        measuredT.push_back({ static_cast<double>(kv.first), kv.second.second / m2[kv.first].second });
      }
    }
    ops.push_back({ "measured node updates M1/M2, M = " + std::to_string(M) + ", N = " + std::to_string(N), measured });
    ops.push_back({ "measured frame time M1/M2", measuredT });
    WritePlot(o.Output + "/ops.png", "Method 1 / Method 2 operations per level (paper Figure 4)", "level j",
      "Op1 / Op2", ops, false, false, true);
  }
  std::printf("wrote %s/bench.csv, %s/bench.md%s\n", o.Output.c_str(), o.Output.c_str(),
    HaveDisplay() ? ", pareto.png, ops.png" : "");
  return 0;
}
} // namespace wsplatcli
