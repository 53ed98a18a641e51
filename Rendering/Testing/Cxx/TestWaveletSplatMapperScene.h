// SPDX-License-Identifier: BSD-3-Clause
// The scene of the mapper's tests (TestWaveletSplatMapper.cxx, TestWaveletSplatMapperInput.cxx):
// Gaussian blobs, the mapper in a window, and the checks shared by the scenes.
#ifndef TestWaveletSplatMapperScene_h
#define TestWaveletSplatMapperScene_h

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

namespace wsplat
{
namespace test
{
/// Failed checks so far (main() reports them).
inline int failures = 0;
/// Print one check; count it when it fails.
inline void Check(bool ok, const std::string& what)
{
  std::printf("%s: %s\n", ok ? "ok" : "FAILED", what.c_str());
  if (!ok)
  {
    ++failures;
  }
}

inline vtkSmartPointer<vtkImageData> Blobs(int M, std::vector<wsplat::GaussianBlob>& blobs)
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
inline wsplat::RenderResult EngineView(vtkWaveletSplatVolumeMapper* mapper, int M, wsplat::RenderOptions o)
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

/// The float projection of the mapper's last frame (GetLastProjection), as doubles.
inline std::vector<double> LastProjectionValues(vtkWaveletSplatVolumeMapper* m)
{
  vtkDataArray* a = m->GetLastProjection()->GetPointData()->GetScalars();
  std::vector<double> v(static_cast<std::size_t>(a->GetNumberOfTuples()));
  for (std::size_t i = 0; i < v.size(); ++i)
    v[i] = a->GetTuple1(static_cast<vtkIdType>(i));
  return v;
}

template <class F>
inline double ProjectionError(vtkWaveletSplatVolumeMapper* m, vtkCamera* cam, F ref)
{
  vtkImageData* p = m->GetLastProjection();
  int d[3];
  p->GetDimensions(d);
  // The pixel from the camera (VTK's parallel scale spans half the viewport's height), not from the
  // mapper's output: a wrong pixel in the mapper must not move the reference with it.
  if (!cam->GetParallelProjection())
  {
    std::fprintf(stderr, "ProjectionError needs a parallel camera\n");
    return 1.0;
  }
  const double pixel = 2.0 * cam->GetParallelScale() / d[1];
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
      const glm::dvec3 q = glm::dvec3(fp[0], fp[1], fp[2]) + (i - 0.5 * (d[0] - 1)) * pixel * f.X +
        (j - 0.5 * (d[1] - 1)) * pixel * f.Y;
      const double r = ref(q, f.Direction);
      const double e = v[j * d[0] + i] - r;
      num += e * e;
      den += r * r;
    }
  return std::sqrt(num / den);
}
/// The copy of a mapper's last projection (float line integrals, row-major).
inline std::vector<float> LastProjection(vtkWaveletSplatVolumeMapper* m)
{
  vtkImageData* p = m->GetLastProjection();
  const float* v = static_cast<float*>(p->GetPointData()->GetScalars()->GetVoidPointer(0));
  return std::vector<float>(v, v + p->GetNumberOfPoints());
}

/// The volume as B^3 image blocks of one lattice (a vtkPartitionedDataSet, what
/// vtkOpenVDBSparseReader gives): blocks without a value above 1e-7 left out, smaller values set to 0.
inline vtkSmartPointer<vtkPartitionedDataSet> ImageBlocks(vtkImageData* image, int M, int B)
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
inline std::pair<double, double> MaxDifference(const std::vector<float>& a, const std::vector<float>& b)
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
  void CameraShapes();
  /// Relative L2 error of the last projection against the closed form along VTK's own rays
  /// (vtkRenderer::DisplayToWorld of every pixel centre) from the camera's position.
  double PerspectiveRayError();
  void WindowCenter();
  void CameraInside();
  void Preclassify();
  void Clipped();
  void PyramidInput();
  void Hounsfield();
  void Blocks();
  void BlocksSkip(vtkWaveletSplatVolumeMapper* sparse, const std::vector<float>& still);
  void BlocksCoarseLevels(vtkWaveletSplatVolumeMapper* sparse);
  void BlocksErrorBudget(vtkWaveletSplatVolumeMapper* sparse);
  void Actor();
};
} // namespace test
} // namespace wsplat
#endif
