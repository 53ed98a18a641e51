// SPDX-License-Identifier: BSD-3-Clause
// The text headers of wsplatFileCheck.h: MetaImage, NRRD and VTK XML image data.
#include "wsplatFileCheckInternals.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace filecheck
{
// ---------------------------------------------------------------------------------------------
// MetaImage: "Key = Value" lines, ElementDataFile last.
namespace
{
int MetaElementBytes(const std::string& type)
{
  static const std::map<std::string, int> sizes = { { "MET_CHAR", 1 }, { "MET_UCHAR", 1 }, { "MET_SHORT", 2 },
    { "MET_USHORT", 2 }, { "MET_INT", 4 }, { "MET_UINT", 4 }, { "MET_LONG", 4 }, { "MET_ULONG", 4 },
    { "MET_LONG_LONG", 8 }, { "MET_ULONG_LONG", 8 }, { "MET_FLOAT", 4 }, { "MET_DOUBLE", 8 } };
  const auto it = sizes.find(type);
  return it == sizes.end() ? 0 : it->second;
}

/// The "Key = Value" lines up to ElementDataFile; `dataStart` is the byte after that line.
bool ReadMetaFields(const std::string& text, Fields& fields, std::size_t& dataStart, std::string& error)
{
  std::size_t pos = 0;
  dataStart = std::string::npos;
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
  return true;
}

/// NDims, DimSize (3D, or one 2D slice), ElementType and ElementNumberOfChannels.
bool MetaGrid(Fields& fields, FileHeader& h, std::string& error)
{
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
  return true;
}

/// ElementSpacing (or ElementSize), Offset (Position, Origin) and TransformMatrix (Rotation,
/// Orientation: the axes' direction cosines, axis by axis); a negative spacing flips its axis.
bool MetaGeometry(const Fields& fields, FileHeader& h, std::string& error)
{
  std::vector<double> v;
  bool found = false;
  if (!FirstNumbers(fields, { "ElementSpacing", "ElementSize" }, 3, v, found, error))
    return false;
  if (found)
    std::copy(v.begin(), v.begin() + 3, h.Spacing.begin());
  if (!FirstNumbers(fields, { "Offset", "Position", "Origin" }, 3, v, found, error))
    return false;
  if (found)
    std::copy(v.begin(), v.begin() + 3, h.Origin.begin());
  if (!FirstNumbers(fields, { "TransformMatrix", "Rotation", "Orientation" }, 9, v, found, error))
    return false;
  if (found)
    for (int a = 0; a < 3; ++a)
      for (int r = 0; r < 3; ++r)
        h.Direction[3 * r + a] = v[3 * a + r];
  return SettleGeometry(h, error);
}

/// The data the header declares is there: LOCAL after the header, or a detached file (after its
/// HeaderSize); compressed data as long as CompressedDataSize; file lists are left to the reader.
bool MetaDataPresent(const std::string& path, Fields& fields, std::size_t dataStart, const FileHeader& h,
  std::string& error)
{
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
} // namespace

bool CheckMetaImage(const std::string& path, FileHeader& h, std::string& error)
{
  const std::string text = Head(path, HeaderLimit, false);
  Fields fields;
  std::size_t dataStart = 0;
  return ReadMetaFields(text, fields, dataStart, error) && MetaGrid(fields, h, error) &&
    MetaGeometry(fields, h, error) && MetaDataPresent(path, fields, dataStart, h, error);
}

// ---------------------------------------------------------------------------------------------
// NRRD: "NRRD000N" magic, "field: value" lines up to a blank line.
namespace
{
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

/// The magic line and the "field: value" lines up to the blank one (keys in lower case, "datafile"
/// as "data file"); `dataStart` is the byte after the blank line (npos: none, a detached header).
bool ReadNrrdFields(const std::string& text, Fields& fields, std::size_t& dataStart, std::string& error)
{
  if (text.compare(0, 7, "NRRD000") != 0)
  {
    error = text.empty() ? "empty file" : "not a NRRD file (no NRRD000 magic)";
    return false;
  }
  std::size_t pos = text.find('\n');
  dataStart = std::string::npos;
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
  return true;
}

/// type, dimension and sizes (3D, or one 2D slice).
bool NrrdGrid(Fields& fields, FileHeader& h, std::string& error)
{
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
  return true;
}

/// space directions (the axis's direction times its spacing) or spacings, and space origin; a
/// negative spacing flips its axis.
bool NrrdGeometry(Fields& fields, FileHeader& h, std::string& error)
{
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
  return SettleGeometry(h, error);
}

/// The data the header declares is there: raw after the header (and byte skip) or in the data
/// file, gzip in a detached file inflated and counted, ascii present.
bool NrrdDataPresent(const std::string& path, Fields& fields, std::size_t dataStart, const FileHeader& h,
  std::string& error)
{
  const bool detached = fields.count("data file") > 0;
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
} // namespace

bool CheckNrrd(const std::string& path, FileHeader& h, std::string& error)
{
  const std::string text = Head(path, HeaderLimit, false);
  Fields fields;
  std::size_t dataStart = 0;
  if (!ReadNrrdFields(text, fields, dataStart, error))
    return false;
  const bool detached = fields.count("data file") > 0;
  if (dataStart == std::string::npos && !detached)
  {
    error = "truncated NRRD header (no blank line before the data)";
    return false;
  }
  return NrrdGrid(fields, h, error) && NrrdGeometry(fields, h, error) &&
    NrrdDataPresent(path, fields, dataStart, h, error);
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
} // namespace filecheck
} // namespace wsplatcli
