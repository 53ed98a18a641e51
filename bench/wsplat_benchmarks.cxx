// SPDX-License-Identifier: BSD-3-Clause
// Google Benchmark suite of the WaveletSplat kernels (run on demand, not in the tests):
//   build/bin/wsplat_benchmarks --benchmark_counters_tabular=true
// Pyramid of a 256^3 float volume (per level and total, peak memory), the direct B-spline
// transform beside vtkImageBSplineCoefficients on the same data, kernel-table builds per grid
// degree, the eq. (10) error model, slice stencils and their exact error model, the affine
// display, and one frame per level for 128^3 -> 512^2 (slice stencils, the table kernel, Method 1).
#include "vtkFloatArray.h"
#include "vtkImageBSplineCoefficients.h"
#include "vtkNIFTIImageReader.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatApproximationError.h"
#include "wsplatBSpline.h"
#include "wsplatGridFilters.h"
#include "wsplatKernelTable.h"
#include "wsplatMath.h"
#include "wsplatPhantom.h"
#include "wsplatPyramid.h"
#include "wsplatRenderer.h"
#include "wsplatSliceGrid.h"

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cmath>
#include <vector>

namespace
{
std::vector<float> Noise(std::size_t n)
{
  std::vector<float> v(n);
  unsigned s = 12345;
  for (auto& x : v)
  {
    s = s * 1664525u + 1013904223u;
    x = static_cast<float>(s >> 8) / 16777216.0f;
  }
  return v;
}

double PeakMiB()
{
  rusage r;
  getrusage(RUSAGE_SELF, &r);
  return r.ru_maxrss / 1024.0;
}

void BM_PrefilterOurs(benchmark::State& state)
{
  const std::size_t M = state.range(0);
  const auto src = Noise(M * M * M);
  std::vector<float> c;
  for (auto _ : state)
  {
    c = src;
    wsplat::bspline::DirectTransform3D(c.data(), { { M, M, M } }, 3, wsplat::SMPParallelFor());
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["voxels/s"] = benchmark::Counter(static_cast<double>(M * M * M), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_PrefilterVTK(benchmark::State& state)
{
  const int M = static_cast<int>(state.range(0));
  const auto src = Noise(static_cast<std::size_t>(M) * M * M);
  vtkNew<vtkImageData> img;
  img->SetDimensions(M, M, M);
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfTuples(static_cast<vtkIdType>(src.size()));
  std::copy(src.begin(), src.end(), a->GetPointer(0));
  img->GetPointData()->SetScalars(a);
  vtkNew<vtkImageBSplineCoefficients> f;
  f->SetInputData(img);
  f->SetSplineDegree(3);
  f->SetBorderModeToMirror();
  f->SetOutputScalarTypeToFloat();
  for (auto _ : state)
  {
    f->Modified();
    f->Update();
    benchmark::DoNotOptimize(f->GetOutput());
  }
  state.counters["voxels/s"] = benchmark::Counter(static_cast<double>(src.size()), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_Pyramid(benchmark::State& state)
{
  const std::size_t M = state.range(0);
  const bool details = state.range(1) != 0;
  const auto src = Noise(M * M * M);
  wsplat::pyramid::BuildOptions o;
  o.ComputeDetails = details;
  o.Parallel = wsplat::SMPParallelFor();
  std::size_t levels = 0;
  for (auto _ : state)
  {
    auto L = wsplat::pyramid::Build<float>(src.data(), { { M, M, M } }, o);
    levels = L.size();
    benchmark::DoNotOptimize(L.data());
  }
  state.counters["levels"] = static_cast<double>(levels);
  state.counters["peak_MiB"] = PeakMiB();
}

void BM_Reduce3D(benchmark::State& state)
{
  // One REDUCE step of a level of size M^3 on its domain: the cost per level of the pyramid.
  const std::size_t M = state.range(0);
  const auto src = Noise(M * M * M);
  wsplat::pyramid::Level<float> fine, coarse;
  fine.Size = { { M, M, M } };
  fine.Approximation.assign(src.begin(), src.end());
  const wsplat::pyramid::Domain domain = wsplat::pyramid::Domain::Of(fine.Size, 3);
  for (auto _ : state)
  {
    wsplat::pyramid::Reduce3D(fine, { { true, true, true } }, domain, 3, coarse, wsplat::SMPParallelFor());
    benchmark::DoNotOptimize(coarse.Approximation.data());
  }
}

void BM_KernelTable(benchmark::State& state)
{
  const int ng = static_cast<int>(state.range(0)), q = static_cast<int>(state.range(1));
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  const wsplat::BoxSplineSplat s(3, glm::dmat3(1.0), f);
  for (auto _ : state)
  {
    wsplat::KernelTable t;
    t.Build(s, 1.0, ng, q, wsplat::KernelTable::Kind::LeastSquares, wsplat::SMPParallelFor());
    benchmark::DoNotOptimize(t.Stencil(0, 0));
  }
}

void BM_ErrorModel2D(benchmark::State& state)
{
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(wsplat::error::RelativeSplat(3, glm::dmat3(1.0), f, 3, 1.0));
  }
}

// The exact stencils of one view (128 slices of a cubic lattice, oblique view), grid step h = arg / 4.
void BM_SliceStencils(benchmark::State& state)
{
  const double h = state.range(0) / 4.0;
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  wsplat::SliceGrid g;
  wsplat::MakeSliceGrid(glm::dmat3(1.0), glm::dvec3(0.0), f, { { h, h, h } }, g);
  for (auto _ : state)
  {
    wsplat::SliceStencils st;
    st.Build(g, 3, static_cast<int>(state.range(1)), 0, 127, wsplat::SMPParallelFor());
    benchmark::DoNotOptimize(st.SubStencil(0, 0, 0));
  }
}

// Eq. (10) on the slice grid of the same view (exact lattice formula), grid step h = arg / 4.
void BM_SliceGridError(benchmark::State& state)
{
  const double h = state.range(0) / 4.0;
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  wsplat::SliceGrid g;
  wsplat::MakeSliceGrid(glm::dmat3(1.0), glm::dvec3(0.0), f, { { h, h, h } }, g);
  for (auto _ : state)
  {
    benchmark::DoNotOptimize(wsplat::error::RelativeSplatOnSliceGrid(3, static_cast<int>(state.range(1)), g));
  }
}

// The cubic grid spline of a 300^2 slice grid evaluated at 512^2 pixels (oblique axes).
void BM_SplineToScreenAffine(benchmark::State& state)
{
  wsplat::Grid2D g;
  g.Nu = g.Nv = 300;
  const auto v = Noise(300 * 300);
  g.Values.assign(v.begin(), v.end());
  std::vector<float> out(512 * 512);
  const double z00[2] = { 20.3, 10.7 }, di[2] = { 0.43, 0.12 }, dj[2] = { -0.1, 0.47 };
  for (auto _ : state)
  {
    wsplat::SplineToScreenAffine(g, 3, z00, di, dj, 512, 512, out.data(), wsplat::SMPParallelFor());
    benchmark::DoNotOptimize(out.data());
  }
}

const std::vector<wsplat::pyramid::Level<float>>& BlobLevels()
{
  static std::vector<wsplat::pyramid::Level<float>> levels;
  const std::size_t M = 128;
  if (levels.empty())
  {
    const auto blobs = wsplat::DefaultBlobs(static_cast<int>(M));
    std::vector<float> s(M * M * M);
    for (std::size_t z = 0; z < M; ++z)
      for (std::size_t y = 0; y < M; ++y)
        for (std::size_t x = 0; x < M; ++x)
          s[x + M * (y + M * z)] = static_cast<float>(wsplat::BlobValue(blobs, glm::dvec3(x, y, z)));
    wsplat::pyramid::BuildOptions o;
    o.Levels = 4;
    o.ComputeDetails = false;
    levels = wsplat::pyramid::Build<float>(s.data(), { { M, M, M } }, o);
  }
  return levels;
}

void BM_Frame(benchmark::State& state)
{
  // One Method-2 frame (tables cached, as while the camera pans) of level j, 128^3 -> 512^2.
  const auto& levels = BlobLevels();
  const int j = static_cast<int>(state.range(0));
  const wsplat::LevelView v = wsplat::ViewOf(levels[j]);
  wsplat::VolumeGeometry g;
  const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp({ 0.48, -0.36, 0.8 }, { 0, 1, 0 });
  const wsplat::Screen sc = wsplat::SplatRenderer::FitScreen(g, levels[0].Size, f, 512, 512);
  wsplat::RenderOptions o;
  o.Method = state.range(1) == 1 ? wsplat::SplatMethod::FullResolution : wsplat::SplatMethod::LeastSquares;
  o.Kernel = state.range(1) == 2 ? wsplat::SplatKernel::Table : wsplat::SplatKernel::SliceStencils;
  o.Parallel = wsplat::SMPParallelFor();
  o.AccurateError = false;
  wsplat::SplatRenderer r;
  r.Render(v, j, g, sc, o); // build the tables once
  for (auto _ : state)
  {
    auto res = r.Render(v, j, g, sc, o);
    benchmark::DoNotOptimize(res.Image.data());
  }
  state.counters["splats"] = static_cast<double>(v.Size[0] * v.Size[1] * v.Size[2]);
}

/// The MNI152 template of Testing/Data as a float pyramid (levels 0-3), its spacing and origin.
const std::vector<wsplat::pyramid::Level<float>>& TemplateLevels(wsplat::VolumeGeometry& g)
{
  static std::vector<wsplat::pyramid::Level<float>> levels;
  static wsplat::VolumeGeometry geometry;
  if (levels.empty())
  {
    vtkNew<vtkNIFTIImageReader> r;
    r->SetFileName(WSPLAT_TEST_DATA "/mni152_t1_1mm.nii.gz");
    r->Update();
    vtkImageData* img = r->GetOutput();
    int d[3];
    img->GetDimensions(d);
    const std::size_t n = static_cast<std::size_t>(d[0]) * d[1] * d[2];
    std::vector<float> s(n);
    vtkDataArray* a = img->GetPointData()->GetScalars();
    for (std::size_t i = 0; i < n; ++i)
      s[i] = static_cast<float>(a->GetTuple1(static_cast<vtkIdType>(i)));
    wsplat::pyramid::BuildOptions o;
    o.Levels = 4;
    o.ComputeDetails = false;
    levels = wsplat::pyramid::Build<float>(s.data(),
      { { static_cast<std::size_t>(d[0]), static_cast<std::size_t>(d[1]), static_cast<std::size_t>(d[2]) } }, o);
    const double* sp = img->GetSpacing();
    geometry.Spacing = glm::dvec3(sp[0], sp[1], sp[2]);
  }
  g = geometry;
  return levels;
}

// A frame of level j (arg 0) at 512^2 while the camera turns 0.5 degrees a frame (a new view each
// frame: set-up included). Arg 1, the camera: 0 parallel, the volume fitting the screen; 1 a cone
// beam 1.6 widths away, 30 degrees (the CLI's --camera-distance 204.8 for 128^3); 2 VTK's default
// camera (ResetCamera: the bounding sphere in a 30-degree view, perspective); 3 the same with
// ParallelProjectionOn. Arg 2, the volume: 0 the blobs 128^3, 1 the MNI152 template. Grid step h = 1.
void BM_TurningFrame(benchmark::State& state)
{
  const int j = static_cast<int>(state.range(0));
  const int camera = static_cast<int>(state.range(1));
  wsplat::VolumeGeometry g;
  const auto& levels = state.range(2) == 1 ? TemplateLevels(g) : BlobLevels();
  wsplat::LevelView v = wsplat::ViewOf(levels[j]);
  const wsplat::LineSummary lines = wsplat::SummarizeLines(v); // as the mapper and the CLI keep them
  v.Lines = &lines;
  wsplat::RenderOptions o;
  o.Parallel = wsplat::SMPParallelFor();
  o.SkipFraction = 0.1;
  wsplat::SplatRenderer r;
  const glm::dvec3 extent = g.Spacing * glm::dvec3(levels[0].Size[0] - 1.0, levels[0].Size[1] - 1.0, levels[0].Size[2] - 1.0);
  const double radius = 0.5 * glm::length(extent);
  double angle = 0, setup = 0, splat = 0, filters = 0;
  std::size_t frames = 0;
  for (auto _ : state)
  {
    angle += 0.5 * wsplat::Pi / 180;
    const glm::dvec3 d(0.48 * std::cos(angle) + 0.36 * std::sin(angle), -0.36 * std::cos(angle) + 0.48 * std::sin(angle), 0.8);
    const wsplat::ScreenFrame f = wsplat::FrameFromDirectionUp(d, { 0, 1, 0 });
    wsplat::Screen sc = wsplat::SplatRenderer::FitScreen(g, levels[0].Size, f, 512, 512);
    if (camera == 1)
      sc = wsplat::SplatRenderer::ConeBeam(sc, 1.6 * extent.x, 30.0);
    else if (camera == 2)
      sc = wsplat::SplatRenderer::ConeBeam(sc, radius / std::sin(15 * wsplat::Pi / 180), 30.0);
    else if (camera == 3)
      sc.Pixel = 2 * radius / sc.Height;
    auto res = r.Render(v, j, g, sc, o);
    setup += res.TablesSeconds;
    splat += res.SplatSeconds;
    filters += res.FiltersSeconds;
    ++frames;
    benchmark::DoNotOptimize(res.Image.data());
  }
  state.counters["setup_ms"] = 1e3 * setup / std::max<std::size_t>(1, frames);
  state.counters["splat_ms"] = 1e3 * splat / std::max<std::size_t>(1, frames);
  state.counters["filters_ms"] = 1e3 * filters / std::max<std::size_t>(1, frames);
}
} // namespace

BENCHMARK(BM_PrefilterOurs)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_PrefilterVTK)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Reduce3D)->Arg(257)->Arg(129)->Arg(65)->Arg(33)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK(BM_Pyramid)->Args({ 256, 0 })->Args({ 256, 1 })->Unit(benchmark::kMillisecond)->Iterations(2);
BENCHMARK(BM_KernelTable)->Args({ 0, 32 })->Args({ 1, 32 })->Args({ 3, 32 })->Args({ 3, 16 })->Args({ 3, 64 })->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ErrorModel2D)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliceStencils)->Args({ 4, 3 })->Args({ 2, 3 })->Args({ 1, 3 })->Args({ 8, 3 })->Args({ 4, 1 })->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SliceGridError)->Args({ 4, 3 })->Args({ 1, 3 })->Args({ 4, 1 })->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SplineToScreenAffine)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Frame)->Args({ 0, 2 })->Args({ 2, 2 })->Args({ 0, 0 })->Args({ 1, 0 })->Args({ 2, 0 })->Args({ 3, 0 })->Args({ 4, 0 })->Args({ 0, 1 })->Args({ 2, 1 })->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TurningFrame)
  ->Args({ 0, 0, 0 })->Args({ 0, 1, 0 })->Args({ 2, 0, 0 })->Args({ 2, 1, 0 })
  ->Args({ 0, 3, 1 })->Args({ 0, 2, 1 })->Args({ 2, 3, 1 })->Args({ 2, 2, 1 })
  ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
