// SPDX-License-Identifier: BSD-3-Clause
// wsplat demo (README command 1): the MNI template shipped with the repository (or the built-in
// blob phantom) at levels 0-3, parallel and cone beam, as one figure (levels.png: the levels side
// by side with their frame time and error, and the time-against-error curve) and a table. No
// display is needed: the figure is composed in memory, its text set by VTK's FreeType tools.
#include "wsplatCommands.h"

#include "vtkFreeTypeTools.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStdString.h"
#include "vtkTextProperty.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatCommon.h"
#include "wsplatRenderer.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace
{
/// The MNI template: beside wsplat in ../share/WaveletSplat/data (build and install trees), else
/// in Testing/Data of the working folder; empty when neither has it.
std::string DemoVolume()
{
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string name = "mni152_t1_1mm.nii.gz";
  std::vector<std::filesystem::path> places;
  if (!ec)
  {
    places.push_back(exe.parent_path() / "../share/WaveletSplat/data" / name);
  }
  places.push_back(std::filesystem::path("Testing/Data") / name); // also when /proc/self/exe is unreadable
  for (const std::filesystem::path& p : places)
  {
    std::error_code missing;
    if (std::filesystem::exists(p, missing))
    {
      return p.string();
    }
  }
  return std::string();
}

/// An RGB canvas: white, pixel (x, y) with y downwards.
struct Canvas
{
  int Width, Height;
  std::vector<unsigned char> Pixels;
  Canvas(int w, int h)
    : Width(w)
    , Height(h)
    , Pixels(static_cast<std::size_t>(w) * h * 3, 255)
  {
  }
  void Put(int x, int y, const unsigned char rgb[3], double alpha = 1.0)
  {
    if (x < 0 || y < 0 || x >= this->Width || y >= this->Height)
      return;
    unsigned char* p = &this->Pixels[(static_cast<std::size_t>(y) * this->Width + x) * 3];
    for (int c = 0; c < 3; ++c)
      p[c] = static_cast<unsigned char>(std::lround((1 - alpha) * p[c] + alpha * rgb[c]));
  }
  void Dot(double x, double y, double radius, const unsigned char rgb[3])
  {
    for (int j = static_cast<int>(y - radius) - 1; j <= static_cast<int>(y + radius) + 1; ++j)
      for (int i = static_cast<int>(x - radius) - 1; i <= static_cast<int>(x + radius) + 1; ++i)
        if ((i - x) * (i - x) + (j - y) * (j - y) <= radius * radius)
          this->Put(i, j, rgb);
  }
  void Line(double x0, double y0, double x1, double y1, const unsigned char rgb[3], double width = 1.5)
  {
    const int steps = 1 + static_cast<int>(2 * std::max(std::fabs(x1 - x0), std::fabs(y1 - y0)));
    for (int s = 0; s <= steps; ++s)
    {
      const double t = static_cast<double>(s) / steps;
      this->Dot(x0 + t * (x1 - x0), y0 + t * (y1 - y0), 0.5 * width, rgb);
    }
  }
  /// `text` with its top-left corner at (x, y) (centred on x with centre), in `size` points.
  void Text(const std::string& text, int x, int y, int size, const unsigned char rgb[3], bool centre = false)
  {
    vtkNew<vtkTextProperty> tp;
    tp->SetFontSize(size);
    tp->SetFontFamilyToArial();
    tp->SetColor(rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0);
    vtkNew<vtkImageData> img;
    int dims[2] = { 0, 0 };
    if (!vtkFreeTypeTools::GetInstance()->RenderString(tp, vtkStdString(text), 72, img, dims) || dims[0] <= 0)
      return;
    int e[6];
    img->GetExtent(e);
    const int w = e[1] - e[0] + 1;
    const int x0 = centre ? x - dims[0] / 2 : x;
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        // The text image's rows run upwards.
        const unsigned char* p = static_cast<unsigned char*>(img->GetScalarPointer(e[0] + i, e[2] + dims[1] - 1 - j, 0));
        if (p && i < w && p[3] > 0)
          this->Put(x0 + i, y + j, p, p[3] / 255.0);
      }
  }
  /// A gray panel of the image `v` (w x h, row 0 at the bottom) scaled by 1 / top, reduced by `shrink`.
  void Panel(const std::vector<float>& v, int w, int h, double top, int shrink, int x0, int y0)
  {
    for (int j = 0; j < h / shrink; ++j)
      for (int i = 0; i < w / shrink; ++i)
      {
        double s = 0;
        for (int b = 0; b < shrink; ++b)
          for (int a = 0; a < shrink; ++a)
            s += v[static_cast<std::size_t>(j * shrink + b) * w + i * shrink + a];
        const double g = std::min(1.0, std::max(0.0, s / (shrink * shrink) / top));
        const unsigned char rgb[3] = { static_cast<unsigned char>(std::lround(255 * g)),
          static_cast<unsigned char>(std::lround(255 * g)), static_cast<unsigned char>(std::lround(255 * g)) };
        this->Put(x0 + i, y0 + h / shrink - 1 - j, rgb);
      }
  }
  void Write(const std::string& path) const
  {
    vtkNew<vtkImageData> img;
    img->SetDimensions(this->Width, this->Height, 1);
    img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
    unsigned char* out = static_cast<unsigned char*>(img->GetScalarPointer());
    for (int y = 0; y < this->Height; ++y) // PNG rows from the image's top: VTK's row 0 is the bottom
      std::copy_n(&this->Pixels[static_cast<std::size_t>(this->Height - 1 - y) * this->Width * 3], this->Width * 3,
        out + static_cast<std::size_t>(y) * this->Width * 3);
    vtkNew<vtkPNGWriter> w;
    w->SetFileName(path.c_str());
    w->SetInputData(img);
    w->Write();
    if (w->GetErrorCode() != 0)
      Fail("wsplat demo: cannot write " + path);
  }
};

/// `v` as "%.3e" (table cells); "" for a negative (unknown) value.
std::string Sci(double v)
{
  if (v < 0)
    return std::string();
  char s[32];
  std::snprintf(s, sizeof(s), "%.3e", v);
  return s;
}

struct DemoRow
{
  std::string Camera;
  wsplat::SplatMethod Method = wsplat::SplatMethod::LeastSquares;
  int Level = 0;
  double Step = 1.0;
  wsplat::RenderResult Result;
  double Seconds = 0, Error = -1, Predicted = 0, Truncation = 0;
};

/// The figure: per camera a row of the levels' panels with time and error under each, and the
/// time-against-error curve of both cameras beside them.
void WriteFigure(const std::string& path, const std::string& title, const std::string& errorName,
  const std::vector<DemoRow>& rows, const std::vector<std::string>& cameras, int levels, int N)
{
  const int shrink = N >= 512 ? 2 : 1, panel = N / shrink, caption = 44, top = 50, pad = 12;
  const int plot = std::max(380, 2 * panel), W = pad + levels * (panel + pad) + plot + 4 * pad;
  const int H = top + static_cast<int>(cameras.size()) * (panel + caption + pad) + pad;
  Canvas cv(W, H);
  const unsigned char black[3] = { 0, 0, 0 }, gray[3] = { 90, 90, 90 }, light[3] = { 215, 215, 215 };
  const unsigned char colours[2][3] = { { 200, 30, 30 }, { 30, 110, 200 } };
  cv.Text(title, pad, 12, 20, black);
  for (std::size_t c = 0; c < cameras.size(); ++c)
  {
    const int y0 = top + static_cast<int>(c) * (panel + caption + pad);
    double peak = 0; // one gray scale per camera: level 0's brightest pixel
    for (const DemoRow& r : rows)
      if (r.Camera == cameras[c] && r.Level == 0 && r.Step == 1.0)
        peak = *std::max_element(r.Result.Image.begin(), r.Result.Image.end());
    for (const DemoRow& r : rows)
    {
      if (r.Camera != cameras[c] || r.Step != 1.0 || r.Level >= levels)
        continue;
      const int x0 = pad + r.Level * (panel + pad);
      cv.Panel(r.Result.Image, r.Result.Width, r.Result.Height, peak > 0 ? peak : 1.0, shrink, x0, y0);
      char line[160];
      std::snprintf(line, sizeof(line), "%s, level %d", cameras[c].c_str(), r.Level);
      cv.Text(line, x0 + panel / 2, y0 + panel + 4, 14, black, true);
      std::snprintf(line, sizeof(line), "%.3f s, error %.1e", r.Seconds, r.Error);
      cv.Text(line, x0 + panel / 2, y0 + panel + 22, 14, gray, true);
    }
  }
  // The curve: frame time (log) against error (log), one series per camera, points named by level.
  const int px0 = pad + levels * (panel + pad) + 3 * pad + 30, py0 = top + 10, pw = plot - 40,
            ph = H - top - 70;
  double tlo = 1e30, thi = 0, elo = 1e30, ehi = 0;
  for (const DemoRow& r : rows)
    if (r.Step == 1.0 && r.Error > 0 && r.Seconds > 0)
    {
      tlo = std::min(tlo, r.Seconds), thi = std::max(thi, r.Seconds);
      elo = std::min(elo, r.Error), ehi = std::max(ehi, r.Error);
    }
  if (!(thi > 0 && ehi > 0))
  {
    cv.Write(path);
    return;
  }
  const double lt0 = std::floor(std::log10(tlo)), lt1 = std::max(lt0 + 1, std::ceil(std::log10(thi)));
  const double le0 = std::floor(std::log10(elo)), le1 = std::max(le0 + 1, std::ceil(std::log10(ehi)));
  auto X = [&](double t) { return px0 + pw * (std::log10(t) - lt0) / (lt1 - lt0); };
  auto Y = [&](double e) { return py0 + ph - ph * (std::log10(e) - le0) / (le1 - le0); };
  for (double d = lt0; d <= lt1 + 1e-9; ++d)
  {
    cv.Line(X(std::pow(10, d)), py0, X(std::pow(10, d)), py0 + ph, light, 1);
    char s[32];
    std::snprintf(s, sizeof(s), "%g s", std::pow(10, d));
    cv.Text(s, static_cast<int>(X(std::pow(10, d))), py0 + ph + 6, 12, gray, true);
  }
  for (double d = le0; d <= le1 + 1e-9; ++d)
  {
    cv.Line(px0, Y(std::pow(10, d)), px0 + pw, Y(std::pow(10, d)), light, 1);
    char s[32];
    std::snprintf(s, sizeof(s), "1e%d", static_cast<int>(d));
    cv.Text(s, px0 - 36, static_cast<int>(Y(std::pow(10, d))) - 7, 12, gray);
  }
  cv.Line(px0, py0 + ph, px0 + pw, py0 + ph, black, 1.5);
  cv.Line(px0, py0, px0, py0 + ph, black, 1.5);
  cv.Text("frame time (s)", px0 + pw / 2, py0 + ph + 24, 14, black, true);
  cv.Text(errorName, px0 + 6, py0 - 2, 13, black);
  for (std::size_t c = 0; c < cameras.size() && c < 2; ++c)
  {
    double lx = -1, ly = -1;
    for (const DemoRow& r : rows)
    {
      if (r.Camera != cameras[c] || r.Step != 1.0 || r.Error <= 0)
        continue;
      const double x = X(r.Seconds), y = Y(r.Error);
      if (lx >= 0)
        cv.Line(lx, ly, x, y, colours[c], 2);
      cv.Dot(x, y, 4.5, colours[c]);
      cv.Text(std::to_string(r.Level), static_cast<int>(x) + 7, static_cast<int>(y) - 16, 12, colours[c]);
      lx = x, ly = y;
    }
    cv.Text(cameras[c], px0 + pw - 110, py0 + 10 + 18 * static_cast<int>(c), 14, colours[c]);
  }
  cv.Write(path);
}
/// table.md and table.csv (also printed), and the parallel camera's level_<j>.png.
void WriteTable(const std::string& dir, const std::vector<DemoRow>& rows, bool closedForm, const std::string& errorName,
  const wsplat::Screen& parallel)
{
  std::ofstream md(dir + "/table.md"), csv(dir + "/table.csv");
  csv << "method,level,h,grid_degree,splats,tables_s,splat_s,filters_s,frame_s,predicted_error,splat_error,"
         "truncation_error,error_vs_closed_form,camera,error,reference\n";
  md << "| camera | method | level | h | n_g | splats | frame (s) | tables (s) | splat (s) | filters (s) | predicted error | "
        "splat error eq. (10) | truncation error | "
     << errorName << " |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::printf("%-9s %-6s %5s %5s %4s %9s %9s %10s %10s\n", "camera", "method", "level", "h", "n_g", "splats", "frame_s",
    "predicted", "error");
  for (const DemoRow& row : rows)
  {
    const wsplat::RenderResult& r = row.Result;
    const char* m = row.Method == wsplat::SplatMethod::LeastSquares ? "lsq" : "full";
    const bool reference = !closedForm && row.Level == 0 && row.Step == 0.5;
    std::printf("%-9s %-6s %5d %5.2f %4d %9zu %9.4f %10.3e %10s\n", row.Camera.c_str(), m, row.Level, row.Step,
      r.GridDegree, r.Splats, row.Seconds, row.Predicted,
      reference ? "reference" : Sci(row.Error).c_str());
    csv << m << "," << row.Level << "," << row.Step << "," << r.GridDegree << "," << r.Splats << "," << r.TablesSeconds
        << "," << r.SplatSeconds << "," << r.FiltersSeconds << "," << row.Seconds << "," << row.Predicted << ","
        << r.PredictedError << "," << row.Truncation << "," << (closedForm ? Sci(row.Error) : "") << ","
        << row.Camera << "," << (reference ? "" : Sci(row.Error)) << ","
        << (closedForm ? "closed form" : "level 0 h 0.5") << "\n";
    char line[512];
    std::snprintf(line, sizeof(line), "| %s | %s | %d | %.2f | %d | %zu | %.4f | %.4f | %.4f | %.4f | %.2e | %.2e | %.2e | %s |\n",
      row.Camera.c_str(), m, row.Level, row.Step, r.GridDegree, r.Splats, row.Seconds, r.TablesSeconds, r.SplatSeconds,
      r.FiltersSeconds, row.Predicted, r.PredictedError, row.Truncation,
      reference ? "(reference)" : Sci(row.Error).c_str());
    md << line;
    if (row.Camera == "parallel" && row.Step == 1.0 && row.Method == wsplat::SplatMethod::LeastSquares)
    {
      WriteImage(dir + "/level_" + std::to_string(row.Level) + ".png", r.Image, r.Width, r.Height, parallel.Pixel,
        parallel.Pixel);
    }
  }
  md << "\nNext: README.md \"Swapping the mapper into an existing pipeline\" (VTK pipelines and Python), \"The "
        "command line\" (DRRs: docs/drr.md), \"In ParaView: the WaveletSplat plugin\".\n";
}

} // namespace

int CmdDemo(int argc, char** argv)
{
  CommandLine c("demo", "wsplat demo [--output DIR] [--input FILE] [--size M] [--screen N]",
    "Renders the MNI template shipped with WaveletSplat (or, with --size or without it, the built-in\n"
    "Gaussian-blob phantom M^3; or --input FILE) at levels 0-3 on an N x N screen, parallel and cone\n"
    "beam, and writes DIR/levels.png (the levels side by side, frame time and error under each, and\n"
    "the time-against-error curve), DIR/level_<j>.png (parallel) and a table (DIR/table.md,\n"
    "DIR/table.csv, also printed). The error is against the closed-form X-ray for the phantom, and\n"
    "against level 0 at h 1/2 (the most accurate frame) for a volume without a closed form.\n");
  c.Value("--output", "DIR", "output directory (default wsplat-demo)")
    .Value("--input", "FILE", "a volume (default: the MNI template; the phantom when it is not found)")
    .Value("--size", "M", "the phantom's size (default 128): renders the phantom")
    .Value("--screen", "N", "screen size (default 512)");
  if (!c.Parse(argc, argv, 2))
  {
    return 0;
  }
  const std::string dir = c.Get("--output", "wsplat-demo");
  const int M = c.Int("--size", 128);
  const int N = c.Int("--screen", 512);
  if (M < 8 || M > 1024 || N < 8 || N > 8192)
  {
    Fail("wsplat demo: --size must be in [8, 1024] and --screen in [8, 8192]", 2);
  }
  std::string input = c.Get("--input", "");
  if (input.empty())
  {
    input = c.Has("--size") ? std::string() : DemoVolume();
    if (input.empty())
    {
      input = "phantom:blobs:" + std::to_string(M);
    }
  }
  const bool closedForm = HasClosedForm(input);
  MakeDirs(dir);
  std::cout << "WaveletSplat demo: " << input << " -> " << N << "^2, " << vtkSMPTools::GetEstimatedNumberOfThreads()
            << " threads\n";
  auto img = Load(input);
  const int levels = 4;
  PyramidData p = BuildPyramid(img, 3, levels, true, false, input);
  const int built = std::min(levels, p.Filter->GetNumberOfOutputLevels());
  wsplat::LevelView v0;
  wsplat::VolumeGeometry geom;
  wsplat::LevelFromImage(p.Filter->GetLevelImage(0), v0, geom);
  // The phantom from an oblique view; a head nearly from its side (rays about +x, up +z: the profile).
  const wsplat::ScreenFrame frame = closedForm ? wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 })
                                               : wsplat::FrameFromDirectionUp({ 1, 0.3, 0.15 }, { 0, 0, 1 });
  const wsplat::Screen parallel = wsplat::SplatRenderer::FitScreen(geom, v0.Size, frame, N, N);
  double width = 0;
  for (int a = 0; a < 3; ++a)
  {
    width = std::max(width, geom.Spacing[a] * (v0.Size[a] - 1.0));
  }
  const wsplat::Screen cone = wsplat::SplatRenderer::ConeBeam(parallel, 2.0 * width, 30.0);
  std::printf("pyramid: %d levels in %.3f s\n", p.Filter->GetNumberOfOutputLevels(), p.Seconds);

  std::vector<DemoRow> rows;
  const std::vector<std::string> cameras = { "parallel", "cone beam" };
  for (const std::string& cam : cameras)
  {
    for (int j = 0; j < built; ++j)
    {
      rows.push_back({ cam, wsplat::SplatMethod::LeastSquares, j, 1.0 });
    }
    rows.push_back({ cam, wsplat::SplatMethod::LeastSquares, 0, 0.5 });
  }
  if (closedForm)
  {
    rows.push_back({ "parallel", wsplat::SplatMethod::FullResolution, 0, 1.0 });
  }
  wsplat::SplatRenderer renderer;
  for (DemoRow& row : rows)
  {
    wsplat::LevelView v;
    wsplat::VolumeGeometry g;
    wsplat::LevelFromImage(p.Filter->GetLevelImage(row.Level), v, g);
    wsplat::RenderOptions opt;
    opt.Method = row.Method;
    opt.Step = row.Step;
    opt.Parallel = wsplat::SMPParallelFor();
    const wsplat::Screen& screen = row.Camera == "parallel" ? parallel : cone;
    row.Result = renderer.Render(v, row.Level, geom, screen, opt);
    row.Seconds = row.Result.TablesSeconds + row.Result.SplatSeconds + row.Result.FiltersSeconds;
    row.Truncation = p.Filter->GetTruncationError(row.Level);
    const bool lsq = row.Method == wsplat::SplatMethod::LeastSquares;
    row.Predicted = lsq ? p.Filter->PredictError(row.Level, row.Result.PredictedError) : row.Truncation;
    if (closedForm)
    {
      row.Error = ReferenceError(input, row.Result.Image, screen);
    }
  }
  if (!closedForm)
  {
    // The relative L2 error against each camera's level 0 at h 1/2.
    for (DemoRow& row : rows)
    {
      for (const DemoRow& ref : rows)
      {
        if (ref.Camera == row.Camera && ref.Level == 0 && ref.Step == 0.5 && &ref != &row)
        {
          double num = 0, den = 0;
          for (std::size_t i = 0; i < ref.Result.Image.size(); ++i)
          {
            const double d = static_cast<double>(row.Result.Image[i]) - ref.Result.Image[i];
            num += d * d;
            den += static_cast<double>(ref.Result.Image[i]) * ref.Result.Image[i];
          }
          row.Error = den > 0 ? std::sqrt(num / den) : -1.0;
        }
      }
    }
  }
  const std::string errorName = closedForm ? "error vs closed form" : "error vs level 0, h 1/2";
  WriteTable(dir, rows, closedForm, errorName, parallel);
  const std::string file = std::filesystem::path(input).filename().string();
  const std::string name = closedForm                           ? "the Gaussian-blob phantom"
    : file.rfind("mni152", 0) == 0 && input == DemoVolume() ? "the MNI152 T1 template"
                                                            : file;
  WriteFigure(dir + "/levels.png",
    "WaveletSplat: " + name + ", levels 0-" + std::to_string(built - 1) + " (" + std::to_string(N) + "^2)", errorName,
    rows, cameras, built, N);
  std::cout << "wrote " << dir << "/levels.png, " << dir << "/level_<j>.png, " << dir << "/table.md, " << dir
            << "/table.csv\n"
            << "next: README.md \"Swapping the mapper into an existing pipeline\" (VTK pipelines and Python), \"The "
               "command line\" (DRRs: docs/drr.md), \"In ParaView: the WaveletSplat plugin\"\n";
  return 0;
}
} // namespace wsplatcli
