// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatFileCheckInternals.h
 * @brief What the format checks of wsplatFileCheck.h share (private to the CLI, not installed):
 * reading a header, numbers and sizes from its text, the 3D grid rule, the data-present rule,
 * and one check per format (wsplatFileCheckText.cxx: MetaImage, NRRD, VTI;
 * wsplatFileCheckBinary.cxx: NIfTI, OpenVDB, DICOM).
 */
#ifndef wsplatFileCheckInternals_h
#define wsplatFileCheckInternals_h

#include "wsplatFileCheck.h"

#include <cstddef>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

namespace wsplatcli
{
namespace filecheck
{
/// Headers are read up to this many bytes (MetaImage, NRRD).
constexpr std::size_t HeaderLimit = 1 << 20;
/// The fields of a text header, by key.
using Fields = std::map<std::string, std::string>;

std::string Lower(std::string s);
bool HasSuffix(const std::string& s, const std::string& suffix);
std::string Trim(const std::string& s);
/// -1 when the file does not exist or is not a regular file.
long long FileSize(const std::string& path);
std::string Directory(const std::string& path);
/// `name` relative to the folder of `base` (or absolute).
std::string Resolve(const std::string& base, const std::string& name);
/// Every number of `text` (whitespace, commas or parentheses between them); false if any word is
/// not a finite number.
bool Numbers(const std::string& text, std::vector<double>& out);
/// Exactly `n` (0: any number of) sizes in [1, 2^31]; `what` names the field in the error.
bool Sizes(const std::string& text, std::size_t n, std::vector<long long>& out, std::string& error,
  const std::string& what);
/// A 3D grid, or a 2D image as one slice; 1D and 4D with more than one volume are refused.
bool ThreeD(const std::vector<long long>& sizes, FileHeader& h, std::string& error);
double Voxels(const FileHeader& h);
/// "12 bytes", "3.4 MB", "4 GB".
std::string Bytes(double b);
std::string DimsText(const FileHeader& h);
/// The `need` bytes the header declares must be there: `have` are, in `where`.
bool Enough(const FileHeader& h, double have, double need, const std::string& where, std::string& error);
/// Bytes of the inflated gzip stream of `path` (counted, not kept); -1 and `error` on a stream
/// that ends early or is corrupt.
double InflatedSize(const std::string& path, std::string& error);
/// The first `limit` bytes of a (possibly gzip-compressed) file.
std::string Head(const std::string& path, std::size_t limit, bool gz);
/// Spacing signs into the direction matrix: spacing |s|, column negated where s < 0.
void ApplySpacingSigns(FileHeader& h);
/// Every spacing finite and non-zero.
bool CheckSpacing(const FileHeader& h, std::string& error);
/// The header's geometry final: every spacing finite and non-zero, the signs in the direction
/// matrix (ApplySpacingSigns), HasGeometry set.
bool SettleGeometry(FileHeader& h, std::string& error);
/// The first of `keys` present in `fields`, as at least `count` numbers in `out` (`found`); false
/// and `error` when it is present but not that many numbers.
bool FirstNumbers(const Fields& fields, std::initializer_list<const char*> keys, std::size_t count,
  std::vector<double>& out, bool& found, std::string& error);

bool CheckMetaImage(const std::string& path, FileHeader& h, std::string& error);
bool CheckNrrd(const std::string& path, FileHeader& h, std::string& error);
bool CheckVti(const std::string& path, FileHeader& h, std::string& error);
bool CheckNifti(const std::string& path, FileHeader& h, std::string& error);
bool CheckVdb(const std::string& path, std::string& error);
} // namespace filecheck
} // namespace wsplatcli
#endif
