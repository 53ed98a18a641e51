// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOpenVDBSparseReader.h"

#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPointData.h"

#include "vtkOpenVDBInternals.h"
#include "vtkOpenVDBReader.h"

#include <set>
#include <tuple>

vtkStandardNewMacro(vtkOpenVDBSparseReader);

namespace
{
/// Cubes (index / size, rounded down) that hold an active voxel or meet an active tile.
template <class GridT>
std::set<std::tuple<int, int, int>> OccupiedCubes(const GridT& grid, int size)
{
  std::set<std::tuple<int, int, int>> cubes;
  auto cube = [size](int v) { return v >= 0 ? v / size : -((-v + size - 1) / size); };
  for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf)
  {
    if (leaf->onVoxelCount() == 0)
    {
      continue;
    }
    if (size % 8 == 0)
    {
      const openvdb::Coord o = leaf->origin(); // 8^3 leaves lie inside one cube
      cubes.emplace(cube(o.x()), cube(o.y()), cube(o.z()));
      continue;
    }
    for (auto v = leaf->cbeginValueOn(); v; ++v)
    {
      const openvdb::Coord c = v.getCoord();
      cubes.emplace(cube(c.x()), cube(c.y()), cube(c.z()));
    }
  }
  // Active tiles above the leaf level.
  auto tiles = grid.tree().cbeginValueOn();
  tiles.setMaxDepth(GridT::TreeType::RootNodeType::LEVEL - 1);
  for (; tiles; ++tiles)
  {
    if (!tiles.isTileValue())
    {
      continue;
    }
    const openvdb::CoordBBox b = tiles.getBoundingBox();
    for (int z = cube(b.min().z()); z <= cube(b.max().z()); ++z)
      for (int y = cube(b.min().y()); y <= cube(b.max().y()); ++y)
        for (int x = cube(b.min().x()); x <= cube(b.max().x()); ++x)
          cubes.emplace(x, y, z);
  }
  return cubes;
}

template <class GridT, class Array>
vtkIdType FillBlocks(const GridT& grid, int size, vtkPartitionedDataSet* out, const double origin[3],
  const double spacing[3], vtkMatrix3x3* direction, const char* name)
{
  const auto cubes = OccupiedCubes(grid, size);
  auto acc = grid.getConstAccessor();
  unsigned int n = 0;
  out->SetNumberOfPartitions(static_cast<unsigned int>(cubes.size()));
  const vtkIdType voxels = static_cast<vtkIdType>(size) * size * size;
  for (const auto& c : cubes)
  {
    const int x0 = std::get<0>(c) * size, y0 = std::get<1>(c) * size, z0 = std::get<2>(c) * size;
    vtkNew<vtkImageData> img;
    img->SetExtent(x0, x0 + size - 1, y0, y0 + size - 1, z0, z0 + size - 1);
    img->SetOrigin(origin);
    img->SetSpacing(spacing);
    img->SetDirectionMatrix(direction);
    vtkNew<Array> values;
    values->SetName(name);
    values->SetNumberOfTuples(voxels);
    auto* dst = values->GetPointer(0);
    for (int z = z0; z < z0 + size; ++z)
      for (int y = y0; y < y0 + size; ++y)
        for (int x = x0; x < x0 + size; ++x)
          *dst++ = static_cast<typename Array::ValueType>(acc.getValue(openvdb::Coord(x, y, z)));
    img->GetPointData()->SetScalars(values);
    out->SetPartition(n++, img);
  }
  return voxels * static_cast<vtkIdType>(cubes.size());
}
} // namespace

vtkOpenVDBSparseReader::vtkOpenVDBSparseReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkOpenVDBSparseReader::~vtkOpenVDBSparseReader()
{
  this->SetFileName(nullptr);
  this->SetGridName(nullptr);
}

int vtkOpenVDBSparseReader::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkPartitionedDataSet* out = vtkPartitionedDataSet::GetData(outputVector);
  out->Initialize();
  this->NumberOfVoxels = 0;
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro("No FileName set.");
    return 0;
  }
  if (!vtkOpenVDBReader::CanReadFile(this->FileName))
  {
    vtkErrorMacro("Cannot read '" << this->FileName << "': missing, unreadable or not an OpenVDB file.");
    return 0;
  }
  openvdb::GridBase::Ptr grid;
  try
  {
    grid = vtkOpenVDBInternals::LoadGrid(this->FileName, this->GridName, this->LevelSetToDensity != 0);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("OpenVDB file '" << this->FileName << "': " << e.what());
    return 0;
  }
  if (!grid->transform().isLinear())
  {
    vtkErrorMacro("Grid '" << grid->getName() << "' has a non-affine transform (" << grid->transform().mapType()
                           << "); only linear transforms map to vtkImageData.");
    return 0;
  }
  if (grid->evalActiveVoxelBoundingBox().empty())
  {
    vtkErrorMacro("Grid '" << grid->getName() << "' has no active voxels.");
    return 0;
  }
  // Index (0, 0, 0) placed by the transform: every block is a window of that one lattice.
  double origin[3], spacing[3], direction[9];
  vtkOpenVDBInternals::BoxGeometry(
    grid->transform(), openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(0)), origin, spacing, direction);
  vtkNew<vtkMatrix3x3> dir;
  dir->DeepCopy(direction);
  const std::string name = grid->getName().empty() ? "density" : grid->getName();
  if (auto g = openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid))
  {
    this->NumberOfVoxels =
      FillBlocks<openvdb::FloatGrid, vtkFloatArray>(*g, this->BlockSize, out, origin, spacing, dir, name.c_str());
  }
  else if (auto g2 = openvdb::gridConstPtrCast<openvdb::DoubleGrid>(grid))
  {
    this->NumberOfVoxels =
      FillBlocks<openvdb::DoubleGrid, vtkDoubleArray>(*g2, this->BlockSize, out, origin, spacing, dir, name.c_str());
  }
  else
  {
    vtkErrorMacro("vtkOpenVDBSparseReader supports float and double grids; grid '"
      << grid->getName() << "' holds " << grid->valueType() << ".");
    return 0;
  }
  return 1;
}

void vtkOpenVDBSparseReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "GridName: " << (this->GridName ? this->GridName : "(first)") << "\n";
  os << indent << "LevelSetToDensity: " << this->LevelSetToDensity << "\n";
  os << indent << "BlockSize: " << this->BlockSize << "\n";
  os << indent << "NumberOfVoxels: " << this->NumberOfVoxels << "\n";
}
