// SPDX-License-Identifier: BSD-3-Clause
// Writes a sparse OpenVDB fog volume for the CLI tests and the sparsity measurements: K Gaussian
// blobs (sigma 2.5 voxels, or --sigma) at fixed pseudo-random places in a box of S^3 voxels, active where the
// density is at least 1e-7, voxel size 0.5, translated by (-3, 4, 1.5).
//
//   MakeTestVDB OUT.vdb [--blobs K] [--box S] [--sigma W]   (defaults: 6 blobs, S = 256, W = 2.5)
//               [--dense OUT.mha [--pad P] [--align A]]
//
// --dense also writes the grid's samples as a dense MetaImage (float, the VDB's world geometry)
// over the box of its active voxels padded with zeros on every side: per axis the smallest
// padding >= P (default 0) at which the padded box starts at a multiple of A (default 1) of the
// VDB's index lattice, the same on both sides (the box's centre stays). The dense pyramid's
// level j then shares its nodes with the sparse path's for 2^j dividing A, and the padding keeps
// the dense domain's faces away from the samples.
#include "wsplatTestVDB.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::fprintf(stderr, "usage: %s OUT.vdb [--blobs K] [--box S]\n", argv[0]);
    return 2;
  }
  int blobsCount = 6, boxSize = 256, pad = 0, align = 1;
  double sigma = 2.5;
  std::string dense;
  for (int i = 2; i + 1 < argc; i += 2)
  {
    const std::string a = argv[i];
    if (a == "--blobs")
      blobsCount = std::atoi(argv[i + 1]);
    else if (a == "--box")
      boxSize = std::atoi(argv[i + 1]);
    else if (a == "--sigma")
      sigma = std::atof(argv[i + 1]);
    else if (a == "--dense")
      dense = argv[i + 1];
    else if (a == "--pad")
      pad = std::atoi(argv[i + 1]);
    else if (a == "--align")
      align = std::atoi(argv[i + 1]);
    else
    {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (blobsCount < 1 || boxSize < 32 || pad < 0 || align < 1 || !(sigma >= 0.5 && sigma <= boxSize / 8.0))
  {
    std::fprintf(stderr, "need --blobs >= 1, --box >= 32, --sigma in [0.5, S / 8], --pad >= 0 and --align >= 1\n");
    return 2;
  }
  std::vector<wsplat::GaussianBlob> blobs;
  unsigned seed = 11;
  auto next = [&seed]() {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) / 16777216.0;
  };
  for (int b = 0; b < blobsCount; ++b)
  {
    const double lo = 20, span = boxSize - 40;
    blobs.push_back({ glm::dvec3(lo + span * next(), lo + span * next(), lo + span * next()), sigma, 0.5 + next() });
  }
  auto grid = wsplat::test::BlobFog(blobs, "density");
  openvdb::io::File(argv[1]).write({ grid });
  std::printf("wrote %s: %d blobs, %llu active voxels\n", argv[1], blobsCount,
    static_cast<unsigned long long>(grid->activeVoxelCount()));
  if (!dense.empty())
  {
    const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
    openvdb::Coord lo = box.min(), hi = box.max();
    for (int a = 0; a < 3; ++a)
    {
      int p = pad;
      while (((lo[a] - p) % align + align) % align != 0)
        ++p;
      lo[a] -= p;
      hi[a] += p;
    }
    const openvdb::Vec3d origin = grid->indexToWorld(lo);
    const openvdb::Vec3d spacing = grid->voxelSize();
    std::FILE* f = std::fopen(dense.c_str(), "wb");
    if (!f)
    {
      std::fprintf(stderr, "cannot write %s\n", dense.c_str());
      return 1;
    }
    std::fprintf(f,
      "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
      "Offset = %.17g %.17g %.17g\nElementSpacing = %.17g %.17g %.17g\nDimSize = %d %d %d\n"
      "ElementType = MET_FLOAT\nElementDataFile = LOCAL\n",
      origin[0], origin[1], origin[2], spacing[0], spacing[1], spacing[2], hi[0] - lo[0] + 1, hi[1] - lo[1] + 1,
      hi[2] - lo[2] + 1);
    auto acc = grid->getConstAccessor();
    std::vector<float> row(static_cast<std::size_t>(hi[0] - lo[0] + 1));
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
      {
        for (int x = lo[0]; x <= hi[0]; ++x)
          row[static_cast<std::size_t>(x - lo[0])] = acc.getValue(openvdb::Coord(x, y, z));
        std::fwrite(row.data(), sizeof(float), row.size(), f);
      }
    std::fclose(f);
    std::printf("wrote %s: %d x %d x %d samples from index (%d, %d, %d)\n", dense.c_str(), hi[0] - lo[0] + 1,
      hi[1] - lo[1] + 1, hi[2] - lo[2] + 1, lo[0], lo[1], lo[2]);
  }
  return 0;
}
