// SPDX-License-Identifier: BSD-3-Clause
#include "wsplatFileCheck.h"
#include "wsplatFileCheckInternals.h"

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
#include <sstream>
#include <vector>

namespace wsplatcli
{
namespace filecheck
{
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

bool SettleGeometry(FileHeader& h, std::string& error)
{
  if (!CheckSpacing(h, error))
    return false;
  ApplySpacingSigns(h);
  h.HasGeometry = true;
  return true;
}

bool FirstNumbers(const Fields& fields, std::initializer_list<const char*> keys, std::size_t count,
  std::vector<double>& out, bool& found, std::string& error)
{
  found = false;
  for (const char* key : keys)
  {
    const auto it = fields.find(key);
    if (it == fields.end())
      continue;
    if (!Numbers(it->second, out) || out.size() < count)
    {
      error = std::string(key) + " '" + it->second + "' is not " + std::to_string(count) + " numbers";
      return false;
    }
    found = true;
    return true;
  }
  return true;
}
} // namespace filecheck

using namespace filecheck;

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
