// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatIO.h"

#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageReader2.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkNew.h"
#include "vtkNrrdReader.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkType.h"
#include "vtkExtractVOI.h"
#include "vtkInformation.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkXMLImageDataReader.h"

#include "wsplatFileCheck.h"
#include "wsplatPhantom.h"
#include "wsplatVtkLog.h"
#ifdef WSPLAT_HAVE_OPENVDB
#include "vtkCommand.h"
#include "vtkOpenVDBReader.h"
#endif

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <vector>

namespace wsplatcli
{
namespace
{
bool EndsWith(std::string s, const std::string& suffix)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
/// The reader of a .vti or .mha/.mhd file (formats whose readers honour extent requests), or null.
vtkSmartPointer<vtkAlgorithm> StreamingReader(const std::string& input)
{
  if (EndsWith(input, ".vti"))
  {
    auto r = vtkSmartPointer<vtkXMLImageDataReader>::New();
    r->SetFileName(input.c_str());
    return r;
  }
  if (EndsWith(input, ".mha") || EndsWith(input, ".mhd"))
  {
    auto r = vtkSmartPointer<vtkMetaImageReader>::New();
    r->SetFileName(input.c_str());
    return r;
  }
  return nullptr;
}

} // namespace

std::vector<wsplat::GaussianBlob> PhantomBlobs(const std::string& kind, int M)
{
  if (kind == "blob")
  {
    // One small blob (sigma = M / 48), a little off the centre.
    return { { glm::dvec3(0.47 * M, 0.52 * M, 0.49 * M), M / 48.0, 1.0 } };
  }
  if (kind == "sparse")
  {
    // 40 small blobs (sigma = M/64) at fixed pseudo-random places, about 5 % of the box above
    // 1e-3 of the peak.
    std::vector<wsplat::GaussianBlob> blobs;
    unsigned seed = 7;
    auto next = [&seed]() {
      seed = seed * 1664525u + 1013904223u;
      return (seed >> 8) / 16777216.0;
    };
    for (int b = 0; b < 40; ++b)
    {
      const double x = 0.15 * M + 0.7 * M * next(), y = 0.15 * M + 0.7 * M * next(), z = 0.15 * M + 0.7 * M * next();
      blobs.push_back({ glm::dvec3(x, y, z), M / 64.0, 0.5 + next() });
    }
    return blobs;
  }
  if (kind == "blobs")
  {
    return wsplat::DefaultBlobs(M);
  }
  return {};
}

namespace
{
/// Smooth noise filling the box: uniform values in [0, 1) (a fixed LCG) smoothed by a separable
/// binomial filter [1 4 6 4 1] / 16 applied twice per axis (edges clamped).
void NoiseValues(int M, float* out)
{
  const std::size_t n = static_cast<std::size_t>(M) * M * M;
  std::vector<float> v(n), t(n);
  unsigned seed = 11;
  for (float& x : v)
  {
    seed = seed * 1664525u + 1013904223u;
    x = static_cast<float>((seed >> 8) / 16777216.0);
  }
  const std::size_t stride[3] = { 1, static_cast<std::size_t>(M), static_cast<std::size_t>(M) * M };
  const float w[5] = { 1 / 16.f, 4 / 16.f, 6 / 16.f, 4 / 16.f, 1 / 16.f };
  for (int pass = 0; pass < 6; ++pass)
  {
    const int axis = pass % 3;
    for (std::size_t i = 0; i < n; ++i)
    {
      const int k = static_cast<int>((i / stride[axis]) % M);
      float s = 0;
      for (int d = -2; d <= 2; ++d)
      {
        const int kk = std::min(M - 1, std::max(0, k + d));
        s += w[d + 2] * v[i + (static_cast<std::ptrdiff_t>(kk) - k) * static_cast<std::ptrdiff_t>(stride[axis])];
      }
      t[i] = s;
    }
    v.swap(t);
  }
  std::copy(v.begin(), v.end(), out);
}
} // namespace

bool ParsePhantom(const std::string& input, std::string& kind, int& size)
{
  const std::string prefix = "phantom:";
  if (input.compare(0, prefix.size(), prefix) != 0)
  {
    return false;
  }
  std::string rest = input.substr(prefix.size());
  size = 128;
  const auto colon = rest.find(':');
  kind = rest.substr(0, colon);
  if (colon != std::string::npos)
  {
    try
    {
      size = std::stoi(rest.substr(colon + 1));
    }
    catch (...)
    {
      size = -1;
    }
  }
  return true;
}

namespace
{
/// A built-in phantom of kind `kind` and size M^3 (ReadVolume's phantom:NAME[:M]).
vtkSmartPointer<vtkImageData> MakePhantom(const std::string& kind, int M, const std::string& input, std::string& error)
{
  if (M < 1 || M > 2048)
  {
    error = "phantom size must be in [1, 2048]: " + input;
    return nullptr;
  }
  if (kind != "blobs" && kind != "ellipsoid" && kind != "sparse" && kind != "blob" && kind != "noise")
  {
    error = "unknown phantom '" + kind +
      "' (use phantom:blobs[:M], phantom:ellipsoid[:M], phantom:sparse[:M], phantom:blob[:M] or phantom:noise[:M])";
    return nullptr;
  }
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(M, M, M);
  vtkNew<vtkFloatArray> a;
  a->SetName("density");
  a->SetNumberOfTuples(static_cast<vtkIdType>(M) * M * M);
  float* p = a->GetPointer(0);
  if (kind == "noise")
  {
    NoiseValues(M, p);
  }
  else
  {
    const std::vector<wsplat::GaussianBlob> blobs = PhantomBlobs(kind, M);
    const double c = 0.5 * (M - 1);
    const wsplat::Ellipsoid e{ glm::dvec3(c), glm::dvec3(0.35 * M, 0.25 * M, 0.3 * M), 1.0 };
    // Air: "sparse" below 1e-6, "blob" below 1e-9 (exact zeros).
    const float air = kind == "sparse" ? 1e-6f : kind == "blob" ? 1e-9f : 0.0f;
    for (int z = 0; z < M; ++z)
    {
      for (int y = 0; y < M; ++y)
      {
        for (int x = 0; x < M; ++x)
        {
          const glm::dvec3 q(x, y, z);
          float v = static_cast<float>(kind == "ellipsoid" ? wsplat::EllipsoidValue(e, q) : wsplat::BlobValue(blobs, q));
          *p++ = v < air ? 0.0f : v;
        }
      }
    }
  }
  img->GetPointData()->SetScalars(a);
  return img;
}

/// The VTK reader of INPUT by its file type, or null and `error`.
vtkSmartPointer<vtkAlgorithm> ReaderFor(const std::string& input, const std::string& grid, std::string& error)
{
  vtkSmartPointer<vtkAlgorithm> reader = StreamingReader(input); // .vti, .mha, .mhd
  if (reader)
  {
    // nothing more to set
  }
  else if (EndsWith(input, ".nii") || EndsWith(input, ".nii.gz") || EndsWith(input, ".hdr"))
  {
    auto r = vtkSmartPointer<vtkNIFTIImageReader>::New();
    r->SetFileName(input.c_str());
    reader = r;
  }
#ifdef WSPLAT_HAVE_OPENVDB
  else if (EndsWith(input, ".vdb"))
  {
    auto r = vtkSmartPointer<vtkOpenVDBReader>::New();
    r->SetFileName(input.c_str());
    if (!grid.empty())
    {
      r->SetGridName(grid.c_str());
    }
    r->LevelSetToDensityOn();
    reader = r;
  }
#else
  else if (EndsWith(input, ".vdb"))
  {
    error = input + ": .vdb input needs the OpenVDB module (this wsplat was built with "
      "WSPLAT_OPENVDB=OFF)";
    return nullptr;
  }
#endif
  else if (EndsWith(input, ".nrrd") || EndsWith(input, ".nhdr"))
  {
    auto r = vtkSmartPointer<vtkNrrdReader>::New();
    r->SetFileName(input.c_str());
    reader = r;
  }
  else
  {
    error = input + ": unsupported file type (use .vti, .mha, .mhd, .nii, .nii.gz, .nrrd, .vdb, a DICOM directory or phantom:NAME)";
    return nullptr;
  }
  return reader;
}

/// NIfTI's physical values and placement: the rescale slope and intercept applied (CT in
/// Hounsfield units), the sform (else qform) as direction matrix and origin (the reader keeps it
/// apart).
vtkSmartPointer<vtkImageData> NiftiPhysical(vtkNIFTIImageReader* nii, vtkSmartPointer<vtkImageData> out)
{
  const double slope = nii->GetRescaleSlope(), intercept = nii->GetRescaleIntercept();
  if ((slope != 0.0 && slope != 1.0) || intercept != 0.0)
  {
    vtkDataArray* sc = out->GetPointData()->GetScalars();
    vtkNew<vtkFloatArray> scaled;
    scaled->SetName(sc->GetName() ? sc->GetName() : "scalars");
    scaled->SetNumberOfComponents(sc->GetNumberOfComponents());
    scaled->SetNumberOfTuples(sc->GetNumberOfTuples());
    // Typed and threaded (a per-value vtkVariant was 1.3-2 s of a 35 M-voxel CT's load).
    const double a = slope == 0.0 ? 1.0 : slope;
    float* dst = scaled->GetPointer(0);
    const vtkIdType n = sc->GetNumberOfValues();
    switch (sc->GetDataType())
    {
      vtkTemplateMacro({
        const VTK_TT* src = static_cast<const VTK_TT*>(sc->GetVoidPointer(0));
        vtkSMPTools::For(0, n, [&](vtkIdType i0, vtkIdType i1) {
          for (vtkIdType i = i0; i < i1; ++i)
          {
            dst[i] = static_cast<float>(static_cast<double>(src[i]) * a + intercept);
          }
        });
      });
      default:
        for (vtkIdType i = 0; i < n; ++i)
        {
          dst[i] = static_cast<float>(sc->GetVariantValue(i).ToDouble() * a + intercept);
        }
    }
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->ShallowCopy(out);
    copy->GetPointData()->SetScalars(scaled);
    out = copy;
  }
  vtkMatrix4x4* m = nii->GetSFormMatrix() ? nii->GetSFormMatrix() : nii->GetQFormMatrix();
  if (m)
  {
    vtkNew<vtkMatrix3x3> d;
    double o[3];
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        d->SetElement(r, c, m->GetElement(r, c));
      }
      o[r] = m->GetElement(r, 3);
    }
    // Columns of the sform carry the spacing: normalise them into the direction matrix.
    double s[3];
    out->GetSpacing(s);
    for (int c = 0; c < 3; ++c)
    {
      double len = 0;
      for (int r = 0; r < 3; ++r)
      {
        len += d->GetElement(r, c) * d->GetElement(r, c);
      }
      len = std::sqrt(len);
      if (len > 0)
      {
        for (int r = 0; r < 3; ++r)
        {
          d->SetElement(r, c, d->GetElement(r, c) / len);
        }
      }
    }
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->ShallowCopy(out);
    copy->SetDirectionMatrix(d);
    // Physical position of index (0,0,0) is the sform translation.
    copy->SetOrigin(o);
    out = copy;
  }
  return out;
}

/// A volume file through its VTK reader: the header checked against the file first
/// (wsplatFileCheck.h), every reader error or warning a failure naming the file, the header's
/// geometry where the reader drops it, NIfTI's physical values.
vtkSmartPointer<vtkImageData> ReadFile(const std::string& input, const std::string& grid, std::string& error)
{
  std::ifstream probe(input, std::ios::binary);
  if (!probe.good())
  {
    error = input + ": cannot be opened for reading";
    return nullptr;
  }
  vtkSmartPointer<vtkAlgorithm> reader = ReaderFor(input, grid, error);
  if (!reader)
  {
    return nullptr;
  }
  FileHeader header;
  vtkSmartPointer<vtkImageData> out;
  // What the header promises, against the file, before the reader allocates (wsplatFileCheck.h).
  std::string why;
  if (!CheckVolumeFile(input, header, why))
  {
    error = input + ": " + why;
    return nullptr;
  }
  // Every error or warning of the reader is a failure that names the file.
  const std::size_t mark = vtklog::Count();
  reader->Update();
  auto* r2 = vtkImageReader2::SafeDownCast(reader);
  vtkImageData* img = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
  const std::string problem = vtklog::FirstProblemSince(mark);
  if (!problem.empty() || (r2 && r2->GetErrorCode() != 0) || reader->GetErrorCode() != 0 || !img ||
    img->GetNumberOfPoints() == 0 || !img->GetPointData()->GetScalars())
  {
    error = input + ": " + (problem.empty() ? std::string("could not be read as a volume") : problem);
    return nullptr;
  }
  out = img;
  if (header.HasGeometry)
  {
    // The geometry VTK 9.1's MetaImage and NRRD readers drop (TransformMatrix, space directions,
    // the sign of a spacing): a negative spacing flips its axis in the direction matrix.
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->ShallowCopy(out);
    copy->SetSpacing(header.Spacing.data());
    copy->SetOrigin(header.Origin.data());
    copy->SetDirectionMatrix(header.Direction.data());
    out = copy;
  }
  if (auto* nii = vtkNIFTIImageReader::SafeDownCast(reader))
  {
    out = NiftiPhysical(nii, out);
  }
  return out;
}
} // namespace

vtkSmartPointer<vtkImageData> ReadVolume(const std::string& input, std::string& error, const std::string& grid)
{
  std::string kind;
  int M = 0;
  if (ParsePhantom(input, kind, M))
  {
    return MakePhantom(kind, M, input, error);
  }
  struct stat st;
  if (stat(input.c_str(), &st) != 0)
  {
    error = input + ": no such file or directory";
    return nullptr;
  }
  vtkSmartPointer<vtkImageData> out = S_ISDIR(st.st_mode) ? ReadDicomSeries(input, error) : ReadFile(input, grid, error);
  if (!out)
  {
    return nullptr;
  }
  if (out->GetPointData()->GetScalars()->GetNumberOfComponents() != 1)
  {
    int nc = out->GetPointData()->GetScalars()->GetNumberOfComponents();
    if (EndsWith(input, ".nii") || EndsWith(input, ".nii.gz"))
    {
      error = input + ": a 4D (or vector) volume with " + std::to_string(nc) +
        " components per voxel; extract one volume first (e.g. with fslroi)";
    }
    else
    {
      error = input + ": has " + std::to_string(nc) + " components per voxel; 1 is needed";
    }
    return nullptr;
  }
  return out;
}
bool VolumeDimensions(const std::string& input, std::string& error, const std::string& grid, int dims[3])
{
  std::string kind;
  int M = 0;
  if (ParsePhantom(input, kind, M))
  {
    if (M < 1 || M > 2048)
    {
      error = "phantom size must be in [1, 2048]: " + input;
      return false;
    }
    dims[0] = dims[1] = dims[2] = M;
    return true;
  }
  vtkSmartPointer<vtkAlgorithm> reader = StreamingReader(input);
  if (reader)
  {
    std::ifstream probe(input, std::ios::binary);
    if (!probe.good())
    {
      error = input + ": no such file or directory";
      return false;
    }
    reader->UpdateInformation();
    int we[6];
    reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), we);
    for (int a = 0; a < 3; ++a)
    {
      dims[a] = we[2 * a + 1] - we[2 * a] + 1;
    }
    if (dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
    {
      error = input + ": could not be read as a volume";
      return false;
    }
    return true;
  }
  vtkSmartPointer<vtkImageData> whole = ReadVolume(input, error, grid);
  if (!whole)
  {
    return false;
  }
  whole->GetDimensions(dims);
  return true;
}

vtkSmartPointer<vtkImageData> ReadVolumePiece(const std::string& input, std::string& error,
  const std::string& grid, int zFirst, int zLast, int wholeDims[3])
{
  if (!VolumeDimensions(input, error, grid, wholeDims))
  {
    return nullptr;
  }
  zFirst = std::max(0, zFirst);
  zLast = std::min(wholeDims[2] - 1, zLast);
  std::string kind;
  int M = 0;
  vtkSmartPointer<vtkImageData> piece;
  bool streamed = false;
  int zOffset = 0; // index of global slice 0 in the piece's extent coordinates
  if (ParsePhantom(input, kind, M))
  {
    // Generate the whole phantom's slices zFirst..zLast only (same formula as ReadVolume).
    vtkSmartPointer<vtkImageData> one = ReadVolume("phantom:" + kind + ":" + std::to_string(M), error);
    if (!one)
    {
      return nullptr;
    }
    piece = one; // phantoms are generated whole and cropped: they cost no I/O
  }
  else if (vtkSmartPointer<vtkAlgorithm> reader = StreamingReader(input))
  {
    reader->UpdateInformation();
    int we[6];
    reader->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), we);
    int ext[6] = { we[0], we[1], we[2], we[3], we[4] + zFirst, we[4] + zLast };
    reader->UpdateExtent(ext);
    vtkImageData* out = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
    if (!out || !out->GetPointData()->GetScalars())
    {
      error = input + ": could not be read as a volume";
      return nullptr;
    }
    piece = vtkSmartPointer<vtkImageData>::New();
    piece->ShallowCopy(out);
    streamed = true;
    zOffset = we[4];
  }
  else
  {
    piece = ReadVolume(input, error, grid);
    if (!piece)
    {
      return nullptr;
    }
  }
  // Crop to the slices (a no-op for streamed pieces) and move the extent to start at 0.
  int e[6];
  piece->GetExtent(e);
  vtkNew<vtkExtractVOI> voi;
  voi->SetInputData(piece);
  if (!streamed)
  {
    zOffset = e[4];
  }
  voi->SetVOI(e[0], e[1], e[2], e[3], zOffset + zFirst, zOffset + zLast);
  voi->Update();
  vtkImageData* c = voi->GetOutput();
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->DeepCopy(c);
  int ce[6];
  out->GetExtent(ce);
  double origin[3];
  out->TransformIndexToPhysicalPoint(ce[0], ce[2], ce[4], origin);
  out->SetExtent(0, ce[1] - ce[0], 0, ce[3] - ce[2], 0, ce[5] - ce[4]);
  out->SetOrigin(origin);
  if (out->GetPointData()->GetScalars()->GetNumberOfComponents() != 1)
  {
    error = input + ": has more than one component per voxel; 1 is needed";
    return nullptr;
  }
  return out;
}
} // namespace wsplatcli
