// SPDX-License-Identifier: BSD-3-Clause
// Regression-image tests of vtkWaveletSplatVolumeMapper in a scene, plus numeric checks of its
// float projection against the closed-form X-ray of Gaussian blobs and against the splat engine
// that the wsplat CLI uses.
//
// Usage: TestWaveletSplatMapper <scene> -V baseline.png -T tempdir
// scenes (one ctest entry each, Mapper.<scene>): still, interactive, budget, transformed,
// perspective, window_center, camera_inside, preclassify, clipped, pyramid_input, blocks, actor
#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkCommand.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"
#include "vtkTesting.h"
#include "vtkTransform.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLMultiBlockDataReader.h"
#include "vtkXMLMultiBlockDataWriter.h"
#include <vtksys/SystemTools.hxx>

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatSMP.h"
#include "vtkWaveletSplatVolumeMapper.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

namespace
{
int failures = 0;
void Check(bool ok, const std::string& what)
{
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok)
  {
    ++failures;
  }
}

vtkSmartPointer<vtkImageData> Blobs(int M, std::vector<wsplat::GaussianBlob>& blobs)
{
  blobs = wsplat::DefaultBlobs(M);
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(M, M, M);
  img->SetSpacing(1, 1, 1);
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(M) * M * M);
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
        a->SetValue(x + M * (y + static_cast<vtkIdType>(M) * z),
          static_cast<float>(wsplat::BlobValue(blobs, glm::dvec3(x, y, z))));
  img->GetPointData()->SetScalars(a);
  return img;
}

/// The mapper scene's parallel view (camera at -(0.48, -0.36, 0.8) from the centre, 256^2, the
/// volume filling the height) rendered by the engine the CLI uses, with the given options.
wsplat::RenderResult EngineView(vtkWaveletSplatVolumeMapper* mapper, int M, wsplat::RenderOptions o)
{
  wsplat::LevelView v;
  wsplat::VolumeGeometry g;
  wsplat::LevelFromImage(mapper->GetPyramidFilter()->GetLevelImage(0), v, g);
  wsplat::Screen s;
  s.Frame = wsplat::FrameFromDirectionUp({ -0.48, 0.36, 0.8 }, { 0, 1, 0 });
  s.Center = glm::dvec3(0.5 * (M - 1));
  s.Width = s.Height = 256;
  s.Pixel = 2.0 * 0.5 * M / 256;
  wsplat::SplatRenderer engine;
  o.Parallel = wsplat::SMPParallelFor();
  return engine.Render(v, 0, g, s, o);
}

/// Relative L2 error of the mapper's projection against a reference per pixel world position.
/// Counts the events it observes (the mapper's warnings).
struct CountEvents : public vtkCommand
{
  static CountEvents* New() { return new CountEvents; }
  void Execute(vtkObject*, unsigned long, void*) override { ++this->Count; }
  int Count = 0;
};

template <class F>
double ProjectionError(vtkWaveletSplatVolumeMapper* m, vtkCamera* cam, F ref)
{
  vtkImageData* p = m->GetLastProjection();
  int d[3];
  p->GetDimensions(d);
  double sp[3];
  p->GetSpacing(sp);
  double dop[3], up[3], fp[3];
  cam->GetDirectionOfProjection(dop);
  cam->GetViewUp(up);
  cam->GetFocalPoint(fp);
  const wsplat::ScreenFrame f =
    wsplat::FrameFromDirectionUp(glm::dvec3(dop[0], dop[1], dop[2]), glm::dvec3(up[0], up[1], up[2]));
  const float* v = static_cast<float*>(p->GetPointData()->GetScalars()->GetVoidPointer(0));
  double num = 0, den = 0;
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      const glm::dvec3 q = glm::dvec3(fp[0], fp[1], fp[2]) + (i - 0.5 * (d[0] - 1)) * sp[0] * f.X +
        (j - 0.5 * (d[1] - 1)) * sp[1] * f.Y;
      const double r = ref(q, f.Direction);
      const double e = v[j * d[0] + i] - r;
      num += e * e;
      den += r * r;
    }
  return std::sqrt(num / den);
}
/// The copy of a mapper's last projection (float line integrals, row-major).
std::vector<float> LastProjection(vtkWaveletSplatVolumeMapper* m)
{
  vtkImageData* p = m->GetLastProjection();
  const float* v = static_cast<float*>(p->GetPointData()->GetScalars()->GetVoidPointer(0));
  return std::vector<float>(v, v + p->GetNumberOfPoints());
}

/// The volume as B^3 image blocks of one lattice (a vtkPartitionedDataSet, what
/// vtkOpenVDBSparseReader gives): blocks without a value above 1e-7 left out, smaller values set to 0.
vtkSmartPointer<vtkPartitionedDataSet> ImageBlocks(vtkImageData* image, int M, int B)
{
  auto blocks = vtkSmartPointer<vtkPartitionedDataSet>::New();
  unsigned int n = 0;
  for (int bz = 0; bz < M; bz += B)
    for (int by = 0; by < M; by += B)
      for (int bx = 0; bx < M; bx += B)
      {
        vtkNew<vtkImageData> b;
        b->SetExtent(bx, bx + B - 1, by, by + B - 1, bz, bz + B - 1);
        vtkNew<vtkFloatArray> v;
        v->SetNumberOfTuples(B * B * B);
        bool any = false;
        vtkIdType i = 0;
        for (int z = bz; z < bz + B; ++z)
          for (int y = by; y < by + B; ++y)
            for (int x = bx; x < bx + B; ++x)
            {
              float value = image->GetScalarComponentAsFloat(x, y, z, 0);
              value = value >= 1e-7f ? value : 0.0f;
              any = any || value != 0.0f;
              v->SetValue(i++, value);
            }
        if (!any)
          continue;
        b->GetPointData()->SetScalars(v);
        blocks->SetPartition(n++, b);
      }
  return blocks;
}

/// max |a - b| and max |b|.
std::pair<double, double> MaxDifference(const std::vector<float>& a, const std::vector<float>& b)
{
  double maxd = 0, maxv = 0;
  for (std::size_t i = 0; i < b.size(); ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(a[i]) - b[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(b[i])));
  }
  return { maxd, maxv };
}

/**
 * The scene every test starts from: Gaussian blobs in a 64^3 volume (closed-form X-ray blobRef),
 * the mapper with a colour transfer function, a 256^2 window and a parallel camera looking at the
 * volume's centre c. Each test is one method; main() runs the one named on its command line and
 * then the regression-image comparison of the window.
 */
struct MapperScene
{
  static constexpr int M = 64;
  std::vector<wsplat::GaussianBlob> blobs;
  vtkSmartPointer<vtkImageData> image = Blobs(M, blobs);
  vtkNew<vtkWaveletSplatVolumeMapper> mapper;
  vtkNew<vtkVolumeProperty> prop;
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkVolume> volume;
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkRenderWindow> win;
  vtkCamera* cam = nullptr;
  const double c = 0.5 * (M - 1);
  std::function<double(const glm::dvec3&, const glm::dvec3&)> blobRef = [this](const glm::dvec3& q,
                                                                           const glm::dvec3& t) {
    return wsplat::BlobProjection(this->blobs, q, t);
  };

  MapperScene()
  {
    mapper->SetInputData(image);
    ctf->AddRGBPoint(0.0, 0.0, 0.0, 0.0);
    ctf->AddRGBPoint(0.5, 1.0, 0.6, 0.2);
    ctf->AddRGBPoint(1.0, 1.0, 1.0, 1.0);
    prop->SetColor(ctf);
    volume->SetMapper(mapper);
    volume->SetProperty(prop);
    ren->SetBackground(0.1, 0.1, 0.2);
    ren->AddVolume(volume);
    win->SetSize(256, 256);
    win->SetMultiSamples(0);
    win->AddRenderer(ren);
    cam = ren->GetActiveCamera();
    cam->SetFocalPoint(c, c, c);
    cam->SetPosition(c + 100 * 0.48, c - 100 * 0.36, c - 100 * 0.8);
    cam->SetViewUp(0, 1, 0);
    cam->ParallelProjectionOn();
    cam->SetParallelScale(0.5 * M);
    cam->SetClippingRange(1, 1000);
  }

  void Still();
  void Interactive();
  void Budget();
  void Transformed();
  void Perspective();
  void WindowCenter();
  void CameraInside();
  void Preclassify();
  void Clipped();
  void PyramidInput();
  void Blocks();
  void BlocksSkip(vtkWaveletSplatVolumeMapper* sparse, const std::vector<float>& still);
  void BlocksCoarseLevels(vtkWaveletSplatVolumeMapper* sparse);
  void BlocksErrorBudget(vtkWaveletSplatVolumeMapper* sparse);
  void Actor();
};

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
  win->SetDesiredUpdateRate(1000.0); // an interactor sets this while the user drags
  win->Render();
  win->Render(); // second frame uses the measured cost model
  Check(mapper->GetLastInteractive(), "desired update rate above the interactive rate");
  Check(mapper->GetLastLevel() > 0, "interactive render picks a coarser level");
  int d[3];
  mapper->GetPyramidFilter()->GetLevelImage(mapper->GetLastLevel())->GetDimensions(d);
  Check(std::max({ d[0], d[1], d[2] }) >= 8, "interactive level keeps at least 8 coefficients per axis");
  std::printf("interactive level %d, predicted error %.3e, %.4f s\n", mapper->GetLastLevel(),
    mapper->GetLastPredictedError(), mapper->GetLastFrameSeconds());
  win->SetDesiredUpdateRate(0.0001);
  win->Render();
  Check(mapper->GetLastLevel() == 0 && !mapper->GetLastInteractive(), "still render refines to level 0");
  // The baseline shows a coarse interactive frame at a fixed level (timing-independent).
  mapper->SetInteractiveLevel(2);
  win->SetDesiredUpdateRate(1000.0);
  win->Render();
  Check(mapper->GetLastLevel() == 2 && mapper->GetLastInteractive(), "forced interactive level 2");
  std::printf("interactive level 2: predicted error %.3e\n", mapper->GetLastPredictedError());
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

void MapperScene::Perspective()
{
  cam->ParallelProjectionOff();
  cam->SetViewAngle(30);
  // 1.6 volume widths away (issue 18): front and back of the volume magnified 1.5-0.8x.
  const double D = 1.6 * M;
  cam->SetPosition(c + D * 0.48, c - D * 0.36, c - D * 0.8);
  // Exact perspective reference: the ray from the eye through each pixel centre (VTK's own
  // display-to-world transform of the camera).
  auto errorAgainstRays = [&]() {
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
  };
  mapper->ExactPerspectiveOff();
  win->Render();
  const double approx = errorAgainstRays();
  mapper->ExactPerspectiveOn();
  win->Render();
  const double err = errorAgainstRays();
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

void MapperScene::Preclassify()
{
  // ADDITIVE semantics: samples s become opacity(s) * s. With an opacity ramp over the data's
  // range (0 at 0, 1 at the maximum, 0.25 at a third) the result is not a multiple of the plain
  // X-ray; the reference is a second mapper given the classified samples, computed here with
  // vtkPiecewiseFunction::GetValue at every voxel.
  double range[2];
  image->GetPointData()->GetScalars()->GetRange(range);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0);
  opacity->AddPoint(range[1] / 3, 0.25);
  opacity->AddPoint(range[1], 1);
  prop->SetScalarOpacity(opacity);
  mapper->PreClassifyOn();
  win->Render();
  const vtkIdType n = mapper->GetLastProjection()->GetNumberOfPoints();
  const float* pc = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  const std::vector<float> classified(pc, pc + n);
  auto manual = vtkSmartPointer<vtkImageData>::New();
  manual->DeepCopy(image);
  vtkDataArray* a = manual->GetPointData()->GetScalars();
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    const double v = a->GetTuple1(i);
    a->SetTuple1(i, opacity->GetValue(v) * v);
  }
  mapper->PreClassifyOff();
  mapper->SetInputData(manual);
  win->Render();
  const float* pr = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  // The plain X-ray of the original samples, scaled to the same mass, must differ: the ramp is
  // not a constant.
  double maxd = 0, maxv = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(classified[i]) - pr[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(pr[i])));
  }
  std::printf("pre-classified vs classified by hand: max difference %.3e of %.3e\n", maxd, maxv);
  Check(maxv > 0 && maxd <= 1e-5 * maxv, "PreClassify replaces each sample s by opacity(s) * s");
  mapper->SetInputData(image);
  win->Render();
  const float* pp = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double sc = 0, sp = 0, cross = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    sc += classified[i] * static_cast<double>(classified[i]);
    sp += pp[i] * static_cast<double>(pp[i]);
    cross += classified[i] * static_cast<double>(pp[i]);
  }
  const double cosine = cross / std::sqrt(sc * sp);
  std::printf("cosine between the classified and the plain X-ray: %.6f\n", cosine);
  Check(cosine < 0.999, "the ramp changes the image beyond a scale factor");
}

void MapperScene::Clipped()
{
  // A clipping plane through the middle and the same half-space as a cropping sub-volume give
  // the engine's clipped image (the engine's accuracy is tested in TestRenderer).
  vtkNew<vtkPlane> plane;
  plane->SetOrigin(c, c, c + 2);
  plane->SetNormal(0, 0.6, 0.8);
  vtkNew<vtkPlaneCollection> planes;
  planes->AddItem(plane);
  mapper->SetClippingPlanes(planes);
  win->Render();
  const vtkIdType n = mapper->GetLastProjection()->GetNumberOfPoints();
  const float* pc = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  std::vector<float> clipped(pc, pc + n);
  wsplat::RenderOptions o;
  o.ClipPlanes = { glm::dvec4(0, 0.6, 0.8, -(0.6 * c + 0.8 * (c + 2))) };
  const auto r = EngineView(mapper, M, o);
  double maxd = 0, maxv = 0, sumClipped = 0, sumPlain = 0;
  for (std::size_t i = 0; i < r.Image.size(); ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(clipped[i]) - r.Image[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(r.Image[i])));
    sumClipped += clipped[i];
  }
  Check(maxd <= 1e-6 * maxv, "clipping plane: the mapper gives the engine's clipped image");
  mapper->RemoveAllClippingPlanes();
  win->Render();
  for (vtkIdType i = 0; i < n; ++i)
    sumPlain += static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0))[i];
  std::printf("clipped mass fraction %.3f\n", sumClipped / sumPlain);
  Check(sumClipped < 0.9 * sumPlain && sumClipped > 0.1 * sumPlain, "the plane removes part of the volume");
  // Cropping to z >= c + 2 equals the clipping plane z >= c + 2.
  mapper->CroppingOn();
  mapper->SetCroppingRegionFlagsToSubVolume();
  mapper->SetCroppingRegionPlanes(-10, M + 10, -10, M + 10, c + 2, M + 10);
  win->Render();
  std::vector<float> cropped(static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0)),
    static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0)) + n);
  mapper->CroppingOff();
  vtkNew<vtkPlane> zplane;
  zplane->SetOrigin(0, 0, c + 2);
  zplane->SetNormal(0, 0, 1);
  vtkNew<vtkPlaneCollection> zplanes;
  zplanes->AddItem(zplane);
  mapper->SetClippingPlanes(zplanes);
  win->Render();
  const float* pz = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double cd = 0;
  for (vtkIdType i = 0; i < n; ++i)
    cd = std::max(cd, std::fabs(static_cast<double>(cropped[i]) - pz[i]));
  Check(cd <= 1e-6 * maxv, "cropping sub-volume equals the same half-space as a clipping plane");
  mapper->RemoveAllClippingPlanes();
}

void MapperScene::PyramidInput()
{
  // reader -> vtkSplineWaveletPyramid -> mapper, and a .vtm written and read back: the pyramid
  // is passed through (not rebuilt) and the frames equal those of the image input, at levels 0
  // and 2; a pyramid of another degree and PreClassify on a pyramid are refused with errors.
  auto projection = [](vtkWaveletSplatVolumeMapper* m) {
    vtkDataArray* a = m->GetLastProjection()->GetPointData()->GetScalars();
    std::vector<double> v(static_cast<std::size_t>(a->GetNumberOfTuples()));
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = a->GetTuple1(static_cast<vtkIdType>(i));
    return v;
  };
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0, m = 0;
    for (std::size_t i = 0; i < a.size() && a.size() == b.size(); ++i)
    {
      d = std::max(d, std::fabs(a[i] - b[i]));
      m = std::max(m, std::fabs(a[i]));
    }
    std::printf("  max difference %.3e of %.3e\n", d, m);
    return a.size() == b.size() && m > 0 && d <= 1e-6 * m;
  };
  vtkNew<vtkSplineWaveletPyramid> filter;
  filter->SetInputData(image);
  vtkNew<vtkXMLMultiBlockDataWriter> writer;
  writer->SetFileName("pyramid_input.vtm");
  writer->SetInputConnection(filter->GetOutputPort());
  Check(writer->Write() == 1, "the pyramid is written as a .vtm");
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  reader->SetFileName("pyramid_input.vtm");
  for (int level : { 0, 2 })
  {
    mapper->SetRequestedLevel(level);
    volume->SetMapper(mapper);
    win->Render();
    const auto direct = projection(mapper);
    double b0[6], b1[6];
    mapper->GetBounds(b0);
    for (vtkAlgorithm* source : { static_cast<vtkAlgorithm*>(filter.GetPointer()), static_cast<vtkAlgorithm*>(reader.GetPointer()) })
    {
      vtkNew<vtkWaveletSplatVolumeMapper> m;
      m->SetInputConnection(source->GetOutputPort());
      m->SetRequestedLevel(level);
      volume->SetMapper(m);
      win->Render();
      m->GetBounds(b1);
      Check(m->GetLastLevel() == level && same(direct, projection(m)),
        std::string(source == reader.GetPointer() ? ".vtm read back" : "vtkSplineWaveletPyramid") +
          " -> mapper equals the image input at level " + std::to_string(level));
      Check(std::equal(b0, b0 + 6, b1), "the pyramid input has the image's bounds");
    }
  }
  vtkNew<vtkWaveletSplatVolumeMapper> m5;
  m5->SetInputConnection(filter->GetOutputPort());
  m5->SetSplineDegree(5);
  vtkNew<CountEvents> errors;
  m5->AddObserver(vtkCommand::ErrorEvent, errors);
  m5->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  volume->SetMapper(m5);
  win->Render();
  Check(errors->Count > 0, "a pyramid of degree 3 under a degree-5 mapper is refused with an error");
  vtkNew<vtkWaveletSplatVolumeMapper> mc;
  mc->SetInputConnection(filter->GetOutputPort());
  mc->PreClassifyOn();
  vtkNew<CountEvents> errorsC;
  mc->AddObserver(vtkCommand::ErrorEvent, errorsC);
  volume->SetMapper(mc);
  win->Render();
  Check(errorsC->Count > 0, "PreClassify on a pyramid input is refused with an error");
  volume->SetMapper(mapper);
  std::remove("pyramid_input.vtm");
  vtksys::SystemTools::RemoveADirectory("pyramid_input");
}

void MapperScene::Blocks()
{
  // The same blobs as 16^3 image blocks: the sparse path (bricks, no dense copy) renders the dense
  // image and the closed form.
  mapper->SetSkipFraction(0.0);
  win->Render();
  const std::vector<float> dense = LastProjection(mapper);
  vtkSmartPointer<vtkPartitionedDataSet> blocks = ImageBlocks(image, M, 16);
  Check(blocks->GetNumberOfPartitions() > 0 && blocks->GetNumberOfPartitions() < 64, "some of the 64 blocks are left out");
  vtkNew<vtkWaveletSplatVolumeMapper> sparse;
  sparse->SetSkipFraction(0.0); // the two paths compared without the automatic skip
  sparse->SetInputDataObject(blocks);
  volume->SetMapper(sparse);
  win->Render();
  Check(sparse->GetLastProjection()->GetNumberOfPoints() == static_cast<vtkIdType>(dense.size()), "the sparse path draws a frame");
  const std::vector<float> still = LastProjection(sparse);
  const auto [maxd, maxv] = MaxDifference(still, dense);
  std::printf("blocks vs dense: max difference %.3e of %.3e\n", maxd, maxv);
  Check(maxd <= 1e-5 * maxv, "image blocks render like the dense volume (1e-5 of the peak)");
  const double err = ProjectionError(sparse, cam, blobRef);
  std::printf("blocks: relative L2 error vs closed form %.3e\n", err);
  Check(err < 1e-4, "image blocks match the closed-form X-ray (< 1e-4)");
  double b[6];
  sparse->GetBounds(b);
  Check(b[0] >= 0 && b[1] <= M - 1 && b[1] > b[0], "bounds of the blocks");
  Check(sparse->GetNumberOfLevels() == 7 && sparse->GetLastLevel() == 0, "the sparse path renders level 0 when still");
  win->Render();
  Check(sparse->GetLastFrameReused(), "an unchanged sparse scene is not splatted again");
  this->BlocksSkip(sparse, still);
  this->BlocksCoarseLevels(sparse);
  this->BlocksErrorBudget(sparse);
}

void MapperScene::BlocksSkip(vtkWaveletSplatVolumeMapper* sparse, const std::vector<float>& still)
{
  // The default automatic skip: the frame moves by at most 0.1 x its predicted error (relative
  // L2 against the unskipped frame), and by at most its reported bound.
  sparse->SetSkipFraction(0.1);
  win->Render();
  {
    const std::vector<float> skipped = LastProjection(sparse);
    double num = 0, den = 0;
    for (std::size_t i = 0; i < still.size(); ++i)
    {
      num += (static_cast<double>(skipped[i]) - still[i]) * (static_cast<double>(skipped[i]) - still[i]);
      den += static_cast<double>(still[i]) * still[i];
    }
    const double change = std::sqrt(num / den);
    std::printf("default skip: threshold %.3e, change %.3e, bound %.3e, 0.1 x predicted %.3e\n",
      sparse->GetLastSkipThreshold(), change, sparse->GetLastSkipL2Bound(), 0.1 * sparse->GetLastPredictedError());
    Check(sparse->GetLastSkipThreshold() > 0, "the default skips small coefficients");
    Check(change <= 0.1 * sparse->GetLastPredictedError() && change <= sparse->GetLastSkipL2Bound() + 1e-7,
      "the default skip stays within 0.1 x the predicted error and its bound");
  }
  sparse->SetSkipFraction(0.0);
  win->Render();
  // Interaction at level 0 (InteractiveLevel 0): more skipping, within the reported bound.
  sparse->SetInteractiveLevel(0);
  win->SetDesiredUpdateRate(1000.0);
  win->Render();
  const std::vector<float> interactive = LastProjection(sparse);
  double l1 = 0, ref1 = 0;
  for (std::size_t i = 0; i < still.size(); ++i)
  {
    l1 += std::fabs(static_cast<double>(interactive[i]) - still[i]);
    ref1 += std::fabs(static_cast<double>(still[i]));
  }
  std::printf("interactive blocks: L1 %.3e, bound %.3e\n", l1 / ref1, sparse->GetLastSkipErrorBound());
  Check(sparse->GetLastInteractive() && sparse->GetLastSkipErrorBound() > 0, "interaction skips small coefficients");
  Check(l1 / ref1 <= sparse->GetLastSkipErrorBound() + 1e-6, "the interactive frame stays within its bound");
}

void MapperScene::BlocksCoarseLevels(vtkWaveletSplatVolumeMapper* sparse)
{
  // Interaction with the automatic level (the default -1): at 1000 frames per second the
  // coarsest interactive level. The bricks' REDUCE is the L2 projection on the unbounded
  // lattice; the dense pyramid projects on the 64^3 box, whose faces its level 1 does not feel
  // here (equal to 1e-5 of the peak) and its levels 2 and 3 do (printed only; CLI.sparse_levels
  // compares every level with a zero-padded dense volume).
  sparse->SetInteractiveLevel(-1);
  win->Render();
  const int coarse = sparse->GetLastLevel();
  Check(sparse->GetLastInteractive() && coarse == 3, "dragging renders the sparse path's coarse level 3");
  const std::vector<float> automatic = LastProjection(sparse);
  for (const int j : { 1, 2, 3 })
  {
    sparse->SetInteractiveLevel(j);
    mapper->SetInteractiveLevel(j);
    volume->SetMapper(sparse);
    win->Render();
    const std::vector<float> ps = LastProjection(sparse);
    if (j == 3)
    {
      Check(ps == automatic, "InteractiveLevel 3 draws the automatic choice's frame");
    }
    volume->SetMapper(mapper);
    win->Render();
    const auto [md, mv] = MaxDifference(ps, LastProjection(mapper));
    std::printf("interactive level %d: blocks vs dense %.3e of %.3e\n", j, md, mv);
    Check(sparse->GetLastLevel() == j && mapper->GetLastLevel() == j, "both render the level asked for");
    if (j == 1)
    {
      Check(md <= 1e-5 * mv, "the blocks' level 1 renders the dense level 1 (1e-5 of the peak)");
    }
  }
  volume->SetMapper(mapper);
  mapper->SetInteractiveLevel(-1);
  win->SetDesiredUpdateRate(0.0001);
}

void MapperScene::BlocksErrorBudget(vtkWaveletSplatVolumeMapper* sparse)
{
  // A still frame's error budget: the coarsest level whose truncation error meets it.
  volume->SetMapper(sparse);
  int chosen[2];
  const double budgets[2] = { 1e-9, 0.99 };
  for (int k = 0; k < 2; ++k)
  {
    sparse->SetErrorBudget(budgets[k]);
    win->Render();
    chosen[k] = sparse->GetLastLevel();
  }
  std::printf("error budget 1e-9: level %d; 0.99: level %d (predicted %.3g)\n", chosen[0], chosen[1],
    sparse->GetLastPredictedError());
  Check(chosen[0] == 0 && chosen[1] == 3, "the blocks' error budget picks level 0 (1e-9) and level 3 (0.99)");
  sparse->SetErrorBudget(0.0);
  volume->SetMapper(mapper);
}

void MapperScene::Actor()
{
  // Depth compositing: the X-ray sits at the volume centre's depth, so an opaque sphere in front
  // of the centre hides the volume and one behind it is covered by the volume's alpha. Both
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

} // namespace

int main(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: %s scene -V baseline.png -T tmp\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const std::pair<const char*, void (MapperScene::*)()> scenes[] = {
    { "still", &MapperScene::Still },
    { "interactive", &MapperScene::Interactive },
    { "budget", &MapperScene::Budget },
    { "transformed", &MapperScene::Transformed },
    { "perspective", &MapperScene::Perspective },
    { "window_center", &MapperScene::WindowCenter },
    { "camera_inside", &MapperScene::CameraInside },
    { "preclassify", &MapperScene::Preclassify },
    { "clipped", &MapperScene::Clipped },
    { "pyramid_input", &MapperScene::PyramidInput },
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
    Check(result == vtkTesting::PASSED, "regression image matches " + std::string(testing->GetValidImageFileName()));
  }
  std::printf("%d passed, %d failed\n", failures == 0 ? 1 : 0, failures);
  return failures == 0 ? 0 : 1;
}
