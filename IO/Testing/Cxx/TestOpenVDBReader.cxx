// SPDX-License-Identifier: BSD-3-Clause
// vtkOpenVDBReader against files written here with OpenVDB's own API: a level-set sphere, the
// fog volume made from it, a noise grid with a translated and scaled transform, int/bool/vec3
// grids; read back and compared voxel by voxel; clear errors for bad files and names.
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "wsplatMath.h"
#include "wsplatTestVDB.h"
#include "wsplatTestVTK.h"

#include "vtkOpenVDBReader.h"
#include "vtkOpenVDBSparseReader.h"
#include "wsplatBricks.h"
#include "wsplatImageBlocks.h"
#include "wsplatPhantom.h"
#include "wsplatRenderer.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <openvdb/tools/LevelSetUtil.h>

#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <tuple>
#include <vector>

namespace
{
using wsplat::test::ErrorCounter;

std::string WriteVdbTestFile()
{
  openvdb::initialize();
  // One file per process: ctest runs the tests of this file in parallel processes.
  const std::string path = testing::TempDir() + "wsplat_test_" + std::to_string(getpid()) + ".vdb";
  openvdb::GridPtrVec grids;
  auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(6.0f, openvdb::Vec3f(1, 2, 3), 0.5f, 3.0f);
  sphere->setName("sphere");
  grids.push_back(sphere);
  auto fog = sphere->deepCopy();
  openvdb::tools::sdfToFogVolume(*fog);
  fog->setName("fog");
  grids.push_back(fog);
  auto noise = openvdb::FloatGrid::create(0.0f);
  noise->setName("noise");
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(0.25);
  xf->postTranslate(openvdb::Vec3d(10.0, -5.0, 2.5));
  noise->setTransform(xf);
  auto acc = noise->getAccessor();
  for (int z = -3; z < 5; ++z)
    for (int y = 0; y < 6; ++y)
      for (int x = 2; x < 9; ++x)
        acc.setValue(openvdb::Coord(x, y, z), static_cast<float>(std::sin(0.7 * x + 1.3 * y - 0.4 * z)));
  grids.push_back(noise);
  auto ints = openvdb::Int32Grid::create(-1);
  ints->setName("ints");
  ints->tree().setValue(openvdb::Coord(0, 0, 0), 7);
  ints->tree().setValue(openvdb::Coord(2, 1, 1), 9);
  grids.push_back(ints);
  auto mask = openvdb::BoolGrid::create(false);
  mask->setName("mask");
  mask->tree().setValue(openvdb::Coord(1, 1, 1), true);
  mask->tree().setValue(openvdb::Coord(3, 1, 2), true);
  grids.push_back(mask);
  auto vec = openvdb::Vec3SGrid::create(openvdb::Vec3s(0));
  vec->setName("velocity");
  vec->tree().setValue(openvdb::Coord(0, 0, 0), openvdb::Vec3s(3, 4, 0));
  grids.push_back(vec);
  openvdb::io::File(path).write(grids);
  return path;
}

const std::string& VdbTestFile()
{
  static const std::string path = WriteVdbTestFile();
  return path;
}

template <class GridT>
typename GridT::Ptr Reopen(const std::string& name)
{
  openvdb::io::File f(VdbTestFile());
  f.open();
  auto g = openvdb::gridPtrCast<GridT>(f.readGrid(name));
  f.close();
  return g;
}
} // namespace

TEST(OpenVDBReader, ListsGrids)
{
  vtkNew<vtkOpenVDBReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->UpdateInformation();
  ASSERT_EQ(r->GetNumberOfGrids(), 6);
  std::map<std::string, std::string> types;
  for (int i = 0; i < r->GetNumberOfGrids(); ++i)
  {
    types[r->GetGridName(i)] = r->GetGridType(i);
  }
  EXPECT_EQ(types["sphere"], "float");
  EXPECT_EQ(types["noise"], "float");
  EXPECT_EQ(types["ints"], "int32");
  EXPECT_EQ(types["mask"], "bool");
  EXPECT_EQ(types["velocity"], "vec3s");
  EXPECT_TRUE(vtkOpenVDBReader::CanReadFile(VdbTestFile().c_str()));
}

TEST(OpenVDBReader, NoiseVoxelByVoxelWithTransform)
{
  vtkNew<vtkOpenVDBReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->SetGridName("noise");
  r->Update();
  vtkImageData* img = r->GetOutput();
  int d[3];
  img->GetDimensions(d);
  EXPECT_EQ(d[0], 7);
  EXPECT_EQ(d[1], 6);
  EXPECT_EQ(d[2], 8);
  double o[3], s[3];
  img->GetOrigin(o);
  img->GetSpacing(s);
  // voxel (2, 0, -3) at 0.25 * (2, 0, -3) + (10, -5, 2.5)
  EXPECT_DOUBLE_EQ(o[0], 10.5);
  EXPECT_DOUBLE_EQ(o[1], -5.0);
  EXPECT_DOUBLE_EQ(o[2], 1.75);
  EXPECT_DOUBLE_EQ(s[0], 0.25);
  EXPECT_DOUBLE_EQ(s[2], 0.25);
  EXPECT_DOUBLE_EQ(img->GetDirectionMatrix()->GetElement(0, 0), 1.0);
  auto g = Reopen<openvdb::FloatGrid>("noise");
  auto acc = g->getConstAccessor();
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
        ASSERT_EQ(img->GetScalarComponentAsDouble(x, y, z, 0), acc.getValue(openvdb::Coord(x + 2, y, z - 3)));
}

TEST(OpenVDBReader, PiecesReadOnlyTheirSubExtent)
{
  // A parallel pipeline asks each process for a slab (an update extent): the reader fills just
  // that box from the grid it loaded in RequestInformation, at the whole image's geometry.
  vtkNew<vtkOpenVDBReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->SetGridName("noise");
  r->UpdateInformation();
  int whole[6];
  r->GetOutputInformation(0)->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  EXPECT_EQ(whole[5], 7);
  EXPECT_EQ(r->GetOutputInformation(0)->Get(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT()), 1);
  r->UpdateExtent(std::array<int, 6>{ { 1, 5, 0, 5, 3, 6 } }.data());
  vtkImageData* img = r->GetOutput();
  int e[6];
  img->GetExtent(e);
  EXPECT_EQ(e[0], 1);
  EXPECT_EQ(e[1], 5);
  EXPECT_EQ(e[4], 3);
  EXPECT_EQ(e[5], 6);
  EXPECT_DOUBLE_EQ(img->GetOrigin()[2], 1.75); // the whole image's origin: index 0 at voxel z = -3
  auto g = Reopen<openvdb::FloatGrid>("noise");
  auto acc = g->getConstAccessor();
  for (int z = e[4]; z <= e[5]; ++z)
    for (int y = e[2]; y <= e[3]; ++y)
      for (int x = e[0]; x <= e[1]; ++x)
        ASSERT_EQ(img->GetScalarComponentAsDouble(x, y, z, 0), acc.getValue(openvdb::Coord(x + 2, y, z - 3)));
  // The whole extent again, from the same loaded grid.
  r->UpdateWholeExtent();
  EXPECT_EQ(r->GetOutput()->GetNumberOfPoints(), 7 * 6 * 8);
}

TEST(OpenVDBReader, LevelSetAndFog)
{
  auto sdf = Reopen<openvdb::FloatGrid>("sphere");
  const openvdb::CoordBBox box = sdf->evalActiveVoxelBoundingBox();
  vtkNew<vtkOpenVDBReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->SetGridName("sphere");
  r->Update();
  vtkImageData* img = r->GetOutput();
  int d[3];
  img->GetDimensions(d);
  EXPECT_EQ(d[0], box.dim().x());
  auto acc = sdf->getConstAccessor();
  for (int z = 0; z < d[2]; z += 3)
    for (int y = 0; y < d[1]; y += 2)
      for (int x = 0; x < d[0]; ++x)
        ASSERT_EQ(img->GetScalarComponentAsDouble(x, y, z, 0), acc.getValue(box.min() + openvdb::Coord(x, y, z)));
  // Level set -> density equals OpenVDB's fog volume of the same sphere.
  vtkNew<vtkOpenVDBReader> rf;
  rf->SetFileName(VdbTestFile().c_str());
  rf->SetGridName("sphere");
  rf->LevelSetToDensityOn();
  rf->Update();
  auto fog = Reopen<openvdb::FloatGrid>("fog");
  const openvdb::CoordBBox fb = fog->evalActiveVoxelBoundingBox();
  vtkImageData* fi = rf->GetOutput();
  fi->GetDimensions(d);
  EXPECT_EQ(d[0], fb.dim().x());
  auto facc = fog->getConstAccessor();
  double inside = 0;
  for (int z = 0; z < d[2]; ++z)
    for (int y = 0; y < d[1]; ++y)
      for (int x = 0; x < d[0]; ++x)
      {
        const double v = fi->GetScalarComponentAsDouble(x, y, z, 0);
        ASSERT_EQ(v, facc.getValue(fb.min() + openvdb::Coord(x, y, z)));
        inside += v;
      }
  // Mass of the fog in voxels: 1 inside r = 9, a linear ramp to 0 at the surface r = 12
  // (radius 6 / voxel 0.5, interior band 3 voxels): 4 pi/3 9^3 + 4 pi/3 int_9^12 r^2 (12 - r) dr.
  const double mass = 4 * wsplat::Pi / 3 * 729 + 4 * wsplat::Pi / 3 * ((4 * 1728 - 20736 / 4.0) - (4 * 729 - 6561 / 4.0));
  EXPECT_NEAR(inside, mass, 0.01 * mass);
}

TEST(OpenVDBReader, IntBoolAndVectorGrids)
{
  vtkNew<vtkOpenVDBReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->SetGridName("ints");
  r->Update();
  EXPECT_EQ(r->GetOutput()->GetScalarType(), VTK_INT);
  EXPECT_EQ(r->GetOutput()->GetScalarComponentAsDouble(2, 1, 1, 0), 9);
  EXPECT_EQ(r->GetOutput()->GetScalarComponentAsDouble(1, 0, 0, 0), -1); // background
  r->SetGridName("mask");
  r->Update();
  EXPECT_EQ(r->GetOutput()->GetScalarType(), VTK_UNSIGNED_CHAR);
  EXPECT_EQ(r->GetOutput()->GetScalarComponentAsDouble(2, 0, 1, 0), 1); // voxel (3,1,2) - min (1,1,1)
  EXPECT_EQ(r->GetOutput()->GetScalarComponentAsDouble(1, 0, 0, 0), 0);
  r->SetGridName("velocity");
  r->Update();
  EXPECT_EQ(r->GetOutput()->GetNumberOfScalarComponents(), 1);
  EXPECT_FLOAT_EQ(r->GetOutput()->GetScalarComponentAsFloat(0, 0, 0, 0), 5.0f);
  r->VectorAsMagnitudeOff();
  r->Update();
  EXPECT_EQ(r->GetOutput()->GetNumberOfScalarComponents(), 3);
  EXPECT_FLOAT_EQ(r->GetOutput()->GetScalarComponentAsFloat(0, 0, 0, 1), 4.0f);
}

TEST(OpenVDBReader, ClearErrors)
{
  struct Case
  {
    std::string File, Grid, Expect;
  };
  const std::string notVdb = testing::TempDir() + "wsplat_not_" + std::to_string(getpid()) + ".vdb";
  std::ofstream(notVdb) << "hello";
  const std::vector<Case> cases = { { "/nonexistent/x.vdb", "", "Cannot read" },
    { notVdb, "", "not an OpenVDB file" }, { VdbTestFile(), "nosuchgrid", "no grid named 'nosuchgrid'" } };
  for (const Case& c : cases)
  {
    vtkNew<vtkOpenVDBReader> r;
    vtkNew<ErrorCounter> e;
    r->AddObserver(vtkCommand::ErrorEvent, e);
    r->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, e);
    r->SetFileName(c.File.c_str());
    if (!c.Grid.empty())
    {
      r->SetGridName(c.Grid.c_str());
    }
    r->Update();
    EXPECT_GE(e->Count, 1);
    EXPECT_NE(e->Text.find(c.Expect), std::string::npos) << e->Text;
  }
  std::remove(notVdb.c_str());
}

TEST(OpenVDBReader, SparseBlocksHoldEveryActiveVoxel)
{
  // The fog sphere (level set -> density, an active interior tile region and a band of leaves)
  // and the translated, scaled noise grid, with blocks of 8 and 16.
  for (const char* name : { "sphere", "noise" })
    for (int size : { 8, 16 })
    {
      vtkNew<vtkOpenVDBSparseReader> sr;
      sr->SetFileName(VdbTestFile().c_str());
      sr->SetGridName(name);
      sr->LevelSetToDensityOn();
      sr->SetBlockSize(size);
      sr->Update();
      auto* blocks = sr->GetOutput();
      ASSERT_TRUE(blocks);
      ASSERT_GT(blocks->GetNumberOfPartitions(), 0u);
      EXPECT_EQ(sr->GetNumberOfVoxels(), static_cast<vtkIdType>(blocks->GetNumberOfPartitions()) * size * size * size);
      vtkNew<vtkOpenVDBReader> r;
      r->SetFileName(VdbTestFile().c_str());
      r->SetGridName(name);
      r->LevelSetToDensityOn();
      r->Update();
      vtkImageData* dense = r->GetOutput();
      int ext[6];
      dense->GetExtent(ext);
      double o0[3];
      dense->GetOrigin(o0);
      // Dense voxel (0, 0, 0) is index box.min() of the grid.
      openvdb::FloatGrid::Ptr g = Reopen<openvdb::FloatGrid>(name);
      if (std::string(name) == "sphere")
        openvdb::tools::sdfToFogVolume(*g);
      const openvdb::Coord min = g->evalActiveVoxelBoundingBox().min();
      std::set<std::tuple<int, int, int>> seen;
      for (unsigned int b = 0; b < blocks->GetNumberOfPartitions(); ++b)
      {
        auto* img = vtkImageData::SafeDownCast(blocks->GetPartition(b));
        ASSERT_TRUE(img);
        int e[6];
        img->GetExtent(e);
        ASSERT_EQ(e[1] - e[0] + 1, size);
        ASSERT_EQ(((e[0] % size) + size) % size, 0); // aligned cubes
        // The shared lattice: index (e0, e2, e4) of the block is the dense output's point there.
        double pb[3], pd[3];
        img->TransformIndexToPhysicalPoint(e[0], e[2], e[4], pb);
        dense->TransformIndexToPhysicalPoint(e[0] - min.x(), e[2] - min.y(), e[4] - min.z(), pd);
        for (int a = 0; a < 3; ++a)
          ASSERT_NEAR(pb[a], pd[a], 1e-9);
        auto acc = g->getConstAccessor();
        for (int z = e[4]; z <= e[5]; ++z)
          for (int y = e[2]; y <= e[3]; ++y)
            for (int x = e[0]; x <= e[1]; ++x)
            {
              ASSERT_EQ(img->GetScalarComponentAsDouble(x, y, z, 0), acc.getValue(openvdb::Coord(x, y, z)));
              if (acc.isValueOn(openvdb::Coord(x, y, z)))
                seen.emplace(x, y, z);
            }
      }
      // Every active voxel lies in a block (the tiles of the fog interior included).
      EXPECT_EQ(seen.size(), g->activeVoxelCount()) << name << " " << size;
    }
  // Unsupported type and missing file: clear errors.
  vtkNew<vtkOpenVDBSparseReader> r;
  r->SetFileName(VdbTestFile().c_str());
  r->SetGridName("ints");
  vtkNew<ErrorCounter> errors;
  r->AddObserver(vtkCommand::ErrorEvent, errors);
  r->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  r->Update();
  EXPECT_GT(errors->Count, 0);
  EXPECT_NE(errors->Text.find("supports float and double"), std::string::npos) << errors->Text;
  r->SetFileName("/nonexistent/cloud.vdb");
  r->Update();
  EXPECT_NE(errors->Text.find("Cannot read"), std::string::npos) << errors->Text;
  EXPECT_EQ(r->GetOutput()->GetNumberOfPartitions(), 0u);
}

TEST(OpenVDBReader, SparseCloudRendersTheClosedFormWithoutADenseCopy)
{
  // Two Gaussian blobs 800 voxels apart in a fog grid (active where the density exceeds 1e-7),
  // with a scaled, translated transform. The sparse reader holds a small fraction of the active
  // bounding box; its bricks render the closed-form X-ray.
  openvdb::initialize();
  const std::vector<wsplat::GaussianBlob> blobs = { { glm::dvec3(10, 12, 8), 3.0, 1.0 },
    { glm::dvec3(610, 420, -300), 2.5, 0.7 } };
  auto grid = wsplat::test::BlobFog(blobs, "cloud");
  const std::string path = testing::TempDir() + "wsplat_cloud_" + std::to_string(getpid()) + ".vdb";
  openvdb::io::File(path).write({ grid });
  vtkNew<vtkOpenVDBSparseReader> sr;
  sr->SetFileName(path.c_str());
  sr->Update();
  const openvdb::CoordBBox box = grid->evalActiveVoxelBoundingBox();
  const double boxVoxels = static_cast<double>(box.volume());
  std::printf("sparse blocks: %u, %lld voxels; active bounding box %.0f voxels (%.1f %%)\n",
    sr->GetOutput()->GetNumberOfPartitions(), static_cast<long long>(sr->GetNumberOfVoxels()), boxVoxels,
    100.0 * sr->GetNumberOfVoxels() / boxVoxels);
  EXPECT_LT(sr->GetNumberOfVoxels(), 0.01 * boxVoxels);
  wsplat::ImageBlockSamples samples;
  std::string error;
  ASSERT_TRUE(samples.Set(sr->GetOutput(), error)) << error;
  wsplat::BrickStats st;
  const auto bricks = wsplat::BuildBricks(samples.Samples(), wsplat::BrickOptions(), &st);
  std::printf("bricks: %zu of %zu candidates, %zu coefficients (%.2f %% of the box)\n", st.Built, st.Candidates,
    st.Coefficients, 100.0 * st.Coefficients / boxVoxels);
  EXPECT_LT(st.Coefficients, 0.05 * boxVoxels);
  const wsplat::VolumeGeometry g = samples.GetGeometry();
  EXPECT_DOUBLE_EQ(g.Spacing.x, 0.5);
  EXPECT_DOUBLE_EQ(g.Origin.y, 4.0);
  // Oblique parallel view centred on the first blob (world = 0.5 index + (-3, 4, 1.5)).
  wsplat::Screen s;
  s.Frame = wsplat::FrameFromDirectionUp(glm::normalize(glm::dvec3(0.3, 0.5, 0.8)), glm::dvec3(0, 0, 1));
  s.Center = g.Origin + 0.5 * blobs[0].Center;
  s.Width = s.Height = 96;
  s.Pixel = 0.12;
  wsplat::SplatRenderer renderer;
  const wsplat::RenderResult r = renderer.Render(wsplat::BrickBlocks(bricks), 0, g, s, wsplat::RenderOptions());
  // Closed form in world units: blobs of sigma 0.5 sigma_index at 0.5 centre + origin.
  std::vector<wsplat::GaussianBlob> world = blobs;
  for (auto& b : world)
  {
    b.Center = g.Origin + 0.5 * b.Center;
    b.Sigma *= 0.5;
  }
  double num = 0, den = 0;
  for (int j = 0; j < s.Height; ++j)
    for (int i = 0; i < s.Width; ++i)
    {
      const glm::dvec3 p = s.Center + (i - 0.5 * (s.Width - 1)) * s.Pixel * s.Frame.X +
        (j - 0.5 * (s.Height - 1)) * s.Pixel * s.Frame.Y;
      const double ref = wsplat::BlobProjection(world, p, s.Frame.Direction);
      num += (r.Image[j * s.Width + i] - ref) * (r.Image[j * s.Width + i] - ref);
      den += ref * ref;
    }
  std::printf("sparse VDB render: relative L2 error vs closed form %.3g\n", std::sqrt(num / den));
  EXPECT_LT(std::sqrt(num / den), 1e-4);
  std::remove(path.c_str());
}
