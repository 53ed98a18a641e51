// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatFileCheck.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

namespace wsplatcli
{
namespace
{
/// Headers are read up to this many bytes (MetaImage, NRRD, VTI).
constexpr std::size_t HeaderLimit = 1 << 20;

std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool HasSuffix(const std::string& s, const std::string& suffix)
{
  const std::string l = Lower(s);
  return l.size() >= suffix.size() && l.compare(l.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::string Trim(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos)
    return std::string();
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

/// -1 when the file does not exist or is not a regular file.
long long FileSize(const std::string& path)
{
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode))
    return -1;
  return static_cast<long long>(st.st_size);
}

std::string Directory(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string Resolve(const std::string& base, const std::string& name)
{
  return !name.empty() && name[0] == '/' ? name : Directory(base) + "/" + name;
}

/// Every number of `text` (whitespace, commas or parentheses between them); false if any word is
/// not a finite number.
bool Numbers(const std::string& text, std::vector<double>& out)
{
  std::string t = text;
  for (char& c : t)
    if (c == ',' || c == '(' || c == ')')
      c = ' ';
  std::istringstream in(t);
  std::string w;
  out.clear();
  while (in >> w)
  {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(w.c_str(), &end);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v))
      return false;
    out.push_back(v);
  }
  return true;
}

/// The sizes of a grid: exactly `n` positive integers (a word "none" of NRRD counts as 1).
bool Sizes(const std::string& text, std::size_t n, std::vector<long long>& out, std::string& error,
  const std::string& what)
{
  std::istringstream in(text);
  std::string w;
  out.clear();
  while (in >> w)
  {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(w.c_str(), &end, 10);
    if (end == w.c_str() || *end != '\0' || errno == ERANGE)
    {
      error = what + " '" + Trim(text) + "' is not a list of integers";
      return false;
    }
    if (v < 1 || v > (1LL << 31))
    {
      error = what + " '" + Trim(text) + "': every size must be in [1, 2^31]";
      return false;
    }
    out.push_back(v);
  }
  if (n > 0 && out.size() != n)
  {
    error = what + " '" + Trim(text) + "' has " + std::to_string(out.size()) + " sizes, " + std::to_string(n) +
      " expected";
    return false;
  }
  return true;
}

/// The grid must be 3D: a 2D grid and a 4D one with more than one volume are refused.
bool ThreeD(const std::vector<long long>& sizes, FileHeader& h, std::string& error)
{
  if (sizes.size() < 2)
  {
    error = "is " + std::to_string(sizes.size()) + "D; a 3D volume (or a 2D image, one slice) is needed";
    return false;
  }
  if (sizes.size() == 2)
  {
    h.Dims = { { sizes[0], sizes[1], 1 } }; // one slice (the CLI renders 2D images as such)
    return true;
  }
  long long extra = 1;
  for (std::size_t i = 3; i < sizes.size(); ++i)
    extra *= sizes[i];
  if (extra != 1)
  {
    error = "is " + std::to_string(sizes.size()) + "D (" + std::to_string(extra) +
      " volumes); extract one 3D volume first";
    return false;
  }
  for (int a = 0; a < 3; ++a)
    h.Dims[a] = sizes[a];
  return true;
}

double Voxels(const FileHeader& h)
{
  return static_cast<double>(h.Dims[0]) * static_cast<double>(h.Dims[1]) * static_cast<double>(h.Dims[2]);
}

std::string Bytes(double b)
{
  char s[64];
  if (b >= 1e9)
    std::snprintf(s, sizeof(s), "%.3g GB", b / 1e9);
  else if (b >= 1e6)
    std::snprintf(s, sizeof(s), "%.3g MB", b / 1e6);
  else
    std::snprintf(s, sizeof(s), "%.0f bytes", b);
  return s;
}

std::string DimsText(const FileHeader& h)
{
  return std::to_string(h.Dims[0]) + " x " + std::to_string(h.Dims[1]) + " x " + std::to_string(h.Dims[2]);
}

/// The data of `bytes` bytes must be present: `have` of them are.
bool Enough(const FileHeader& h, double have, double need, const std::string& where, std::string& error)
{
  if (have >= need)
    return true;
  error = "truncated: the header declares " + DimsText(h) + " voxels of " + std::to_string(h.BytesPerVoxel) +
    " bytes (" + Bytes(need) + ") but " + where + " holds " + Bytes(std::max(0.0, have));
  return false;
}

/// Bytes of the inflated gzip stream of `path` from byte 0 (counted, not kept); -1 on a stream that
/// ends early or is corrupt (the bytes before that are not counted as data).
double InflatedSize(const std::string& path, std::string& error)
{
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f)
  {
    error = "cannot be opened";
    return -1;
  }
  std::vector<char> buf(1 << 16);
  double total = 0;
  for (;;)
  {
    const int n = gzread(f, buf.data(), static_cast<unsigned>(buf.size()));
    if (n < 0)
    {
      int code = 0;
      const char* msg = gzerror(f, &code);
      error = std::string("corrupt compressed data (") + (msg ? msg : "zlib error") + ")";
      gzclose(f);
      return -1;
    }
    if (n == 0)
      break;
    total += n;
  }
  int code = 0;
  const char* msg = gzerror(f, &code);
  const bool ok = code == Z_OK || code == Z_STREAM_END;
  const std::string why = msg ? msg : "zlib error"; // gzclose frees msg
  gzclose(f);
  if (!ok)
  {
    error = "truncated or corrupt compressed data (" + why + ")";
    return -1;
  }
  return total;
}

/// The first `limit` bytes of a (possibly gzip-compressed) file.
std::string Head(const std::string& path, std::size_t limit, bool gz)
{
  std::string out;
  if (gz)
  {
    gzFile f = gzopen(path.c_str(), "rb");
    if (!f)
      return out;
    out.resize(limit);
    const int n = gzread(f, &out[0], static_cast<unsigned>(limit));
    gzclose(f);
    out.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return out;
  }
  std::ifstream in(path, std::ios::binary);
  out.resize(limit);
  in.read(&out[0], static_cast<std::streamsize>(limit));
  out.resize(static_cast<std::size_t>(std::max<std::streamsize>(0, in.gcount())));
  return out;
}

/// Spacing signs into the direction matrix: spacing |s|, column negated where s < 0.
void ApplySpacingSigns(FileHeader& h)
{
  for (int a = 0; a < 3; ++a)
  {
    if (h.Spacing[a] < 0)
    {
      h.Spacing[a] = -h.Spacing[a];
      for (int r = 0; r < 3; ++r)
        h.Direction[3 * r + a] = -h.Direction[3 * r + a];
    }
  }
}

bool CheckSpacing(const FileHeader& h, std::string& error)
{
  for (int a = 0; a < 3; ++a)
  {
    if (!(h.Spacing[a] != 0) || !std::isfinite(h.Spacing[a]))
    {
      error = "spacing along axis " + std::to_string(a) + " is " + std::to_string(h.Spacing[a]) +
        "; it must be finite and non-zero";
      return false;
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------------
// MetaImage: "Key = Value" lines, ElementDataFile last.
int MetaElementBytes(const std::string& type)
{
  static const std::map<std::string, int> sizes = { { "MET_CHAR", 1 }, { "MET_UCHAR", 1 }, { "MET_SHORT", 2 },
    { "MET_USHORT", 2 }, { "MET_INT", 4 }, { "MET_UINT", 4 }, { "MET_LONG", 4 }, { "MET_ULONG", 4 },
    { "MET_LONG_LONG", 8 }, { "MET_ULONG_LONG", 8 }, { "MET_FLOAT", 4 }, { "MET_DOUBLE", 8 } };
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

bool CheckMetaImage(const std::string& path, FileHeader& h, std::string& error)
{
  const std::string text = Head(path, HeaderLimit, false);
  std::map<std::string, std::string> fields;
  std::size_t pos = 0, dataStart = std::string::npos;
  while (pos < text.size())
  {
    std::size_t eol = text.find('\n', pos);
    const bool last = eol == std::string::npos;
    const std::string line = text.substr(pos, last ? std::string::npos : eol - pos);
    pos = last ? text.size() : eol + 1;
    const auto eq = line.find('=');
    if (eq == std::string::npos)
    {
      if (Trim(line).empty())
        continue;
      error = "not a MetaImage header (line '" + Trim(line).substr(0, 40) + "' has no '=')";
      return false;
    }
    const std::string key = Trim(line.substr(0, eq)), value = Trim(line.substr(eq + 1));
    fields[key] = value;
    if (key == "ElementDataFile")
    {
      if (last)
      {
        error = "truncated: the header ends inside its ElementDataFile line";
        return false;
      }
      dataStart = pos;
      break;
    }
  }
  if (fields.empty())
  {
    error = "empty or not a MetaImage file";
    return false;
  }
  if (dataStart == std::string::npos)
  {
    error = "truncated MetaImage header: no ElementDataFile line";
    return false;
  }
  if (!fields.count("NDims") || !fields.count("DimSize") || !fields.count("ElementType"))
  {
    error = std::string("MetaImage header lacks ") +
      (!fields.count("NDims") ? "NDims" : !fields.count("DimSize") ? "DimSize" : "ElementType");
    return false;
  }
  std::vector<long long> n;
  if (!Sizes(fields["NDims"], 1, n, error, "NDims"))
    return false;
  std::vector<long long> dims;
  if (!Sizes(fields["DimSize"], static_cast<std::size_t>(n[0]), dims, error, "DimSize") || !ThreeD(dims, h, error))
    return false;
  const int element = MetaElementBytes(fields["ElementType"]);
  if (element == 0)
  {
    error = "unsupported ElementType '" + fields["ElementType"] + "'";
    return false;
  }
  h.Components = 1;
  if (fields.count("ElementNumberOfChannels"))
  {
    std::vector<long long> c;
    if (!Sizes(fields["ElementNumberOfChannels"], 1, c, error, "ElementNumberOfChannels"))
      return false;
    if (c[0] > 64)
    {
      error = "ElementNumberOfChannels " + std::to_string(c[0]) + " is not a volume's";
      return false;
    }
    h.Components = static_cast<int>(c[0]);
  }
  h.BytesPerVoxel = element * h.Components;
  // Geometry: ElementSpacing (or ElementSize), Offset (Position, Origin), TransformMatrix (Rotation,
  // Orientation) = the axes' direction cosines, axis by axis.
  std::vector<double> v;
  for (const char* key : { "ElementSpacing", "ElementSize" })
  {
    if (fields.count(key))
    {
      if (!Numbers(fields[key], v) || v.size() < 3)
      {
        error = std::string(key) + " '" + fields[key] + "' is not 3 numbers";
        return false;
      }
      std::copy(v.begin(), v.begin() + 3, h.Spacing.begin());
      break;
    }
  }
  for (const char* key : { "Offset", "Position", "Origin" })
  {
    if (fields.count(key))
    {
      if (!Numbers(fields[key], v) || v.size() < 3)
      {
        error = std::string(key) + " '" + fields[key] + "' is not 3 numbers";
        return false;
      }
      std::copy(v.begin(), v.begin() + 3, h.Origin.begin());
      break;
    }
  }
  for (const char* key : { "TransformMatrix", "Rotation", "Orientation" })
  {
    if (fields.count(key))
    {
      if (!Numbers(fields[key], v) || v.size() < 9)
      {
        error = std::string(key) + " '" + fields[key] + "' is not 9 numbers";
        return false;
      }
      for (int a = 0; a < 3; ++a)
        for (int r = 0; r < 3; ++r)
          h.Direction[3 * r + a] = v[3 * a + r];
      break;
    }
  }
  if (!CheckSpacing(h, error))
    return false;
  ApplySpacingSigns(h);
  h.HasGeometry = true;
  const double need = Voxels(h) * h.BytesPerVoxel;
  const bool compressed = Lower(fields["CompressedData"]) == "true";
  const bool ascii = fields.count("BinaryData") && Lower(fields["BinaryData"]) == "false";
  const std::string file = fields["ElementDataFile"];
  if (file == "LIST" || file.find('%') != std::string::npos || file.find(' ') != std::string::npos)
    return true; // file lists: the reader checks them
  long long headerSize = 0;
  if (fields.count("HeaderSize"))
  {
    char* end = nullptr;
    headerSize = std::strtoll(fields["HeaderSize"].c_str(), &end, 10);
  }
  const bool local = file == "LOCAL";
  const std::string dataPath = local ? path : Resolve(path, file);
  const long long size = FileSize(dataPath);
  if (size < 0)
  {
    error = "its data file '" + dataPath + "' does not exist";
    return false;
  }
  const double available = local ? static_cast<double>(size) - static_cast<double>(dataStart)
                                 : static_cast<double>(size) - static_cast<double>(std::max(0LL, headerSize));
  const std::string where = local ? "the file" : "'" + dataPath + "'";
  if (ascii)
    return available > 0 || Enough(h, available, 1, where, error);
  if (compressed)
  {
    double stated = 1;
    if (fields.count("CompressedDataSize"))
    {
      std::vector<double> c;
      if (!Numbers(fields["CompressedDataSize"], c) || c.size() != 1 || !(c[0] > 0))
      {
        error = "CompressedDataSize '" + fields["CompressedDataSize"] + "' is not a positive number";
        return false;
      }
      stated = c[0];
    }
    if (available < stated)
    {
      error = "truncated: the header declares " + Bytes(stated) + " of compressed data but " + where + " holds " +
        Bytes(std::max(0.0, available));
      return false;
    }
    return true;
  }
  return Enough(h, available, need, where, error);
}

// ---------------------------------------------------------------------------------------------
// NRRD: "NRRD000N" magic, "field: value" lines up to a blank line.
int NrrdTypeBytes(const std::string& t)
{
  const std::string s = Lower(Trim(t));
  static const std::map<std::string, int> sizes = { { "signed char", 1 }, { "int8", 1 }, { "int8_t", 1 },
    { "uchar", 1 }, { "unsigned char", 1 }, { "uint8", 1 }, { "uint8_t", 1 }, { "short", 2 }, { "short int", 2 },
    { "signed short", 2 }, { "signed short int", 2 }, { "int16", 2 }, { "int16_t", 2 }, { "ushort", 2 },
    { "unsigned short", 2 }, { "unsigned short int", 2 }, { "uint16", 2 }, { "uint16_t", 2 }, { "int", 4 },
    { "signed int", 4 }, { "int32", 4 }, { "int32_t", 4 }, { "uint", 4 }, { "unsigned int", 4 }, { "uint32", 4 },
    { "uint32_t", 4 }, { "longlong", 8 }, { "long long", 8 }, { "long long int", 8 }, { "signed long long", 8 },
    { "signed long long int", 8 }, { "int64", 8 }, { "int64_t", 8 }, { "ulonglong", 8 },
    { "unsigned long long", 8 }, { "unsigned long long int", 8 }, { "uint64", 8 }, { "uint64_t", 8 },
    { "float", 4 }, { "double", 8 } };
  const auto it = sizes.find(s);
  return it == sizes.end() ? 0 : it->second;
}

bool CheckNrrd(const std::string& path, FileHeader& h, std::string& error)
{
  const std::string text = Head(path, HeaderLimit, false);
  if (text.compare(0, 7, "NRRD000") != 0)
  {
    error = text.empty() ? "empty file" : "not a NRRD file (no NRRD000 magic)";
    return false;
  }
  std::map<std::string, std::string> fields;
  std::size_t pos = text.find('\n');
  std::size_t dataStart = std::string::npos;
  while (pos != std::string::npos && pos + 1 <= text.size())
  {
    ++pos;
    const std::size_t eol = text.find('\n', pos);
    const std::string line = text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    if (Trim(line).empty())
    {
      dataStart = eol == std::string::npos ? text.size() : eol + 1;
      break;
    }
    if (line[0] != '#')
    {
      const auto colon = line.find(':');
      if (colon == std::string::npos)
      {
        error = "NRRD header line '" + Trim(line).substr(0, 40) + "' has no ':'";
        return false;
      }
      std::string key = Lower(Trim(line.substr(0, colon))), value = line.substr(colon + 1);
      if (!value.empty() && value[0] == '=')
        continue; // key/value pairs (key:=value)
      if (key == "datafile")
        key = "data file";
      fields[key] = Trim(value);
    }
    pos = eol;
  }
  const bool detached = fields.count("data file") > 0;
  if (dataStart == std::string::npos && !detached)
  {
    error = "truncated NRRD header (no blank line before the data)";
    return false;
  }
  for (const char* key : { "type", "dimension", "sizes" })
  {
    if (!fields.count(key))
    {
      error = std::string("NRRD header lacks '") + key + "'";
      return false;
    }
  }
  std::vector<long long> n, dims;
  if (!Sizes(fields["dimension"], 1, n, error, "dimension") ||
    !Sizes(fields["sizes"], static_cast<std::size_t>(n[0]), dims, error, "sizes") || !ThreeD(dims, h, error))
    return false;
  h.BytesPerVoxel = NrrdTypeBytes(fields["type"]);
  if (h.BytesPerVoxel == 0)
  {
    error = "unsupported NRRD type '" + fields["type"] + "'";
    return false;
  }
  std::vector<double> v;
  if (fields.count("space directions"))
  {
    // One vector per axis, the axis's direction times its spacing.
    if (!Numbers(fields["space directions"], v) || v.size() < 9)
    {
      error = "space directions '" + fields["space directions"] + "' are not three 3D vectors";
      return false;
    }
    for (int a = 0; a < 3; ++a)
    {
      const double len = std::sqrt(v[3 * a] * v[3 * a] + v[3 * a + 1] * v[3 * a + 1] + v[3 * a + 2] * v[3 * a + 2]);
      if (!(len > 0))
      {
        error = "space direction of axis " + std::to_string(a) + " is zero";
        return false;
      }
      h.Spacing[a] = len;
      for (int r = 0; r < 3; ++r)
        h.Direction[3 * r + a] = v[3 * a + r] / len;
    }
  }
  else if (fields.count("spacings"))
  {
    if (!Numbers(fields["spacings"], v) || v.size() < 3)
    {
      error = "spacings '" + fields["spacings"] + "' are not 3 numbers";
      return false;
    }
    std::copy(v.begin(), v.begin() + 3, h.Spacing.begin());
  }
  if (fields.count("space origin"))
  {
    if (!Numbers(fields["space origin"], v) || v.size() < 3)
    {
      error = "space origin '" + fields["space origin"] + "' is not 3 numbers";
      return false;
    }
    std::copy(v.begin(), v.begin() + 3, h.Origin.begin());
  }
  if (!CheckSpacing(h, error))
    return false;
  ApplySpacingSigns(h);
  h.HasGeometry = true;
  const std::string encoding = Lower(fields.count("encoding") ? fields["encoding"] : "raw");
  const std::string file = detached ? fields["data file"] : std::string();
  if (detached && (file == "LIST" || file.find('%') != std::string::npos || file.find(' ') != std::string::npos))
    return true; // file lists: the reader checks them
  const std::string dataPath = detached ? Resolve(path, file) : path;
  const long long size = FileSize(dataPath);
  if (size < 0)
  {
    error = "its data file '" + dataPath + "' does not exist";
    return false;
  }
  const double need = Voxels(h) * h.BytesPerVoxel;
  const std::string where = detached ? "'" + dataPath + "'" : "the file";
  long long skip = 0;
  if (fields.count("byte skip"))
  {
    char* end = nullptr;
    skip = std::strtoll(fields["byte skip"].c_str(), &end, 10);
  }
  if (encoding == "raw")
  {
    const double available =
      static_cast<double>(size) - (detached ? 0.0 : static_cast<double>(dataStart)) - (skip > 0 ? double(skip) : 0.0);
    return Enough(h, available, need, where, error);
  }
  if (encoding == "gzip" || encoding == "gz")
  {
    if (!detached)
    {
      error = "gzip-encoded data inside a .nrrd file is not supported (use raw encoding or a detached .nhdr)";
      return false;
    }
    std::string why;
    const double inflated = InflatedSize(dataPath, why);
    if (inflated < 0)
    {
      error = "'" + dataPath + "': " + why;
      return false;
    }
    return Enough(h, inflated, need, where + " (inflated)", error);
  }
  if (encoding == "ascii" || encoding == "text" || encoding == "txt")
  {
    const double available = static_cast<double>(size) - (detached ? 0.0 : static_cast<double>(dataStart));
    return available > 0 || Enough(h, available, 1, where, error);
  }
  error = "NRRD encoding '" + encoding + "' is not supported (raw, ascii, or gzip in a detached .nhdr)";
  return false;
}

// ---------------------------------------------------------------------------------------------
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

bool CheckNifti(const std::string& path, FileHeader& h, std::string& error)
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
  if (two && b.size() < 540)
  {
    error = "truncated NIfTI-2 header (" + std::to_string(b.size()) + " of 540 bytes)";
    return false;
  }
  std::vector<long long> dim(8);
  int datatype = 0, bitpix = 0;
  double voxOffset = 0;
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

// ---------------------------------------------------------------------------------------------
// VTK XML image data: the WholeExtent attribute; the arrays are left to the reader.
bool CheckVti(const std::string& path, FileHeader& h, std::string& error)
{
  const std::string text = Head(path, 1 << 16, false);
  if (text.find("<VTKFile") == std::string::npos)
  {
    error = text.empty() ? "empty file" : "not a VTK XML file (no <VTKFile>)";
    return false;
  }
  const auto image = text.find("<ImageData");
  const auto at = image == std::string::npos ? image : text.find("WholeExtent=\"", image);
  if (at == std::string::npos)
  {
    error = "not a VTK XML image (no ImageData WholeExtent)";
    return false;
  }
  const auto end = text.find('"', at + 13);
  std::vector<double> e;
  if (end == std::string::npos || !Numbers(text.substr(at + 13, end - at - 13), e) || e.size() != 6)
  {
    error = "ImageData WholeExtent is not 6 integers";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    const double n = e[2 * a + 1] - e[2 * a] + 1;
    if (!(n >= 1) || n > double(1LL << 31))
    {
      error = "ImageData WholeExtent has " + std::to_string(static_cast<long long>(n)) + " points along axis " +
        std::to_string(a);
      return false;
    }
    h.Dims[a] = static_cast<long long>(n);
  }
  // The pieces must cover the whole extent (a reader fills the rest with whatever memory held).
  double covered = 0;
  for (std::size_t p = text.find("<Piece"); p != std::string::npos; p = text.find("<Piece", p + 6))
  {
    const auto q = text.find("Extent=\"", p);
    const auto qe = q == std::string::npos ? q : text.find('"', q + 8);
    std::vector<double> pe;
    if (qe == std::string::npos || !Numbers(text.substr(q + 8, qe - q - 8), pe) || pe.size() != 6)
    {
      error = "a Piece without a valid Extent";
      return false;
    }
    double n = 1;
    for (int a = 0; a < 3; ++a)
    {
      if (pe[2 * a] < e[2 * a] || pe[2 * a + 1] > e[2 * a + 1] || pe[2 * a + 1] < pe[2 * a])
      {
        error = "a Piece extent lies outside the WholeExtent";
        return false;
      }
      n *= pe[2 * a + 1] - pe[2 * a] + 1;
    }
    covered += n;
  }
  if (covered < Voxels(h))
  {
    error = "its pieces hold " + std::to_string(static_cast<long long>(covered)) + " of the WholeExtent's " +
      std::to_string(static_cast<long long>(Voxels(h))) + " points";
    return false;
  }
  h.BytesPerVoxel = 4;
  return true;
}

// ---------------------------------------------------------------------------------------------
// OpenVDB: the archive header, the file's metadata and the grid descriptors (io/Archive, io/File),
// every length and offset inside the file, before OpenVDB (which allocates from what it reads).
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

double MemoryNeeded(double voxels, int bytesPerVoxel)
{
  // The stored data, the float volume and the pyramid: level 0 coefficients (float), the coarser
  // levels (1/7 more), the detail energies and the transforms' temporaries (measured peak: about
  // 30 bytes per voxel, docs/performance.md).
  return voxels * (bytesPerVoxel + 30.0);
}

double AvailableMemory()
{
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  while (in >> key >> kb)
  {
    if (key == "MemAvailable:")
      return kb * 1024.0;
    in.ignore(256, '\n');
  }
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * page : 1e18;
}

bool CheckMemory(const std::array<long long, 3>& dims, int bytesPerVoxel, std::string& error)
{
  const double voxels = static_cast<double>(dims[0]) * dims[1] * dims[2];
  const double need = MemoryNeeded(voxels, bytesPerVoxel), have = AvailableMemory();
  if (need > have)
  {
    error = std::to_string(dims[0]) + " x " + std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
      " voxels need about " + Bytes(need) + " of memory; " + Bytes(have) + " are available";
    return false;
  }
  return true;
}

bool CheckVolumeFile(const std::string& path, FileHeader& header, std::string& error)
{
  header = FileHeader();
  const long long size = FileSize(path);
  if (size < 0)
  {
    error = "no such file";
    return false;
  }
  if (size == 0)
  {
    error = "empty file";
    return false;
  }
  bool ok = true;
  if (HasSuffix(path, ".mha") || HasSuffix(path, ".mhd"))
    ok = CheckMetaImage(path, header, error);
  else if (HasSuffix(path, ".nrrd") || HasSuffix(path, ".nhdr"))
    ok = CheckNrrd(path, header, error);
  else if (HasSuffix(path, ".nii") || HasSuffix(path, ".nii.gz") || HasSuffix(path, ".hdr") || HasSuffix(path, ".hdr.gz"))
    ok = CheckNifti(path, header, error);
  else if (HasSuffix(path, ".vti"))
    ok = CheckVti(path, header, error);
  else if (HasSuffix(path, ".vdb"))
    return CheckVdb(path, error);
  else
    return true;
  // The data is all there (or left to the reader): does the volume fit in memory?
  return ok && (header.Dims[0] == 0 || CheckMemory(header.Dims, header.BytesPerVoxel, error));
}

bool CheckWritable(const std::string& path, std::string& error)
{
  struct stat st;
  if (stat(path.c_str(), &st) == 0)
  {
    if (S_ISDIR(st.st_mode))
    {
      error = "is a directory";
      return false;
    }
    if (access(path.c_str(), W_OK) != 0)
    {
      error = std::string("cannot be written (") + std::strerror(errno) + ")";
      return false;
    }
    return true;
  }
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0 && errno == EEXIST)
    return true; // made a moment ago (another MPI rank checking the same path)
  if (fd < 0)
  {
    error = std::string("cannot be created (") + std::strerror(errno) + ")";
    return false;
  }
  close(fd);
  unlink(path.c_str());
  return true;
}
} // namespace wsplatcli
