// SPDX-License-Identifier: BSD-3-Clause
// An ordinary VTK volume-rendering pipeline (reader -> mapper -> volume -> renderer) in which
// vtkSmartVolumeMapper is swapped for vtkWaveletSplatVolumeMapper. The two lines marked SWAP
// are the whole change; everything else is the pipeline as the application had it.
//
//   SwapMapper [volume.nii.gz|.mha|.vti] [--smart] [--interactive] [-V baseline.png -T dir]
//
// Default volume: Testing/Data/mni152_t1_1mm.nii.gz. --smart renders the same scene with VTK's
// own mapper (ADDITIVE blend) for comparison; -V runs a regression-image test.
#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkImageReader2.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSmartVolumeMapper.h"
#include "vtkTesting.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkXMLImageDataReader.h"

#include "vtkWaveletSplatVolumeMapper.h" // SWAP (1/2): the new mapper's header

#include <cstdio>
#include <cstring>
#include <string>

#ifndef WSPLAT_DATA_DIR
#define WSPLAT_DATA_DIR "Testing/Data"
#endif

int main(int argc, char* argv[])
{
  std::string path = std::string(WSPLAT_DATA_DIR) + "/mni152_t1_1mm.nii.gz";
  bool smart = false, interactive = false;
  vtkNew<vtkTesting> testing;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--smart")
      smart = true;
    else if (a == "--interactive")
      interactive = true;
    else if ((a == "-V" || a == "-T" || a == "-D") && i + 1 < argc)
    {
      testing->AddArgument(argv[i]);
      testing->AddArgument(argv[++i]);
    }
    else if (a[0] != '-')
      path = a;
    else
    {
      std::fprintf(stderr, "SwapMapper: unknown option %s\n", a.c_str());
      return 2;
    }
  }

  // The application's reader.
  vtkSmartPointer<vtkImageReader2> reader;
  vtkSmartPointer<vtkAlgorithm> source;
  if (path.size() > 4 && path.substr(path.size() - 4) == ".vti")
  {
    auto r = vtkSmartPointer<vtkXMLImageDataReader>::New();
    r->SetFileName(path.c_str());
    source = r;
  }
  else if (path.find(".nii") != std::string::npos)
  {
    reader = vtkSmartPointer<vtkNIFTIImageReader>::New();
  }
  else
  {
    reader = vtkSmartPointer<vtkMetaImageReader>::New();
  }
  if (reader)
  {
    if (!reader->CanReadFile(path.c_str()))
    {
      std::fprintf(stderr, "SwapMapper: cannot read %s\n", path.c_str());
      return 1;
    }
    reader->SetFileName(path.c_str());
    source = reader;
  }

  // was: vtkNew<vtkSmartVolumeMapper> mapper;
  vtkSmartPointer<vtkVolumeMapper> mapper;
  if (smart)
  {
    auto m = vtkSmartPointer<vtkSmartVolumeMapper>::New();
    m->SetBlendModeToAdditive();
    mapper = m;
  }
  else
  {
    mapper = vtkSmartPointer<vtkWaveletSplatVolumeMapper>::New(); // SWAP (2/2)
  }
  mapper->SetInputConnection(source->GetOutputPort());

  // The application's transfer functions, volume, renderer and camera: unchanged.
  vtkNew<vtkPiecewiseFunction> gray;
  gray->AddPoint(0, 0.0);
  gray->AddPoint(255, 1.0);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(0, 0.0);
  opacity->AddPoint(255, 0.02);
  vtkNew<vtkVolumeProperty> property;
  property->SetColor(gray);
  property->SetScalarOpacity(opacity);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(property);
  vtkNew<vtkRenderer> renderer;
  renderer->AddVolume(volume);
  vtkNew<vtkRenderWindow> window;
  window->SetSize(300, 300);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
  renderer->ResetCamera();
  renderer->GetActiveCamera()->Azimuth(90);
  renderer->GetActiveCamera()->Elevation(-90);
  renderer->GetActiveCamera()->SetViewUp(0, 0, 1);
  renderer->GetActiveCamera()->ParallelProjectionOn();
  renderer->ResetCamera();
  window->Render();
  if (auto* w = vtkWaveletSplatVolumeMapper::SafeDownCast(mapper))
  {
    std::printf("level %d, predicted error %.2e, %.3f s\n", w->GetLastLevel(), w->GetLastPredictedError(),
      w->GetLastFrameSeconds());
  }
  if (testing->IsValidImageSpecified())
  {
    testing->SetRenderWindow(window);
    const int result = testing->RegressionTest(10);
    std::printf("%d passed, %d failed\n", result == vtkTesting::PASSED ? 1 : 0, result == vtkTesting::PASSED ? 0 : 1);
    return result == vtkTesting::PASSED ? 0 : 1;
  }
  if (interactive)
  {
    vtkNew<vtkRenderWindowInteractor> iren;
    vtkNew<vtkInteractorStyleTrackballCamera> style;
    iren->SetInteractorStyle(style);
    iren->SetRenderWindow(window);
    iren->Start();
  }
  return 0;
}
