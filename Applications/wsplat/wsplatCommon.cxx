// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatCommon.h"

#include "vtkExecutive.h"
#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkMetaImageWriter.h"
#include "vtkNIFTIImageWriter.h"
#include "vtkPNGWriter.h"
#include "vtkTIFFWriter.h"
#include "vtkUnsignedShortArray.h"
#include "vtkPointData.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLImageDataWriter.h"
#include "vtkXMLMultiBlockDataReader.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatIO.h"
#include "wsplatPhantom.h"
#include "wsplatVtkLog.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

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

PyramidData LoadPyramidFile(const std::string& path, int degree)
{
  PyramidData p;
  const auto t = Clock::now();
  if (access(path.c_str(), R_OK) != 0)
  {
    Fail("'" + path + "': no such file or not readable");
  }
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  vtkNew<ErrorObserver> readErrors;
  reader->AddObserver(vtkCommand::ErrorEvent, readErrors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, readErrors);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (readErrors->Failed || !vtkSplineWaveletPyramid::IsPyramid(reader->GetOutputDataObject(0)))
  {
    Fail("'" + path + "': " +
      (readErrors->Failed ? readErrors->Message : std::string("not a pyramid written by 'wsplat pyramid --output P.vtm'")));
  }
  p.Filter = vtkSmartPointer<vtkSplineWaveletPyramid>::New();
  vtkNew<ErrorObserver> obs;
  p.Filter->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, obs);
  p.Filter->SetInputData(reader->GetOutputDataObject(0));
  p.Filter->SetSplineDegree(degree);
  p.Filter->Update();
  p.Seconds = Since(t);
  if (obs->Failed || p.Filter->GetNumberOfOutputLevels() == 0)
  {
    Fail("'" + path + "': " + (obs->Failed ? obs->Message : std::string("the pyramid has no levels")));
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

bool IsImageOutput(const std::string& path)
{
  for (const char* ext : { ".vti", ".mha", ".mhd", ".nii", ".nii.gz", ".tif", ".tiff", ".png" })
  {
    if (EndsWith(path, ext))
      return true;
  }
  return false;
}

const char* ImageOutputTypes()
{
  return ".vti, .mha, .mhd, .nii, .nii.gz, .tif, .tiff or .png";
}

void WriteImage(const std::string& path, const std::vector<float>& image, int w, int h, double du, double dv,
  const DisplayOptions& display)
{
  if (!IsImageOutput(path))
  {
    Fail(std::string("output must end in ") + ImageOutputTypes() + ": '" + path + "'", 2);
  }
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(w, h, 1);
  out->SetSpacing(du, dv, 1);
  out->SetOrigin(-0.5 * (w - 1) * du, -0.5 * (h - 1) * dv, 0);
  auto written = [&](vtkImageWriter* wr) {
    wr->SetFileName(path.c_str());
    wr->SetInputData(out);
    vtkNew<ErrorObserver> errors;
    wr->AddObserver(vtkCommand::ErrorEvent, errors);
    wr->Write();
    if (wr->GetErrorCode() != 0 || errors->Failed)
    {
      Fail("cannot write '" + path + "'" + (errors->Failed ? ": " + errors->Message : std::string()));
    }
  };
  if (!EndsWith(path, ".png"))
  {
    vtkNew<vtkFloatArray> a;
    a->SetName("LineIntegral");
    a->SetNumberOfTuples(static_cast<vtkIdType>(w) * h);
    std::copy(image.begin(), image.end(), a->GetPointer(0));
    out->GetPointData()->SetScalars(a);
    if (EndsWith(path, ".vti"))
    {
      vtkNew<vtkXMLImageDataWriter> wr;
      wr->SetFileName(path.c_str());
      wr->SetInputData(out);
      if (wr->Write() != 1)
      {
        Fail("cannot write '" + path + "'");
      }
    }
    else if (EndsWith(path, ".mha") || EndsWith(path, ".mhd"))
    {
      vtkNew<vtkMetaImageWriter> wr;
      wr->SetCompression(false);
      written(wr);
    }
    else if (EndsWith(path, ".tif") || EndsWith(path, ".tiff"))
    {
      vtkNew<vtkTIFFWriter> wr;
      written(wr);
    }
    else
    {
      vtkNew<vtkNIFTIImageWriter> wr;
      written(wr);
    }
    return;
  }
  double lo = 0, hi = 0;
  if (display.Window)
  {
    lo = display.Low;
    hi = display.High;
  }
  else
  {
    for (float v : image)
      hi = std::max(hi, static_cast<double>(v));
    if (!(hi > 0))
      hi = 1;
  }
  const double top = display.PngBits == 16 ? 65535.0 : 255.0;
  auto level = [&](float v) {
    double t = (static_cast<double>(v) - lo) / (hi - lo);
    t = std::isfinite(t) ? std::min(1.0, std::max(0.0, t)) : 0.0;
    return std::lround(top * (display.Invert ? 1.0 - t : t));
  };
  const vtkIdType n = static_cast<vtkIdType>(w) * h;
  if (display.PngBits == 16)
  {
    vtkNew<vtkUnsignedShortArray> a;
    a->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
      a->SetValue(i, static_cast<unsigned short>(level(image[static_cast<std::size_t>(i)])));
    out->GetPointData()->SetScalars(a);
  }
  else
  {
    vtkNew<vtkUnsignedCharArray> a;
    a->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
      a->SetValue(i, static_cast<unsigned char>(level(image[static_cast<std::size_t>(i)])));
    out->GetPointData()->SetScalars(a);
  }
  vtkNew<vtkPNGWriter> wr;
  written(wr);
}

namespace
{
template <class S>
double Smallest(const S* v, vtkIdType n)
{
  double m = std::numeric_limits<double>::infinity();
  for (vtkIdType i = 0; i < n; ++i)
  {
    m = std::min(m, static_cast<double>(v[i]));
  }
  return m;
}
} // namespace

vtkSmartPointer<vtkImageData> HounsfieldToAttenuation(vtkImageData* hu, double muWater)
{
  vtkDataArray* s = hu ? hu->GetPointData()->GetScalars() : nullptr;
  if (!s || s->GetNumberOfComponents() != 1)
  {
    Fail("--hu needs a single-component volume");
  }
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->CopyStructure(hu);
  vtkNew<vtkFloatArray> mu;
  mu->SetName("Attenuation");
  const vtkIdType n = s->GetNumberOfTuples();
  mu->SetNumberOfTuples(n);
  switch (s->GetDataType())
  {
    vtkTemplateMacro(wsplat::HounsfieldToAttenuation(static_cast<const VTK_TT*>(s->GetVoidPointer(0)), mu->GetPointer(0),
      static_cast<std::size_t>(n), muWater, wsplat::SMPParallelFor()));
    default:
      Fail(std::string("--hu: unsupported scalar type ") + s->GetDataTypeAsString());
  }
  out->GetPointData()->SetScalars(mu);
  return out;
}

double SmallestValue(vtkImageData* img)
{
  vtkDataArray* s = img ? img->GetPointData()->GetScalars() : nullptr;
  if (!s || s->GetNumberOfTuples() == 0)
  {
    return std::numeric_limits<double>::infinity();
  }
  switch (s->GetDataType())
  {
    vtkTemplateMacro(return Smallest(static_cast<const VTK_TT*>(s->GetVoidPointer(0)),
      s->GetNumberOfTuples() * s->GetNumberOfComponents()));
  }
  return std::numeric_limits<double>::infinity();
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
      const glm::dvec3 p = wsplat::PixelPoint(s, i, j);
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
