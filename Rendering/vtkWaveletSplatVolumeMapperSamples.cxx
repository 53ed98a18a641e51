// SPDX-License-Identifier: BSD-3-Clause
// vtkWaveletSplatVolumeMapper: the samples a pyramid is built from. The array SelectScalarArray /
// ScalarMode name as one component (VectorMode), and their classification: PreClassify's
// opacity(s) s, and the emission of the Additive and AverageIntensity blend modes
// (wsplatTransferFunction.h) with the screens those modes draw (wsplatBlendScreens.h).

#include "vtkWaveletSplatVolumeMapper.h"

#include "vtkAbstractMapper.h"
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
