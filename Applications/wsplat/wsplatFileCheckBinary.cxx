// SPDX-License-Identifier: BSD-3-Clause
// The binary headers of wsplatFileCheck.h: NIfTI/Analyze, OpenVDB and DICOM.
#include "wsplatFileCheckInternals.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace filecheck
{
// ---------------------------------------------------------------------------------------------
namespace
{
// NIfTI-1 / Analyze 7.5 (348-byte header) and NIfTI-2 (540 bytes), possibly gzip-compressed.
template <typename T>
T Get(const std::string& b, std::size_t offset, bool swap)
{
  T v;
  std::memcpy(&v, b.data() + offset, sizeof(T));
  if (swap)
  {
    unsigned char* p = reinterpret_cast<unsigned char*>(&v);
    std::reverse(p, p + sizeof(T));
  }
  return v;
}

int NiftiTypeBytes(int datatype)
{
  switch (datatype)
  {
    case 2: case 256: return 1;           // uint8, int8
    case 4: case 512: return 2;           // int16, uint16
    case 8: case 16: case 768: return 4;  // int32, float32, uint32
    case 64: case 1024: case 1280: return 8; // float64, int64, uint64
    case 128: return 3;                   // RGB24
    case 2304: return 4;                  // RGBA32
    case 32: return 8;                    // complex64
    case 1792: return 16;                 // complex128
    default: return 0;
  }
}

/// The grid, element type and data offset of a NIfTI header (`two`: NIfTI-2).
struct NiftiHeader
{
  bool Two = false;
  double VoxOffset = 0;
};

/// sizeof_hdr (either byte order), dim (3D; a 5th dimension of vector components, or one 2D slice),
/// datatype and bitpix, vox_offset.
bool ReadNiftiHeader(const std::string& path, FileHeader& h, NiftiHeader& n, std::string& error)
{
  const bool gz = HasSuffix(path, ".gz");
  const std::string b = Head(path, 540, gz);
  if (b.size() < 348)
  {
    error = b.empty() ? "empty file" : "truncated NIfTI header (" + std::to_string(b.size()) + " of 348 bytes)";
    return false;
  }
  const int32_t s1 = Get<int32_t>(b, 0, false);
  bool swap = false, two = false;
  if (s1 == 348 || s1 == 540)
    two = s1 == 540;
  else if (Get<int32_t>(b, 0, true) == 348 || Get<int32_t>(b, 0, true) == 540)
  {
    swap = true;
    two = Get<int32_t>(b, 0, true) == 540;
  }
  else
  {
    error = "not a NIfTI or Analyze file (sizeof_hdr " + std::to_string(s1) + ")";
    return false;
  }
  n.Two = two;
  if (two && b.size() < 540)
  {
    error = "truncated NIfTI-2 header (" + std::to_string(b.size()) + " of 540 bytes)";
    return false;
  }
  std::vector<long long> dim(8);
  int datatype = 0, bitpix = 0;
  double& voxOffset = n.VoxOffset;
  if (!two)
  {
    for (int i = 0; i < 8; ++i)
      dim[i] = Get<int16_t>(b, 40 + 2 * i, swap);
    datatype = Get<int16_t>(b, 70, swap);
    bitpix = Get<int16_t>(b, 72, swap);
    voxOffset = Get<float>(b, 108, swap);
  }
  else
  {
    datatype = Get<int16_t>(b, 12, swap);
    bitpix = Get<int16_t>(b, 14, swap);
    for (int i = 0; i < 8; ++i)
      dim[i] = Get<int64_t>(b, 16 + 8 * i, swap);
    voxOffset = static_cast<double>(Get<int64_t>(b, 168, swap));
  }
  if (dim[0] < 1 || dim[0] > 7)
  {
    error = "NIfTI dim[0] = " + std::to_string(dim[0]) + " (must be 1..7)";
    return false;
  }
  std::vector<long long> sizes;
  for (int i = 1; i <= dim[0]; ++i)
  {
    if (dim[i] < 1 || dim[i] > (1LL << 31))
    {
      error = "NIfTI dim[" + std::to_string(i) + "] = " + std::to_string(dim[i]) + " (must be in [1, 2^31])";
      return false;
    }
    sizes.push_back(dim[i]);
  }
  // A 5th dimension of vector components (intent vector, dim[4] = 1) is one volume of vectors.
  h.Components = 1;
  if (sizes.size() >= 5 && sizes[3] == 1)
  {
    h.Components = static_cast<int>(std::min<long long>(sizes[4], 1 << 16));
    sizes.erase(sizes.begin() + 4);
  }
  if (!ThreeD(sizes, h, error))
  {
    if (sizes.size() >= 4)
      error += " (e.g. with fslroi)";
    return false;
  }
  const int element = NiftiTypeBytes(datatype);
  if (element == 0)
  {
    error = "unsupported NIfTI datatype " + std::to_string(datatype);
    return false;
  }
  if (bitpix != 8 * element)
  {
    error = "NIfTI bitpix " + std::to_string(bitpix) + " does not match datatype " + std::to_string(datatype) + " (" +
      std::to_string(8 * element) + " bits)";
    return false;
  }
  h.BytesPerVoxel = element * h.Components;
  return true;
}
} // namespace

bool CheckNifti(const std::string& path, FileHeader& h, std::string& error)
{
  NiftiHeader n;
  if (!ReadNiftiHeader(path, h, n, error))
    return false;
  const bool gz = HasSuffix(path, ".gz"), two = n.Two;
  const double voxOffset = n.VoxOffset;
  const double need = Voxels(h) * h.BytesPerVoxel;
  // Single file (.nii, magic "n+1"/"n+2"): data at vox_offset; a header/image pair: the .img file.
  const bool single = HasSuffix(path, ".nii") || HasSuffix(path, ".nii.gz");
  if (single)
  {
    if (!(voxOffset >= (two ? 540 : 348)) || !(voxOffset < 1e12))
    {
      error = "NIfTI vox_offset " + std::to_string(voxOffset) + " lies inside the header";
      return false;
    }
    double have = 0;
    if (gz)
    {
      std::string why;
      have = InflatedSize(path, why);
      if (have < 0)
      {
        error = why;
        return false;
      }
    }
    else
      have = static_cast<double>(FileSize(path));
    return Enough(h, have - std::floor(voxOffset), need, gz ? "the inflated file" : "the file", error);
  }
  std::string img = path.substr(0, path.size() - (gz ? 7 : 4)) + (gz ? ".img.gz" : ".img");
  if (FileSize(img) < 0 && FileSize(path.substr(0, path.size() - (gz ? 7 : 4)) + ".img.gz") >= 0)
    img = path.substr(0, path.size() - (gz ? 7 : 4)) + ".img.gz";
  if (FileSize(img) < 0)
  {
    error = "its image file '" + img + "' does not exist";
    return false;
  }
  double have = 0;
  if (HasSuffix(img, ".gz"))
  {
    std::string why;
    have = InflatedSize(img, why);
    if (have < 0)
    {
      error = "'" + img + "': " + why;
      return false;
    }
  }
  else
    have = static_cast<double>(FileSize(img));
  return Enough(h, have - std::max(0.0, std::floor(voxOffset)), need, "'" + img + "'", error);
}

// OpenVDB: the archive header, the file's metadata and the grid descriptors (io/Archive, io/File),
// every length and offset inside the file, before OpenVDB (which allocates from what it reads).
namespace
{
struct Cursor
{
  const std::string& B;
  std::size_t At = 0;
  bool Ok = true;
  template <typename T>
  T Read()
  {
    T v{};
    if (!this->Ok || this->At + sizeof(T) > this->B.size())
    {
      this->Ok = false;
      return v;
    }
    std::memcpy(&v, this->B.data() + this->At, sizeof(T));
    this->At += sizeof(T);
    return v;
  }
  void Skip(double n)
  {
    if (!this->Ok || !(n >= 0) || static_cast<double>(this->At) + n > static_cast<double>(this->B.size()))
      this->Ok = false;
    else
      this->At += static_cast<std::size_t>(n);
  }
  std::string String()
  {
    const uint32_t n = this->Read<uint32_t>();
    const std::size_t at = this->At;
    this->Skip(n);
    return this->Ok ? this->B.substr(at, n) : std::string();
  }
};

/// A MetaMap (count, then name, type name and sized value per entry): every length inside the
/// file and every fixed-size value of its type's size. False with `error` otherwise.
bool MetaMapFits(Cursor& c, const std::string& what, std::string& error)
{
  static const std::map<std::string, uint32_t> fixed = { { "bool", 1 }, { "int32", 4 }, { "int64", 8 },
    { "float", 4 }, { "double", 8 }, { "vec2i", 8 }, { "vec2s", 8 }, { "vec2d", 16 }, { "vec3i", 12 },
    { "vec3s", 12 }, { "vec3d", 24 }, { "vec4i", 16 }, { "vec4s", 16 }, { "vec4d", 32 }, { "mat4s", 64 },
    { "mat4d", 128 } };
  const int32_t n = c.Read<int32_t>();
  if (!c.Ok || n < 0 || n > 100000)
  {
    error = c.Ok ? "corrupt OpenVDB " + what + " (" + std::to_string(n) + " entries)" : "truncated OpenVDB " + what;
    return false;
  }
  for (int32_t i = 0; i < n; ++i)
  {
    const std::string name = c.String(), type = c.String();
    const uint32_t size = c.Read<uint32_t>();
    const auto f = fixed.find(type);
    if (!c.Ok || name.empty() || type.empty() || (f != fixed.end() && f->second != size))
    {
      error = "truncated or corrupt OpenVDB " + what + " (entry " + std::to_string(i) + ")";
      return false;
    }
    c.Skip(size);
  }
  if (!c.Ok)
  {
    error = "truncated OpenVDB " + what;
    return false;
  }
  return true;
}

} // namespace

bool CheckVdb(const std::string& path, std::string& error)
{
  const long long size = FileSize(path);
  // The header and descriptors lie at the front (grids follow them): read up to 16 MB of it.
  const std::string b = Head(path, static_cast<std::size_t>(std::min<long long>(size, 16 << 20)), false);
  Cursor c{ b };
  const int64_t magic = c.Read<int64_t>();
  if (!c.Ok || magic != 0x56444220)
  {
    error = "not an OpenVDB file (no VDB magic number)";
    return false;
  }
  const uint32_t version = c.Read<uint32_t>();
  if (version < 213 || version > 224)
  {
    error = "unsupported OpenVDB file version " + std::to_string(version) + " (213..224 are read)";
    return false;
  }
  const uint32_t major = c.Read<uint32_t>(), minor = c.Read<uint32_t>();
  const char offsets = c.Read<char>();
  if (!c.Ok || major < 1 || major > 100 || minor > 1000 || (offsets != 0 && offsets != 1))
  {
    error = "corrupt OpenVDB header (library version " + std::to_string(major) + "." + std::to_string(minor) + ")";
    return false;
  }
  if (version >= 220)
    c.Skip(36); // UUID
  const int32_t metas = c.Read<int32_t>();
  if (!c.Ok || metas < 0 || metas > 100000)
  {
    error = "corrupt OpenVDB file metadata (" + std::to_string(metas) + " entries)";
    return false;
  }
  c.At -= sizeof(int32_t);
  if (!MetaMapFits(c, "file metadata", error))
    return false;
  const int32_t grids = c.Read<int32_t>();
  if (!c.Ok || grids < 0 || grids > 100000)
  {
    error = c.Ok ? "corrupt OpenVDB file (" + std::to_string(grids) + " grids)" : "truncated OpenVDB file metadata";
    return false;
  }
  for (int32_t g = 0; g < grids; ++g)
  {
    const std::string name = c.String(), type = c.String();
    if (version >= 216)
      c.String(); // instance parent
    const int64_t gridPos = c.Read<int64_t>(), blockPos = c.Read<int64_t>(), endPos = c.Read<int64_t>();
    if (!c.Ok)
    {
      error = "truncated or corrupt OpenVDB grid descriptor " + std::to_string(g);
      return false;
    }
    if (type.empty() || gridPos < 0 || blockPos < gridPos || endPos < blockPos || endPos > size)
    {
      error = "corrupt OpenVDB grid descriptor '" + name + "' (data at " + std::to_string(gridPos) + ".." +
        std::to_string(endPos) + " of a " + std::to_string(size) + "-byte file; truncated?)";
      return false;
    }
    if (!offsets)
      break; // grids read in sequence: OpenVDB checks the rest
    // The grid: its compression flags (file version >= 222), then its own metadata.
    if (static_cast<std::size_t>(gridPos) < b.size())
    {
      Cursor m{ b };
      m.At = static_cast<std::size_t>(gridPos);
      if (version >= 222)
        m.Read<uint32_t>();
      if (!MetaMapFits(m, "metadata of grid '" + name + "'", error))
        return false;
    }
    c.At = static_cast<std::size_t>(endPos); // the next descriptor follows the grid
    if (c.At >= b.size())
      break; // beyond the part read: OpenVDB checks the rest
  }
  return true;
}
} // namespace filecheck

// ---------------------------------------------------------------------------------------------
// DICOM
namespace
{
using namespace filecheck;
uint16_t U16(const std::string& b, std::size_t i)
{
  return static_cast<uint16_t>(static_cast<unsigned char>(b[i]) | (static_cast<unsigned char>(b[i + 1]) << 8));
}
uint32_t U32(const std::string& b, std::size_t i)
{
  return static_cast<uint32_t>(U16(b, i)) | (static_cast<uint32_t>(U16(b, i + 2)) << 16);
}

/// The value of a little-endian US element (group, element) at its first occurrence, or -1.
long long DicomUS(const std::string& b, uint16_t group, uint16_t element, std::size_t before)
{
  const char tag[4] = { static_cast<char>(group & 0xff), static_cast<char>(group >> 8),
    static_cast<char>(element & 0xff), static_cast<char>(element >> 8) };
  std::size_t at = 0;
  while ((at = b.find(std::string(tag, 4), at)) != std::string::npos && at + 10 <= std::min(before, b.size()))
  {
    if (b.compare(at + 4, 2, "US") == 0 && U16(b, at + 6) == 2)
      return U16(b, at + 8); // explicit VR
    if (U32(b, at + 4) == 2 && at + 10 <= b.size())
      return U16(b, at + 8); // implicit VR
    ++at;
  }
  return -1;
}
} // namespace

bool LooksLikeDicom(const std::string& path)
{
  if (HasSuffix(path, ".dcm") || HasSuffix(path, ".ima") || HasSuffix(path, ".dicom"))
    return true;
  const std::string b = Head(path, 132, false);
  return b.size() == 132 && b.compare(128, 4, "DICM") == 0;
}

bool CheckDicomFile(const std::string& path, std::string& error)
{
  const long long size = FileSize(path);
  if (size < 0)
  {
    error = "cannot be read";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  std::string b(static_cast<std::size_t>(size), '\0');
  in.read(&b[0], size);
  if (in.gcount() != size)
  {
    error = "cannot be read";
    return false;
  }
  // The pixel data element: its last occurrence (an icon sequence may hold another one earlier).
  const char tag[4] = { '\xe0', '\x7f', '\x10', '\x00' };
  const std::size_t at = b.rfind(std::string(tag, 4));
  if (at == std::string::npos || at + 8 > b.size())
  {
    error = "truncated DICOM file: no pixel data";
    return false;
  }
  std::size_t start = 0;
  uint32_t length = 0;
  const std::string vr = b.substr(at + 4, 2);
  if (vr == "OW" || vr == "OB" || vr == "OF" || vr == "UN" || vr == "OD")
  {
    if (at + 12 > b.size())
    {
      error = "truncated DICOM file: pixel data header cut";
      return false;
    }
    length = U32(b, at + 8);
    start = at + 12;
  }
  else
  {
    length = U32(b, at + 4);
    start = at + 8;
  }
  if (length == 0xffffffffu)
  {
    error = "compressed (encapsulated) pixel data is not supported; decompress the series first (e.g. gdcmconv --raw)";
    return false;
  }
  if (static_cast<double>(start) + length > static_cast<double>(size))
  {
    error = "truncated DICOM file: pixel data of " + std::to_string(length) + " bytes declared, " +
      std::to_string(size - static_cast<long long>(start)) + " present";
    return false;
  }
  const long long rows = DicomUS(b, 0x0028, 0x0010, at), cols = DicomUS(b, 0x0028, 0x0011, at);
  const long long bits = DicomUS(b, 0x0028, 0x0100, at), samples = std::max(1LL, DicomUS(b, 0x0028, 0x0002, at));
  if (rows <= 0 || cols <= 0 || bits <= 0)
  {
    error = "DICOM file without Rows, Columns or BitsAllocated";
    return false;
  }
  const double need = static_cast<double>(rows) * cols * samples * ((bits + 7) / 8);
  if (need > length)
  {
    error = "truncated DICOM file: " + std::to_string(rows) + " x " + std::to_string(cols) + " pixels of " +
      std::to_string(bits) + " bits need " + std::to_string(static_cast<long long>(need)) + " bytes, pixel data has " +
      std::to_string(length);
    return false;
  }
  return true;
}
} // namespace wsplatcli
