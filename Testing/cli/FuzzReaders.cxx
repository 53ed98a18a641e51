// SPDX-License-Identifier: BSD-3-Clause
// Fuzz test of the CLI's volume input (wsplatIO.h ReadVolume, wsplatFileCheck.h), built with
// AddressSanitizer and UndefinedBehaviorSanitizer.
//
//   FuzzReaders SEEDDIR [--cases N]
//
// SEEDDIR holds valid volumes (.mha, .mhd + .raw, .nrrd, .nii, .nii.gz, .vti, .vdb) and DICOM series
// (directories). For each seed, N mutated copies are read in this process:
// - strict cases, which no reader may accept: truncations (at least 16 bytes cut, anywhere), and
//   header fields set to what no volume can have (sizes zero, negative, huge or missing; unknown
//   element types; a missing data file; NIfTI dims, datatype, bitpix and vox_offset out of range;
//   DICOM rows and pixel-data lengths that the data cannot hold). ReadVolume must refuse every one
//   with a message that starts with the file's name;
// - weak cases: random bytes of the header overwritten; they may still be valid, so the reader
//   may accept them, but never crash, hang or trip a sanitizer.
// Every case runs in a child process (fork) with a hang guard of 5 minutes (its time is reported in
// the table, not asserted: a loaded machine is no failure). OpenVDB's own reader
// allocates from sizes it reads past the end of a truncated file: a release build throws
// std::bad_alloc there, which the reader reports as an error, while ASan aborts on any such request
// (its operator new never throws); a .vdb case that ends in that ASan report inside libopenvdb
// counts as refused ("bad_alloc" column). Prints a table per format; exits 1 on any failure.
#include "wsplatFileCheck.h"
#include "wsplatIO.h"
#include "wsplatVtkLog.h"

#include "vtkPointData.h"

#include <dirent.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
std::string ReadAll(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteAll(const std::string& path, const std::string& data)
{
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
}

std::string Gunzip(const std::string& path)
{
  gzFile f = gzopen(path.c_str(), "rb");
  std::string out;
  char buf[65536];
  int n = 0;
  while (f && (n = gzread(f, buf, sizeof(buf))) > 0)
    out.append(buf, static_cast<std::size_t>(n));
  if (f)
    gzclose(f);
  return out;
}

void Gzip(const std::string& path, const std::string& data)
{
  gzFile f = gzopen(path.c_str(), "wb");
  gzwrite(f, data.data(), static_cast<unsigned>(data.size()));
  gzclose(f);
}

struct Rng
{
  unsigned long long S;
  unsigned Next()
  {
    S = S * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<unsigned>(S >> 33);
  }
  std::size_t Below(std::size_t n) { return n == 0 ? 0 : Next() % n; }
};

/// Replace the value of "Key = value" (MetaImage) or "key: value" (NRRD) on its line.
std::string SetField(const std::string& text, const std::string& key, const std::string& sep, const std::string& value)
{
  const std::size_t at = text.find(key + sep);
  if (at == std::string::npos)
    return std::string();
  const std::size_t eol = text.find('\n', at);
  return text.substr(0, at) + key + sep + value + text.substr(eol);
}

template <typename T>
std::string Put(std::string b, std::size_t offset, T v)
{
  if (offset + sizeof(T) <= b.size())
    std::memcpy(&b[offset], &v, sizeof(T));
  return b;
}

/// Replace the first attribute `name="..."` after `after`.
std::string SetAttribute(const std::string& text, const std::string& name, const std::string& value)
{
  const std::size_t at = text.find(name + "=\"");
  if (at == std::string::npos)
    return std::string();
  const std::size_t end = text.find('"', at + name.size() + 2);
  return text.substr(0, at) + name + "=\"" + value + text.substr(end);
}

/// The offset of a little-endian DICOM tag's value (explicit VR US: tag + 8), or npos.
std::size_t DicomValue(const std::string& b, uint16_t g, uint16_t e)
{
  const char tag[4] = { static_cast<char>(g & 0xff), static_cast<char>(g >> 8), static_cast<char>(e & 0xff),
    static_cast<char>(e >> 8) };
  const std::size_t at = b.find(std::string(tag, 4), 132);
  return at == std::string::npos ? at : at + 8;
}

struct Case
{
  std::string Name;
  bool Strict;
  std::function<void(const std::string& dir)> Make; // writes the mutated input into dir
  std::string Input;                                // the path handed to ReadVolume
};

struct Tally
{
  int Cases = 0, Refused = 0, Accepted = 0, Failures = 0, BadAlloc = 0;
  double Slowest = 0;
};

/// ReadVolume(input) in a child process with an alarm after `seconds` (wall clock): 'A' accepted,
/// 'R' refused (message in `error`), 'C' crashed or timed out (its stderr in `error`).
char ReadInChild(const std::string& input, const std::string& stderrPath, std::string& error, unsigned seconds = 300)
{
  int fd[2];
  if (pipe(fd) != 0)
    return 'C';
  const pid_t pid = fork();
  if (pid == 0)
  {
    close(fd[0]);
    if (!std::freopen(stderrPath.c_str(), "w", stderr))
      _exit(3);
    alarm(seconds);
    // Where a child stood when its guard fired: every step marks the stderr file it leaves.
    std::fprintf(stderr, "[child] started\n");
    std::fflush(stderr);
    wsplatcli::vtklog::Install();
    std::fprintf(stderr, "[child] reading %s\n", input.c_str());
    std::fflush(stderr);
    std::string err;
    vtkSmartPointer<vtkImageData> img = wsplatcli::ReadVolume(input, err);
    std::fprintf(stderr, "[child] read\n");
    const std::string msg = img ? std::string("A") : "R" + err;
    if (write(fd[1], msg.data(), msg.size()) < 0)
      _exit(4);
    close(fd[1]);
    std::fflush(stderr);
    _exit(0);
  }
  close(fd[1]);
  std::string msg;
  char buf[4096];
  ssize_t n = 0;
  while ((n = read(fd[0], buf, sizeof(buf))) > 0)
    msg.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && !msg.empty())
  {
    error = msg.substr(1);
    return msg[0];
  }
  error = (WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status)) : "exit " +
    std::to_string(WEXITSTATUS(status))) + "; stderr: " + ReadAll(stderrPath);
  return 'C';
}

std::string Format(const std::string& seed)
{
  for (const char* ext : { ".nii.gz", ".mha", ".mhd", ".nrrd", ".nii", ".vti", ".vdb" })
  {
    const std::size_t n = std::strlen(ext);
    if (seed.size() > n && seed.compare(seed.size() - n, n, ext) == 0)
      return ext + 1;
  }
  return "dicom";
}
/// A valid input and what the mutations start from.
struct Seed
{
  std::string Name, Path, Format, SeedDir, Work, Out;
  bool Dicom = false, Gz = false;
  std::vector<std::string> Slices; // DICOM: the files of the series
  std::string Bytes, Plain;        // the file (DICOM: its middle slice), and inflated
};

Seed LoadSeed(const std::string& seeds, const std::string& name, const std::string& work)
{
  Seed s;
  s.Name = name;
  s.Path = seeds + "/" + name;
  s.Format = Format(name);
  s.SeedDir = seeds;
  s.Work = work;
  struct stat st;
  stat(s.Path.c_str(), &st);
  s.Dicom = S_ISDIR(st.st_mode);
  if (s.Dicom)
  {
    if (DIR* d = opendir(s.Path.c_str()))
    {
      while (dirent* e = readdir(d))
        if (e->d_name[0] != '.')
          s.Slices.push_back(e->d_name);
      closedir(d);
    }
    std::sort(s.Slices.begin(), s.Slices.end());
  }
  s.Bytes = !s.Dicom          ? ReadAll(s.Path)
    : s.Slices.empty()        ? std::string()
                              : ReadAll(s.Path + "/" + s.Slices[s.Slices.size() / 2]);
  s.Gz = s.Format == "nii.gz";
  s.Plain = s.Gz ? Gunzip(s.Path) : s.Bytes;
  s.Out = work + "/" + (s.Dicom ? std::string("series") : "case." + s.Format);
  return s;
}

/// A case that writes `data` as the seed's mutated copy (DICOM: the middle slice, beside the others).
Case Mutated(const Seed& seed, const std::string& caseName, bool strict, const std::string& data, bool compress)
{
  return { caseName, strict, [seed, data, compress](const std::string&) {
    if (seed.Dicom)
    {
      std::system(("rm -rf '" + seed.Out + "' && mkdir -p '" + seed.Out + "'").c_str());
      for (const std::string& s : seed.Slices)
        WriteAll(seed.Out + "/" + s, s == seed.Slices[seed.Slices.size() / 2] ? data : ReadAll(seed.Path + "/" + s));
    }
    else if (compress)
      Gzip(seed.Out, data);
    else
      WriteAll(seed.Out, data);
    if (seed.Format == "mhd")
    {
      const std::string raw = seed.Name.substr(0, seed.Name.size() - 4) + ".raw";
      WriteAll(seed.Work + "/" + raw, ReadAll(seed.SeedDir + "/" + raw));
    }
  }, seed.Out };
}

/// Header fields no volume can have (strict cases), for the seed's format.
std::vector<std::pair<std::string, std::string>> BadHeaders(const Seed& seed)
{
  const std::string &bytes = seed.Bytes, &plain = seed.Plain, &format = seed.Format;
  const bool dicom = seed.Dicom;
  std::vector<std::pair<std::string, std::string>> bad;
  if (format == "mha" || format == "mhd")
  {
    for (const char* v : { "0 10 10", "10 -10 10", "10 10", "abc 10 10", "99999 99999 99999", "10 10 10 10",
           "1e3 10 10", "2147483648000 1 1" })
      bad.push_back({ std::string("DimSize = ") + v, SetField(bytes, "DimSize", " = ", v) });
    for (const char* v : { "MET_FOO", "", "MET_UCHAR_ARRAY" })
      bad.push_back({ std::string("ElementType = ") + v, SetField(bytes, "ElementType", " = ", v) });
    for (const char* v : { "1", "4", "0", "-3" })
      bad.push_back({ std::string("NDims = ") + v, SetField(bytes, "NDims", " = ", v) });
    bad.push_back({ "ElementNumberOfChannels = 3", SetField(bytes, "ElementType", " = ", "MET_FLOAT\nElementNumberOfChannels = 3") });
    if (format == "mhd")
      bad.push_back({ "missing data file", SetField(bytes, "ElementDataFile", " = ", "nowhere.raw") });
    bad.push_back({ "ElementSpacing = 1 0 1", SetField(bytes, "ElementSpacing", " = ", "1 0 1") });
  }
  else if (format == "nrrd")
  {
    for (const char* v : { "0 10 10", "10 -10 10", "10 10", "x 10 10", "99999 99999 99999", "10 10 10 10" })
      bad.push_back({ std::string("sizes: ") + v, SetField(bytes, "sizes", ": ", v) });
    for (const char* v : { "quaternion", "" })
      bad.push_back({ std::string("type: ") + v, SetField(bytes, "type", ": ", v) });
    for (const char* v : { "1", "4", "0" })
      bad.push_back({ std::string("dimension: ") + v, SetField(bytes, "dimension", ": ", v) });
    for (const char* v : { "bzip2", "hex", "gzip" })
      bad.push_back({ std::string("encoding: ") + v, SetField(bytes, "encoding", ": ", v) });
    bad.push_back({ "data file: nowhere.raw", SetField(bytes, "encoding", ": ", "raw\ndata file: nowhere.raw") });
    bad.push_back({ "type: double", SetField(bytes, "type", ": ", "double") });
  }
  else if (format == "nii" || format == "nii.gz")
  {
    for (int16_t v : { 0, 8, -1 })
      bad.push_back({ "dim[0] = " + std::to_string(v), Put<int16_t>(plain, 40, v) });
    for (int16_t v : { 0, -3, 32767 })
      bad.push_back({ "dim[1] = " + std::to_string(v), Put<int16_t>(plain, 42, v) });
    for (int16_t v : { 0, 3, 9999, 64 })
      bad.push_back({ "datatype = " + std::to_string(v), Put<int16_t>(plain, 70, v) });
    bad.push_back({ "bitpix = 7", Put<int16_t>(plain, 72, 7) });
    for (float v : { 0.0f, 1e9f, -352.0f, 1e30f })
      bad.push_back({ "vox_offset = " + std::to_string(v), Put<float>(plain, 108, v) });
    bad.push_back({ "sizeof_hdr = 0", Put<int32_t>(plain, 0, 0) });
    bad.push_back({ "dim[4] = 5 volumes", Put<int16_t>(Put<int16_t>(plain, 40, 4), 48, 5) });
  }
  else if (format == "vti")
  {
    for (const char* v : { "0 -5 0 9 0 9", "0 99999 0 99999 0 99999", "0 19 0 9 0 9", "a b c d e f", "0 9 0 9" })
      bad.push_back({ std::string("WholeExtent=") + v, SetAttribute(bytes, "WholeExtent", v) });
    bad.push_back({ "Piece Extent beyond the data", SetAttribute(bytes.substr(0, bytes.find("<Piece")) +
      SetAttribute(bytes.substr(bytes.find("<Piece")), "Extent", "0 19 0 19 0 19"), "WholeExtent", "0 19 0 19 0 19") });
    bad.push_back({ "NumberOfComponents=3", SetAttribute(bytes, "NumberOfComponents", "3").empty()
        ? std::string()
        : SetAttribute(bytes, "NumberOfComponents", "3") });
    bad.push_back({ "offset beyond the data", SetAttribute(bytes, "offset", "999999") });
    bad.push_back({ "no ImageData", bytes.substr(0, bytes.find("<ImageData")) });
  }
  else if (format == "vdb")
  {
    bad.push_back({ "magic cleared", Put<uint32_t>(bytes, 0, 0) });
    bad.push_back({ "empty", std::string(1, '\0') });
  }
  else if (dicom)
  {
    const std::size_t rows = DicomValue(bytes, 0x0028, 0x0010), cols = DicomValue(bytes, 0x0028, 0x0011);
    const std::size_t bits = DicomValue(bytes, 0x0028, 0x0100);
    const std::size_t pix = bytes.rfind(std::string("\xe0\x7f\x10\x00", 4));
    if (rows != std::string::npos)
      bad.push_back({ "Rows doubled", Put<uint16_t>(bytes, rows, 2 * static_cast<uint16_t>(static_cast<unsigned char>(bytes[rows]) | (static_cast<unsigned char>(bytes[rows + 1]) << 8))) });
    if (cols != std::string::npos)
      bad.push_back({ "Columns 65535", Put<uint16_t>(bytes, cols, 65535) });
    if (bits != std::string::npos)
      bad.push_back({ "BitsAllocated 32", Put<uint16_t>(bytes, bits, 32) });
    if (pix != std::string::npos)
    {
      bad.push_back({ "pixel data length + 2", Put<uint32_t>(bytes, pix + 8, static_cast<uint32_t>(bytes.size() - pix - 12 + 2)) });
      bad.push_back({ "pixel data length undefined", Put<uint32_t>(bytes, pix + 8, 0xffffffffu) });
      bad.push_back({ "pixel data tag gone", Put<uint32_t>(bytes, pix, 0x12345678u) });
    }
    bad.push_back({ "empty slice", std::string(132, '\0').replace(128, 4, "DICM") });
  }
  return bad;
}

/// Truncations (at least 16 bytes cut; a gzip file: its inflated stream cut and recompressed, or
/// the compressed bytes cut), the bad headers, then random header bytes (weak) up to `perSeed`.
std::vector<Case> MakeCases(const Seed& seed, int perSeed)
{
  std::vector<Case> cases;
  auto emit = [&](const std::string& caseName, bool strict, const std::string& data, bool compress) {
    if (!data.empty())
      cases.push_back(Mutated(seed, caseName, strict, data, compress));
  };
  Rng rng{ std::hash<std::string>()(seed.Name) | 1 };
  const bool gz = seed.Gz;
  for (int k = 0; k < perSeed / 3; ++k)
  {
    const std::string& b = gz && (k % 2) ? seed.Plain : seed.Bytes;
    if (b.size() <= 16)
      break;
    const std::size_t keep = rng.Below(b.size() - 16);
    emit("truncated to " + std::to_string(keep) + (gz && (k % 2) ? " inflated" : "") + " bytes", true, b.substr(0, keep),
      gz && (k % 2));
  }
  for (const auto& b : BadHeaders(seed))
    emit(b.first, true, b.second, gz);
  const std::string& plain = seed.Plain;
  const std::size_t head = std::min<std::size_t>(plain.size(), seed.Format == "vdb" ? 256 : seed.Dicom ? plain.size() : 400);
  while (static_cast<int>(cases.size()) < perSeed && head > 0)
  {
    std::string b = plain;
    const int flips = 1 + static_cast<int>(rng.Below(4));
    for (int f = 0; f < flips; ++f)
      b[rng.Below(head)] = static_cast<char>(rng.Next() & 0xff);
    emit("random header bytes", false, b, gz);
  }
  return cases;
}

/// Run one case in a child; count it in `t`; true when it fails the contract.
bool RunCase(const Seed& seed, const Case& c, Tally& t, int failures)
{
  const std::string& name = seed.Name;
  const std::string& format = seed.Format;
  const std::string& work = seed.Work;
  c.Make(work);
  std::string err;
  const auto t0 = std::chrono::steady_clock::now();
  const char r = ReadInChild(c.Input, work + "/stderr.txt", err);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++t.Cases;
  t.Slowest = std::max(t.Slowest, s);
  bool fail = false;
  if (r == 'A')
  {
    ++t.Accepted;
    fail = c.Strict;
    if (fail)
      std::fprintf(stderr, "FAIL %s (%s): accepted\n", name.c_str(), c.Name.c_str());
  }
  else if (r == 'R')
  {
    ++t.Refused;
    const bool names = err.compare(0, c.Input.size(), c.Input) == 0;
    if (!names || err.find('\n') != std::string::npos)
    {
      fail = true;
      std::fprintf(stderr, "FAIL %s (%s): the message does not start with the file's name on one line: %s\n",
        name.c_str(), c.Name.c_str(), err.c_str());
    }
  }
  else if (format == "vdb" && err.find("libopenvdb") != std::string::npos &&
    (err.find("requested allocation size") != std::string::npos ||
      err.find("allocator is out of memory") != std::string::npos))
  {
    ++t.BadAlloc; // std::bad_alloc in a release build (see the top of this file)
  }
  else
  {
    fail = true;
    std::fprintf(stderr, "FAIL %s (%s): crashed: %s\n", name.c_str(), c.Name.c_str(), err.c_str());
  }
  if (fail && std::getenv("WSPLAT_FUZZ_KEEP"))
  {
    // Keep the failing input for a rerun by hand.
    const std::string keep = std::string(std::getenv("WSPLAT_FUZZ_KEEP")) + "/fail" + std::to_string(failures) + "_" +
      name;
    std::system(("cp -r '" + c.Input + "' '" + keep + "'").c_str());
  }
  return fail;
}

} // namespace

int main(int argc, char** argv)
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: FuzzReaders SEEDDIR [--cases N]\n");
    return 2;
  }
  const std::string seeds = argv[1];
  int perSeed = 60;
  if (argc >= 4 && std::string(argv[2]) == "--cases")
    perSeed = std::max(4, std::atoi(argv[3]));
  std::vector<std::string> inputs;
  if (DIR* d = opendir(seeds.c_str()))
  {
    while (dirent* e = readdir(d))
      if (e->d_name[0] != '.' && std::string(e->d_name).find(".raw") == std::string::npos)
        inputs.push_back(e->d_name);
    closedir(d);
  }
  std::sort(inputs.begin(), inputs.end());
  char tmpl[] = "/tmp/wsplat_fuzz_XXXXXX";
  const std::string work = mkdtemp(tmpl) ? tmpl : "/tmp";
  std::map<std::string, Tally> tally;
  int failures = 0;
  for (const std::string& name : inputs)
  {
    const Seed seed = LoadSeed(seeds, name, work);
    std::string err;
    // The seed itself must read, within the same 5-minute hang guard: a machine stalled on other
    // tests' I/O once held a 1 KB NIfTI seed past 10 s beside a 350 MB write, and the CT seed past
    // 60 s beside two CPU hogs and ctest -j2.
    if (ReadInChild(seed.Path, work + "/stderr.txt", err) != 'A')
    {
      std::fprintf(stderr, "seed %s does not read: %s\n", seed.Path.c_str(), err.c_str());
      ++failures;
      continue;
    }
    Tally& t = tally[seed.Format];
    for (const Case& c : MakeCases(seed, perSeed))
    {
      const bool fail = RunCase(seed, c, t, failures);
      t.Failures += fail;
      failures += fail;
    }
  }
  std::system(("rm -rf '" + work + "'").c_str());
  std::printf("%-8s %6s %8s %9s %9s %9s %10s\n", "format", "cases", "refused", "bad_alloc", "accepted", "failures",
    "slowest_s");
  int total = 0;
  for (const auto& kv : tally)
  {
    std::printf("%-8s %6d %8d %9d %9d %9d %10.3f\n", kv.first.c_str(), kv.second.Cases, kv.second.Refused,
      kv.second.BadAlloc, kv.second.Accepted, kv.second.Failures, kv.second.Slowest);
    total += kv.second.Cases;
  }
  std::printf("%d cases, %d failures\n", total, failures);
  return failures == 0 && total > 0 ? 0 : 1;
}
