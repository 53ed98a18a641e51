// SPDX-License-Identifier: BSD-3-Clause
// DICOM series directories (wsplatIO.h, ReadDicomSeries): every file checked, read, sorted by
// position and placed in patient coordinates.
#include "wsplatIO.h"

#include "vtkDICOMImageReader.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"

#include "wsplatFileCheck.h"
#include "wsplatVtkLog.h"

#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace wsplatcli
{
namespace
{
/// One slice of a DICOM series: its image, ImagePositionPatient and position along the normal.
struct Slice
{
  vtkSmartPointer<vtkImageData> Image;
  double Position[3];
  double Along;
};

/// The regular files of `dir`, sorted by name.
std::vector<std::string> DirectoryFiles(const std::string& dir)
{
  std::vector<std::string> files;
  if (DIR* d = opendir(dir.c_str()))
  {
    while (dirent* e = readdir(d))
    {
      const std::string path = dir + "/" + e->d_name;
      struct stat st;
      if (e->d_name[0] != '.' && stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode))
      {
        files.push_back(path);
      }
    }
    closedir(d);
  }
  std::sort(files.begin(), files.end());
  return files;
}

/// Every DICOM file of `dir` read by vtkDICOMImageReader (each checked first, wsplatFileCheck.h),
/// with the first slice's size, orientation and pixel spacing; the series must agree on them.
bool ReadDicomSlices(const std::string& dir, std::vector<Slice>& slices, int dims[3], double orientation[6],
  double pixel[2], std::string& error)
{
  const std::vector<std::string> files = DirectoryFiles(dir);
  vtkNew<vtkDICOMImageReader> probe;
  for (const std::string& f : files)
  {
    std::string why;
    const bool dicomName = LooksLikeDicom(f);
    if (!dicomName && !probe->CanReadFile(f.c_str()))
    {
      continue; // not DICOM (a DICOMDIR, notes, ...)
    }
    if (!CheckDicomFile(f, why) || !probe->CanReadFile(f.c_str()))
    {
      error = f + ": " + (why.empty() ? std::string("not a readable DICOM file") : why);
      return false;
    }
    vtkNew<vtkDICOMImageReader> r;
    r->SetFileName(f.c_str());
    const std::size_t mark = vtklog::Count();
    r->Update();
    vtkImageData* img = r->GetOutput();
    int d[3];
    img->GetDimensions(d);
    const std::string problem = vtklog::FirstProblemSince(mark);
    if (!problem.empty() || r->GetErrorCode() != 0 || img->GetNumberOfPoints() == 0 ||
      !img->GetPointData()->GetScalars())
    {
      error = f + ": " + (problem.empty() ? std::string("could not be read as a DICOM image") : problem);
      return false;
    }
    if (d[2] != 1)
    {
      error = f + ": a multi-frame DICOM file (" + std::to_string(d[2]) +
        " frames); only series of single-frame files are read";
      return false;
    }
    const float* iop = r->GetImageOrientationPatient();
    if (slices.empty())
    {
      std::copy(d, d + 3, dims);
      std::copy(iop, iop + 6, orientation);
      pixel[0] = r->GetPixelSpacing()[0];
      pixel[1] = r->GetPixelSpacing()[1];
    }
    else if (d[0] != dims[0] || d[1] != dims[1])
    {
      error = dir + ": slices of different sizes (more than one series in the directory?)";
      return false;
    }
    else
    {
      for (int k = 0; k < 6; ++k)
      {
        if (std::abs(iop[k] - orientation[k]) > 1e-4)
        {
          error = dir + ": slices with different orientations (more than one series?)";
          return false;
        }
      }
    }
    Slice s;
    s.Image = img;
    const float* ipp = r->GetImagePositionPatient();
    std::copy(ipp, ipp + 3, s.Position);
    slices.push_back(s);
  }
  return true;
}
} // namespace

/**
 * A DICOM series directory as one volume in patient coordinates (DICOM's LPS, as ITK). Each file
 * is read by vtkDICOMImageReader (which applies the rescale slope and intercept and stores rows
 * bottom-up), the slices are sorted by ImagePositionPatient along the slice normal, and the
 * geometry comes from the header: origin = position of the first slice, direction columns = the
 * row and column cosines of ImageOrientationPatient and their cross product, spacing = (column
 * spacing, row spacing, distance between slice positions). PixelSpacing is "row spacing \ column
 * spacing", so x takes its second value (vtkDICOMImageReader's series mode takes the first, and
 * neither orders nor places slices by position).
 */
vtkSmartPointer<vtkImageData> ReadDicomSeries(const std::string& dir, std::string& error)
{
  std::vector<Slice> slices;
  int dims[3] = { 0, 0, 0 };
  double orientation[6] = { 1, 0, 0, 0, 1, 0 }, pixel[2] = { 1, 1 };
  if (!ReadDicomSlices(dir, slices, dims, orientation, pixel, error))
  {
    return nullptr;
  }
  if (slices.empty())
  {
    error = dir + ": holds no DICOM files";
    return nullptr;
  }
  // Direction cosines: row (x, along a row), column (y, down the rows), normal.
  double rowDir[3], colDir[3], normal[3];
  for (int k = 0; k < 3; ++k)
  {
    rowDir[k] = orientation[k];
    colDir[k] = orientation[3 + k];
  }
  normal[0] = rowDir[1] * colDir[2] - rowDir[2] * colDir[1];
  normal[1] = rowDir[2] * colDir[0] - rowDir[0] * colDir[2];
  normal[2] = rowDir[0] * colDir[1] - rowDir[1] * colDir[0];
  const double nlen = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
  if (!(nlen > 0.5))
  {
    error = dir + ": ImageOrientationPatient is degenerate";
    return nullptr;
  }
  for (auto& s : slices)
  {
    s.Along = (s.Position[0] * normal[0] + s.Position[1] * normal[1] + s.Position[2] * normal[2]) / nlen;
  }
  std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.Along < b.Along; });
  double step = 1.0;
  const int nz = static_cast<int>(slices.size());
  if (nz > 1)
  {
    step = (slices.back().Along - slices.front().Along) / (nz - 1);
    for (int k = 1; k < nz; ++k)
    {
      const double gap = slices[k].Along - slices[k - 1].Along;
      if (!(step > 0) || std::abs(gap - step) > 1e-3 * step + 1e-4)
      {
        error = dir + ": slice positions are not evenly spaced (" + std::to_string(gap) + " mm after slice " +
          std::to_string(k - 1) + ", mean " + std::to_string(step) + " mm); duplicate or missing slices?";
        return nullptr;
      }
    }
  }
  // Assemble in file row order (row 0 = the first DICOM row), x fastest.
  const vtkIdType nx = dims[0], ny = dims[1];
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(dims[0], dims[1], nz);
  out->SetSpacing(pixel[1], pixel[0], step);
  out->SetOrigin(slices[0].Position);
  vtkNew<vtkMatrix3x3> direction;
  for (int r = 0; r < 3; ++r)
  {
    direction->SetElement(r, 0, rowDir[r]);
    direction->SetElement(r, 1, colDir[r]);
    direction->SetElement(r, 2, normal[r] / nlen);
  }
  out->SetDirectionMatrix(direction);
  vtkNew<vtkFloatArray> values;
  values->SetName("DICOM");
  values->SetNumberOfTuples(nx * ny * nz);
  float* dst = values->GetPointer(0);
  for (int k = 0; k < nz; ++k)
  {
    vtkDataArray* src = slices[k].Image->GetPointData()->GetScalars();
    for (vtkIdType j = 0; j < ny; ++j)
    {
      for (vtkIdType i = 0; i < nx; ++i)
      {
        *dst++ = static_cast<float>(src->GetComponent(i + nx * (ny - 1 - j), 0));
      }
    }
  }
  out->GetPointData()->SetScalars(values);
  return out;
}
} // namespace wsplatcli
