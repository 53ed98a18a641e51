// SPDX-License-Identifier: BSD-3-Clause
// The mapper's scenes about its input (TestWaveletSplatMapper.cxx runs them): pre-classified
// scalars, clipping planes, a pyramid as input, and image blocks (the sparse path).
#include "TestWaveletSplatMapperScene.h"

namespace wsplat
{
namespace test
{
void MapperScene::Preclassify()
{
  // ADDITIVE semantics: samples s become opacity(s) * s. With an opacity ramp over the data's
  // range (0 at 0, 1 at the maximum, 0.25 at a third) the result is not a multiple of the plain
  // X-ray; the reference is a second mapper given the classified samples, computed here with
  // vtkPiecewiseFunction::GetValue at every voxel.
  double range[2];
  image->GetPointData()->GetScalars()->GetRange(range);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0);
  opacity->AddPoint(range[1] / 3, 0.25);
  opacity->AddPoint(range[1], 1);
  prop->SetScalarOpacity(opacity);
  mapper->PreClassifyOn();
  win->Render();
  const vtkIdType n = mapper->GetLastProjection()->GetNumberOfPoints();
  const float* pc = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  const std::vector<float> classified(pc, pc + n);
  auto manual = vtkSmartPointer<vtkImageData>::New();
  manual->DeepCopy(image);
  vtkDataArray* a = manual->GetPointData()->GetScalars();
  for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
  {
    const double v = a->GetTuple1(i);
    a->SetTuple1(i, opacity->GetValue(v) * v);
  }
  mapper->PreClassifyOff();
  mapper->SetInputData(manual);
  win->Render();
  const float* pr = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  // The plain X-ray of the original samples, scaled to the same mass, must differ: the ramp is
  // not a constant.
  double maxd = 0, maxv = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(classified[i]) - pr[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(pr[i])));
  }
  std::printf("pre-classified vs classified by hand: max difference %.3e of %.3e\n", maxd, maxv);
  Check(maxv > 0 && maxd <= 1e-5 * maxv, "PreClassify replaces each sample s by opacity(s) * s");
  mapper->SetInputData(image);
  win->Render();
  const float* pp = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double sc = 0, sp = 0, cross = 0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    sc += classified[i] * static_cast<double>(classified[i]);
    sp += pp[i] * static_cast<double>(pp[i]);
    cross += classified[i] * static_cast<double>(pp[i]);
  }
  const double cosine = cross / std::sqrt(sc * sp);
  std::printf("cosine between the classified and the plain X-ray: %.6f\n", cosine);
  Check(cosine < 0.999, "the ramp changes the image beyond a scale factor");
}

void MapperScene::Clipped()
{
  // A clipping plane through the middle and the same half-space as a cropping sub-volume give
  // the engine's clipped image (the engine's accuracy is tested in TestRenderer).
  vtkNew<vtkPlane> plane;
  plane->SetOrigin(c, c, c + 2);
  plane->SetNormal(0, 0.6, 0.8);
  vtkNew<vtkPlaneCollection> planes;
  planes->AddItem(plane);
  mapper->SetClippingPlanes(planes);
  win->Render();
  const vtkIdType n = mapper->GetLastProjection()->GetNumberOfPoints();
  const float* pc = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  std::vector<float> clipped(pc, pc + n);
  wsplat::RenderOptions o;
  o.ClipPlanes = { glm::dvec4(0, 0.6, 0.8, -(0.6 * c + 0.8 * (c + 2))) };
  const auto r = EngineView(mapper, M, o);
  double maxd = 0, maxv = 0, sumClipped = 0, sumPlain = 0;
  for (std::size_t i = 0; i < r.Image.size(); ++i)
  {
    maxd = std::max(maxd, std::fabs(static_cast<double>(clipped[i]) - r.Image[i]));
    maxv = std::max(maxv, std::fabs(static_cast<double>(r.Image[i])));
    sumClipped += clipped[i];
  }
  Check(maxd <= 1e-6 * maxv, "clipping plane: the mapper gives the engine's clipped image");
  mapper->RemoveAllClippingPlanes();
  win->Render();
  for (vtkIdType i = 0; i < n; ++i)
    sumPlain += static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0))[i];
  std::printf("clipped mass fraction %.3f\n", sumClipped / sumPlain);
  Check(sumClipped < 0.9 * sumPlain && sumClipped > 0.1 * sumPlain, "the plane removes part of the volume");
  // Cropping to z >= c + 2 equals the clipping plane z >= c + 2.
  mapper->CroppingOn();
  mapper->SetCroppingRegionFlagsToSubVolume();
  mapper->SetCroppingRegionPlanes(-10, M + 10, -10, M + 10, c + 2, M + 10);
  win->Render();
  std::vector<float> cropped(static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0)),
    static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0)) + n);
  mapper->CroppingOff();
  vtkNew<vtkPlane> zplane;
  zplane->SetOrigin(0, 0, c + 2);
  zplane->SetNormal(0, 0, 1);
  vtkNew<vtkPlaneCollection> zplanes;
  zplanes->AddItem(zplane);
  mapper->SetClippingPlanes(zplanes);
  win->Render();
  const float* pz = static_cast<float*>(mapper->GetLastProjection()->GetPointData()->GetScalars()->GetVoidPointer(0));
  double cd = 0;
  for (vtkIdType i = 0; i < n; ++i)
    cd = std::max(cd, std::fabs(static_cast<double>(cropped[i]) - pz[i]));
  Check(cd <= 1e-6 * maxv, "cropping sub-volume equals the same half-space as a clipping plane");
  mapper->RemoveAllClippingPlanes();
  // Both became the same planes in the engine: the cropped image also against the closed form of
  // the blobs cut at z = c + 2. Every cut basis function keeps its exact mass fraction but spreads
  // it over its support (wsplatRenderer.h): 1.1e-2 relative L2 here, while a cut half a voxel off
  // is 0.13-0.16 away.
  mapper->CroppingOn();
  win->Render();
  const double cropError = ProjectionError(mapper, cam, [&](const glm::dvec3& q, const glm::dvec3& t) {
    return wsplat::ClippedBlobProjection(blobs, q, t, glm::dvec3(0, 0, 1), -(c + 2));
  });
  double shifted[2];
  for (int k = 0; k < 2; ++k)
    shifted[k] = ProjectionError(mapper, cam, [&](const glm::dvec3& q, const glm::dvec3& t) {
      return wsplat::ClippedBlobProjection(blobs, q, t, glm::dvec3(0, 0, 1), -(c + 2 + (k ? 0.5 : -0.5)));
    });
  std::printf("cropped to z >= c + 2: relative L2 error vs the clipped closed form %.3e (against the cut at "
              "c + 1.5: %.3e, c + 2.5: %.3e)\n", cropError, shifted[0], shifted[1]);
  Check(cropError < 3e-2 && std::min(shifted[0], shifted[1]) > 0.1,
    "cropping: the closed form of the half-space, and not of a cut half a voxel away");
  mapper->CroppingOff();
}

void MapperScene::Hounsfield()
{
  // The scene's blobs as a CT in Hounsfield units (HU = 1000 (v / W - 1): air -1000 around them)
  // under HounsfieldInputOn equal the blobs themselves, mu = W (1 + HU / 1000) = v, rendered
  // directly (issue 43; the CLI's --hu converts with the same wsplat::HounsfieldToAttenuation); off,
  // the raw HU render gets one warning naming HounsfieldInputOn.
  const double W = 0.02;
  vtkNew<vtkImageData> hu;
  hu->CopyStructure(image);
  vtkNew<vtkFloatArray> values;
  vtkDataArray* v = image->GetPointData()->GetScalars();
  values->SetNumberOfTuples(v->GetNumberOfTuples());
  for (vtkIdType i = 0; i < v->GetNumberOfTuples(); ++i)
    values->SetValue(i, static_cast<float>(1000.0 * (v->GetTuple1(i) / W - 1.0)));
  hu->GetPointData()->SetScalars(values);
  cam->Azimuth(20);
  cam->Elevation(10);
  win->Render();
  const std::vector<double> direct = LastProjectionValues(mapper);
  vtkNew<vtkWaveletSplatVolumeMapper> m;
  m->SetInputData(hu);
  m->HounsfieldInputOn();
  m->SetMuWater(W);
  vtkNew<CountEvents> warnings;
  m->AddObserver(vtkCommand::WarningEvent, warnings);
  volume->SetMapper(m);
  win->Render();
  const std::vector<double> converted = LastProjectionValues(m);
  double d = 0, big = 0;
  for (std::size_t i = 0; i < direct.size() && direct.size() == converted.size(); ++i)
  {
    d = std::max(d, std::fabs(direct[i] - converted[i]));
    big = std::max(big, std::fabs(direct[i]));
  }
  std::printf("HounsfieldInputOn against the attenuation rendered directly: max difference %.3e of %.3e\n", d, big);
  Check(direct.size() == converted.size() && big > 0 && d <= 2e-6 * big, // measured 2.3e-7
    "HounsfieldInputOn renders the attenuation mu = W (1 + HU / 1000)");
  Check(warnings->Count == 0, "no raw-Hounsfield warning with HounsfieldInputOn");
  m->HounsfieldInputOff();
  win->Render();
  win->Render();
  cam->Azimuth(5);
  win->Render();
  std::printf("raw Hounsfield units: %d warning(s)\n", warnings->Count);
  Check(warnings->Count == 1, "raw Hounsfield units get one warning, not one per frame");
  cam->Azimuth(-25);
  cam->Elevation(-10);
  volume->SetMapper(mapper);
}

void MapperScene::PyramidInput()
{
  // reader -> vtkSplineWaveletPyramid -> mapper, and a .vtm written and read back: the pyramid
  // is passed through (not rebuilt) and the frames equal those of the image input, at levels 0
  // and 2; a pyramid of another degree and PreClassify on a pyramid are refused with errors.
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    double d = 0, m = 0;
    for (std::size_t i = 0; i < a.size() && a.size() == b.size(); ++i)
    {
      d = std::max(d, std::fabs(a[i] - b[i]));
      m = std::max(m, std::fabs(a[i]));
    }
    std::printf("  max difference %.3e of %.3e\n", d, m);
    return a.size() == b.size() && m > 0 && d <= 1e-6 * m;
  };
  vtkNew<vtkSplineWaveletPyramid> filter;
  filter->SetInputData(image);
  vtkNew<vtkXMLMultiBlockDataWriter> writer;
  writer->SetFileName("pyramid_input.vtm");
  writer->SetInputConnection(filter->GetOutputPort());
  Check(writer->Write() == 1, "the pyramid is written as a .vtm");
  vtkNew<vtkXMLMultiBlockDataReader> reader;
  reader->SetFileName("pyramid_input.vtm");
  for (int level : { 0, 2 })
  {
    mapper->SetRequestedLevel(level);
    volume->SetMapper(mapper);
    win->Render();
    const auto direct = LastProjectionValues(mapper);
    double b0[6], b1[6];
    mapper->GetBounds(b0);
    for (vtkAlgorithm* source : { static_cast<vtkAlgorithm*>(filter.GetPointer()), static_cast<vtkAlgorithm*>(reader.GetPointer()) })
    {
      vtkNew<vtkWaveletSplatVolumeMapper> m;
      m->SetInputConnection(source->GetOutputPort());
      m->SetRequestedLevel(level);
      volume->SetMapper(m);
      win->Render();
      m->GetBounds(b1);
      Check(m->GetLastLevel() == level && same(direct, LastProjectionValues(m)),
        std::string(source == reader.GetPointer() ? ".vtm read back" : "vtkSplineWaveletPyramid") +
          " -> mapper equals the image input at level " + std::to_string(level));
      Check(std::equal(b0, b0 + 6, b1), "the pyramid input has the image's bounds");
    }
  }
  vtkNew<vtkWaveletSplatVolumeMapper> m5;
  m5->SetInputConnection(filter->GetOutputPort());
  m5->SetSplineDegree(5);
  vtkNew<CountEvents> errors;
  m5->AddObserver(vtkCommand::ErrorEvent, errors);
  m5->GetPyramidFilter()->AddObserver(vtkCommand::ErrorEvent, errors);
  volume->SetMapper(m5);
  win->Render();
  Check(errors->Count > 0, "a pyramid of degree 3 under a degree-5 mapper is refused with an error");
  vtkNew<vtkWaveletSplatVolumeMapper> mc;
  mc->SetInputConnection(filter->GetOutputPort());
  mc->PreClassifyOn();
  vtkNew<CountEvents> errorsC;
  mc->AddObserver(vtkCommand::ErrorEvent, errorsC);
  volume->SetMapper(mc);
  win->Render();
  Check(errorsC->Count > 0, "PreClassify on a pyramid input is refused with an error");
  volume->SetMapper(mapper);
  std::remove("pyramid_input.vtm");
  vtksys::SystemTools::RemoveADirectory("pyramid_input");
}

void MapperScene::Blocks()
{
  // The same blobs as 16^3 image blocks: the sparse path (bricks, no dense copy) renders the dense
  // image and the closed form.
  mapper->SetSkipFraction(0.0);
  win->Render();
  const std::vector<float> dense = LastProjection(mapper);
  vtkSmartPointer<vtkPartitionedDataSet> blocks = ImageBlocks(image, M, 16);
  Check(blocks->GetNumberOfPartitions() > 0 && blocks->GetNumberOfPartitions() < 64, "some of the 64 blocks are left out");
  vtkNew<vtkWaveletSplatVolumeMapper> sparse;
  sparse->SetSkipFraction(0.0); // the two paths compared without the automatic skip
  sparse->SetInputDataObject(blocks);
  volume->SetMapper(sparse);
  win->Render();
  Check(sparse->GetLastProjection()->GetNumberOfPoints() == static_cast<vtkIdType>(dense.size()), "the sparse path draws a frame");
  const std::vector<float> still = LastProjection(sparse);
  const auto [maxd, maxv] = MaxDifference(still, dense);
  std::printf("blocks vs dense: max difference %.3e of %.3e\n", maxd, maxv);
  Check(maxd <= 1e-5 * maxv, "image blocks render like the dense volume (1e-5 of the peak)");
  const double err = ProjectionError(sparse, cam, blobRef);
  std::printf("blocks: relative L2 error vs closed form %.3e\n", err);
  Check(err < 1e-4, "image blocks match the closed-form X-ray (< 1e-4)");
  double b[6];
  sparse->GetBounds(b);
  Check(b[0] >= 0 && b[1] <= M - 1 && b[1] > b[0], "bounds of the blocks");
  Check(sparse->GetNumberOfLevels() == 7 && sparse->GetLastLevel() == 0, "the sparse path renders level 0 when still");
  win->Render();
  Check(sparse->GetLastFrameReused(), "an unchanged sparse scene is not splatted again");
  this->BlocksSkip(sparse, still);
  this->BlocksCoarseLevels(sparse);
  this->BlocksErrorBudget(sparse);
}

void MapperScene::BlocksSkip(vtkWaveletSplatVolumeMapper* sparse, const std::vector<float>& still)
{
  // The default automatic skip: the frame moves by at most 0.1 x its predicted error (relative
  // L2 against the unskipped frame), and by at most its reported bound.
  sparse->SetSkipFraction(0.1);
  win->Render();
  {
    const std::vector<float> skipped = LastProjection(sparse);
    double num = 0, den = 0;
    for (std::size_t i = 0; i < still.size(); ++i)
    {
      num += (static_cast<double>(skipped[i]) - still[i]) * (static_cast<double>(skipped[i]) - still[i]);
      den += static_cast<double>(still[i]) * still[i];
    }
    const double change = std::sqrt(num / den);
    std::printf("default skip: threshold %.3e, change %.3e, bound %.3e, 0.1 x predicted %.3e\n",
      sparse->GetLastSkipThreshold(), change, sparse->GetLastSkipL2Bound(), 0.1 * sparse->GetLastPredictedError());
    Check(sparse->GetLastSkipThreshold() > 0, "the default skips small coefficients");
    Check(change <= 0.1 * sparse->GetLastPredictedError() && change <= sparse->GetLastSkipL2Bound() + 1e-7,
      "the default skip stays within 0.1 x the predicted error and its bound");
  }
  sparse->SetSkipFraction(0.0);
  win->Render();
  // Interaction at level 0 (InteractiveLevel 0): more skipping, within the reported bound.
  sparse->SetInteractiveLevel(0);
  win->SetDesiredUpdateRate(1000.0);
  win->Render();
  const std::vector<float> interactive = LastProjection(sparse);
  double l1 = 0, ref1 = 0;
  for (std::size_t i = 0; i < still.size(); ++i)
  {
    l1 += std::fabs(static_cast<double>(interactive[i]) - still[i]);
    ref1 += std::fabs(static_cast<double>(still[i]));
  }
  std::printf("interactive blocks: L1 %.3e, bound %.3e\n", l1 / ref1, sparse->GetLastSkipErrorBound());
  Check(sparse->GetLastInteractive() && sparse->GetLastSkipErrorBound() > 0, "interaction skips small coefficients");
  Check(l1 / ref1 <= sparse->GetLastSkipErrorBound() + 1e-6, "the interactive frame stays within its bound");
}

void MapperScene::BlocksCoarseLevels(vtkWaveletSplatVolumeMapper* sparse)
{
  // Interaction with the automatic level (the default -1): at 1000 frames per second the
  // coarsest interactive level. The bricks' REDUCE is the L2 projection on the unbounded
  // lattice; the dense pyramid projects on the 64^3 box, whose faces its level 1 does not feel
  // here (equal to 1e-5 of the peak) and its levels 2 and 3 do (printed only; CLI.sparse_levels
  // compares every level with a zero-padded dense volume).
  sparse->SetInteractiveLevel(-1);
  // A fixed cost model whose 10 ms per frame no level meets at 1 ms: the coarsest interactive
  // level, whatever this machine's speed.
  sparse->FixedCostModelOn();
  sparse->SetCostModel(2e-7, 0.01);
  win->Render();
  const int coarse = sparse->GetLastLevel();
  sparse->FixedCostModelOff();
  Check(sparse->GetLastInteractive() && coarse == 3, "dragging renders the sparse path's coarse level 3");
  const std::vector<float> automatic = LastProjection(sparse);
  for (const int j : { 1, 2, 3 })
  {
    sparse->SetInteractiveLevel(j);
    mapper->SetInteractiveLevel(j);
    volume->SetMapper(sparse);
    win->Render();
    const std::vector<float> ps = LastProjection(sparse);
    if (j == 3)
    {
      Check(ps == automatic, "InteractiveLevel 3 draws the automatic choice's frame");
    }
    volume->SetMapper(mapper);
    win->Render();
    const auto [md, mv] = MaxDifference(ps, LastProjection(mapper));
    std::printf("interactive level %d: blocks vs dense %.3e of %.3e\n", j, md, mv);
    Check(sparse->GetLastLevel() == j && mapper->GetLastLevel() == j, "both render the level asked for");
    if (j == 1)
    {
      Check(md <= 1e-5 * mv, "the blocks' level 1 renders the dense level 1 (1e-5 of the peak)");
    }
  }
  volume->SetMapper(mapper);
  mapper->SetInteractiveLevel(-1);
  win->SetDesiredUpdateRate(0.0001);
}

void MapperScene::BlocksErrorBudget(vtkWaveletSplatVolumeMapper* sparse)
{
  // A still frame's error budget: the coarsest level whose truncation error meets it.
  volume->SetMapper(sparse);
  int chosen[2];
  const double budgets[2] = { 1e-9, 0.99 };
  for (int k = 0; k < 2; ++k)
  {
    sparse->SetErrorBudget(budgets[k]);
    win->Render();
    chosen[k] = sparse->GetLastLevel();
  }
  std::printf("error budget 1e-9: level %d; 0.99: level %d (predicted %.3g)\n", chosen[0], chosen[1],
    sparse->GetLastPredictedError());
  Check(chosen[0] == 0 && chosen[1] == 3, "the blocks' error budget picks level 0 (1e-9) and level 3 (0.99)");
  sparse->SetErrorBudget(0.0);
  volume->SetMapper(mapper);
}
} // namespace test
} // namespace wsplat
