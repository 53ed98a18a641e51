// SPDX-License-Identifier: BSD-3-Clause
// wsplat view (the mapper in an interactive window) and wsplat figure2 (eq. (10) as a plot).
#include "wsplatCommands.h"
#include "wsplatMath.h"

#include "vtkAxis.h"
#include "vtkCamera.h"
#include "vtkChartXY.h"
#include "vtkContextScene.h"
#include "vtkContextView.h"
#include "vtkFloatArray.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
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
#include "vtkWaveletSplatVolumeMapper.h"
#include "vtkWindowToImageFilter.h"

#include "wsplatCommon.h"
#include "wsplatApproximationError.h"
#include "wsplatSplat.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

namespace wsplatcli
{
int CmdView(int argc, char** argv)
{
  CommandLine a("view",
    "wsplat view INPUT [--size N] [--degree n] [--level J] [--error-budget E] [--interactive-error-budget E]\n"
    "                   [--snapshot OUT.png]",
    "Opens a window with a trackball camera. While you drag, the mapper renders a coarse level that\n"
    "fits the interactive frame time; when you let go it renders the requested quality (--level,\n"
    "default 0). The text line shows level, frame time and predicted error. Press q to quit.\n");
  a.Value("--size", "N", "window size in pixels (default 600)")
    .Value("--degree", "n", "volume spline degree 1, 3 (default) or 5")
    .Value("--level", "J", "level of the still frames (default 0)")
    .Value("--error-budget", "E",
      "still frames: the cheapest level and grid step h whose modelled error\n"
      "meets E (the mapper's ErrorBudget; default 0: --level)")
    .Value("--interactive-error-budget", "E",
      "frames while dragging: the same with budget E (InteractiveErrorBudget;\n"
      "default 0: the coarsest level that fits the frame time)")
    .Value("--snapshot", "OUT.png",
      "render one interactive and one still frame offscreen, write the still one\n"
      "and exit (a VTK error exits 1)");
  if (!a.Parse(argc, argv, 2))
  {
    return 0;
  }
  if (a.Positional().size() != 1)
  {
    Fail("wsplat view: exactly one INPUT is needed", 2);
  }
  const int N = a.Int("--size", 600);
  const int degree = a.Int("--degree", 3);
  const int level = a.Int("--level", 0);
  const double budget = a.Double("--error-budget", 0), interactiveBudget = a.Double("--interactive-error-budget", 0);
  if (!(budget >= 0 && budget < 1) || !(interactiveBudget >= 0 && interactiveBudget < 1))
  {
    Fail("wsplat view: --error-budget and --interactive-error-budget must be in [0, 1)", 2);
  }
  if (N < 16 || N > 8192 || (degree != 1 && degree != 3 && degree != 5) || level < 0)
  {
    Fail("wsplat view: --size in [16, 8192], --degree 1, 3 or 5, --level >= 0", 2);
  }
  RequireDisplay("wsplat view");
  auto img = Load(a.Positional()[0]);
  vtkNew<vtkWaveletSplatVolumeMapper> mapper;
  vtkNew<ErrorObserver> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  mapper->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  mapper->SetInputData(img);
  mapper->SetSplineDegree(degree);
  mapper->SetRequestedLevel(level);
  mapper->SetErrorBudget(budget);
  mapper->SetInteractiveErrorBudget(interactiveBudget);
  if (mapper->GetNumberOfLevels() == 0 || errors->Failed)
  {
    Fail(errors->Failed ? errors->Message : std::string("cannot build the pyramid of ") + a.Positional()[0]);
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
      std::snprintf(line, sizeof(line), "%s  level %d  h %g  %.1f ms  predicted error %.2e",
        this->Mapper->GetLastInteractive() ? "interactive" : "still", this->Mapper->GetLastLevel(),
        this->Mapper->GetLastStep(),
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
    std::cout << "interactive: level " << mapper->GetLastLevel() << ", h " << mapper->GetLastStep() << ", "
              << mapper->GetLastFrameSeconds()
              << " s, predicted error " << mapper->GetLastPredictedError() << "\n";
    win->SetDesiredUpdateRate(0.0001);
    win->Render();
    win->Render(); // the status line of the still frame
    std::cout << "still: level " << mapper->GetLastLevel() << ", h " << mapper->GetLastStep() << ", "
              << mapper->GetLastFrameSeconds()
              << " s, predicted error " << mapper->GetLastPredictedError() << "\n";
    // The camera, in the geometry of `wsplat render` (a parallel view of the window's size).
    vtkCamera* cam = ren->GetActiveCamera();
    const double* dop = cam->GetDirectionOfProjection();
    const double* up = cam->GetViewUp();
    std::printf("camera: direction %.17g,%.17g,%.17g up %.17g,%.17g,%.17g pixel %.17g\n", dop[0], dop[1], dop[2],
      up[0], up[1], up[2], 2 * cam->GetParallelScale() / N);
    vtkNew<vtkWindowToImageFilter> grab;
    grab->SetInput(win);
    grab->Update();
    vtkNew<vtkPNGWriter> w;
    w->SetFileName(a.Get("--snapshot").c_str());
    w->SetInputConnection(grab->GetOutputPort());
    w->Write();
    if (w->GetErrorCode() != 0)
    {
      Fail("cannot write '" + a.Get("--snapshot") + "'");
    }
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

int CmdFigure2(int argc, char** argv)
{
  CommandLine a("figure2", "wsplat figure2 --output fig.png [--alpha A --beta B] [--csv fig.csv]",
    "Plots eq. (10) against the grid step h in [0.2, 1.5] for grid degrees 0, 1, 3, 5: the 1D cubic\n"
    "B-spline (solid); with angles, also the shortest and longest 1D cuts of the 2D splat at that view\n"
    "(dashed), as in the paper's Figure 2. Needs an X display (run under xvfb-run on a server).\n");
  a.Value("--output", "fig.png", "the plot (PNG, 800 x 560)")
    .Value("--alpha", "A", "Euler angle alpha (radians; with --beta)")
    .Value("--beta", "B", "Euler angle beta (radians; with --alpha)")
    .Value("--csv", "FILE", "also write the plotted values (h, then one column per curve, in %)");
  if (!a.Parse(argc, argv, 2))
  {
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
  const double alpha = a.Double("--alpha", 0.0);
  const double beta = a.Double("--beta", 0.0);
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
      const double g = k * wsplat::Pi / 36;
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
  if (a.Has("--csv"))
  {
    std::ofstream csv(a.Get("--csv"));
    for (vtkIdType c = 0; c < table->GetNumberOfColumns(); ++c)
      csv << (c ? "," : "") << table->GetColumnName(c);
    csv << "\n";
    csv.precision(10);
    for (vtkIdType r = 0; r < table->GetNumberOfRows(); ++r)
    {
      for (vtkIdType c = 0; c < table->GetNumberOfColumns(); ++c)
        csv << (c ? "," : "") << table->GetValue(r, c).ToDouble();
      csv << "\n";
    }
    if (!csv)
    {
      Fail("cannot write '" + a.Get("--csv") + "'");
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
} // namespace wsplatcli
