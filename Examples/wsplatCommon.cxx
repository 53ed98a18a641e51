// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatCommon.h"

#include "vtkExecutive.h"
#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLImageDataWriter.h"

#include "wsplatIO.h"
#include "wsplatPhantom.h"
#include "wsplatVtkLog.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace wsplatcli
{
void ErrorObserver::Execute(vtkObject*, unsigned long, void* data)
{
  if (!this->Failed)
  {
    this->Message = data ? vtklog::Clean(static_cast<const char*>(data)) : "unknown VTK error";
  }
  this->Failed = true;
}

namespace
{
/// The pyramid's progress as a percentage on stderr (terminals only).
struct Progress : public vtkCommand
{
  static Progress* New() { return new Progress; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    std::fprintf(stderr, "\rpyramid %3.0f%%", 100.0 * *static_cast<double*>(data));
  }
};
} // namespace

PyramidData BuildPyramid(vtkImageData* img, int degree, int levels, bool details, bool dbl, const std::string& source)
{
  PyramidData p;
  p.Filter = vtkSmartPointer<vtkSplineWaveletPyramid>::New();
  vtkNew<ErrorObserver> obs;
  p.Filter->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->SetInputData(img);
  p.Filter->SetSplineDegree(degree);
  p.Filter->SetNumberOfLevels(levels);
  p.Filter->SetComputeDetails(details);
  if (dbl)
  {
    p.Filter->SetOutputScalarTypeToDouble();
  }
  const bool tty = isatty(fileno(stderr));
  vtkNew<Progress> prog;
  if (tty)
  {
    p.Filter->AddObserver(vtkCommand::ProgressEvent, prog);
  }
  const auto t = Clock::now();
  p.Filter->Update();
  p.Seconds = Since(t);
  if (tty)
  {
    std::fprintf(stderr, "\r              \r");
  }
  if (obs->Failed || p.Filter->GetNumberOfOutputLevels() == 0)
  {
    const std::string what = obs->Failed ? obs->Message : std::string("pyramid build produced no output");
    Fail(source.empty() ? what : source + ": " + what);
  }
  return p;
}

vtkSmartPointer<vtkImageData> Load(const std::string& input, const std::string& grid)
{
  std::string err;
  vtkSmartPointer<vtkImageData> img = ReadVolume(input, err, grid);
  if (!img)
  {
    Fail(err);
  }
  return img;
}

void WriteImage(const std::string& path, const std::vector<float>& image, int w, int h, double pixel)
{
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(w, h, 1);
  out->SetSpacing(pixel, pixel, 1);
  out->SetOrigin(-0.5 * (w - 1) * pixel, -0.5 * (h - 1) * pixel, 0);
  if (EndsWith(path, ".vti"))
  {
    vtkNew<vtkFloatArray> a;
    a->SetName("LineIntegral");
    a->SetNumberOfTuples(static_cast<vtkIdType>(w) * h);
    std::copy(image.begin(), image.end(), a->GetPointer(0));
    out->GetPointData()->SetScalars(a);
    vtkNew<vtkXMLImageDataWriter> wr;
    wr->SetFileName(path.c_str());
    wr->SetInputData(out);
    if (wr->Write() != 1)
    {
      Fail("cannot write '" + path + "'");
    }
    return;
  }
  if (!EndsWith(path, ".png"))
  {
    Fail("output must end in .vti or .png: '" + path + "'", 2);
  }
  float hi = 0;
  for (float v : image)
  {
    hi = std::max(hi, v);
  }
  if (!(hi > 0))
  {
    hi = 1;
  }
  vtkNew<vtkUnsignedCharArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(w) * h);
  for (std::size_t i = 0; i < image.size(); ++i)
  {
    const double t = std::max(0.0, static_cast<double>(image[i])) / hi;
    a->SetValue(static_cast<vtkIdType>(i), static_cast<unsigned char>(std::lround(255 * std::min(1.0, t))));
  }
  out->GetPointData()->SetScalars(a);
  vtkNew<vtkPNGWriter> wr;
  wr->SetFileName(path.c_str());
  wr->SetInputData(out);
  wr->Write();
  if (wr->GetErrorCode() != 0)
  {
    Fail("cannot write '" + path + "'");
  }
}

namespace
{
template <class F>
double RelativeError(const std::vector<float>& img, const wsplat::Screen& s, F ref)
{
  double num = 0, den = 0;
  for (int j = 0; j < s.Height; ++j)
  {
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 p = s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * s.Frame.X +
        (j - 0.5 * (s.Height - 1)) * s.Pixel * s.Frame.Y;
      const double r = ref(p);
      const double e = img[static_cast<std::size_t>(j) * s.Width + i] - r;
      num += e * e;
      den += r * r;
    }
  }
  return den > 0 ? std::sqrt(num / den) : std::sqrt(num);
}
} // namespace

bool HasClosedForm(const std::string& input)
{
  std::string kind;
  int M = 0;
  return ParsePhantom(input, kind, M) && (!PhantomBlobs(kind, M).empty() || kind == "ellipsoid");
}

double ReferenceError(const std::string& input, const std::vector<float>& image, const wsplat::Screen& screen)
{
  std::string kind;
  int M = 0;
  if (!ParsePhantom(input, kind, M))
  {
    return -1;
  }
  const auto blobs = PhantomBlobs(kind, M);
  if (!blobs.empty())
  {
    return RelativeError(image, screen,
      [&](const glm::dvec3& q) { return wsplat::BlobProjection(blobs, q, wsplat::RayDirection(screen, q)); });
  }
  if (kind == "ellipsoid")
  {
    const double c = 0.5 * (M - 1);
    const wsplat::Ellipsoid e{ glm::dvec3(c), glm::dvec3(0.35 * M, 0.25 * M, 0.3 * M), 1.0 };
    return RelativeError(image, screen,
      [&](const glm::dvec3& q) { return wsplat::EllipsoidProjection(e, q, wsplat::RayDirection(screen, q)); });
  }
  return -1;
}

void RequireDisplay(const char* what)
{
  const char* d = std::getenv("DISPLAY");
  if (!d || !*d)
  {
    Fail(std::string(what) + " needs an X display (Debian's VTK renders through GLX): run it under "
      "xvfb-run -a -s \"-screen 0 1280x1024x24\"");
  }
}
} // namespace wsplatcli
