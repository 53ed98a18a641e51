// SPDX-License-Identifier: BSD-3-Clause
// Volume input for the wsplat CLI and examples: VTK's readers by file type, plus built-in phantoms.
#ifndef wsplatIO_h
#define wsplatIO_h

#include "vtkImageData.h"
#include "vtkSmartPointer.h"

#include "wsplatPhantom.h"

#include <string>
#include <vector>

namespace wsplatcli
{
/**
 * Read INPUT: .vti, .mha/.mhd, .nii/.nii.gz, .nrrd/.nhdr, .vdb (grid `grid`, default the
 * first; level sets become densities), a DICOM directory, or a
 * built-in phantom "phantom:blobs[:M]" / "phantom:ellipsoid[:M]" / "phantom:sparse[:M]" (40 small
 * blobs in air) / "phantom:blob[:M]" (one small blob, values below 1e-9 set to 0) /
 * "phantom:noise[:M]" (smooth noise filling the box) (M^3, default 128).
 * Returns nullptr and sets `error` on failure.
 */
vtkSmartPointer<vtkImageData> ReadVolume(
  const std::string& input, std::string& error, const std::string& grid = std::string());

/**
 * Read only the slices z in [zFirst, zLast] (global indices, clamped) of INPUT, and report the
 * whole volume's dimensions: phantoms generate just those slices, .vti and .mha/.mhd request that
 * extent from their (streaming) readers, other formats are read whole and cropped. The piece keeps
 * the world placement of its slices (origin moved to slice zFirst).
 */
vtkSmartPointer<vtkImageData> ReadVolumePiece(const std::string& input, std::string& error,
  const std::string& grid, int zFirst, int zLast, int wholeDims[3]);

/// Dimensions of INPUT without reading its voxels where the format allows; false on error.
bool VolumeDimensions(const std::string& input, std::string& error, const std::string& grid, int dims[3]);

/// The Gaussian blobs of phantom KIND of size M ("blobs", "blob", "sparse"; empty otherwise):
/// their closed-form X-ray is the reference of --reference.
std::vector<wsplat::GaussianBlob> PhantomBlobs(const std::string& kind, int M);

/**
 * A DICOM series directory as one volume in patient coordinates (DICOM's LPS): every file checked
 * first (wsplatFileCheck.h), the slices sorted by ImagePositionPatient along the slice normal,
 * the geometry from the header. Returns nullptr and sets `error` on failure.
 */
vtkSmartPointer<vtkImageData> ReadDicomSeries(const std::string& dir, std::string& error);

/// True when INPUT names a built-in phantom; sets its kind and size.
bool ParsePhantom(const std::string& input, std::string& kind, int& size);
} // namespace wsplatcli
#endif
