// SPDX-License-Identifier: BSD-3-Clause
// Regression-image tests of vtkWaveletSplatVolumeMapper in a scene, plus numeric checks of its
// float projection against the closed-form X-ray of Gaussian blobs and against the splat engine
// that the wsplat CLI uses.
//
// Usage: TestWaveletSplatMapper <scene> -V baseline.png -T tempdir
// scenes (one ctest entry each, Mapper.<scene>): still, interactive, budget, transformed,
// perspective, window_center, camera_inside, actor (this file); preclassify, clipped,
// pyramid_input, hounsfield, blocks (TestWaveletSplatMapperInput.cxx).
#include "TestWaveletSplatMapperScene.h"

namespace wsplat
{
namespace test
{
void MapperScene::Still()
{
  // The pyramid's own steps, strictly between 0 and 1 (the pipeline alone reports 0 and 1).
  int steps = 0;
  vtkNew<vtkCallbackCommand> progress;
  progress->SetClientData(&steps);
  progress->SetCallback([](vtkObject* caller, unsigned long, void* n, void*) {
    const double p = static_cast<vtkAlgorithm*>(caller)->GetProgress();
    *static_cast<int*>(n) += p > 0.0 && p < 1.0 ? 1 : 0;
  });
  mapper->AddObserver(vtkCommand::ProgressEvent, progress);
  win->Render();
  Check(steps >= 1 && mapper->GetProgress() == 1.0, "the first frame reports the pyramid's progress");
  Check(mapper->GetLastLevel() == 0 && !mapper->GetLastInteractive(), "still render uses level 0");
  const double err = ProjectionError(mapper, cam, blobRef);
  std::printf("relative L2 error vs closed form: %.3e\n", err);
  Check(err < 1e-4, "projection matches the closed-form X-ray (< 1e-4)");
  // Same image as the engine the CLI uses, for the same view.
  const auto r = EngineView(mapper, M, wsplat::RenderOptions());
  const float* pm = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double maxd = 0, maxv = 0;
  for (std::size_t i = 0; i < r.Image.size(); ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(pm[i]) - r.Image[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(r.Image[i])));
  }
  std::printf("mapper vs engine: max abs difference %.3e (max %.3e)\n", maxd, maxv);
  Check(maxd <= 1e-6 * maxv, "mapper and engine (CLI path) give the same image");
  std::printf("predicted error %.3e\n", mapper->GetLastPredictedError());
  Check(mapper->GetLastPredictedError() > 0 && mapper->GetLastPredictedError() < 1e-3,
    "predicted error is reported and small for level 0");
  Check(!mapper->GetLastFrameReused(), "first frame is splatted");
  win->Render();
  Check(mapper->GetLastFrameReused(), "an unchanged scene is not splatted again");
  cam->Azimuth(0.5);
  win->Render();
  Check(!mapper->GetLastFrameReused(), "a camera change splats again");
  cam->Azimuth(-0.5);
  win->Render();
}

void MapperScene::Interactive()
{
  // A fixed cost model (1e-8 s per coefficient, nothing per frame), so that the level follows from
  // the scene and not from this machine's speed: at 1000 frames/s the first level of at most
  // 1e5 coefficients.
  mapper->FixedCostModelOn();
  mapper->SetCostModel(1e-8, 0.0);
  win->SetDesiredUpdateRate(1000.0); // an interactor sets this while the user drags
  win->Render();
  win->Render();
  int expected = -1;
  for (int j = 0; j < mapper->GetNumberOfLevels() && expected < 0; ++j)
  {
    int n[3];
    mapper->GetPyramidFilter()->GetLevelImage(j)->GetDimensions(n);
    if (1e-8 * n[0] * n[1] * n[2] <= 1e-3)
      expected = j;
  }
  std::printf("interactive level %d, expected %d\n", mapper->GetLastLevel(), expected);
  Check(mapper->GetLastInteractive(), "desired update rate above the interactive rate");
  Check(expected > 0 && mapper->GetLastLevel() == expected,
    "interactive render picks the finest level whose modelled cost fits the frame time");
  int d[3];
  mapper->GetPyramidFilter()->GetLevelImage(mapper->GetLastLevel())->GetDimensions(d);
  Check(std::max({ d[0], d[1], d[2] }) >= 8, "interactive level keeps at least 8 coefficients per axis");
  std::printf("interactive level %d, predicted error %.3e, %.4f s\n", mapper->GetLastLevel(),
    mapper->GetLastPredictedError(), mapper->GetLastFrameSeconds());
  win->SetDesiredUpdateRate(0.0001);
  win->Render();
  Check(mapper->GetLastLevel() == 0 && !mapper->GetLastInteractive(), "still render refines to level 0");
  // Without a budget the predicted error of a fixed level is still the error model's e(j, h) (issue
  // 38), within 3x of the error against the closed form (measured 1.15x and 0.93x at levels 1 and
  // 2; the per-level estimate is 5-85x above at level 1). The baseline shows the last, a coarse
  // interactive frame at a fixed level (timing-independent).
  win->SetDesiredUpdateRate(1000.0);
  for (int level : { 1, 2 })
  {
    mapper->SetInteractiveLevel(level);
    win->Render();
    Check(mapper->GetLastLevel() == level && mapper->GetLastInteractive(), "forced interactive level");
    const double measured = ProjectionError(mapper, cam, blobRef);
    std::printf("interactive level %d: predicted error %.3e, against the closed form %.3e (ratio %.2f)\n", level,
      mapper->GetLastPredictedError(), measured, mapper->GetLastPredictedError() / measured);
    Check(mapper->GetLastPredictedError() >= measured / 3 && mapper->GetLastPredictedError() <= 3 * measured,
      "the predicted error of a fixed level is the model's, within 3x of the measured error");
  }
}

void MapperScene::Budget()
{
  // Error budgets: the chosen level and grid step meet each budget against the closed form, a
  // looser budget never picks a finer level, and the interactive budget drives interactive frames.
  int previous = -1, still = -1;
  for (double budget : { 1e-4, 1e-3, 1e-2 })
  {
    mapper->SetErrorBudget(budget);
    win->Render();
    const double err = ProjectionError(mapper, cam, blobRef);
    std::printf("budget %.0e: level %d, h %.3f, error vs closed form %.3e, %.4f s\n", budget, mapper->GetLastLevel(),
      mapper->GetLastStep(), err, mapper->GetLastFrameSeconds());
    Check(err <= budget, "the chosen level and step meet the error budget");
    Check(mapper->GetLastLevel() >= previous, "a looser budget never picks a finer level");
    Check(mapper->GetLastBudgetMet() == 1 && mapper->GetLastPredictedError() <= budget,
      "a met budget is reported met, with the model's predicted error within it");
    previous = still = mapper->GetLastLevel();
  }
  Check(still > 0, "a budget of 1e-2 picks a coarse level");
  // Zoomed out to pixels of 2 voxels (256 pixels over 4 M; the footprint rule alone would draw
  // level 1, whose dropped details alone are 8e-4): the budget still decides, and meets 1e-4
  // against the closed form.
  cam->SetParallelScale(4.0 * M);
  mapper->SetErrorBudget(1e-4);
  win->Render();
  const double zoomed = ProjectionError(mapper, cam, blobRef);
  std::printf("pixels of 2 voxels, budget 1e-4: level %d, h %.3f, error %.3e\n", mapper->GetLastLevel(),
    mapper->GetLastStep(), zoomed);
  Check(zoomed <= 1e-4 && mapper->GetLastBudgetMet() == 1, "zoomed out, the footprint never overrides the budget");
  cam->SetParallelScale(0.5 * M);
  // A budget no configuration meets: the most accurate frame (level 0), one warning, BudgetMet 0.
  vtkNew<CountEvents> warnings;
  mapper->AddObserver(vtkCommand::WarningEvent, warnings);
  mapper->SetErrorBudget(1e-12);
  win->Render();
  win->Render();
  Check(mapper->GetLastBudgetMet() == 0 && mapper->GetLastLevel() == 0 && warnings->Count == 1,
    "an unmeetable budget draws level 0, warns once and reports BudgetMet 0");
  mapper->SetErrorBudget(0.0);
  mapper->SetInteractiveErrorBudget(1e-2);
  win->SetDesiredUpdateRate(1000.0);
  win->Render();
  const double err = ProjectionError(mapper, cam, blobRef);
  std::printf("interactive budget 1e-2: level %d, h %.3f, error %.3e\n", mapper->GetLastLevel(), mapper->GetLastStep(), err);
  Check(mapper->GetLastInteractive() && mapper->GetLastLevel() == still && err <= 1e-2,
    "the interactive budget picks the interactive level and step");
}

void MapperScene::Transformed()
{
  vtkNew<vtkTransform> xf;
  xf->Translate(5, -3, 2);
  xf->RotateWXYZ(35, 0.3, 1, 0.2);
  volume->SetUserTransform(xf);
  cam->SetFocalPoint(c + 5, c - 3, c + 2);
  cam->SetPosition(c + 5, c - 3, c + 2 - 100);
  win->Render();
  vtkMatrix4x4* mat = volume->GetMatrix();
  std::vector<wsplat::GaussianBlob> moved = blobs;
  for (auto& b : moved)
  {
    double p[4] = { b.Center.x, b.Center.y, b.Center.z, 1 }, q[4];
    mat->MultiplyPoint(p, q);
    b.Center = glm::dvec3(q[0], q[1], q[2]);
  }
  const double err = ProjectionError(mapper, cam,
    [&](const glm::dvec3& q, const glm::dvec3& t) { return wsplat::BlobProjection(moved, q, t); });
  std::printf("transformed volume: relative L2 error vs closed form %.3e\n", err);
  Check(err < 1e-4, "vtkVolume transform honoured (closed form of the moved blobs)");
}

double MapperScene::PerspectiveRayError()
{
  // Exact perspective reference: the ray from the eye through each pixel centre (VTK's own
  // display-to-world transform of the camera).
  vtkImageData* p = mapper->GetLastProjection();
  int d[3];
  p->GetDimensions(d);
  double pos[3];
  cam->GetPosition(pos);
  const glm::dvec3 eye(pos[0], pos[1], pos[2]);
  double num = 0, den = 0;
  const float* v = static_cast<float*>(p->GetPointData()->GetScalars()->GetVoidPointer(0));
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      ren->SetDisplayPoint(i + 0.5, j + 0.5, 0.5);
      ren->DisplayToWorld();
      const double* w = ren->GetWorldPoint();
      const glm::dvec3 dir = glm::normalize(glm::dvec3(w[0] / w[3], w[1] / w[3], w[2] / w[3]) - eye);
      const double r = wsplat::BlobProjection(blobs, eye, dir);
      num += (v[j * d[0] + i] - r) * (v[j * d[0] + i] - r);
      den += r * r;
    }
  return std::sqrt(num / den);
}

void MapperScene::CameraShapes()
{
  // A 400 x 200 window whose view angle spans its width (UseHorizontalViewAngle): VTK's rays.
  win->SetSize(400, 200);
  cam->ParallelProjectionOff();
  cam->UseHorizontalViewAngleOn();
  cam->SetViewAngle(40);
  const double D = 1.6 * M;
  cam->SetPosition(c + D * 0.48, c - D * 0.36, c - D * 0.8);
  win->Render();
  const double horizontal = PerspectiveRayError();
  std::printf("400 x 200, UseHorizontalViewAngle, 40 deg: relative L2 error vs VTK's rays %.3e\n", horizontal);
  Check(horizontal < 1e-4, "UseHorizontalViewAngle: the cone beam of the window's width, within 1e-4");
  cam->UseHorizontalViewAngleOff();
  win->Render();
  const double vertical = PerspectiveRayError();
  std::printf("400 x 200, vertical view angle: %.3e\n", vertical);
  Check(vertical < 1e-4, "the vertical view angle of a wide window, within 1e-4");
  // What the screen cannot draw is said once per setting.
  vtkNew<CountEvents> warnings;
  mapper->AddObserver(vtkCommand::WarningEvent, warnings);
  cam->SetViewShear(0.2, 0.0, 1.0);
  win->Render();
  win->Render();
  Check(warnings->Count == 1, "ViewShear: one warning, not one per frame");
  cam->SetViewShear(0.0, 0.0, 1.0);
  cam->UseOffAxisProjectionOn();
  win->Render();
  cam->UseOffAxisProjectionOff();
  Check(warnings->Count == 2, "UseOffAxisProjection: a warning of its own");
  win->Render();
  Check(warnings->Count == 2, "no warning for a camera the screen draws");
  // Blend modes the X-ray does not draw are named once each, and the frame is the line integral
  // (the composite display) whatever the mode.
  const std::vector<double> composite = LastProjectionValues(mapper);
  mapper->SetBlendModeToMaximumIntensity();
  win->Render();
  win->Render();
  Check(warnings->Count == 3, "MaximumIntensity: one warning, not one per frame");
  Check(LastProjectionValues(mapper) == composite, "MaximumIntensity draws the same line integrals");
  mapper->SetBlendModeToMinimumIntensity();
  win->Render();
  mapper->SetBlendModeToIsoSurface();
  win->Render();
  Check(warnings->Count == 5, "MinimumIntensity and IsoSurface: a warning each");
  mapper->SetBlendModeToComposite();
  win->Render();
  mapper->SetBlendModeToMaximumIntensity();
  win->Render();
  mapper->SetBlendModeToComposite();
  Check(warnings->Count == 5, "Composite, the X-ray's own display, is not warned about; a mode is named once");
}

void MapperScene::Perspective()
{
  cam->ParallelProjectionOff();
  cam->SetViewAngle(30);
  // 1.6 volume widths away (issue 18): front and back of the volume magnified 1.5-0.8x.
  const double D = 1.6 * M;
  cam->SetPosition(c + D * 0.48, c - D * 0.36, c - D * 0.8);
  mapper->ExactPerspectiveOff();
  win->Render();
  const double approx = PerspectiveRayError();
  mapper->ExactPerspectiveOn();
  win->Render();
  const double err = PerspectiveRayError();
  std::printf("perspective (30 deg, 1.6 volume widths): relative L2 error vs exact perspective rays %.3e "
              "(ExactPerspective off: %.3e)\n", err, approx);
  Check(err < 2e-4, "the cone-beam X-ray of every pixel's ray, within 2e-4 of the closed form");
  Check(approx > 5e-3, "ExactPerspective off: the parallel approximation, measurably off at this distance");
}

void MapperScene::WindowCenter()
{
  // A window centre (as tiled and magnified screenshots set it) shifts the image: with
  // wc = (0.5, -0.25) on 256^2 the focal point moves 64 pixels left and 32 up, so the projection
  // equals the centred one shifted by (-64, +32) pixels (VTK's convention, checked through
  // vtkRenderer::WorldToDisplay of the focal point).
  win->Render();
  vtkImageData* p0 = mapper->GetLastProjection();
  int d[3];
  p0->GetDimensions(d);
  const float* v0 = static_cast<float*>(p0->GetPointData()->GetScalars()->GetVoidPointer(0));
  const std::vector<float> centred(v0, v0 + d[0] * d[1]);
  cam->SetWindowCenter(0.5, -0.25);
  win->Render();
  ren->SetWorldPoint(c, c, c, 1.0);
  ren->WorldToDisplay();
  const double* fp = ren->GetDisplayPoint();
  std::printf("focal point at display (%.1f, %.1f)\n", fp[0], fp[1]);
  Check(std::fabs(fp[0] - 64) < 1e-6 && std::fabs(fp[1] - 160) < 1e-6, "VTK puts the focal point at (64, 160)");
  const float* v1 = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double maxd = 0, maxv = 0;
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      const int si = i + 64, sj = j - 32; // the centred image's pixel shown at (i, j)
      if (si < 0 || si >= d[0] || sj < 0 || sj >= d[1])
        continue;
      maxd = std::max(maxd, std::fabs(static_cast<double>(v1[j * d[0] + i]) - centred[sj * d[0] + si]));
      maxv = std::max(maxv, std::fabs(static_cast<double>(centred[sj * d[0] + si])));
    }
  std::printf("window centre: max difference to the shifted centred image %.3e of %.3e\n", maxd, maxv);
  Check(maxv > 0 && maxd <= 1e-4 * maxv, "a window centre shifts the image as VTK's camera does");
  cam->SetWindowCenter(0, 0);
}

void MapperScene::CameraInside()
{
  // A perspective camera inside the volume's box: a clear error and no image, not garbage; the
  // frame after the camera moves back out renders again.
  struct Errors : public vtkCommand
  {
    static Errors* New() { return new Errors; }
    void Execute(vtkObject*, unsigned long, void* data) override
    {
      ++this->Count;
      this->Last = data ? static_cast<const char*>(data) : "";
    }
    int Count = 0;
    std::string Last;
  };
  vtkNew<Errors> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  cam->ParallelProjectionOff();
  cam->SetViewAngle(30);
  cam->SetPosition(c + 5 * 0.48, c - 5 * 0.36, c - 5 * 0.8); // 5 voxels from the centre
  win->Render();
  std::printf("error: %s\n", errors->Last.c_str());
  Check(errors->Count == 1 && errors->Last.find("inside the volume") != std::string::npos,
    "a camera inside the volume's box is refused with a clear error");
  // 1.6 volume widths away (issue 18): front and back of the volume magnified 1.5-0.8x.
  const double D = 1.6 * M;
  cam->SetPosition(c + D * 0.48, c - D * 0.36, c - D * 0.8);
  win->Render();
  Check(errors->Count == 1 && mapper->GetLastLevel() == 0 && mapper->GetLastProjection()->GetNumberOfPoints() > 0,
    "the camera moved out renders again");
}

void MapperScene::Actor()
{
  // Opaque geometry: each ray stops at the depth buffer, so an opaque sphere in front of the
  // centre (little of the volume before it) stays visible and one behind it is covered by the
  // X-ray of the volume in front of it. Both
  // spheres are placed over bright parts of the projection; frames of the spheres alone, the
  // volume alone and both are compared at the pixels of the spheres' centres.
  const glm::dvec3 toCamera(0.48, -0.36, -0.8), centre(c);
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp(-toCamera, { 0, 1, 0 });
  // The brightest pixel of the projection, and the one a few pixels beside it, as world points.
  win->Render();
  vtkImageData* proj = mapper->GetLastProjection();
  int d[3];
  proj->GetDimensions(d);
  double sp[3];
  proj->GetSpacing(sp);
  const float* pv = static_cast<float*>(proj->GetPointData()->GetScalars()->GetVoidPointer(0));
  const int peak = static_cast<int>(std::max_element(pv, pv + d[0] * d[1]) - pv);
  const glm::dvec3 onPeak = centre + ((peak % d[0]) - 0.5 * (d[0] - 1)) * sp[0] * f.X +
    ((peak / d[0]) - 0.5 * (d[1] - 1)) * sp[1] * f.Y;
  const glm::dvec3 besidePeak = onPeak + 4.2 * f.X;
  const glm::dvec3 frontCentre = besidePeak + 30.0 * toCamera, backCentre = onPeak - 30.0 * toCamera;
  vtkNew<vtkSphereSource> front, back;
  front->SetCenter(frontCentre.x, frontCentre.y, frontCentre.z);
  back->SetCenter(backCentre.x, backCentre.y, backCentre.z);
  vtkNew<vtkActor> actors[2];
  vtkSphereSource* spheres[2] = { front, back };
  for (int k = 0; k < 2; ++k)
  {
    spheres[k]->SetRadius(2);
    spheres[k]->SetThetaResolution(32);
    spheres[k]->SetPhiResolution(32);
    vtkNew<vtkPolyDataMapper> pm;
    pm->SetInputConnection(spheres[k]->GetOutputPort());
    actors[k]->SetMapper(pm);
    actors[k]->GetProperty()->SetColor(0.2, 0.8, 0.3);
    ren->AddActor(actors[k]);
  }
  // RGB at the display position of a world point, 0-255.
  auto rgbAt = [&](const glm::dvec3& x) {
    ren->SetWorldPoint(x.x, x.y, x.z, 1.0);
    ren->WorldToDisplay();
    double dp[3];
    ren->GetDisplayPoint(dp);
    const int px = static_cast<int>(std::lround(dp[0])), py = static_cast<int>(std::lround(dp[1]));
    unsigned char* rgb = win->GetPixelData(px, py, px, py, 0);
    const glm::dvec3 v(rgb[0], rgb[1], rgb[2]);
    delete[] rgb;
    return v;
  };
  auto frame = [&](bool vol, bool spheresOn) {
    volume->SetVisibility(vol);
    actors[0]->SetVisibility(spheresOn);
    actors[1]->SetVisibility(spheresOn);
    win->Render();
    return std::array<glm::dvec3, 2>{ { rgbAt(frontCentre), rgbAt(backCentre) } };
  };
  const auto onlySpheres = frame(false, true), onlyVolume = frame(true, false), both = frame(true, true);
  const glm::dvec3 background(0.1 * 255, 0.1 * 255, 0.2 * 255);
  auto dist = [](const glm::dvec3& a, const glm::dvec3& b) { return glm::length(a - b); };
  std::printf("front sphere pixel: spheres %.0f %.0f %.0f, volume %.0f %.0f %.0f, both %.0f %.0f %.0f\n",
    onlySpheres[0].x, onlySpheres[0].y, onlySpheres[0].z, onlyVolume[0].x, onlyVolume[0].y, onlyVolume[0].z,
    both[0].x, both[0].y, both[0].z);
  std::printf("back sphere pixel:  spheres %.0f %.0f %.0f, volume %.0f %.0f %.0f, both %.0f %.0f %.0f\n",
    onlySpheres[1].x, onlySpheres[1].y, onlySpheres[1].z, onlyVolume[1].x, onlyVolume[1].y, onlyVolume[1].z,
    both[1].x, both[1].y, both[1].z);
  Check(dist(onlyVolume[0], background) > 40 && dist(onlyVolume[1], background) > 40,
    "both spheres lie over bright parts of the X-ray");
  Check(dist(onlySpheres[0], onlyVolume[0]) > 60 && dist(onlySpheres[1], onlyVolume[1]) > 60,
    "the spheres' colour differs from the volume's there");
  Check(dist(both[0], onlySpheres[0]) <= 3, "an opaque sphere in front of the volume hides it");
  Check(dist(both[1], onlySpheres[1]) >= 0.5 * dist(onlyVolume[1], background),
    "the volume is drawn over an opaque sphere behind its centre");
  Check(mapper->GetLastLevel() == 0, "volume rendered beside opaque actors at level 0");
}
} // namespace test
} // namespace wsplat

int main(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: %s scene -V baseline.png -T tmp\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  using wsplat::test::MapperScene;
  using wsplat::test::failures;
  const std::pair<const char*, void (MapperScene::*)()> scenes[] = {
    { "still", &MapperScene::Still },
    { "interactive", &MapperScene::Interactive },
    { "budget", &MapperScene::Budget },
    { "transformed", &MapperScene::Transformed },
    { "perspective", &MapperScene::Perspective },
    { "camera_shapes", &MapperScene::CameraShapes },
    { "window_center", &MapperScene::WindowCenter },
    { "camera_inside", &MapperScene::CameraInside },
    { "preclassify", &MapperScene::Preclassify },
    { "clipped", &MapperScene::Clipped },
    { "pyramid_input", &MapperScene::PyramidInput },
    { "hounsfield", &MapperScene::Hounsfield },
    { "blocks", &MapperScene::Blocks },
    { "actor", &MapperScene::Actor }
  };
  const auto* scene = std::find_if(std::begin(scenes), std::end(scenes), [&](const auto& s) { return name == s.first; });
  if (scene == std::end(scenes))
  {
    std::fprintf(stderr, "unknown scene %s\n", name.c_str());
    return 2;
  }
  MapperScene s;
  (s.*(scene->second))();

  vtkNew<vtkTesting> testing;
  for (int i = 2; i < argc; ++i)
  {
    testing->AddArgument(argv[i]);
  }
  int result = vtkTesting::PASSED;
  if (testing->IsValidImageSpecified())
  {
    testing->SetRenderWindow(s.win);
    result = testing->RegressionTest(10);
    wsplat::test::Check(result == vtkTesting::PASSED, "regression image matches " + std::string(testing->GetValidImageFileName()));
  }
  std::printf("%d passed, %d failed\n", failures == 0 ? 1 : 0, failures);
  return failures == 0 ? 0 : 1;
}
