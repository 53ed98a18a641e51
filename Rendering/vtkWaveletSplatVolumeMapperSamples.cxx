// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatVolumeMapper: the samples a pyramid is built from. The array SelectScalarArray /
// ScalarMode name as one component (VectorMode), and their classification: PreClassify's
// opacity(s) s, and the emission of the Additive and AverageIntensity blend modes
// (wsplatTransferFunction.h) with the screens those modes draw (wsplatBlendScreens.h), and rays
// that stop at the depth buffer.

#include "vtkWaveletSplatVolumeMapper.h"

#include "vtkAbstractMapper.h"
#include "vtkActor.h"
#include "vtkActorCollection.h"
#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include "vtkSplineWaveletPyramid.h"
#include "vtkWaveletSplatSMP.h"
#include "vtkWaveletSplatVolumeMapperInternals.h"
#include "wsplatHounsfield.h"
#include "wsplatBlendScreens.h"
#include "wsplatTransferFunction.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace
{
/// The opacity table VTK's GPU ray caster reads (a texture over the scalar range, 1024 entries
/// in VTK 9.1), here finer: 4096 entries, linear between them.
wsplat::OpacityTable TableOf(vtkPiecewiseFunction* f, double r0, double r1)
{
  wsplat::OpacityTable t;
  t.Lo = r0;
  t.Hi = r1 > r0 ? r1 : r0 + 1.0;
  t.Values.resize(4096);
  f->GetTable(t.Lo, t.Hi, static_cast<int>(t.Values.size()), t.Values.data());
  return t;
}
}

bool vtkWaveletSplatVolumeMapper::Internals::EmissionBlend(vtkWaveletSplatVolumeMapper* self)
{
  const int mode = self->GetBlendMode();
  vtkDataObject* in = self->GetInputDataObject(0, 0);
  return (mode == vtkVolumeMapper::ADDITIVE_BLEND || mode == vtkVolumeMapper::AVERAGE_INTENSITY_BLEND) &&
    !self->IsParallel() && vtkImageData::SafeDownCast(in) && !vtkSplineWaveletPyramid::IsPyramid(in);
}

vtkImageData* vtkWaveletSplatVolumeMapper::Internals::SelectScalars(vtkWaveletSplatVolumeMapper* self, vtkImageData* input)
{
  int cellFlag = 0;
  vtkDataArray* a = vtkAbstractMapper::GetScalars(input, self->GetScalarMode(), self->GetArrayAccessMode(),
    self->GetArrayId(), self->GetArrayName(), cellFlag);
  if (!a)
  {
    vtkErrorWithObjectMacro(self, "The input has no point array to render"
        << (self->GetScalarMode() == VTK_SCALAR_MODE_DEFAULT ? "" : " under this ScalarMode/SelectScalarArray") << ".");
    return nullptr;
  }
  if (cellFlag)
  {
    vtkErrorWithObjectMacro(self, "Cell scalars are not rendered: the spline model interpolates point samples "
                                  "(use vtkCellDataToPointData, or select a point array).");
    return nullptr;
  }
  const int components = a->GetNumberOfComponents();
  const bool magnitude = self->GetVectorMode() == vtkWaveletSplatVolumeMapper::MAGNITUDE && components > 1;
  const int component = std::min(self->GetVectorComponent(), components - 1);
  if (a == input->GetPointData()->GetScalars() && components == 1)
  {
    return input; // the active scalars as they are
  }
  std::ostringstream key;
  key << a << ' ' << a->GetMTime() << ' ' << input << ' ' << input->GetMTime() << ' ' << magnitude << ' ' << component;
  if (this->SelectedKey != key.str())
  {
    this->Selected->CopyStructure(input);
    this->Selected->GetPointData()->Initialize();
    if (components == 1)
    {
      this->Selected->GetPointData()->SetScalars(a);
    }
    else
    {
      vtkNew<vtkFloatArray> one;
      one->SetName(a->GetName() ? a->GetName() : "Scalars");
      const vtkIdType n = a->GetNumberOfTuples();
      one->SetNumberOfTuples(n);
      float* out = one->GetPointer(0);
      vtkSMPTools::For(0, n, [&](vtkIdType i0, vtkIdType i1) {
        for (vtkIdType i = i0; i < i1; ++i)
        {
          if (magnitude)
          {
            double s = 0;
            for (int c = 0; c < components; ++c)
              s += a->GetComponent(i, c) * a->GetComponent(i, c);
            out[i] = static_cast<float>(std::sqrt(s));
          }
          else
          {
            out[i] = static_cast<float>(a->GetComponent(i, component));
          }
        }
      });
      this->Selected->GetPointData()->SetScalars(one);
    }
    this->SelectedKey = key.str();
  }
  return this->Selected;
}

vtkImageData* vtkWaveletSplatVolumeMapper::Internals::Classify(
  vtkWaveletSplatVolumeMapper* self, vtkImageData* source, vtkVolume* vol)
{
  const bool emission = EmissionBlend(self);
  if ((!emission && !self->GetPreClassify()) || !vol || !vol->GetProperty())
  {
    return source;
  }
  vtkPiecewiseFunction* opacity = vol->GetProperty()->GetScalarOpacity();
  // PreClassify: opacity(s) x the value the X-ray integrates (the attenuation of Hounsfield input);
  // the emission blend modes: opacity(s) t(s), in the data's own units.
  const double muWater = !emission && self->GetHounsfieldInput() ? self->GetMuWater() : 0.0;
  vtkDataArray* s = source->GetPointData()->GetScalars();
  std::ostringstream key;
  key << source << ' ' << source->GetMTime() << ' ' << s << ' ' << s->GetMTime() << ' ' << opacity->GetMTime() << ' '
      << emission << ' ' << muWater;
  if (this->ClassifiedKey == key.str())
  {
    return this->Classified;
  }
  double range[2];
  s->GetRange(range, 0);
  if (!std::isfinite(range[0]) || !std::isfinite(range[1]) || range[0] > range[1])
  {
    // An array of NaN has no range; Inf makes t undefined: refused, never classified to zero.
    vtkErrorWithObjectMacro(self, "The scalars' range [" << range[0] << ", " << range[1]
                                  << "] is not finite (NaN or Inf samples): they cannot be classified.");
    return nullptr;
  }
  const wsplat::OpacityTable table = TableOf(opacity, range[0], range[1]);
  this->Classified->CopyStructure(source);
  vtkNew<vtkFloatArray> out;
  out->SetName(emission ? "Emission" : "ClassifiedScalars");
  const vtkIdType n = s->GetNumberOfTuples();
  out->SetNumberOfTuples(n);
  float* e = out->GetPointer(0);
  if (emission)
  {
    switch (s->GetDataType())
    {
      vtkTemplateMacro(wsplat::BlendEmission(static_cast<const VTK_TT*>(s->GetVoidPointer(0)), static_cast<std::size_t>(n),
        s->GetNumberOfComponents(), 0, table, range[0], range[1], e, wsplat::SMPParallelFor()));
      default:
        vtkErrorWithObjectMacro(self, "Scalars of type " << s->GetDataTypeAsString() << " cannot be classified.");
        return nullptr;
    }
  }
  else
  {
    vtkSMPTools::For(0, n, [&](vtkIdType i0, vtkIdType i1) {
      for (vtkIdType i = i0; i < i1; ++i)
      {
        const double v = s->GetComponent(i, 0);
        e[i] = static_cast<float>(opacity->GetValue(v) * (muWater > 0 ? wsplat::Attenuation(v, muWater) : v));
      }
    });
  }
  this->Classified->GetPointData()->SetScalars(out);
  this->ClassifiedKey = key.str();
  return this->Classified;
}

void vtkWaveletSplatVolumeMapper::Internals::EmissionColours(
  vtkWaveletSplatVolumeMapper* self, vtkVolume* vol, const wsplat::RenderResult& r)
{
  // VTK's screens of the emission: gray, opaque where the ray meets the box (wsplatBlendScreens.h).
  const std::size_t n = static_cast<std::size_t>(r.Width) * r.Height;
  const bool additive = self->GetBlendMode() == vtkVolumeMapper::ADDITIVE_BLEND;
  const double unit = vol->GetProperty() ? vol->GetProperty()->GetScalarOpacityUnitDistance() : 1.0;
  if (this->FrameChords.size() != n || r.Image.size() != n)
  {
    this->RGBA.assign(4 * n, 0);
    return;
  }
  const std::vector<float> gray = wsplat::EmissionGray(r.Image.data(), this->FrameChords.data(), n,
    additive ? wsplat::EmissionBlend::Additive : wsplat::EmissionBlend::Average, unit);
  this->RGBA.resize(4 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const unsigned char g = gray[i] < 0 ? 0 : static_cast<unsigned char>(std::lround(255.0 * gray[i]));
    unsigned char* px = this->RGBA.data() + 4 * i;
    px[0] = px[1] = px[2] = g;
    px[3] = gray[i] < 0 ? 0 : 255;
  }
}

bool vtkWaveletSplatVolumeMapper::Internals::GeometryDepth(
  vtkRenderer* ren, const wsplat::Screen& screen, std::vector<float>& depth)
{
  // Opaque actors are drawn before volumes: their depth is in the buffer when the volume renders
  // (vtkFixedPointVolumeRayCastMapper reads it the same way). No visible actor: nothing to read.
  vtkActorCollection* actors = ren ? ren->GetActors() : nullptr;
  bool any = false;
  if (actors)
  {
    vtkCollectionSimpleIterator it;
    actors->InitTraversal(it);
    while (vtkActor* a = actors->GetNextActor(it))
    {
      any = any || (a->GetVisibility() && a->HasOpaqueGeometry());
    }
  }
  vtkRenderWindow* win = ren ? ren->GetRenderWindow() : nullptr;
  int w = 0, h = 0, x0 = 0, y0 = 0;
  if (!any || !win)
  {
    return false;
  }
  ren->GetTiledSizeAndOrigin(&w, &h, &x0, &y0);
  int tile[2] = { 1, 1 };
  win->GetTileScale(tile);
  if (w != screen.Width || h != screen.Height || tile[0] != 1 || tile[1] != 1)
  {
    return false;
  }
  std::vector<float> z(static_cast<std::size_t>(w) * h);
  if (!win->GetZbufferData(x0, y0, x0 + w - 1, y0 + h - 1, z.data()))
  {
    return false;
  }
  // Window depth -> world point through the inverse of the camera's composite projection.
  vtkNew<vtkMatrix4x4> m;
  m->DeepCopy(ren->GetActiveCamera()->GetCompositeProjectionTransformMatrix(ren->GetTiledAspectRatio(), -1, 1));
  m->Invert();
  double e[16];
  vtkMatrix4x4::DeepCopy(e, m);
  depth.assign(z.size(), std::numeric_limits<float>::infinity());
  vtkSMPTools::For(0, h, [&](vtkIdType j0, vtkIdType j1) {
    for (vtkIdType j = j0; j < j1; ++j)
    {
      for (int i = 0; i < w; ++i)
      {
        const std::size_t p = static_cast<std::size_t>(j) * w + i;
        if (!(z[p] < 1.0f))
        {
          continue; // nothing drawn: the ray goes on
        }
        const double ndc[4] = { 2.0 * (i + 0.5) / w - 1.0, 2.0 * (j + 0.5) / h - 1.0, 2.0 * z[p] - 1.0, 1.0 };
        double x[4] = { 0, 0, 0, 0 };
        for (int r = 0; r < 4; ++r)
        {
          for (int c = 0; c < 4; ++c)
          {
            x[r] += e[4 * r + c] * ndc[c];
          }
        }
        if (x[3] != 0)
        {
          depth[p] = static_cast<float>(wsplat::EyeDepth(screen, glm::dvec3(x[0], x[1], x[2]) / x[3]));
        }
      }
    }
  });
  return true;
}

bool vtkWaveletSplatVolumeMapper::DepthLimitFrame(const wsplat::LevelView& view, int level,
  const wsplat::VolumeGeometry& geom, const std::array<std::size_t, 3>& size, const wsplat::Screen& screen,
  const wsplat::RenderOptions& opt, const std::vector<float>& depth, wsplat::RenderResult& r)
{
  // The volume's depth range, and the depths of the geometry inside it.
  double nearest = 0, farthest = 0;
  wsplat::BoxDepthRange(screen, geom, size, nearest, farthest);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (float z : depth)
  {
    if (z > nearest && z < farthest)
    {
      lo = std::min(lo, static_cast<double>(z));
      hi = std::max(hi, static_cast<double>(z));
    }
  }
  // Planes about two of the level's voxels apart (the clip's cut is smoothed over about two), at
  // most 16: the cumulative X-ray is interpolated linearly between them.
  std::vector<double> depths = { nearest };
  if (lo <= hi)
  {
    const double spacing = std::min({ geom.Spacing[0], geom.Spacing[1], geom.Spacing[2] }) * std::ldexp(1.0, level);
    const int count = std::min(16, 1 + static_cast<int>(std::ceil((hi - lo) / (2.0 * spacing))));
    for (int k = 0; k < count; ++k)
    {
      const double d = count == 1 ? lo : lo + (hi - lo) * k / (count - 1);
      if (d > depths.back() && d < farthest)
      {
        depths.push_back(d);
      }
    }
  }
  depths.push_back(farthest);
  // The slabs between consecutive planes (the first from the volume's near side), summed: each
  // splats only the slices it reaches, and slabs tile the volume exactly (wsplatClip.h).
  const std::size_t n = r.Image.size();
  std::vector<std::vector<float>> fronts(depths.size() - 1);
  fronts[0].assign(n, 0.0f);
  std::vector<const float*> cumulative = { fronts[0].data() };
  const wsplat::Collective none{ nullptr };
  const glm::dvec3 t = screen.Frame.Direction, o = screen.Perspective ? screen.Camera : screen.Center;
  for (std::size_t k = 1; k + 1 < depths.size(); ++k)
  {
    // Eye depth in [d_{k-1}, d_k]: t . x - (t . o + d_{k-1}) >= 0 and -t . x + (t . o + d_k) >= 0.
    wsplat::RenderOptions slab = opt;
    if (k > 1)
    {
      slab.ClipPlanes.emplace_back(t, -glm::dot(t, o) - depths[k - 1]);
    }
    slab.ClipPlanes.emplace_back(-t, glm::dot(t, o) + depths[k]);
    wsplat::RenderResult part;
    if (!this->SplatFrame(view, level, geom, screen, slab, false, none, part) || part.Image.size() != n)
    {
      return false;
    }
    fronts[k].resize(n);
    for (std::size_t i = 0; i < n; ++i)
    {
      fronts[k][i] = fronts[k - 1][i] + part.Image[i];
    }
    cumulative.push_back(fronts[k].data());
  }
  cumulative.push_back(r.Image.data());
  r.Image = wsplat::DepthLimitedImage(depth.data(), n, depths, cumulative);
  return true;
}

bool vtkWaveletSplatVolumeMapper::FinishScreens(vtkRenderer* ren, const wsplat::LevelView& view, int level,
  const wsplat::VolumeGeometry& splatGeom, const wsplat::VolumeGeometry& geom, const std::array<std::size_t, 3>& size,
  const wsplat::Screen& screen, const wsplat::RenderOptions& opt, bool collectiveOrEmpty, wsplat::RenderResult& r)
{
  Internals& I = *this->Internal;
  // Opaque geometry in the renderer: every ray stops at the depth buffer (serial renders).
  std::vector<float> depthBuffer;
  I.FrameDepthLimited = !collectiveOrEmpty && I.GeometryDepth(ren, screen, depthBuffer);
  if (I.FrameDepthLimited && !this->DepthLimitFrame(view, level, splatGeom, size, screen, opt, depthBuffer, r))
  {
    return false;
  }
  I.Frame = r;
  I.FrameScreen = screen;
  // The emission modes' screens need each ray's chord through the (clipped) box of the samples.
  I.FrameEmission = Internals::EmissionBlend(this);
  I.FrameChords.clear();
  if (I.FrameEmission)
  {
    I.FrameChords = wsplat::RayChords(
      screen, geom, size, opt.ClipPlanes, wsplat::SMPParallelFor(), I.FrameDepthLimited ? depthBuffer.data() : nullptr);
  }
  return true;
}
