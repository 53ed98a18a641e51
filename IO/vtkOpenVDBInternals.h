// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file vtkOpenVDBInternals.h
 * @brief Grid access shared by vtkOpenVDBReader and vtkOpenVDBSparseReader (private, not installed).
 */
#ifndef vtkOpenVDBInternals_h
#define vtkOpenVDBInternals_h

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

namespace vtkOpenVDBInternals
{
inline void InitializeOpenVDB()
{
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

/// Read a grid of a file; throws openvdb exceptions or std::runtime_error.
inline openvdb::GridBase::Ptr ReadGrid(const std::string& file, const std::string& name,
  std::vector<std::string>* names, std::vector<std::string>* types)
{
  InitializeOpenVDB();
  openvdb::io::File f(file);
  f.open(false);
  auto metas = f.getGrids();
  if (names)
  {
    names->clear();
    types->clear();
    for (const auto& g : *metas)
    {
      names->push_back(g->getName());
      types->push_back(g->valueType());
    }
  }
  if (metas->empty())
  {
    f.close();
    throw std::runtime_error("the file holds no grids");
  }
  openvdb::GridBase::Ptr grid;
  if (name.empty())
  {
    grid = (*metas)[0];
  }
  else
  {
    for (const auto& g : *metas)
    {
      if (g->getName() == name)
      {
        grid = g;
      }
    }
    if (!grid)
    {
      f.close();
      throw std::runtime_error("no grid named '" + name + "'");
    }
  }
  f.close();
  return grid;
}

/// World placement of index box.min(): origin, spacing and direction (row-major 3x3) of a
/// linear transform, from the images of the index axes.
inline void BoxGeometry(const openvdb::math::Transform& xf, const openvdb::CoordBBox& box, double origin[3],
  double spacing[3], double direction[9])
{
  const openvdb::Vec3d o = xf.indexToWorld(box.min());
  for (int a = 0; a < 3; ++a)
  {
    origin[a] = o[a];
    openvdb::Coord c = box.min();
    c[a] += 1;
    const openvdb::Vec3d col = xf.indexToWorld(c) - o;
    spacing[a] = col.length();
    for (int r = 0; r < 3; ++r)
    {
      direction[3 * r + a] = spacing[a] > 0 ? col[r] / spacing[a] : (r == a ? 1.0 : 0.0);
    }
  }
}

/// The grid `name` (empty: the first) of a file, read in full, a level set turned into a fog
/// density on request; throws on read errors.
inline openvdb::GridBase::Ptr LoadGrid(const char* file, const char* name, bool toDensity)
{
  openvdb::GridBase::Ptr grid = ReadGrid(file, name ? name : "", nullptr, nullptr);
  openvdb::io::File f(file);
  f.open(false);
  grid = f.readGrid(grid->getName());
  f.close();
  if (toDensity && grid->getGridClass() == openvdb::GRID_LEVEL_SET)
  {
    if (auto fg = openvdb::gridPtrCast<openvdb::FloatGrid>(grid))
    {
      openvdb::tools::sdfToFogVolume(*fg);
    }
    else if (auto dg = openvdb::gridPtrCast<openvdb::DoubleGrid>(grid))
    {
      openvdb::tools::sdfToFogVolume(*dg);
    }
  }
  return grid;
}
} // namespace vtkOpenVDBInternals
#endif
