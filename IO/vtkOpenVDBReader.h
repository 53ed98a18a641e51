// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOpenVDBReader
 * @brief   Read one grid of an OpenVDB file as vtkImageData
 *
 * Lists the grids of a .vdb file (GetNumberOfGrids / GetGridName after
 * UpdateInformation) and reads the one named by GridName (default: the
 * first scalar grid) over its active bounding box. Supported value types:
 * float, double, int32, int64, bool and mask (0/1), vec3 as magnitude
 * (default) or as three components. The voxel size and the affine
 * transform give origin, spacing and direction matrix: point (i, j, k)
 * of the output is voxel min + (i, j, k) of the grid, at its world position.
 * Voxels outside the active set hold the grid's background (0 for fog
 * volumes); level sets (GRID_LEVEL_SET class) can be turned into a density
 * with LevelSetToDensity (OpenVDB's sdfToFogVolume: 1 inside, falling to 0
 * across the narrow band), which is what an X-ray needs.
 *
 * Choices against upstream VTK 9.3's vtkOpenVDBReader (which VTK 9.1 lacks):
 * this reader outputs one vtkImageData of one named grid, not a
 * vtkPartitionedDataSetCollection of all grids, because the volume mapper
 * renders one scalar field; it never downsamples; the output type follows
 * the grid (float, double, int, long long, unsigned char for bool/mask).
 *
 * Pieces: the whole extent is the active box of the grid as read (after a level set's
 * conversion), so RequestInformation loads the grid once and keeps it (its sparse tree, not a
 * dense copy) until FileName, GridName, LevelSetToDensity or the file's modification time
 * changes; any sub-extent is then filled from it (CAN_PRODUCE_SUB_EXTENT), so each process of a
 * parallel pipeline holds only its piece. An empty update extent gives an empty image.
 *
 * Errors (vtkErrorMacro, no output): missing or unreadable file, unknown
 * grid name, a non-affine (e.g. frustum) transform, an unsupported value
 * type, an empty grid. Not thread-safe across instances sharing a file.
 *
 * @sa vtkOpenVDBSparseReader vtkSplineWaveletPyramid vtkWaveletSplatVolumeMapper
 */
#ifndef vtkOpenVDBReader_h
#define vtkOpenVDBReader_h

#include "WaveletSplatIOOpenVDBModule.h" // for export macro
#include "vtkImageAlgorithm.h"

#include <memory>
#include <string>
#include <vector>

class WAVELETSPLATIOOPENVDB_EXPORT vtkOpenVDBReader : public vtkImageAlgorithm
{
public:
  static vtkOpenVDBReader* New();
  vtkTypeMacro(vtkOpenVDBReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The .vdb file.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// Grid to read; empty (default) reads the first grid.
  vtkSetStringMacro(GridName);
  vtkGetStringMacro(GridName);
  ///@}

  ///@{
  /// Convert a level set to a fog density (default off: the signed distance is read).
  vtkSetMacro(LevelSetToDensity, vtkTypeBool);
  vtkGetMacro(LevelSetToDensity, vtkTypeBool);
  vtkBooleanMacro(LevelSetToDensity, vtkTypeBool);
  ///@}

  ///@{
  /// Vec3 grids: magnitude (default, 1 component) or the 3 components.
  vtkSetMacro(VectorAsMagnitude, vtkTypeBool);
  vtkGetMacro(VectorAsMagnitude, vtkTypeBool);
  vtkBooleanMacro(VectorAsMagnitude, vtkTypeBool);
  ///@}

  /// Grids of the file (valid after UpdateInformation).
  int GetNumberOfGrids() { return static_cast<int>(this->GridNames.size()); }
  const char* GetGridName(int i);
  /// Value type of grid i as OpenVDB names it ("float", "vec3s", ...).
  const char* GetGridType(int i);

  /// True when the file can be opened as an OpenVDB file.
  static bool CanReadFile(const char* name);

protected:
  vtkOpenVDBReader();
  ~vtkOpenVDBReader() override;
  int FillInputPortInformation(int, vtkInformation*) override { return 1; }
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  char* GridName = nullptr;
  vtkTypeBool LevelSetToDensity = 0;
  vtkTypeBool VectorAsMagnitude = 1;

private:
  vtkOpenVDBReader(const vtkOpenVDBReader&) = delete;
  void operator=(const vtkOpenVDBReader&) = delete;
  std::vector<std::string> GridNames, GridTypes;
  int Extent[6] = { 0, -1, 0, -1, 0, -1 };
  struct LoadedGrid;
  std::unique_ptr<LoadedGrid> Loaded; ///< the grid as read, and what it was read from
  bool Load(std::string& error);
};
#endif
