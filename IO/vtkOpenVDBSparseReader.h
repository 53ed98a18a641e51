// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkOpenVDBSparseReader
 * @brief   Read one grid of an OpenVDB file as image blocks around its active voxels, never densely
 *
 * The output is a vtkPartitionedDataSet of vtkImageData blocks, one per cube of BlockSize^3
 * voxels (aligned to multiples of BlockSize in the grid's index space) that holds an active
 * voxel or meets an active tile. Each block holds the value of every voxel of its cube (inactive
 * ones: the background or tile value). Block extents are the grid's index coordinates, and
 * origin, spacing and direction place index (0, 0, 0) by the grid's affine transform, so all
 * blocks are windows of one lattice (vtkImageData::TransformIndexToPhysicalPoint gives the same
 * world point as vtkOpenVDBReader for the same voxel). Memory is that of the occupied cubes, not
 * of the active bounding box: a sparse cloud in a 4096^3 index box reads as the few cubes it
 * occupies.
 *
 * vtkWaveletSplatVolumeMapper renders this output directly (background 0 outside the blocks).
 * GridName and LevelSetToDensity behave as in vtkOpenVDBReader; float and double grids are
 * supported (others: an error naming the type).
 *
 * Errors (vtkErrorMacro, empty output): missing or unreadable file, unknown grid name,
 * non-affine transform, unsupported value type, a grid without active voxels.
 *
 * @sa vtkOpenVDBReader vtkWaveletSplatVolumeMapper
 */
#ifndef vtkOpenVDBSparseReader_h
#define vtkOpenVDBSparseReader_h

#include "WaveletSplatIOOpenVDBModule.h" // for export macro
#include "vtkPartitionedDataSetAlgorithm.h"

class WAVELETSPLATIOOPENVDB_EXPORT vtkOpenVDBSparseReader : public vtkPartitionedDataSetAlgorithm
{
public:
  static vtkOpenVDBSparseReader* New();
  vtkTypeMacro(vtkOpenVDBSparseReader, vtkPartitionedDataSetAlgorithm);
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
  /// Convert a level set to a fog density (default off).
  vtkSetMacro(LevelSetToDensity, vtkTypeBool);
  vtkGetMacro(LevelSetToDensity, vtkTypeBool);
  vtkBooleanMacro(LevelSetToDensity, vtkTypeBool);
  ///@}

  ///@{
  /// Edge of the blocks in voxels (default 32, range [8, 512]).
  vtkSetClampMacro(BlockSize, int, 8, 512);
  vtkGetMacro(BlockSize, int);
  ///@}

  /// Voxels held by the blocks of the last update (BlockSize^3 per block).
  vtkGetMacro(NumberOfVoxels, vtkIdType);

protected:
  vtkOpenVDBSparseReader();
  ~vtkOpenVDBSparseReader() override;
  int FillInputPortInformation(int, vtkInformation*) override { return 1; }
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  char* GridName = nullptr;
  vtkTypeBool LevelSetToDensity = 0;
  int BlockSize = 32;
  vtkIdType NumberOfVoxels = 0;

private:
  vtkOpenVDBSparseReader(const vtkOpenVDBSparseReader&) = delete;
  void operator=(const vtkOpenVDBSparseReader&) = delete;
};
#endif
