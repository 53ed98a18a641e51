// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatVolumeMapper in a parallel VTK pipeline, the way pvbatch or pvserver run one:
// every MPI process builds the same pipeline (source -> mapper -> volume -> renderer), the
// global controller tells the mapper how many processes share the frame, each process's source
// produces only the slab the mapper asks for (ghost slices included), and the X-ray images are
// summed so that every process holds the whole picture. Rank 0 writes it.
//
//   mpirun -np K ParallelPipeline [volume.vti|.mha] [--size N] [--level J] [--error-budget E]
//                                 [--direction x,y,z] [--output PREFIX]
//
// Default volume: three Gaussian blobs in a 128^3 lattice made by a piece-aware source, so that
// rank 0 also reports the relative L2 error against their closed-form X-ray. Outputs:
// PREFIX.vti (float line integrals) and PREFIX.png (the rendered window), default "parallel".
// Exit status: 0 on success, 1 when the frame could not be rendered, 2 for bad arguments.
#include "vtkCamera.h"
#include "vtkImageAlgorithm.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMPIController.h"
#include "vtkMetaImageReader.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkFloatArray.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include "vtkWaveletSplatVolumeMapper.h"
#include "wsplatCollective.h"
#include "wsplatPhantom.h"
#include "wsplatViewGeometry.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace
{
/// The default blobs of wsplatPhantom.h, sampled only over the requested update extent.
class BlobSource : public vtkImageAlgorithm
{
public:
  static BlobSource* New();
  vtkTypeMacro(BlobSource, vtkImageAlgorithm);
  int M = 128;
  int Generated[6] = { 0, -1, 0, -1, 0, -1 };
  bool Fail = false; ///< simulate a process that cannot produce its piece

protected:
  BlobSource() { this->SetNumberOfInputPorts(0); }
  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector* out) override
  {
    const int whole[6] = { 0, this->M - 1, 0, this->M - 1, 0, this->M - 1 };
    vtkInformation* info = out->GetInformationObject(0);
    info->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole, 6);
    vtkDataObject::SetPointDataActiveScalarInfo(info, VTK_FLOAT, 1);
    return 1;
  }
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector* out) override
  {
    if (this->Fail)
    {
      vtkErrorMacro("cannot produce this piece (failure injected by WSPLAT_TEST_FAIL_RANK)");
      return 0;
    }
    vtkInformation* info = out->GetInformationObject(0);
    vtkImageData* img = vtkImageData::GetData(info);
    int ext[6];
    info->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), ext);
    img->SetExtent(ext);
    img->AllocateScalars(VTK_FLOAT, 1);
    std::copy(ext, ext + 6, this->Generated);
    const auto blobs = wsplat::DefaultBlobs(this->M);
    float* v = static_cast<float*>(img->GetScalarPointer());
    for (int z = ext[4]; z <= ext[5]; ++z)
      for (int y = ext[2]; y <= ext[3]; ++y)
        for (int x = ext[0]; x <= ext[1]; ++x)
          *v++ = static_cast<float>(wsplat::BlobValue(blobs, glm::dvec3(x, y, z)));
    return 1;
  }
};
vtkStandardNewMacro(BlobSource);

bool ParseVector(const std::string& s, double v[3])
{
  return std::sscanf(s.c_str(), "%lf,%lf,%lf", v, v + 1, v + 2) == 3;
}
/// The command line of the example.
struct Options
{
  std::string Input, Prefix = "parallel";
  int Size = 256, Level = 0;
  double Budget = 0; // --error-budget E: the mapper's ErrorBudget (level and grid step from the model)
  double Direction[3] = { 0.3, 0.5, 0.8 };
};

/// Parse the command line into o: 0, or the exit code of a bad one (with its message).
int ParseOptions(int argc, char* argv[], Options& o)
{
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--size" && more)
      o.Size = std::atoi(argv[++i]);
    else if (a == "--level" && more)
      o.Level = std::atoi(argv[++i]);
    else if (a == "--output" && more)
      o.Prefix = argv[++i];
    else if (a == "--error-budget" && more)
      o.Budget = std::atof(argv[++i]);
    else if (a == "--direction" && more)
    {
      if (!ParseVector(argv[++i], o.Direction))
      {
        std::fprintf(stderr, "ParallelPipeline: --direction needs x,y,z\n");
        return 2;
      }
    }
    else if (!a.empty() && a[0] != '-' && o.Input.empty())
      o.Input = a;
    else
    {
      std::fprintf(stderr, "ParallelPipeline: unknown or incomplete option '%s'\n", a.c_str());
      return 2;
    }
  }
  if (o.Size < 8 || o.Size > 8192 || o.Level < 0 || o.Budget < 0)
  {
    std::fprintf(stderr, "ParallelPipeline: need 8 <= --size <= 8192, --level >= 0 and --error-budget >= 0\n");
    return 2;
  }
  return 0;
}

/// Relative L2 error of the projection of the default blobs (M^3) against their closed form.
double ClosedFormError(vtkImageData* projection, vtkCamera* camera, int M)
{
  // Closed form: pixel (i, j) lies at focal point + (i - (W-1)/2) P X + (j - (H-1)/2) P Y.
  double dop[3], up[3], fp[3];
  camera->GetDirectionOfProjection(dop);
  camera->GetViewUp(up);
  camera->GetFocalPoint(fp);
  const wsplat::ScreenFrame frame =
    wsplat::FrameFromDirectionUp(glm::dvec3(dop[0], dop[1], dop[2]), glm::dvec3(up[0], up[1], up[2]));
  int d[3];
  projection->GetDimensions(d);
  const double pixel = projection->GetSpacing()[0];
  const auto truth = wsplat::DefaultBlobs(M);
  vtkDataArray* values = projection->GetPointData()->GetScalars();
  double num = 0, den = 0;
  for (int j = 0; j < d[1]; ++j)
    for (int i = 0; i < d[0]; ++i)
    {
      const glm::dvec3 p = glm::dvec3(fp[0], fp[1], fp[2]) + (i - 0.5 * (d[0] - 1)) * pixel * frame.X +
        (j - 0.5 * (d[1] - 1)) * pixel * frame.Y;
      const double ref = wsplat::BlobProjection(truth, p, frame.Direction);
      const double e = values->GetComponent(i + d[0] * j, 0) - ref;
      num += e * e;
      den += ref * ref;
    }
  return std::sqrt(num / den);
}
} // namespace

int main(int argc, char* argv[])
{
  vtkNew<vtkMPIController> controller;
  controller->Initialize(&argc, &argv);
  vtkMultiProcessController::SetGlobalController(controller);
  const int rank = controller->GetLocalProcessId(), ranks = controller->GetNumberOfProcesses();
  struct Finalize
  {
    vtkMPIController* C;
    ~Finalize()
    {
      vtkMultiProcessController::SetGlobalController(nullptr);
      this->C->Finalize();
    }
  } finalize{ controller };

  Options o;
  if (const int rc = ParseOptions(argc, argv, o))
  {
    return rc;
  }
  const std::string& input = o.Input;
  const std::string& prefix = o.Prefix;
  const int size = o.Size, level = o.Level;
  const double budget = o.Budget;
  const double* direction = o.Direction;

  // The pipeline every process builds: only the source differs with the input kind.
  vtkSmartPointer<vtkAlgorithm> source;
  vtkNew<BlobSource> blobs;
  const char* failRank = std::getenv("WSPLAT_TEST_FAIL_RANK");
  if (input.empty())
  {
    blobs->Fail = failRank && std::atoi(failRank) == rank;
    source = blobs;
  }
  else if (input.size() > 4 && input.compare(input.size() - 4, 4, ".vti") == 0)
  {
    vtkNew<vtkXMLImageDataReader> r;
    r->SetFileName(input.c_str());
    source = r;
  }
  else
  {
    vtkNew<vtkMetaImageReader> r;
    r->SetFileName(input.c_str());
    source = r;
  }
  vtkNew<vtkWaveletSplatVolumeMapper> mapper; // picks up the global controller
  mapper->SetInputConnection(source->GetOutputPort());
  mapper->SetRequestedLevel(level);
  mapper->SetFootprintLevel(false);
  mapper->SetParallelCoarsestLevel(budget > 0 ? 3 : level); // the narrowest ghosts that serve the levels
  mapper->SetErrorBudget(budget);
  vtkNew<vtkPiecewiseFunction> gray;
  gray->AddPoint(0.0, 0.0);
  gray->AddPoint(1.0, 1.0);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->GetProperty()->SetColor(gray);
  vtkNew<vtkRenderer> renderer;
  renderer->AddVolume(volume);
  vtkNew<vtkRenderWindow> window;
  window->SetSize(size, size);
  window->SetOffScreenRendering(1);
  window->AddRenderer(renderer);
  // The same camera on every process (bounds are the whole volume's, not the piece's).
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->ParallelProjectionOn();
  const double* b = volume->GetBounds();
  const double c[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  camera->SetFocalPoint(c);
  camera->SetPosition(c[0] - direction[0], c[1] - direction[1], c[2] - direction[2]);
  camera->SetViewUp(0, 0, 1);
  renderer->ResetCamera();
  window->Render();

  const int* piece = mapper->GetLastPieceExtent();
  std::printf("rank %d of %d: piece extent [%d %d %d %d %d %d]\n", rank, ranks, piece[0], piece[1], piece[2],
    piece[3], piece[4], piece[5]);
  std::fflush(stdout);
  // Every process agrees whether all of them rendered (wsplatCollective.h, as the mapper does).
  if (!wsplat::Collective{ controller }.All(mapper->GetLastLevel() >= 0))
  {
    std::fprintf(stderr, "ParallelPipeline: rank %d: the frame could not be rendered\n", rank);
    return 1;
  }
  if (rank != 0)
  {
    return 0;
  }
  vtkImageData* projection = mapper->GetLastProjection();
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetFileName((prefix + ".vti").c_str());
  writer->SetInputData(projection);
  writer->Write();
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->ShouldRerenderOff(); // a re-render is collective: the other processes have moved on
  grab->ReadFrontBufferOff();
  vtkNew<vtkPNGWriter> png;
  png->SetFileName((prefix + ".png").c_str());
  png->SetInputConnection(grab->GetOutputPort());
  png->Write();
  std::printf("level %d h %g on %d processes, predicted error %.3g, frame %.3f s -> %s.vti, %s.png\n",
    mapper->GetLastLevel(), mapper->GetLastStep(), ranks, mapper->GetLastPredictedError(), mapper->GetLastFrameSeconds(),
    prefix.c_str(), prefix.c_str());
  if (input.empty())
  {
    std::printf("relative L2 error vs closed form: %.3g\n", ClosedFormError(projection, camera, blobs->M));
  }
  return 0;
}
