// SPDX-License-Identifier: BSD-3-Clause
// Sample volumes shared by the tests (no VTK types).
#ifndef wsplatTestScenes_h
#define wsplatTestScenes_h

#include <cmath>
#include <cstddef>
#include <vector>

namespace wsplat
{
namespace test
{
/// A CT's table seen by a cone beam (issue 38): a plate one slice thick (slice 4, 0.3 inside
/// [6, nx - 6) x [6, ny - 6)) below a smooth blob at the box's centre, for voxels 1 x 1 x 3.6; x fastest.
inline std::vector<float> PlateBelowBlob(std::size_t nx, std::size_t ny, std::size_t nz)
{
  std::vector<float> v(nx * ny * nz);
  const double cx = 0.5 * (nx - 1.0), cy = 0.5 * (ny - 1.0), cz = 0.5 * (nz - 1.0);
  for (std::size_t z = 0; z < nz; ++z)
    for (std::size_t y = 0; y < ny; ++y)
      for (std::size_t x = 0; x < nx; ++x)
      {
        const double dx = x - cx, dy = y - cy, dz = 3.6 * (z - cz);
        const bool plate = z == 4 && x >= 6 && x + 6 < nx && y >= 6 && y + 6 < ny;
        v[x + nx * (y + ny * z)] = static_cast<float>((plate ? 0.3 : 0.0) + std::exp(-(dx * dx + dy * dy) / 200.0 - dz * dz / 450.0));
      }
  return v;
}
} // namespace test
} // namespace wsplat
#endif
