// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOpenVDBReader.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "vtkOpenVDBInternals.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>

vtkStandardNewMacro(vtkOpenVDBReader);

namespace
{
using namespace vtkOpenVDBInternals;

template <class GridT, class Out, class Convert>
void Fill(const GridT& grid, const openvdb::CoordBBox& box, Out* out, int comps, Convert convert)
{
  // Every voxel of the box through a cached accessor: active values, and the values of inactive
  // voxels and tiles too (the negative inside of a level set is an inactive tile value).
  auto acc = grid.getConstAccessor();
  std::size_t idx = 0;
  for (int z = box.min().z(); z <= box.max().z(); ++z)
    for (int y = box.min().y(); y <= box.max().y(); ++y)
      for (int x = box.min().x(); x <= box.max().x(); ++x, ++idx)
      {
        convert(acc.getValue(openvdb::Coord(x, y, z)), out + idx * comps);
      }
}
} // namespace

struct vtkOpenVDBReader::LoadedGrid
{
  openvdb::GridBase::Ptr Grid;
  openvdb::CoordBBox Box; ///< active voxels of Grid
  std::string File, Name;
  bool ToDensity = false;
  std::filesystem::file_time_type Time;
};

vtkOpenVDBReader::vtkOpenVDBReader()
{
  this->SetNumberOfInputPorts(0);
}

bool vtkOpenVDBReader::Load(std::string& error)
{
  std::error_code ec;
  const auto time = std::filesystem::last_write_time(this->FileName, ec);
  const std::string name = this->GridName ? this->GridName : "";
  const bool toDensity = this->LevelSetToDensity != 0;
  LoadedGrid* l = this->Loaded.get();
  if (l && l->Grid && l->File == this->FileName && l->Name == name && l->ToDensity == toDensity && !ec && l->Time == time)
  {
    return true;
  }
  this->Loaded.reset();
  try
  {
    auto loaded = std::make_unique<LoadedGrid>();
    loaded->Grid = LoadGrid(this->FileName, this->GridName, toDensity);
    loaded->Box = loaded->Grid->evalActiveVoxelBoundingBox();
    loaded->File = this->FileName;
    loaded->Name = name;
    loaded->ToDensity = toDensity;
    loaded->Time = time;
    this->Loaded = std::move(loaded);
  }
  catch (const std::exception& e)
  {
    error = e.what();
    return false;
  }
  return true;
}

vtkOpenVDBReader::~vtkOpenVDBReader()
{
  this->SetFileName(nullptr);
  this->SetGridName(nullptr);
}

const char* vtkOpenVDBReader::GetGridName(int i)
{
  return (i >= 0 && i < static_cast<int>(this->GridNames.size())) ? this->GridNames[i].c_str() : nullptr;
}

const char* vtkOpenVDBReader::GetGridType(int i)
{
  return (i >= 0 && i < static_cast<int>(this->GridTypes.size())) ? this->GridTypes[i].c_str() : nullptr;
}

bool vtkOpenVDBReader::CanReadFile(const char* name)
{
  if (!name)
  {
    return false;
  }
  std::ifstream in(name, std::ios::binary);
  char magic[8] = { 0 };
  in.read(magic, 8);
  // OpenVDB files start with the 64-bit magic number 0x56444220 ("VDB ").
  return in.good() && static_cast<unsigned char>(magic[0]) == 0x20 && magic[1] == 'B' && magic[2] == 'D' &&
    magic[3] == 'V';
}

int vtkOpenVDBReader::RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro("No FileName set.");
    return 0;
  }
  if (!CanReadFile(this->FileName))
  {
    vtkErrorMacro("Cannot read '" << this->FileName << "': missing, unreadable or not an OpenVDB file.");
    return 0;
  }
  openvdb::GridBase::Ptr grid;
  try
  {
    grid = ReadGrid(this->FileName, this->GridName ? this->GridName : "", &this->GridNames, &this->GridTypes);
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("OpenVDB file '" << this->FileName << "': " << e.what());
    return 0;
  }
  const openvdb::math::Transform& xf = grid->transform();
  if (!xf.isLinear())
  {
    vtkErrorMacro("Grid '" << grid->getName() << "' has a non-affine transform (" << xf.mapType()
                           << "); only linear transforms map to vtkImageData.");
    return 0;
  }
  // The whole extent: the active box of the grid as RequestData reads it (kept for the pieces).
  std::string error;
  if (!this->Load(error))
  {
    vtkErrorMacro("OpenVDB file '" << this->FileName << "': " << error);
    return 0;
  }
  const openvdb::CoordBBox box = this->Loaded->Box;
  int ext[6] = { 0, -1, 0, -1, 0, -1 };
  if (!box.empty())
  {
    const openvdb::Coord d = box.dim();
    ext[1] = d.x() - 1;
    ext[3] = d.y() - 1;
    ext[5] = d.z() - 1;
  }
  std::copy(ext, ext + 6, this->Extent);
  double origin[3] = { 0, 0, 0 }, spacing[3] = { 1, 1, 1 }, direction[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  if (!box.empty())
  {
    BoxGeometry(xf, box, origin, spacing, direction); // an empty grid: RequestData says so
  }
  vtkInformation* info = outputVector->GetInformationObject(0);
  info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), ext, 6);
  info->Set(vtkDataObject::ORIGIN(), origin, 3);
  info->Set(vtkDataObject::SPACING(), spacing, 3);
  info->Set(vtkDataObject::DIRECTION(), direction, 9);
  info->Set(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT(), 1);
  return 1;
}

int vtkOpenVDBReader::RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  output->Initialize();
  std::string error;
  if (!this->Load(error))
  {
    vtkErrorMacro("OpenVDB file '" << this->FileName << "': " << error);
    return 0;
  }
  const openvdb::GridBase::Ptr grid = this->Loaded->Grid;
  // The output covers the active voxels (of the converted grid, for a fog volume), or the piece
  // of them the pipeline asks for.
  const openvdb::CoordBBox whole = this->Loaded->Box;
  if (whole.empty())
  {
    vtkErrorMacro("Grid '" << grid->getName() << "' has no active voxels.");
    return 0;
  }
  const openvdb::Coord d = whole.dim();
  int ext[6] = { 0, d.x() - 1, 0, d.y() - 1, 0, d.z() - 1 };
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT()))
  {
    int u[6];
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), u);
    for (int a = 0; a < 3; ++a)
    {
      ext[2 * a] = std::max(ext[2 * a], u[2 * a]);
      ext[2 * a + 1] = std::min(ext[2 * a + 1], u[2 * a + 1]);
    }
  }
  if (ext[1] < ext[0] || ext[3] < ext[2] || ext[5] < ext[4])
  {
    return 1; // an empty piece
  }
  const openvdb::CoordBBox box(whole.min() + openvdb::Coord(ext[0], ext[2], ext[4]),
    whole.min() + openvdb::Coord(ext[1], ext[3], ext[5]));
  double origin[3], spacing[3], direction[9];
  BoxGeometry(grid->transform(), whole, origin, spacing, direction);
  vtkNew<vtkMatrix3x3> dir;
  dir->DeepCopy(direction);
  output->SetExtent(ext);
  output->SetOrigin(origin);
  output->SetSpacing(spacing);
  output->SetDirectionMatrix(dir);
  const bool vec = grid->isType<openvdb::Vec3SGrid>() || grid->isType<openvdb::Vec3DGrid>();
  const int comps = vec && !this->VectorAsMagnitude ? 3 : 1;
  int type = VTK_FLOAT;
  if (grid->isType<openvdb::DoubleGrid>() || grid->isType<openvdb::Vec3DGrid>())
    type = VTK_DOUBLE;
  else if (grid->isType<openvdb::Int32Grid>())
    type = VTK_INT;
  else if (grid->isType<openvdb::Int64Grid>())
    type = VTK_LONG_LONG;
  else if (grid->isType<openvdb::BoolGrid>() || grid->isType<openvdb::MaskGrid>())
    type = VTK_UNSIGNED_CHAR;
  else if (!grid->isType<openvdb::FloatGrid>() && !grid->isType<openvdb::Vec3SGrid>())
  {
    vtkErrorMacro("Grid '" << grid->getName() << "' has the unsupported value type " << grid->valueType() << ".");
    return 0;
  }
  output->AllocateScalars(type, comps);
  vtkDataArray* arr = output->GetPointData()->GetScalars();
  arr->SetName(grid->getName().empty() ? "density" : grid->getName().c_str());
  void* p = arr->GetVoidPointer(0);
  auto scalar = [](auto v, auto* out) { out[0] = static_cast<std::decay_t<decltype(out[0])>>(v); };
  auto vector = [this](const auto& v, auto* out) {
    using O = std::decay_t<decltype(out[0])>;
    if (this->VectorAsMagnitude)
      out[0] = static_cast<O>(v.length());
    else
      for (int c = 0; c < 3; ++c)
        out[c] = static_cast<O>(v[c]);
  };
  if (auto g = openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid))
    Fill(*g, box, static_cast<float*>(p), 1, scalar);
  else if (auto g2 = openvdb::gridConstPtrCast<openvdb::DoubleGrid>(grid))
    Fill(*g2, box, static_cast<double*>(p), 1, scalar);
  else if (auto g3 = openvdb::gridConstPtrCast<openvdb::Int32Grid>(grid))
    Fill(*g3, box, static_cast<int*>(p), 1, scalar);
  else if (auto g4 = openvdb::gridConstPtrCast<openvdb::Int64Grid>(grid))
    Fill(*g4, box, static_cast<long long*>(p), 1, scalar);
  else if (auto g5 = openvdb::gridConstPtrCast<openvdb::BoolGrid>(grid))
    Fill(*g5, box, static_cast<unsigned char*>(p), 1, scalar);
  else if (auto g6 = openvdb::gridConstPtrCast<openvdb::MaskGrid>(grid))
    Fill(*g6, box, static_cast<unsigned char*>(p), 1, scalar);
  else if (auto g7 = openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(grid))
    Fill(*g7, box, static_cast<float*>(p), comps, vector);
  else if (auto g8 = openvdb::gridConstPtrCast<openvdb::Vec3DGrid>(grid))
    Fill(*g8, box, static_cast<double*>(p), comps, vector);
  return 1;
}

void vtkOpenVDBReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "GridName: " << (this->GridName ? this->GridName : "(first)") << "\n";
  os << indent << "LevelSetToDensity: " << this->LevelSetToDensity << "\n";
  os << indent << "VectorAsMagnitude: " << this->VectorAsMagnitude << "\n";
}
