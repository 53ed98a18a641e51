// SPDX-License-Identifier: BSD-3-Clause
// Writes a sparse OpenVDB fog volume for the CLI tests and the sparsity measurements: K Gaussian
// blobs (sigma 2.5 voxels) at fixed pseudo-random places in a box of S^3 voxels, active where the
// density is at least 1e-7, voxel size 0.5, translated by (-3, 4, 1.5).
//
//   MakeTestVDB OUT.vdb [--blobs K] [--box S]      (defaults: 6 blobs, S = 256)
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
  int blobsCount = 6, boxSize = 256;
  for (int i = 2; i + 1 < argc; i += 2)
  {
    const std::string a = argv[i];
    if (a == "--blobs")
      blobsCount = std::atoi(argv[i + 1]);
    else if (a == "--box")
      boxSize = std::atoi(argv[i + 1]);
    else
    {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (blobsCount < 1 || boxSize < 32)
  {
    std::fprintf(stderr, "need --blobs >= 1 and --box >= 32\n");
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
    blobs.push_back({ glm::dvec3(lo + span * next(), lo + span * next(), lo + span * next()), 2.5, 0.5 + next() });
  }
  auto grid = wsplattest::BlobFog(blobs, "density");
  openvdb::io::File(argv[1]).write({ grid });
  std::printf("wrote %s: %d blobs, %llu active voxels\n", argv[1], blobsCount,
    static_cast<unsigned long long>(grid->activeVoxelCount()));
  return 0;
}
