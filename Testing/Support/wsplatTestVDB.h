// SPDX-License-Identifier: BSD-3-Clause
// Test helper: Gaussian blobs as an OpenVDB fog grid (used by TestOpenVDBReader and MakeTestVDB).
#ifndef wsplatTestVDB_h
#define wsplatTestVDB_h

#include "wsplatPhantom.h"

#include <openvdb/openvdb.h>

#include <cmath>
#include <string>
#include <vector>

namespace wsplat
{
namespace test
{
/// A fog grid of the blobs (index coordinates), active where the density is at least `cut`, voxel
/// size 0.5 and translation (-3, 4, 1.5): the placement the sparse-path tests and docs use.
inline openvdb::FloatGrid::Ptr BlobFog(
  const std::vector<wsplat::GaussianBlob>& blobs, const std::string& name, double cut = 1e-7)
{
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName(name);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(0.5);
  xf->postTranslate(openvdb::Vec3d(-3.0, 4.0, 1.5));
  grid->setTransform(xf);
  auto acc = grid->getAccessor();
  for (const auto& b : blobs)
  {
    // exp(-r^2 / 2 sigma^2) >= 1e-7 needs r <= 5.7 sigma: 6.5 sigma covers every active voxel.
    const int r = static_cast<int>(std::ceil(6.5 * b.Sigma));
    for (int z = -r; z <= r; ++z)
      for (int y = -r; y <= r; ++y)
        for (int x = -r; x <= r; ++x)
        {
          const glm::dvec3 q = glm::floor(b.Center) + glm::dvec3(x, y, z);
          const double v = wsplat::BlobValue(blobs, q);
          if (v >= cut)
            acc.setValue(openvdb::Coord(static_cast<int>(q.x), static_cast<int>(q.y), static_cast<int>(q.z)),
              static_cast<float>(v));
        }
  }
  return grid;
}
} // namespace test
} // namespace wsplat
#endif
