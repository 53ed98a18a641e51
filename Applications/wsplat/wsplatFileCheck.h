// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file wsplatFileCheck.h
 * @brief What a volume file's header promises, checked against the file before any reader
 * allocates or reads (no VTK types).
 *
 * Contract. CheckVolumeFile parses the header of a MetaImage (.mha/.mhd), NRRD (.nrrd/.nhdr),
 * NIfTI/Analyze (.nii, .nii.gz, .hdr/.img), VTK XML image (.vti) file or one DICOM file, and refuses
 * (false, `error` saying what is wrong, without the file name) a header that declares no 3D grid
 * (missing, zero, negative or non-numeric sizes; 2D; 4D with more than one volume), an element type
 * it cannot hold, a data file that is missing, or fewer bytes of data than the header declares
 * (raw data: the file size; gzip-compressed NIfTI and NRRD: the inflated stream, counted without
 * storing it). A volume whose voxels cannot fit in the machine's available memory (MemoryNeeded
 * against AvailableMemory) is refused before anything is allocated. Formats whose sizes only
 * their reader knows (compressed .vti appended data, MetaImage/NRRD file lists) pass the header
 * checks and are left to the reader, whose errors the caller turns into failures.
 *
 * The geometry the header states is returned where VTK 9.1's reader loses it: MetaImage's
 * TransformMatrix and signed ElementSpacing, NRRD's space directions, space origin and signed
 * spacings. Negative spacing is not an error: the axis is flipped as the direction matrix says
 * (spacing |s|, direction column negated), the same rule for every format.
 *
 * Thread safety: plain functions; each call reads its own file.
 */
#ifndef wsplatFileCheck_h
#define wsplatFileCheck_h

#include <array>
#include <cstdint>
#include <string>

namespace wsplatcli
{
/// The header's promise of a volume file.
struct FileHeader
{
  std::array<long long, 3> Dims{ { 0, 0, 0 } };
  int BytesPerVoxel = 0; ///< of one stored voxel (all components)
  int Components = 1;
  /// Geometry the header states, for the formats whose VTK 9.1 reader drops part of it.
  bool HasGeometry = false;
  std::array<double, 3> Origin{ { 0, 0, 0 } };
  std::array<double, 3> Spacing{ { 1, 1, 1 } }; ///< signed, as written
  std::array<double, 9> Direction{ { 1, 0, 0, 0, 1, 0, 0, 0, 1 } }; ///< row-major, columns = axes
};

/// Check the header of `path` against the file (see the contract above); false and `error` when
/// the file cannot hold the volume it declares.
bool CheckVolumeFile(const std::string& path, FileHeader& header, std::string& error);

/**
 * One DICOM file: the pixel data element (7FE0,0010) must exist, be uncompressed (a defined
 * length), fit in the file, and hold Rows x Columns x SamplesPerPixel x BitsAllocated / 8 bytes.
 */
bool CheckDicomFile(const std::string& path, std::string& error);
/// Whether `path` looks like a DICOM file (the "DICM" magic at byte 128, or a .dcm/.ima name): a
/// directory's file that looks like one but cannot be read is an error, not skipped.
bool LooksLikeDicom(const std::string& path);

/// Bytes of memory a render of a volume of `voxels` voxels stored at `bytesPerVoxel` needs (the
/// stored data, the float volume and the pyramid's working set), an estimate.
double MemoryNeeded(double voxels, int bytesPerVoxel);
/// MemAvailable of /proc/meminfo (bytes), or physical memory where that is not known.
double AvailableMemory();
/// Refuse (false, `error`) a volume of `voxels` voxels that cannot fit in the available memory.
bool CheckMemory(const std::array<long long, 3>& dims, int bytesPerVoxel, std::string& error);

/// Whether `path` can be written: an existing file writable, or a new one creatable in an
/// existing directory (created and removed again). `error` says why not.
bool CheckWritable(const std::string& path, std::string& error);
} // namespace wsplatcli
#endif
