// SPDX-License-Identifier: BSD-3-Clause
#include "vtkWaveletSplatVolumeMapperInternals.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "wsplatMath.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatVTKBridge.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <cstdint>
#include <cstring>

using wsplat::Collective;

namespace wsplat
{
namespace detail
{
/// Everything a frame's float image depends on: data, level, screen, geometry and settings.
std::vector<double> FrameKey(int level, const wsplat::Screen& screen, const wsplat::RenderOptions& opt, int method,
  vtkMTimeType dataTime, const wsplat::VolumeGeometry& geom)
{
  std::vector<double> key = { static_cast<double>(level), static_cast<double>(screen.Width),
    static_cast<double>(screen.Height), screen.Pixel, opt.Step, static_cast<double>(opt.GridDegree),
    static_cast<double>(method), static_cast<double>(opt.Oversampling), static_cast<double>(opt.SplatDegree),
    static_cast<double>(dataTime), opt.AccurateError ? 1.0 : 0.0, opt.SkipBelow, opt.SkipFraction, opt.SkipBudget,
    opt.Kernel == wsplat::SplatKernel::Table ? 1.0 : 0.0, screen.Perspective ? 1.0 : 0.0 };
  for (const glm::dvec4& pl : opt.ClipPlanes)
  {
    key.insert(key.end(), { pl.x, pl.y, pl.z, pl.w });
  }
  for (int k = 0; k < 3; ++k)
  {
    key.insert(key.end(), { screen.Center[k], screen.Camera[k], screen.Frame.Direction[k], screen.Frame.X[k], screen.Frame.Y[k],
                            geom.Origin[k], geom.Spacing[k], geom.Direction[k][0], geom.Direction[k][1],
                            geom.Direction[k][2] });
  }
  return key;
}
} // namespace detail
} // namespace wsplat

void vtkWaveletSplatVolumeMapper::Internals::SetSkip(vtkWaveletSplatVolumeMapper* self, vtkSplineWaveletPyramid* pyr,
  const Collective& all, int level, bool empty, wsplat::LevelView& view, wsplat::RenderOptions& opt,
  wsplat::RenderOptions::SkipScene& scene)
{
  if ((self->SkipBelow > 0 || self->SkipFraction > 0) && !empty)
  {
    const vtkMTimeType t = pyr->GetOutputDataObject(0)->GetMTime();
    if (this->LinesTime != t)
    {
      this->Lines.clear();
      this->LinesTime = t;
    }
    auto it = this->Lines.find(level);
    if (it == this->Lines.end())
    {
      it = this->Lines.emplace(level, wsplat::SummarizeLines(view, wsplat::SMPParallelFor())).first;
    }
    view.Lines = &it->second;
    double cmax = 0;
    for (float m : it->second.MaxAbs)
    {
      cmax = std::max(cmax, static_cast<double>(m));
    }
    opt.SkipBelow = self->SkipBelow * cmax;
  }
  if (self->SkipBelow > 0)
  {
    opt.SkipBelow = all.Max(opt.SkipBelow); // the threshold of the global max|c|
  }
  // The automatic skip: a fraction of the frame's predicted error (wsplatSkip.h); in parallel the
  // whole level's histogram and energies, so that every process skips what one process would.
  opt.SkipFraction = self->SkipFraction;
  if (all.Active())
  {
    const std::array<double, 5>& e = this->LevelEnergies(pyr, all, level);
    opt.LevelError = wsplat::ErrorFromEnergies(e, 0.0, true);
    opt.DetailRatio = wsplat::DetailRatioFromEnergies(e);
    if (opt.SkipFraction > 0)
    {
      scene = wsplat::SkipSceneOfSlabs(view, this->Slab, [&](std::vector<double>& v) { all.Sum(v); },
        [&](std::vector<double>& v) { all.Min(v); }, wsplat::SMPParallelFor());
      opt.Scene = &scene;
    }
  }
  else
  {
    opt.LevelError = pyr->GetTruncationError(level);
    opt.DetailRatio = pyr->GetDetailRatio(level);
  }
}

const std::array<double, 5>& vtkWaveletSplatVolumeMapper::Internals::LevelEnergies(
  vtkSplineWaveletPyramid* pyr, const Collective& all, int level)
{
  const vtkMTimeType t = pyr->GetOutputDataObject(0)->GetMTime();
  if (all.Max(this->EnergiesTime != t || this->EnergiesLevel != level ? 1 : 0))
  {
    std::vector<double> sum = wsplat::OwnedLevelEnergies(pyr, this->Slab, level);
    all.Sum(sum);
    this->Energies = wsplat::EnergiesForLevel(sum, level);
    this->EnergiesTime = t;
    this->EnergiesLevel = level;
  }
  return this->Energies;
}

void vtkWaveletSplatVolumeMapper::Internals::EnsureModel(vtkSplineWaveletPyramid* pyr, int levels,
  const wsplat::VolumeGeometry& geom, int degree, const Collective& all, bool empty)
{
  std::vector<double> modelKey = { empty ? 0.0 : static_cast<double>(pyr->GetOutputDataObject(0)->GetMTime()),
    static_cast<double>(degree), static_cast<double>(levels) };
  for (int c = 0; c < 3; ++c)
  {
    modelKey.push_back(geom.Spacing[c]);
    for (int r = 0; r < 3; ++r)
      modelKey.push_back(geom.Direction[c][r]);
  }
  // In a parallel render every process rebuilds, and re-uses, together (Build is collective).
  if (all.All(modelKey == this->ModelKey))
  {
    return;
  }
  std::vector<wsplat::LevelView> views(static_cast<std::size_t>(levels));
  if (!empty)
  {
    views = wsplat::ErrorModelLevels(pyr, levels);
    views.resize(static_cast<std::size_t>(levels));
  }
  for (std::size_t j = 0; !empty && all.Active() && j < views.size(); ++j)
  {
    // This process's owned slices, placed in the whole volume's lattice.
    wsplat::VolumeGeometry unused;
    views[j] = wsplat::OwnedSlices(views[j], this->Slab, unused);
    views[j].First[2] += this->Slab.ReadBegin >> views[j].Log2Step[2];
  }
  if (all.Active())
  {
    this->Model.Build(views, geom, degree, wsplat::SMPParallelFor(),
      [&](std::vector<double>& v) { all.Sum(v); }, [&](std::vector<double>& v) { all.Min(v); });
  }
  else
  {
    this->Model.Build(views, geom, degree, wsplat::SMPParallelFor());
  }
  this->ModelKey = modelKey;
  this->ChoiceKey.clear();
}

double vtkWaveletSplatVolumeMapper::Internals::PredictFrame(const PendingPrediction& f, const Collective& all, bool empty)
{
  if (f.Level >= this->Model.Levels())
  {
    return -1.0;
  }
  // A process without slices has no geometry of its own: the others' value (all the same).
  const double e = empty ? -1.0 : this->Model.Predict(f.Level, f.Screen, f.GridDegree, f.Step, wsplat::SMPParallelFor());
  return all.Active() ? all.Max(e) : e;
}

wsplat::FrameChoice vtkWaveletSplatVolumeMapper::Internals::ChooseWithinBudget(vtkSplineWaveletPyramid* pyr,
  int levels, const wsplat::VolumeGeometry& geom, const wsplat::Screen& screen, int degree, int gridDegree, int finest,
  double budget, const Collective& all, bool empty)
{
  this->EnsureModel(pyr, std::min(levels, 4), geom, degree, all, empty);
  finest = std::min(all.Max(finest), this->Model.Levels() - 1);
  const std::vector<double> choiceKey = { static_cast<double>(gridDegree), static_cast<double>(finest), budget,
    static_cast<double>(screen.Width), static_cast<double>(screen.Height) };
  const bool near = glm::dot(screen.Frame.Direction, this->ChoiceDirection) > std::cos(2.0 * wsplat::Pi / 180) &&
    std::fabs(screen.Pixel - this->ChoicePixel) <= 0.05 * this->ChoicePixel;
  if (!all.All(choiceKey == this->ChoiceKey && near))
  {
    // A process without slices has no geometry of its own: the others' choice (all the same).
    wsplat::FrameChoice c;
    if (!empty)
      c = wsplat::ChooseFrame(
        this->Model, screen, gridDegree, finest, this->Model.Levels() - 1, budget, wsplat::SMPParallelFor());
    std::vector<double> agreed{ empty ? -1.0 : double(c.Level), empty ? -1.0 : c.Step,
      empty ? -1.0 : c.PredictedError, empty ? -1.0 : c.Cost, empty ? -1.0 : (c.BudgetMet ? 0.0 : 1.0) };
    if (all.Active())
    {
      for (double& x : agreed)
        x = -x;
      all.Min(agreed); // the maximum
      for (double& x : agreed)
        x = -x;
    }
    this->Choice.Level = static_cast<int>(agreed[0]);
    this->Choice.Step = agreed[1];
    this->Choice.PredictedError = agreed[2];
    this->Choice.Cost = agreed[3];
    this->Choice.BudgetMet = agreed[4] < 0.5;
    this->ChoiceKey = choiceKey;
    this->ChoiceDirection = screen.Frame.Direction;
    this->ChoicePixel = screen.Pixel;
  }
  return this->Choice;
}

void vtkWaveletSplatVolumeMapper::Internals::KeepProjection(const wsplat::RenderResult& r, const wsplat::Screen& screen)
{
  vtkImageData* proj = this->LastProjection;
  proj->SetDimensions(r.Width, r.Height, 1);
  proj->SetSpacing(screen.Pixel, screen.Pixel, 1.0);
  proj->SetOrigin(-0.5 * (r.Width - 1) * screen.Pixel, -0.5 * (r.Height - 1) * screen.Pixel, 0.0);
  vtkNew<vtkFloatArray> values;
  values->SetName("LineIntegral");
  values->SetNumberOfTuples(static_cast<vtkIdType>(r.Width) * r.Height);
  std::copy(r.Image.begin(), r.Image.end(), values->GetPointer(0));
  proj->GetPointData()->SetScalars(values);
}

void vtkWaveletSplatVolumeMapper::Internals::PlaceImage(
  vtkRenderer* ren, const wsplat::RenderResult& r, const wsplat::Screen& screen, int viewport[2], int origin[2])
{
  // The image's first and last pixel centres through the projection in use, in normalised device
  // coordinates: [-1, 1] edge to edge for a screen made from this viewport, another rectangle where
  // IceT installs its own projection (the quarter of the window of a reduced-resolution render).
  // As the display helper's integers: the image fills [origin, origin + size] of a viewport.
  auto ndc = [&](double i, double j, double out[2]) {
    const glm::dvec3 p = screen.Center + (i - 0.5 * (r.Width - 1)) * screen.Pixel * screen.Frame.X +
      (j - 0.5 * (r.Height - 1)) * screen.Pixel * screen.Frame.Y;
    ren->SetWorldPoint(p.x, p.y, p.z, 1.0);
    ren->WorldToView();
    out[0] = ren->GetViewPoint()[0];
    out[1] = ren->GetViewPoint()[1];
  };
  if (r.Width < 2 || r.Height < 2)
  {
    return;
  }
  double lo[2], hi[2];
  ndc(0, 0, lo);
  ndc(r.Width - 1, r.Height - 1, hi);
  const int size[2] = { r.Width, r.Height };
  for (int a = 0; a < 2; ++a)
  {
    const double perPixel = (hi[a] - lo[a]) / (size[a] - 1);
    if (!(perPixel > 0) || !std::isfinite(perPixel))
    {
      return; // keep the whole viewport
    }
    const double v = std::round(2.0 / perPixel), o = std::round((lo[a] - 0.5 * perPixel + 1.0) / perPixel);
    if (v < 1 || v > 1e8 || std::fabs(o) > 1e8)
    {
      return;
    }
    viewport[a] = static_cast<int>(v);
    origin[a] = static_cast<int>(o);
  }
}

bool vtkWaveletSplatVolumeMapper::Internals::PixelExactTexture(int width, int height, const std::vector<unsigned char>& rgba,
  int viewport[2], int origin[2], int memSize[2], std::vector<unsigned char>& texels)
{
  // vtkRayCastImageDisplayHelper (VTK 9.1's OpenGL helper) puts the centres of the first and last
  // texel on the edges of the quad: N texels over N pixels are stretched by N / (N - 1) and
  // resampled bilinearly (0.4 % and a blur of up to half a pixel at 256^2, the larger part of the
  // difference from vtkGPUVolumeRayCastMapper's screens, docs/mapper.md). With 2N + 1 texels over
  // the same quad, texel k sits at k / 2 pixels from its edge: texel 2i + 1 exactly on pixel centre
  // i, which the fragment there reads with weight 1 (texel 2i repeats pixel i - 1). The quad's
  // viewport and origin must then be multiples of N / (2N + 1) units: so where the image's pixels
  // divide the viewport's and its offset (always for an image of the whole viewport).
  const int size[2] = { width, height };
  for (int a = 0; a < 2; ++a)
  {
    if (size[a] < 1 || viewport[a] % size[a] != 0 || origin[a] % size[a] != 0)
    {
      return false;
    }
  }
  for (int a = 0; a < 2; ++a)
  {
    viewport[a] = viewport[a] / size[a] * (2 * size[a] + 1);
    origin[a] = origin[a] / size[a] * (2 * size[a] + 1);
    memSize[a] = 2 * size[a] + 1;
  }
  // Texel row 2j + 1 and 2j + 2 both repeat pixel row j (row 0 repeats row 0): each source row is
  // expanded once (texel 2i + 1 and 2i + 2 repeat pixel i) and copied to its second row.
  const int tw = memSize[0], th = memSize[1];
  const std::size_t rowBytes = 4 * static_cast<std::size_t>(tw);
  texels.resize(rowBytes * th);
  vtkSMPTools::For(0, height, [&](vtkIdType j0, vtkIdType j1) {
    for (vtkIdType j = j0; j < j1; ++j)
    {
      const std::uint32_t* src = reinterpret_cast<const std::uint32_t*>(rgba.data()) + j * width;
      std::uint32_t* dst = reinterpret_cast<std::uint32_t*>(texels.data() + rowBytes * (2 * j + 1));
      dst[0] = src[0];
      for (int i = 0; i < width; ++i)
      {
        dst[2 * i + 1] = dst[2 * i + 2] = src[i];
      }
      std::memcpy(texels.data() + rowBytes * (2 * j + 2), dst, rowBytes);
    }
  });
  std::memcpy(texels.data(), texels.data() + rowBytes, rowBytes);
  return true;
}

void vtkWaveletSplatVolumeMapper::Internals::XRayColours(
  vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren, vtkVolume* vol, const wsplat::RenderResult& r)
{
  // Window/level and transfer function -> premultiplied RGBA, through a table of 4096 levels of
  // the normalised line integral x (colour x, alpha x).
  double lo = self->Level - 0.5 * self->Window, hi = self->Level + 0.5 * self->Window;
  if (self->AutomaticWindowLevel)
  {
    lo = 0.0;
    float m = 0.0f;
    for (float v : r.Image)
    {
      m = std::max(m, v);
    }
    hi = m;
    // A tile of a tiled (magnified) screenshot sees part of the image: it keeps the window of the
    // last whole frame, so that the tiles match.
    double wc[2];
    ren->GetActiveCamera()->GetWindowCenter(wc);
    int tile[2] = { 1, 1 };
    if (ren->GetRenderWindow())
    {
      ren->GetRenderWindow()->GetTileScale(tile);
    }
    const bool tiled = wc[0] != 0 || wc[1] != 0 || tile[0] > 1 || tile[1] > 1;
    if (tiled && this->WholeFrameMax > 0)
    {
      hi = this->WholeFrameMax;
    }
    else if (!tiled)
    {
      this->WholeFrameMax = hi;
    }
  }
  if (!(hi > lo))
  {
    hi = lo + 1.0;
  }
  const int tableSize = 4096;
  std::vector<float> rgb(3 * tableSize, 0.f);
  vtkVolumeProperty* prop = vol->GetProperty();
  bool haveTF = false;
  if (prop && prop->GetColorChannels() == 3 && prop->GetRGBTransferFunction()->GetSize() > 0)
  {
    vtkColorTransferFunction* ctf = prop->GetRGBTransferFunction();
    double range[2];
    ctf->GetRange(range);
    ctf->GetTable(range[0], range[1], tableSize, rgb.data());
    haveTF = true;
  }
  else if (prop && prop->GetColorChannels() == 1 && prop->GetGrayTransferFunction()->GetSize() > 0)
  {
    vtkPiecewiseFunction* g = prop->GetGrayTransferFunction();
    double range[2];
    g->GetRange(range);
    std::vector<float> gray(tableSize);
    g->GetTable(range[0], range[1], tableSize, gray.data());
    for (int k = 0; k < tableSize; ++k)
    {
      rgb[3 * k] = rgb[3 * k + 1] = rgb[3 * k + 2] = gray[k];
    }
    haveTF = true;
  }
  if (!haveTF)
  {
    for (int k = 0; k < tableSize; ++k)
    {
      rgb[3 * k] = rgb[3 * k + 1] = rgb[3 * k + 2] = static_cast<float>(k) / (tableSize - 1);
    }
  }
  std::vector<unsigned char> lut(4 * tableSize);
  for (int k = 0; k < tableSize; ++k)
  {
    const double x = static_cast<double>(k) / (tableSize - 1);
    for (int c = 0; c < 3; ++c)
    {
      lut[4 * k + c] = static_cast<unsigned char>(std::lround(255.0 * x * std::min(1.0f, std::max(0.0f, rgb[3 * k + c]))));
    }
    lut[4 * k + 3] = static_cast<unsigned char>(std::lround(255.0 * x));
  }
  this->RGBA.resize(static_cast<std::size_t>(r.Width) * r.Height * 4);
  const float flo = static_cast<float>(lo), fscale = static_cast<float>((tableSize - 1) / (hi - lo));
  vtkSMPTools::For(0, static_cast<vtkIdType>(r.Height), 16, [&](vtkIdType j0, vtkIdType j1) {
    for (vtkIdType j = j0; j < j1; ++j)
    {
      const float* v = r.Image.data() + j * r.Width;
      unsigned char* px = this->RGBA.data() + 4 * j * r.Width;
      for (int i = 0; i < r.Width; ++i)
      {
        const float x = std::min(static_cast<float>(tableSize - 1), std::max(0.0f, (v[i] - flo) * fscale));
        std::memcpy(px + 4 * i, lut.data() + 4 * static_cast<int>(x + 0.5f), 4);
      }
    }
  });
}

void vtkWaveletSplatVolumeMapper::Internals::Show(vtkWaveletSplatVolumeMapper* self, vtkRenderer* ren,
  vtkVolume* vol, const wsplat::RenderResult& r, const wsplat::Screen& screen)
{
  if (this->FrameEmission)
  {
    this->EmissionColours(self, vol, r);
  }
  else
  {
    this->XRayColours(self, ren, vol, r);
  }
  if (!this->Display)
  {
    // Created at the first render, so that the OpenGL override registered by then is found.
    this->Display.TakeReference(vtkRayCastImageDisplayHelper::New());
    if (this->Display)
    {
      this->Display->SetPreMultipliedColors(1);
    }
  }
  if (this->Display)
  {
    int memSize[2] = { r.Width, r.Height };
    int viewport[2] = { r.Width, r.Height };
    int inUse[2] = { r.Width, r.Height };
    int origin[2] = { 0, 0 };
    PlaceImage(ren, r, screen, viewport, origin);
    const unsigned char* texels = this->RGBA.data();
    if (PixelExactTexture(r.Width, r.Height, this->RGBA, viewport, origin, memSize, this->Texels))
    {
      texels = this->Texels.data();
      inUse[0] = memSize[0];
      inUse[1] = memSize[1];
    }
    // The image sits at the depth of the volume's centre. The helper's own default (a negative
    // depth) places the quad at the centre's display z taken as a normalised device z, behind the
    // centre (VTK 9.1), so geometry behind the centre showed through: pass the display z instead.
    const double* centre = vol->GetCenter();
    ren->SetWorldPoint(centre[0], centre[1], centre[2], 1.0);
    ren->WorldToDisplay();
    const float depth = this->FrameDepthLimited ? 1e-6f
                                                : static_cast<float>(std::min(1.0, std::max(1e-6, ren->GetDisplayPoint()[2])));
    this->Display->RenderTexture(vol, ren, memSize, viewport, inUse, origin, depth, const_cast<unsigned char*>(texels));
  }
  else
  {
    vtkErrorWithObjectMacro(self, "No vtkRayCastImageDisplayHelper implementation: link VTK::RenderingVolumeOpenGL2.");
  }
}

int vtkWaveletSplatVolumeMapper::Internals::ChooseLevel(vtkWaveletSplatVolumeMapper* self, vtkVolume* vol,
  const wsplat::Collective& all, int levels, bool empty, const wsplat::VolumeGeometry& geom,
  const wsplat::Screen& screen, bool interactive, double desired, double& chosenStep)
{
  vtkSplineWaveletPyramid* pyr = this->Pyramid;
  int level = std::min(self->RequestedLevel, levels - 1);
  int footprintLevel = 0;
  if (empty)
  {
    // No pyramid here: the level is the one the other processes choose.
  }
  else if (self->FootprintLevel)
  {
    // The finest level whose voxels the pixels still resolve.
    const int footprint = wsplat::FootprintLevel(geom, screen.Pixel);
    footprintLevel = std::min(levels - 1, footprint);
    level = std::min(levels - 1, std::max(level, footprint));
  }
  if (interactive && self->InteractiveAdjustLevel && self->InteractiveLevel >= 0)
  {
    level = std::min(self->InteractiveLevel, levels - 1);
  }
  else if (interactive && self->InteractiveAdjustLevel && !empty && !(self->InteractiveErrorBudget > 0))
  {
    double budget = vol->GetAllocatedRenderTime();
    if (!(budget > 0) || budget > 1e9)
    {
      budget = 1.0 / desired;
    }
    // Coarsest useful level: at least 8 coefficients along the longest axis.
    int coarsest = level;
    for (int j = level; j < levels; ++j)
    {
      int d[3];
      pyr->GetLevelImage(j)->GetDimensions(d);
      if (std::max({ d[0], d[1], d[2] }) >= 8)
      {
        coarsest = j;
      }
    }
    int chosen = coarsest;
    for (int j = level; j <= coarsest; ++j)
    {
      int d[3];
      pyr->GetLevelImage(j)->GetDimensions(d);
      const double count = static_cast<double>(d[0]) * d[1] * d[2];
      if (this->PredictedSeconds(self, count) <= budget)
      {
        chosen = j;
        break;
      }
    }
    level = chosen;
  }
  // An error budget (still or interactive): the one decision of wsplatErrorModel.h, the cheapest level
  // and grid step h whose modelled error meets it, from level 0 (the footprint never overrides the
  // budget; coarse levels win where they meet it); the most accurate one when none does. In a
  // parallel render the model of the whole volume, built collectively, and the same choice on
  // every process.
  (void)footprintLevel;
  const double errorBudget = interactive && self->InteractiveAdjustLevel ? self->InteractiveErrorBudget : self->ErrorBudget;
  this->BudgetChoiceUsed = false;
  if (errorBudget > 0 && self->Method == LEAST_SQUARES)
  {
    const wsplat::FrameChoice c = this->ChooseWithinBudget(
      pyr, levels, geom, screen, self->SplineDegree, self->GridDegree, 0, errorBudget, all, empty);
    level = c.Level;
    chosenStep = c.Step;
    this->BudgetChoiceUsed = true;
  }
  level = std::min(all.Max(level), levels - 1);
  if (screen.Perspective)
  {
    // A close perspective camera: the finest level the choice allows whose basis functions all
    // lie in front of it (coarse supports are wide), agreed over the processes.
    int usable = level;
    while (usable > 0 && !empty)
    {
      wsplat::LevelView v;
      wsplat::VolumeGeometry unused;
      wsplat::LevelFromImage(pyr->GetLevelImage(usable), v, unused);
      if (wsplat::SplatRenderer::InFrontOfCamera(v, geom, screen, self->SplineDegree))
      {
        break;
      }
      --usable;
    }
    level = all.Min(usable);
  }
  return level;
}

void vtkWaveletSplatVolumeMapper::Internals::SumOverProcesses(const wsplat::Collective& all, wsplat::RenderResult& r)
{
  // Sum the partial images (and the skip bookkeeping) in double on every process.
  std::vector<double> sum(r.Image.begin(), r.Image.end());
  // The L2 bounds add up too: each is the process's skipped mass times the same factor (the
  // whole level's signed mass and support).
  sum.insert(sum.end(), { r.SkippedMass, r.TotalMass, static_cast<double>(r.Splats), r.SkipL2Bound });
  all.Sum(sum);
  const std::size_t n = r.Image.size();
  std::copy(sum.begin(), sum.begin() + static_cast<std::ptrdiff_t>(n), r.Image.begin());
  r.SkippedMass = sum[n];
  r.TotalMass = sum[n + 1];
  r.Splats = static_cast<std::size_t>(sum[n + 2]);
  r.SkipL2Bound = sum[n + 3];
  r.PredictedError = all.Max(r.PredictedError);
}

bool vtkWaveletSplatVolumeMapper::Internals::AgreeOnDeliveredSlabs(
  vtkWaveletSplatVolumeMapper* self, const wsplat::Collective& all, bool got)
{
  if (all.Min(got ? 1 : 0) == 1)
  {
    return true;
  }
  const int rank = all.C->GetLocalProcessId();
  const int alone = all.Min(this->HoldsWhole ? rank : INT_MAX);
  if (alone == INT_MAX)
  {
    if (!got)
    {
      vtkErrorWithObjectMacro(self, "Cannot render the distributed image: " << this->DeliveryProblem << ".");
    }
    return false;
  }
  // A reader without piece support: one process holds everything and renders it alone.
  const int* w = this->WholeExtent;
  this->Slab = wsplat::SlabPiece();
  if (rank == alone)
  {
    this->Slab.OwnedEnd = w[5] - w[4] + 1;
    this->Slab.ReadEnd = w[5] - w[4];
    this->Slab.Last = true;
  }
  return true;
}

void vtkWaveletSplatVolumeMapper::Internals::AgreeOnBounds(
  const wsplat::Collective& all, vtkImageData* input, const int whole[6], double margin)
{
  double local[6] = { 1, -1, 1, -1, 1, -1 };
  double grow = 0;
  if (input && input->GetNumberOfPoints() > 0)
  {
    vtkNew<vtkImageData> frame;
    frame->CopyStructure(input);
    frame->SetExtent(const_cast<int*>(whole));
    frame->GetBounds(local);
    const double* sp = frame->GetSpacing();
    grow = margin * std::max({ std::fabs(sp[0]), std::fabs(sp[1]), std::fabs(sp[2]) });
  }
  this->AgreeOnBox(all, local, grow);
}

void vtkWaveletSplatVolumeMapper::Internals::AgreeOnBox(
  const wsplat::Collective& all, const double local[6], double grow)
{
  // Min of (x_min, -x_max, ...) over the processes, without and with the growth; a process with
  // an empty box adds +inf.
  std::vector<double> b(12, std::numeric_limits<double>::infinity());
  if (local[0] <= local[1] && local[2] <= local[3] && local[4] <= local[5])
  {
    for (int k = 0; k < 6; ++k)
    {
      b[k] = k % 2 ? -local[k] : local[k];
      b[6 + k] = b[k] - grow;
    }
  }
  all.Min(b);
  this->AgreedBoundsValid = std::isfinite(b[0]);
  for (int k = 0; k < 6 && this->AgreedBoundsValid; ++k)
  {
    this->Bounds[k] = k % 2 ? -b[k] : b[k];
    this->ReachBounds[k] = k % 2 ? -b[6 + k] : b[6 + k];
  }
}

void vtkWaveletSplatVolumeMapper::Internals::UpdateCostModel(const wsplat::RenderResult& r, std::size_t count)
{
  // Cost model update (exponential average of measured frames; not from re-used frames).
  const double perSplat = r.SplatSeconds / std::max<std::size_t>(1, count);
  const double fixed = r.FiltersSeconds + (r.TableReused ? 0.0 : r.TablesSeconds);
  if (!this->CostMeasured)
  {
    this->SecondsPerSplat = perSplat;
    this->FixedSeconds = fixed;
    this->CostMeasured = true;
  }
  else
  {
    this->SecondsPerSplat = 0.5 * (this->SecondsPerSplat + perSplat);
    this->FixedSeconds = 0.5 * (this->FixedSeconds + fixed);
  }
}
