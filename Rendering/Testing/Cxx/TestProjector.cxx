// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatProjector: the X-ray as a float image without a render window. Against the
// closed-form X-ray of Gaussian blobs (parallel, oblique with a pixel size, cone beam; the screen
// convention of `wsplat render`), against the splat engine on the same pyramid, a pyramid input
// equal to the image input, the pyramid kept across views, and bad views refused with errors.
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"

#include "vtkSplineWaveletPyramid.h"
#include "vtkDoubleArray.h"
#include "vtkWaveletSplatBackProjector.h"
#include "vtkWaveletSplatProjector.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatTestVTK.h"
#include "wsplatVTKBridge.h"
#include "wsplatViewGeometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace
{
constexpr int M = 64;

vtkSmartPointer<vtkImageData> Blobs(std::vector<wsplat::GaussianBlob>& blobs)
{
  blobs = wsplat::DefaultBlobs(M);
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(M, M, M);
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(M) * M * M);
  for (int z = 0; z < M; ++z)
    for (int y = 0; y < M; ++y)
      for (int x = 0; x < M; ++x)
        a->SetValue(x + M * (y + static_cast<vtkIdType>(M) * z), static_cast<float>(wsplat::BlobValue(blobs, glm::dvec3(x, y, z))));
  img->GetPointData()->SetScalars(a);
  return img;
}

/// Relative L2 error of the projector's output against the blobs' closed form, pixel (i, j) at
/// centre + (i - (N-1)/2) P x + (j - (N-1)/2) P y, rays parallel or from the camera.
double ClosedFormError(vtkWaveletSplatProjector* p, const std::vector<wsplat::GaussianBlob>& blobs)
{
  vtkImageData* out = p->GetOutput();
  int d[3];
  out->GetDimensions(d);
  const double P = out->GetSpacing()[0];
  const glm::dvec3 t = glm::normalize(glm::dvec3(p->GetDirection()[0], p->GetDirection()[1], p->GetDirection()[2]));
  const wsplat::ScreenFrame f =
    wsplat::FrameFromDirectionUp(t, glm::dvec3(p->GetViewUp()[0], p->GetViewUp()[1], p->GetViewUp()[2]));
  const glm::dvec3 centre(0.5 * (M - 1));
  const glm::dvec3 camera = centre - p->GetCameraDistance() * f.Direction;
  const float* v = static_cast<const float*>(out->GetPointData()->GetScalars()->GetVoidPointer(0));
  double num = 0, den = 0;
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      const glm::dvec3 q = centre + (i - 0.5 * (d[0] - 1)) * P * f.X + (j - 0.5 * (d[1] - 1)) * P * f.Y;
      const glm::dvec3 ray = p->GetCameraDistance() > 0 ? glm::normalize(q - camera) : f.Direction;
      const double r = wsplat::BlobProjection(blobs, q, ray);
      const double e = v[j * d[0] + i] - r;
      num += e * e;
      den += r * r;
    }
  return std::sqrt(num / den);
}

/// A projector of `img` onto a size x size screen (not yet updated).
vtkSmartPointer<vtkWaveletSplatProjector> Projector(vtkImageData* img, int size, double skipFraction = 0.1)
{
  auto p = vtkSmartPointer<vtkWaveletSplatProjector>::New();
  p->SetInputData(img);
  p->SetSize(size);
  p->SetSkipFraction(skipFraction);
  return p;
}
} // namespace

TEST(Projector, MatchesTheClosedFormParallelObliqueAndConeBeam)
{
  std::vector<wsplat::GaussianBlob> blobs;
  auto img = Blobs(blobs);
  auto p = Projector(img, 64);
  p->Update();
  EXPECT_EQ(p->GetLastLevel(), 0);
  EXPECT_LT(ClosedFormError(p, blobs), 2e-4);
  EXPECT_GT(p->GetLastPyramidSeconds(), 0.0);
  p->SetDirection(0.48, -0.36, 0.8);
  p->SetPixelSize(0.9);
  p->Update();
  EXPECT_EQ(p->GetOutput()->GetDimensions()[0], 64);
  EXPECT_DOUBLE_EQ(p->GetOutput()->GetSpacing()[0], 0.9);
  EXPECT_LT(ClosedFormError(p, blobs), 2e-4);
  EXPECT_EQ(p->GetLastPyramidSeconds(), 0.0) << "a new view re-used the pyramid";
  p->SetPixelSize(0);
  p->SetCameraDistance(4.0 * M);
  p->SetViewAngle(20);
  p->Update();
  EXPECT_LT(ClosedFormError(p, blobs), 5e-4);
  // Coarser levels err more, and say so.
  p->SetCameraDistance(0);
  p->SetLevel(2);
  p->Update();
  const double e2 = ClosedFormError(p, blobs);
  EXPECT_EQ(p->GetLastLevel(), 2);
  EXPECT_GT(e2, 1e-3);
  std::printf("level 2: measured %.3e, predicted %.3e (ratio %.2f)\n", e2, p->GetLastPredictedError(),
    p->GetLastPredictedError() / e2);
  // The fixed level's estimate bounds the error from above without overstating it much (measured
  // 1.97 e2 here): both sides are checked.
  EXPECT_GT(p->GetLastPredictedError(), e2);
  EXPECT_LT(p->GetLastPredictedError(), 3.0 * e2);
}

TEST(Projector, EqualsTheEngineAndAPyramidInput)
{
  std::vector<wsplat::GaussianBlob> blobs;
  auto img = Blobs(blobs);
  auto p = Projector(img, 40, 0.0);
  p->SetDirection(0.3, 0.5, 0.81);
  p->Update();
  // The engine on the projector's own pyramid, with the same screen.
  wsplat::LevelView view;
  wsplat::VolumeGeometry g;
  ASSERT_TRUE(wsplat::LevelFromImage(p->GetPyramidFilter()->GetLevelImage(0), view, g));
  const wsplat::Screen s = wsplat::SplatRenderer::FitScreen(
    g, view.Size, wsplat::FrameFromDirectionUp(glm::dvec3(0.3, 0.5, 0.81), glm::dvec3(0, 1, 0)), 40, 40);
  wsplat::RenderOptions o;
  o.LevelError = 0;
  o.DetailRatio = p->GetPyramidFilter()->GetDetailRatio(0);
  wsplat::SplatRenderer engine;
  const wsplat::RenderResult r = engine.Render(view, 0, g, s, o);
  const float* v = static_cast<const float*>(p->GetOutput()->GetPointData()->GetScalars()->GetVoidPointer(0));
  ASSERT_EQ(r.Image.size(), 40u * 40u);
  for (std::size_t i = 0; i < r.Image.size(); ++i)
    ASSERT_EQ(v[i], r.Image[i]) << i;
  // A pyramid built upstream renders the same image.
  vtkNew<vtkSplineWaveletPyramid> pyr;
  pyr->SetInputData(img);
  vtkNew<vtkWaveletSplatProjector> q;
  q->SetInputConnection(pyr->GetOutputPort());
  q->SetSize(40);
  q->SetDirection(0.3, 0.5, 0.81);
  q->SetSkipFraction(0);
  q->Update();
  const float* w = static_cast<const float*>(q->GetOutput()->GetPointData()->GetScalars()->GetVoidPointer(0));
  for (std::size_t i = 0; i < r.Image.size(); ++i)
    ASSERT_EQ(v[i], w[i]) << i;
}

TEST(Projector, BadViewsAndInputsAreRefusedWithErrors)
{
  std::vector<wsplat::GaussianBlob> blobs;
  auto img = Blobs(blobs);
  struct Case
  {
    const char* What;
    void (*Set)(vtkWaveletSplatProjector*);
    const char* Message;
  };
  const Case cases[] = {
    { "up parallel to the direction", [](vtkWaveletSplatProjector* p) { p->SetViewUp(0, 0, 2); }, "parallel" },
    { "a level the volume lacks", [](vtkWaveletSplatProjector* p) { p->SetLevel(30); }, "does not exist" },
    { "a pixel size with a cone beam",
      [](vtkWaveletSplatProjector* p) {
        p->SetCameraDistance(200);
        p->SetPixelSize(1);
      },
      "PixelSize" },
    { "grid degree 2", [](vtkWaveletSplatProjector* p) { p->SetGridDegree(2); }, "GridDegree" },
  };
  for (const Case& c : cases)
  {
    vtkNew<vtkWaveletSplatProjector> p;
    vtkNew<wsplat::test::ErrorCounter> errors;
    p->AddObserver(vtkCommand::ErrorEvent, errors);
    p->SetInputData(img);
    p->SetSize(16);
    c.Set(p);
    p->Update();
    EXPECT_GT(errors->Count, 0) << c.What;
    EXPECT_NE(errors->Text.find(c.Message), std::string::npos) << c.What << ": " << errors->Text;
  }
  // An empty image: the pyramid's error, no output, no crash.
  vtkNew<vtkImageData> empty;
  vtkNew<vtkWaveletSplatProjector> p;
  vtkNew<wsplat::test::ErrorCounter> errors;
  p->AddObserver(vtkCommand::ErrorEvent, errors);
  p->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  p->SetInputData(empty);
  p->Update();
  EXPECT_GT(errors->Count, 0);
}

namespace
{
/// The back projector of a size^2 image onto an n^3 volume (spacing, origin), not yet updated.
vtkSmartPointer<vtkWaveletSplatBackProjector> BackProjector(vtkImageData* image, int size, int n, double spacing, double origin)
{
  auto b = vtkSmartPointer<vtkWaveletSplatBackProjector>::New();
  b->SetInputData(image);
  b->SetSize(size);
  b->SetVolumeDimensions(n, n, n);
  b->SetVolumeSpacing(spacing, spacing, spacing);
  b->SetVolumeOrigin(origin, origin, origin);
  return b;
}

vtkSmartPointer<vtkImageData> RandomImage(int nx, int ny, int nz, unsigned seed)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(nx, ny, nz);
  vtkNew<vtkDoubleArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(nx) * ny * nz);
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    a->SetValue(i, u(rng));
  img->GetPointData()->SetScalars(a);
  return img;
}

double Dot(vtkImageData* a, vtkImageData* b)
{
  vtkDataArray* x = a->GetPointData()->GetScalars();
  vtkDataArray* y = b->GetPointData()->GetScalars();
  double s = 0.0;
  for (vtkIdType i = 0; i < x->GetNumberOfTuples(); ++i)
    s += x->GetComponent(i, 0) * y->GetComponent(i, 0);
  return s;
}
} // namespace

TEST(BackProjector, IsTheProjectorsAdjoint)
{
  // <P x, y> = <x, B y> with the projector's skip off, levels 0 and 2, parallel and cone beam.
  const int n = 24, size = 40;
  auto x = RandomImage(n, n, n, 1);
  x->SetSpacing(0.9, 0.9, 0.9);
  x->SetOrigin(-4, -4, -4);
  auto y = RandomImage(size, size, 1, 2);
  for (int level : { 0, 2 })
  {
    for (double distance : { 0.0, 70.0 })
    {
      auto p = Projector(x, size, 0.0);
      p->SetDirection(0.3, 0.4, 0.87);
      p->SetLevel(level);
      p->SetCameraDistance(distance);
      p->Update();
      auto b = BackProjector(y, size, n, 0.9, -4);
      b->SetDirection(0.3, 0.4, 0.87);
      b->SetLevel(level);
      b->SetCameraDistance(distance);
      b->Update();
      ASSERT_EQ(b->GetLastLevel(), level);
      int d[3];
      b->GetOutput()->GetDimensions(d);
      EXPECT_EQ(d[0], n);
      EXPECT_EQ(d[2], n);
      EXPECT_DOUBLE_EQ(b->GetOutput()->GetSpacing()[0], 0.9);
      const double lhs = Dot(p->GetOutput(), y), rhs = Dot(x, b->GetOutput());
      EXPECT_LT(std::fabs(lhs - rhs), 1e-6 * std::fabs(lhs)) << "level " << level << " distance " << distance;
    }
  }
}

TEST(BackProjector, ManyViewsAreTheSumOfTheirAdjoints)
{
  // With K views the input's slice k is view k's image and the output sum_k A_k^T y_k: equal to
  // the K one-view backprojections summed, and the adjoint of the K projections stacked.
  const int n = 20, size = 32, K = 3;
  auto x = RandomImage(n, n, n, 4);
  x->SetSpacing(1.1, 1.1, 1.1);
  x->SetOrigin(-5, -5, -5);
  struct View
  {
    double Direction[3], Up[3], Distance, Angle, Pixel;
  };
  const View views[K] = { { { 0.3, 0.4, 0.87 }, { 0, 1, 0 }, 0.0, 30.0, 0.0 },
    { { 1.0, 0.2, 0.1 }, { 0, 0, 1 }, 60.0, 40.0, 0.0 }, { { -0.6, 0.2, 0.5 }, { 0, 0, 1 }, 0.0, 30.0, 0.9 } };
  auto stack = RandomImage(size, size, K, 5);
  const vtkIdType pixels = static_cast<vtkIdType>(size) * size;
  for (int level : { 0, 2 })
  {
    auto b = BackProjector(stack, size, n, 1.1, -5);
    b->SetLevel(level);
    for (const View& v : views)
      b->AddView(v.Direction, v.Up, v.Distance, v.Angle, v.Pixel);
    ASSERT_EQ(b->GetNumberOfViews(), K);
    b->Update();
    ASSERT_EQ(b->GetLastLevel(), level);
    vtkDataArray* sum = b->GetOutput()->GetPointData()->GetScalars();
    std::vector<double> singles(static_cast<std::size_t>(n) * n * n, 0.0);
    double forward = 0.0;
    for (int k = 0; k < K; ++k)
    {
      auto yk = RandomImage(size, size, 1, 0);
      for (vtkIdType i = 0; i < pixels; ++i)
        yk->GetPointData()->GetScalars()->SetComponent(i, 0, stack->GetPointData()->GetScalars()->GetComponent(k * pixels + i, 0));
      auto one = BackProjector(yk, size, n, 1.1, -5);
      one->SetLevel(level);
      one->SetDirection(views[k].Direction);
      one->SetViewUp(views[k].Up);
      one->SetCameraDistance(views[k].Distance);
      one->SetViewAngle(views[k].Angle);
      one->SetPixelSize(views[k].Pixel);
      one->Update();
      vtkDataArray* a = one->GetOutput()->GetPointData()->GetScalars();
      for (std::size_t i = 0; i < singles.size(); ++i)
        singles[i] += a->GetComponent(static_cast<vtkIdType>(i), 0);
      auto p = Projector(x, size, 0.0);
      p->SetLevel(level);
      p->SetDirection(views[k].Direction);
      p->SetViewUp(views[k].Up);
      p->SetCameraDistance(views[k].Distance);
      p->SetViewAngle(views[k].Angle);
      p->SetPixelSize(views[k].Pixel);
      p->Update();
      forward += Dot(p->GetOutput(), yk);
    }
    double worst = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < singles.size(); ++i)
    {
      worst = std::max(worst, std::fabs(sum->GetComponent(static_cast<vtkIdType>(i), 0) - singles[i]));
      peak = std::max(peak, std::fabs(singles[i]));
    }
    EXPECT_LT(worst, 1e-12 * peak) << "level " << level;
    const double back = Dot(x, b->GetOutput());
    EXPECT_LT(std::fabs(forward - back), 1e-6 * std::fabs(forward)) << "level " << level;
  }
  // The input must have one slice per view; each view is checked.
  vtkNew<wsplat::test::ErrorCounter> errors;
  auto b = BackProjector(RandomImage(size, size, 2, 6), size, n, 1.0, 0.0);
  b->AddObserver(vtkCommand::ErrorEvent, errors);
  for (const View& v : views)
    b->AddView(v.Direction, v.Up, v.Distance, v.Angle, v.Pixel);
  b->Update();
  EXPECT_NE(errors->Text.find("x 3 image"), std::string::npos) << errors->Text;
  b->RemoveAllViews();
  const double up[3] = { 0, 1, 0 }, t[3] = { 0, 0, 1 };
  b->AddView(t, up, 50.0, 30.0, 0.0);
  b->AddView(t, up, 50.0, 30.0, 0.5);
  errors->Text.clear();
  b->Update();
  EXPECT_NE(errors->Text.find("View 1: PixelSize applies to parallel rays"), std::string::npos) << errors->Text;
  b->RemoveAllViews();
  b->AddView(t, up, 0.0, std::nan(""), 0.0);
  b->AddView(t, up, 0.0, 30.0, 0.0);
  errors->Text.clear();
  b->Update();
  EXPECT_NE(errors->Text.find("View 0: its parameters hold NaN"), std::string::npos) << errors->Text;
}

TEST(BackProjector, ReadsTheProjectorsFloatImage)
{
  // The projector's float output connected straight to the back projector (A^T A x) equals the
  // same image as doubles; an Inf in it is refused.
  const int n = 16, size = 24;
  auto x = RandomImage(n, n, n, 8);
  auto p = Projector(x, size, 0.0);
  p->SetDirection(0.2, -0.3, 0.9);
  auto b = vtkSmartPointer<vtkWaveletSplatBackProjector>::New();
  b->SetInputConnection(p->GetOutputPort());
  b->SetSize(size);
  b->SetDirection(0.2, -0.3, 0.9);
  b->SetVolumeDimensions(n, n, n);
  b->Update();
  ASSERT_TRUE(vtkFloatArray::SafeDownCast(p->GetOutput()->GetPointData()->GetScalars()));
  auto copy = RandomImage(size, size, 1, 0);
  for (vtkIdType i = 0; i < static_cast<vtkIdType>(size) * size; ++i)
    copy->GetPointData()->GetScalars()->SetComponent(i, 0, p->GetOutput()->GetPointData()->GetScalars()->GetComponent(i, 0));
  auto d = BackProjector(copy, size, n, 1.0, 0.0);
  d->SetDirection(0.2, -0.3, 0.9);
  d->Update();
  vtkDataArray* a = b->GetOutput()->GetPointData()->GetScalars();
  vtkDataArray* e = d->GetOutput()->GetPointData()->GetScalars();
  ASSERT_EQ(a->GetNumberOfTuples(), static_cast<vtkIdType>(n) * n * n);
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    ASSERT_EQ(a->GetComponent(i, 0), e->GetComponent(i, 0)) << i;
  auto bad = vtkSmartPointer<vtkImageData>::New();
  bad->DeepCopy(p->GetOutput());
  vtkFloatArray::SafeDownCast(bad->GetPointData()->GetScalars())->SetValue(7, std::numeric_limits<float>::infinity());
  auto r = BackProjector(bad, size, n, 1.0, 0.0);
  vtkNew<wsplat::test::ErrorCounter> errors;
  r->AddObserver(vtkCommand::ErrorEvent, errors);
  r->Update();
  EXPECT_NE(errors->Text.find("NaN or Inf"), std::string::npos) << errors->Text;
}

TEST(BackProjector, BadInputsAreRefusedWithErrors)
{
  struct Case
  {
    const char* What;
    int Size, Nx, Ny, Nz;
    double Value;
    void (*Set)(vtkWaveletSplatBackProjector*);
    const char* Message;
  };
  const Case cases[] = {
    { "an image of another size", 16, 20, 20, 1, 1.0, [](vtkWaveletSplatBackProjector*) {}, "16 x 16 x 1" },
    { "a 3D image", 16, 16, 16, 2, 1.0, [](vtkWaveletSplatBackProjector*) {}, "16 x 16 x 1" },
    { "NaN", 16, 16, 16, 1, std::nan(""), [](vtkWaveletSplatBackProjector*) {}, "NaN" },
    { "no volume", 16, 16, 16, 1, 1.0, [](vtkWaveletSplatBackProjector* b) { b->SetVolumeDimensions(0, 4, 4); },
      "VolumeDimensions" },
    { "a level the volume lacks", 16, 16, 16, 1, 1.0, [](vtkWaveletSplatBackProjector* b) { b->SetLevel(30); },
      "does not exist" },
    { "a cone beam on the kernel table", 16, 16, 16, 1, 1.0,
      [](vtkWaveletSplatBackProjector* b) {
        b->SetVolumeSpacing(0.2, 0.2, 8.0); // slices 40 times thicker than the pixels, seen from the side
        b->SetDirection(1, 0, 0);
        b->SetViewUp(0, 0, 1);
        b->SetCameraDistance(300);
      },
      "perspective slice grid" },
    { "grid degree 2", 16, 16, 16, 1, 1.0, [](vtkWaveletSplatBackProjector* b) { b->SetGridDegree(2); }, "GridDegree" },
  };
  for (const Case& c : cases)
  {
    auto y = RandomImage(c.Nx, c.Ny, c.Nz, 3);
    y->GetPointData()->GetScalars()->SetComponent(5, 0, c.Value);
    auto b = BackProjector(y, c.Size, 12, 1.0, 0.0);
    vtkNew<wsplat::test::ErrorCounter> errors;
    b->AddObserver(vtkCommand::ErrorEvent, errors);
    c.Set(b);
    b->Update();
    EXPECT_GT(errors->Count, 0) << c.What;
    EXPECT_NE(errors->Text.find(c.Message), std::string::npos) << c.What << ": " << errors->Text;
  }
}
