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
#include "vtkWaveletSplatProjector.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"
#include "wsplatTestVTK.h"
#include "wsplatVTKBridge.h"
#include "wsplatViewGeometry.h"

#include <gtest/gtest.h>

#include <cmath>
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
  EXPECT_GT(p->GetLastPredictedError(), 0.1 * e2);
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
    vtkNew<wsplattest::ErrorCounter> errors;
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
  vtkNew<wsplattest::ErrorCounter> errors;
  p->AddObserver(vtkCommand::ErrorEvent, errors);
  p->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  p->SetInputData(empty);
  p->Update();
  EXPECT_GT(errors->Count, 0);
}
