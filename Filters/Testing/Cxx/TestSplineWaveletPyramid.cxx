// SPDX-License-Identifier: BSD-3-Clause
// vtkSplineWaveletPyramid: every scalar type, geometry and tags of the output, round trip through
// VTK's XML writer, interpolation of the input by level 0, and refusal of bad input.
#include "vtkCommand.h"
#include "wsplatTestVTK.h"
#include "vtkExecutive.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkMatrix3x3.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include "vtkSplineWaveletPyramid.h"
#include "wsplatBSpline.h"
#include "wsplatHounsfield.h"
#include "wsplatPyramid.h"
#include "wsplatSlabs.h"
#include "wsplatVTKBridge.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace
{
using wsplat::test::ErrorCounter;

vtkSmartPointer<vtkImageData> MakeImage(int type, int nx, int ny, int nz, int components = 1)
{
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(nx, ny, nz);
  img->SetOrigin(1.5, -2.0, 10.0);
  img->SetSpacing(0.5, 0.75, 2.0);
  vtkNew<vtkMatrix3x3> d;
  const double c = std::cos(0.3), s = std::sin(0.3);
  d->SetElement(0, 0, c);
  d->SetElement(0, 1, -s);
  d->SetElement(1, 0, s);
  d->SetElement(1, 1, c);
  img->SetDirectionMatrix(d);
  img->AllocateScalars(type, components);
  vtkDataArray* a = img->GetPointData()->GetScalars();
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    for (int k = 0; k < components; ++k)
    {
      a->SetComponent(i, k, (i * 37 + 11 * k) % 100);
    }
  }
  return img;
}

/// Value of the level-0 spline (mirror-extended coefficients) at grid point (x, y, z).
double SampleLevel0(vtkImageData* level, int x, int y, int z)
{
  int d[3];
  level->GetDimensions(d);
  vtkDataArray* c = level->GetPointData()->GetScalars();
  double v = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
      {
        const vtkIdType i = wsplat::pyramid::MirrorIndex(x + dx, d[0]) +
          d[0] * (wsplat::pyramid::MirrorIndex(y + dy, d[1]) +
                   d[1] * static_cast<vtkIdType>(wsplat::pyramid::MirrorIndex(z + dz, d[2])));
        v += c->GetTuple1(i) * wsplat::bspline::Value(3, dx) * wsplat::bspline::Value(3, dy) *
          wsplat::bspline::Value(3, dz);
      }
  return v;
}
} // namespace

TEST(SplineWaveletPyramid, EveryScalarTypeInterpolatesItsInput)
{
  for (int type : { VTK_CHAR, VTK_SIGNED_CHAR, VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_UNSIGNED_SHORT, VTK_INT,
         VTK_UNSIGNED_INT, VTK_LONG, VTK_UNSIGNED_LONG, VTK_LONG_LONG, VTK_UNSIGNED_LONG_LONG,
         VTK_FLOAT, VTK_DOUBLE, VTK_ID_TYPE })
  {
    auto img = MakeImage(type, 9, 6, 5);
    vtkNew<vtkSplineWaveletPyramid> p;
    p->SetInputData(img);
    p->SetOutputScalarTypeToDouble();
    p->Update();
    ASSERT_GT(p->GetNumberOfOutputLevels(), 1) << vtkImageScalarTypeNameMacro(type);
    vtkImageData* l0 = p->GetLevelImage(0);
    ASSERT_NE(l0, nullptr);
    double maxErr = 0;
    for (int z = 0; z < 5; ++z)
      for (int y = 0; y < 6; ++y)
        for (int x = 0; x < 9; ++x)
        {
          const double ref = img->GetScalarComponentAsDouble(x, y, z, 0);
          maxErr = std::max(maxErr, std::fabs(SampleLevel0(l0, x, y, z) - ref));
        }
    EXPECT_LE(maxErr, 1e-12 * 100) << vtkImageScalarTypeNameMacro(type);
  }
}

TEST(SplineWaveletPyramid, GeometryAndTags)
{
  auto img = MakeImage(VTK_FLOAT, 17, 8, 1);
  vtkNew<vtkSplineWaveletPyramid> p;
  p->SetInputData(img);
  p->Update();
  const int n = p->GetNumberOfOutputLevels();
  ASSERT_EQ(n, wsplat::pyramid::MaximumLevels({ { 17, 8, 1 } }) + 1);
  for (int j = 0; j < n; ++j)
  {
    vtkImageData* a = p->GetLevelImage(j, 0);
    ASSERT_NE(a, nullptr);
    double o[3], s[3];
    a->GetOrigin(o);
    a->GetSpacing(s);
    // Coefficient 0 is lattice index First (wsplatPyramid.h): origin + D (spacing_j First).
    vtkDataArray* first = a->GetFieldData()->GetArray("LatticeFirst");
    ASSERT_NE(first, nullptr);
    const double f0 = first->GetTuple1(0) * s[0], f1 = first->GetTuple1(1) * s[1];
    EXPECT_EQ(first->GetTuple1(2), 0.0);
    if (j == 0)
    {
      EXPECT_EQ(f0, 0.0);
      EXPECT_EQ(f1, 0.0);
    }
    else
    {
      EXPECT_LT(f0, 0.0); // the coarse basis functions that meet the domain's lower face
    }
    vtkMatrix3x3* dm = a->GetDirectionMatrix();
    EXPECT_NEAR(o[0], 1.5 + dm->GetElement(0, 0) * f0 + dm->GetElement(0, 1) * f1, 1e-12);
    EXPECT_NEAR(o[1], -2.0 + dm->GetElement(1, 0) * f0 + dm->GetElement(1, 1) * f1, 1e-12);
    EXPECT_DOUBLE_EQ(o[2], 10.0);
    for (int k = 0; k < 3; ++k)
    {
      vtkDataArray* share = a->GetFieldData()->GetArray(("DomainFraction" + std::to_string(k)).c_str());
      ASSERT_NE(share, nullptr);
      int dd[3];
      a->GetDimensions(dd);
      EXPECT_EQ(share->GetNumberOfTuples(), dd[k]);
    }
    int d[3];
    a->GetDimensions(d);
    EXPECT_EQ(d[2], 1); // a single-slice axis is never reduced
    EXPECT_DOUBLE_EQ(s[2], 2.0);
    vtkDataArray* steps = a->GetFieldData()->GetArray("Log2Step");
    ASSERT_NE(steps, nullptr);
    EXPECT_DOUBLE_EQ(s[0], 0.5 * std::ldexp(1.0, static_cast<int>(steps->GetTuple1(0))));
    EXPECT_EQ(static_cast<int>(a->GetFieldData()->GetArray("Level")->GetTuple1(0)), j);
    EXPECT_EQ(static_cast<int>(a->GetFieldData()->GetArray("Degree")->GetTuple1(0)), 3);
    EXPECT_EQ(static_cast<int>(a->GetFieldData()->GetArray("Role")->GetTuple1(0)), 0);
    EXPECT_NEAR(a->GetDirectionMatrix()->GetElement(1, 0), std::sin(0.3), 1e-15);
    if (j + 1 < n)
    {
      vtkImageData* det = p->GetLevelImage(j, 1);
      ASSERT_NE(det, nullptr);
      EXPECT_EQ(static_cast<int>(det->GetFieldData()->GetArray("Role")->GetTuple1(0)), 1);
    }
  }
  // Level 1 of a 17-sample axis: the basis functions of twice the spacing (centres 2l, radius 4)
  // that meet the domain (-2, 18): l = -2..10, 13 coefficients.
  int d1[3];
  p->GetLevelImage(1)->GetDimensions(d1);
  EXPECT_EQ(d1[0], 13);
  // Truncation error grows with the level and starts at 0.
  EXPECT_EQ(p->GetTruncationError(0), 0.0);
  for (int j = 1; j < n; ++j)
  {
    EXPECT_GE(p->GetTruncationError(j), p->GetTruncationError(j - 1));
  }
}

TEST(SplineWaveletPyramid, TruncationErrorIsTheL2NormOfTheDroppedSpline)
{
  // Independent check: |f_0 - f_1|^2 from the Pythagoras identity of orthogonal projections,
  // |f_0|^2 = |f_1|^2 + |d_0|^2, with energies from exact B-spline inner products.
  auto img = MakeImage(VTK_DOUBLE, 15, 11, 9);
  vtkNew<vtkSplineWaveletPyramid> p;
  p->SetInputData(img);
  p->SetOutputScalarTypeToDouble();
  p->Update();
  const wsplat::pyramid::Domain domain = wsplat::pyramid::Domain::Of({ { 15, 11, 9 } }, 3);
  auto energy = [&](vtkImageData* im) {
    int d[3];
    im->GetDimensions(d);
    double s[3];
    im->GetSpacing(s);
    vtkDataArray* a = im->GetPointData()->GetScalars();
    vtkDataArray* first = im->GetFieldData()->GetArray("LatticeFirst");
    vtkDataArray* steps = im->GetFieldData()->GetArray("Log2Step");
    std::vector<double> c(a->GetNumberOfTuples());
    for (std::size_t i = 0; i < c.size(); ++i)
    {
      c[i] = a->GetTuple1(static_cast<vtkIdType>(i));
    }
    std::array<wsplat::pyramid::AxisLattice, 3> lattice;
    for (int k = 0; k < 3; ++k)
    {
      lattice[k] = { static_cast<long long>(first->GetTuple1(k)), static_cast<std::size_t>(d[k]),
        static_cast<int>(steps->GetTuple1(k)) };
    }
    return s[0] * s[1] * s[2] * wsplat::pyramid::SplineEnergy(c, lattice, domain, 3);
  };
  const double e0 = energy(p->GetLevelImage(0)), e1 = energy(p->GetLevelImage(1));
  const double t = p->GetTruncationError(1);
  // Projections in L2 of the object's domain: the identity is exact up to rounding.
  EXPECT_NEAR(t * t, (e0 - e1) / e0, 1e-10);
  EXPECT_GT(t, 0.01);
}

TEST(SplineWaveletPyramid, OwnedEnergiesOfTheSlabsAddUpToTheWholeVolume)
{
  // A distributed render's error model: every process sums the energies of the slices it owns
  // (OwnedLevelEnergies, cross terms to the neighbouring slices included). Over the slabs of
  // 2, 3 and 5 processes they must give the pyramid's own energies of the whole volume.
  auto img = MakeImage(VTK_DOUBLE, 13, 11, 47);
  vtkNew<vtkSplineWaveletPyramid> p;
  p->SetInputData(img);
  p->SetOutputScalarTypeToDouble();
  p->SetNumberOfLevels(2);
  p->Update();
  ASSERT_EQ(p->GetNumberOfOutputLevels(), 3);
  for (int ranks : { 2, 3, 5 })
  {
    std::vector<double> sum(6, 0.0);
    for (int r = 0; r < ranks; ++r)
    {
      // The whole pyramid stands for each process's piece (its ghosts reach everywhere).
      wsplat::SlabPiece piece = wsplat::SlabForRank(47, r, ranks, 2);
      piece.ReadBegin = 0;
      piece.ReadEnd = 46;
      const std::vector<double> e = wsplat::OwnedLevelEnergies(p, piece, 2);
      for (int k = 0; k < 6; ++k)
      {
        sum[k] += std::isnan(e[k]) ? 0.0 : e[k];
      }
    }
    for (int j = 0; j <= 2; ++j)
    {
      const double whole = p->GetApproximationEnergy(j);
      EXPECT_NEAR(sum[2 * j], whole, 1e-12 * whole) << ranks << " ranks, level " << j;
      const double sliced = p->ComputeSliceEnergy(j, 0, 0, 1 << 20);
      EXPECT_NEAR(sliced, whole, 1e-12 * whole);
    }
    // Without the cross terms (each slab's energy alone) the sum misses them: the test can tell.
    double alone = 0;
    for (int r = 0; r < ranks; ++r)
    {
      const wsplat::SlabPiece piece = wsplat::SlabForRank(47, r, ranks, 2);
      const int end = piece.Last ? 1 << 20 : piece.OwnedEnd;
      alone += p->ComputeSliceEnergy(0, 0, piece.OwnedBegin, end);
    }
    EXPECT_GT(std::fabs(alone - p->GetApproximationEnergy(0)), 1e-6 * p->GetApproximationEnergy(0));
  }
}

TEST(SplineWaveletPyramid, LevelsOwnTheirArraysAfterTheFilterIsGone)
{
  // The coefficient arrays take the build's memory without a copy; they must stay valid when the
  // filter is deleted or re-executes, and grow and free like any VTK array (ASan checks the frees).
  auto img = MakeImage(VTK_FLOAT, 12, 10, 9);
  auto p = vtkSmartPointer<vtkSplineWaveletPyramid>::New();
  p->SetInputData(img);
  p->Update();
  auto kept = vtkSmartPointer<vtkMultiBlockDataSet>::New();
  kept->ShallowCopy(p->GetPyramid());
  vtkDataArray* a0 = p->GetLevelImage(0)->GetPointData()->GetScalars();
  vtkDataArray* d0 = p->GetLevelImage(0, 1)->GetPointData()->GetScalars();
  std::vector<double> before(static_cast<std::size_t>(a0->GetNumberOfTuples()));
  for (std::size_t i = 0; i < before.size(); ++i)
    before[i] = a0->GetTuple1(static_cast<vtkIdType>(i));
  vtkSmartPointer<vtkDataArray> held = a0, detail = d0;
  p->Modified();
  p->Update(); // a new output: the old arrays live on in `kept` and `held`
  p = nullptr;
  kept = nullptr;
  ASSERT_EQ(static_cast<std::size_t>(held->GetNumberOfTuples()), before.size());
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_EQ(held->GetTuple1(static_cast<vtkIdType>(i)), before[i]) << i;
  held->InsertNextTuple1(7.0); // reallocates: the build's memory is released, values moved
  for (std::size_t i = 0; i < before.size(); ++i)
    ASSERT_EQ(held->GetTuple1(static_cast<vtkIdType>(i)), before[i]) << i;
  EXPECT_EQ(held->GetTuple1(static_cast<vtkIdType>(before.size())), 7.0);
  const double d = detail->GetTuple1(0);
  detail->Initialize(); // frees the build's memory
  EXPECT_EQ(detail->GetNumberOfTuples(), 0);
  EXPECT_TRUE(std::isfinite(d));
}

TEST(SplineWaveletPyramid, XMLRoundTrip)
{
  auto img = MakeImage(VTK_SHORT, 10, 7, 6);
  vtkNew<vtkSplineWaveletPyramid> p;
  p->SetInputData(img);
  p->Update();
  vtkImageData* l1 = p->GetLevelImage(1);
  const std::string path = testing::TempDir() + "wsplat_level1.vti";
  vtkNew<vtkXMLImageDataWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputData(l1);
  ASSERT_EQ(w->Write(), 1);
  vtkNew<vtkXMLImageDataReader> r;
  r->SetFileName(path.c_str());
  r->Update();
  vtkImageData* back = r->GetOutput();
  ASSERT_EQ(back->GetNumberOfPoints(), l1->GetNumberOfPoints());
  for (vtkIdType i = 0; i < back->GetNumberOfPoints(); ++i)
  {
    ASSERT_EQ(back->GetPointData()->GetScalars()->GetTuple1(i), l1->GetPointData()->GetScalars()->GetTuple1(i));
  }
  double s[3];
  back->GetSpacing(s);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  std::remove(path.c_str());
}

TEST(SplineWaveletPyramid, BadInputIsRefusedWithAClearError)
{
  struct Case
  {
    vtkSmartPointer<vtkImageData> Image;
    const char* Expect;
  };
  auto nan = MakeImage(VTK_FLOAT, 5, 5, 5);
  nan->GetPointData()->GetScalars()->SetTuple1(7, std::numeric_limits<double>::quiet_NaN());
  auto inf = MakeImage(VTK_DOUBLE, 5, 5, 5);
  inf->GetPointData()->GetScalars()->SetTuple1(3, std::numeric_limits<double>::infinity());
  auto empty = vtkSmartPointer<vtkImageData>::New();
  Case cases[] = { { nan, "NaN" }, { inf, "Inf" }, { MakeImage(VTK_FLOAT, 4, 4, 4, 2), "components" },
    { empty, "empty" } };
  for (auto& c : cases)
  {
    vtkNew<vtkSplineWaveletPyramid> p;
    vtkNew<ErrorCounter> errors;
    p->AddObserver(vtkCommand::ErrorEvent, errors);
    p->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
    p->SetInputData(c.Image);
    p->Update();
    EXPECT_GE(errors->Count, 1) << c.Expect;
    EXPECT_NE(errors->Text.find(c.Expect), std::string::npos) << errors->Text;
    EXPECT_EQ(p->GetNumberOfOutputLevels(), 0);
  }
}

TEST(SplineWaveletPyramid, AbortLeavesAnEmptyOutput)
{
  auto img = MakeImage(VTK_FLOAT, 16, 16, 16);
  vtkNew<vtkSplineWaveletPyramid> p;
  p->SetInputData(img);
  struct Aborter : public vtkCommand
  {
    static Aborter* New() { return new Aborter; }
    void Execute(vtkObject* caller, unsigned long, void* data) override
    {
      if (*static_cast<double*>(data) > 0.2)
      {
        static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
      }
    }
  };
  vtkNew<Aborter> ab;
  p->AddObserver(vtkCommand::ProgressEvent, ab);
  p->Update();
  EXPECT_EQ(p->GetNumberOfOutputLevels(), 0);
}

TEST(SplineWaveletPyramid, HounsfieldInputIsThePyramidOfTheAttenuation)
{
  // A short CT in Hounsfield units (air -1000, padding -3024, water 0, bone 1200) and its
  // attenuation mu = W (1 + HU / 1000) clamped at 0, computed here: the pyramid of the first with
  // HounsfieldInputOn is the pyramid of the second, level by level, to float rounding.
  const double W = 0.0193;
  auto hu = MakeImage(VTK_SHORT, 11, 9, 7);
  auto mu = MakeImage(VTK_FLOAT, 11, 9, 7);
  vtkDataArray* h = hu->GetPointData()->GetScalars();
  vtkDataArray* m = mu->GetPointData()->GetScalars();
  const double values[] = { -3024, -1000, -1000, -400, 0, 40, 1200, -950 };
  for (vtkIdType i = 0; i < h->GetNumberOfTuples(); ++i)
  {
    const double v = values[(i * 7) % 8];
    h->SetTuple1(i, v);
    m->SetTuple1(i, std::max(0.0, W * (1.0 + v / 1000.0)));
  }
  vtkNew<vtkSplineWaveletPyramid> fromHu, fromMu;
  fromHu->SetInputData(hu);
  fromHu->HounsfieldInputOn();
  fromHu->SetMuWater(W);
  fromHu->Update();
  fromMu->SetInputData(mu);
  fromMu->Update();
  EXPECT_EQ(fromHu->GetInputMinimum(), -3024.0); // the raw input's, for the raw-HU warning
  EXPECT_TRUE(wsplat::LooksLikeHounsfield(fromHu->GetInputMinimum()));
  EXPECT_FALSE(wsplat::LooksLikeHounsfield(fromMu->GetInputMinimum()));
  ASSERT_EQ(fromHu->GetNumberOfOutputLevels(), fromMu->GetNumberOfOutputLevels());
  for (int j = 0; j < fromHu->GetNumberOfOutputLevels(); ++j)
  {
    vtkDataArray* a = fromHu->GetLevelImage(j)->GetPointData()->GetScalars();
    vtkDataArray* b = fromMu->GetLevelImage(j)->GetPointData()->GetScalars();
    ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples());
    double worst = 0, scale = 0;
    for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
    {
      worst = std::max(worst, std::fabs(a->GetTuple1(i) - b->GetTuple1(i)));
      scale = std::max(scale, std::fabs(b->GetTuple1(i)));
    }
    EXPECT_LE(worst, 1e-6 * scale) << "level " << j;
  }
  // Off, the same HU image is the spline of the raw values (level 0 interpolates -1000 etc.).
  vtkNew<vtkSplineWaveletPyramid> raw;
  raw->SetInputData(hu);
  raw->SetOutputScalarTypeToDouble();
  raw->Update();
  EXPECT_NEAR(SampleLevel0(raw->GetLevelImage(0), 3, 4, 2), hu->GetScalarComponentAsDouble(3, 4, 2, 0), 1e-9);
  // A pyramid input holds coefficients: HounsfieldInput on it is refused with a clear error.
  vtkNew<vtkSplineWaveletPyramid> again;
  vtkNew<ErrorCounter> errors;
  again->AddObserver(vtkCommand::ErrorEvent, errors);
  again->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  again->SetInputData(fromMu->GetPyramid());
  again->HounsfieldInputOn();
  again->Update();
  EXPECT_GE(errors->Count, 1);
  EXPECT_NE(errors->Text.find("HounsfieldInput"), std::string::npos) << errors->Text;
}
