// SPDX-License-Identifier: BSD-3-Clause
#include "vtkSplineWaveletPyramid.h"

#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMatrix3x3.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkTimerLog.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"

#include "vtkWaveletSplatSMP.h"
#include "wsplatHounsfield.h"
#include "wsplatPyramid.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <new>
#include <type_traits>
#include <unordered_map>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSplineWaveletPyramid);

struct vtkSplineWaveletPyramid::Internals
{
  std::vector<double> DetailEnergy; // world units
  std::vector<double> ApproximationEnergy;
  double Energy0 = 0;
  // The lattices of the levels (approximation, detail) and the object's domain (for energies of
  // slice ranges).
  std::vector<std::array<wsplat::pyramid::AxisLattice, 3>> Lattices, DetailLattices;
  wsplat::pyramid::Domain Domain;
};

namespace
{
/// The first non-finite value (true and its index) and the largest magnitude of the others.
template <class S>
bool FirstNonFinite(const S* p, vtkIdType n, vtkIdType& where, double& maxAbs, double& minimum)
{
  double m = 0, lo = std::numeric_limits<double>::infinity();
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double v = static_cast<double>(p[i]);
    if (!std::isfinite(v))
    {
      where = i;
      return true;
    }
    m = std::max(m, std::fabs(v));
    lo = std::min(lo, v);
  }
  maxAbs = m;
  minimum = lo;
  return false;
}

/**
 * Coefficient arrays handed to VTK without a copy: the level's std::vector moves into a holder
 * kept here under its data pointer, and the vtkDataArray frees it through ReleaseAdopted (VTK's
 * free callback gets only the pointer). Thread-safe; the table is never destroyed, so arrays that
 * outlive static destruction still free safely.
 */
std::mutex& AdoptedMutex()
{
  static std::mutex* m = new std::mutex;
  return *m;
}
std::unordered_map<const void*, std::shared_ptr<void>>& Adopted()
{
  static auto* table = new std::unordered_map<const void*, std::shared_ptr<void>>;
  return *table;
}
void ReleaseAdopted(void* data)
{
  std::shared_ptr<void> holder; // destroyed after the lock is released
  std::lock_guard<std::mutex> lock(AdoptedMutex());
  auto it = Adopted().find(data);
  if (it != Adopted().end())
  {
    holder = std::move(it->second);
    Adopted().erase(it);
  }
}

/// arr takes the values of v (left empty) without copying them.
template <class T, class A>
void AdoptValues(A* arr, std::vector<T>& v)
{
  if (v.empty())
  {
    arr->SetNumberOfTuples(0);
    return;
  }
  auto holder = std::make_shared<std::vector<T>>(std::move(v));
  T* data = holder->data();
  const vtkIdType n = static_cast<vtkIdType>(holder->size());
  {
    std::lock_guard<std::mutex> lock(AdoptedMutex());
    Adopted()[data] = std::move(holder);
  }
  arr->SetArray(data, n, 0, vtkAbstractArray::VTK_DATA_ARRAY_USER_DEFINED);
  arr->SetArrayFreeFunction(ReleaseAdopted);
}

/// The block's spline energy (world units) as field data "SplineEnergy", kept in written files.
void AddEnergy(vtkImageData* img, double energy)
{
  auto a = vtkSmartPointer<vtkDoubleArray>::New();
  a->SetName("SplineEnergy");
  a->InsertNextValue(energy);
  img->GetFieldData()->AddArray(a);
}

/// The image of one level's coefficients; `values` moves into it (left empty).
template <class T>
vtkSmartPointer<vtkImageData> MakeImage(std::vector<T>& values, const std::array<wsplat::pyramid::AxisLattice, 3>& lattice,
  const std::array<std::vector<double>, 3>& fraction, const double origin[3], const double spacing[3],
  vtkMatrix3x3* direction, int level, int degree, int role)
{
  const wsplat::pyramid::Dims size{ { lattice[0].Count, lattice[1].Count, lattice[2].Count } };
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(static_cast<int>(size[0]), static_cast<int>(size[1]), static_cast<int>(size[2]));
  // Coefficient 0 is lattice index First: origin + D (spacing First).
  double o[3];
  for (int r = 0; r < 3; ++r)
  {
    o[r] = origin[r];
    for (int c = 0; c < 3; ++c)
    {
      o[r] += direction->GetElement(r, c) * spacing[c] * static_cast<double>(lattice[c].First);
    }
  }
  img->SetOrigin(o);
  img->SetSpacing(spacing);
  img->SetDirectionMatrix(direction);
  using ArrayType = typename std::conditional<std::is_same<T, float>::value, vtkFloatArray, vtkDoubleArray>::type;
  auto arr = vtkSmartPointer<ArrayType>::New();
  arr->SetName("Coefficients");
  AdoptValues(arr.GetPointer(), values);
  img->GetPointData()->SetScalars(arr);
  auto tag = [&](const char* name, int v) {
    auto a = vtkSmartPointer<vtkIntArray>::New();
    a->SetName(name);
    a->InsertNextValue(v);
    img->GetFieldData()->AddArray(a);
  };
  {
    auto a = vtkSmartPointer<vtkIntArray>::New();
    a->SetName("LatticeFirst");
    for (int k = 0; k < 3; ++k)
    {
      a->InsertNextValue(static_cast<int>(lattice[k].First));
    }
    img->GetFieldData()->AddArray(a);
  }
  for (int k = 0; k < 3 && role == 0; ++k)
  {
    auto a = vtkSmartPointer<vtkDoubleArray>::New();
    a->SetName(("DomainFraction" + std::to_string(k)).c_str());
    a->SetNumberOfTuples(static_cast<vtkIdType>(fraction[k].size()));
    std::copy(fraction[k].begin(), fraction[k].end(), a->GetPointer(0));
    img->GetFieldData()->AddArray(a);
  }
  const std::array<int, 3> log2Step{ { lattice[0].Log2Step, lattice[1].Log2Step, lattice[2].Log2Step } };
  tag("Level", level);
  {
    auto a = vtkSmartPointer<vtkIntArray>::New();
    a->SetName("Log2Step");
    for (int k = 0; k < 3; ++k)
    {
      a->InsertNextValue(log2Step[k]);
    }
    img->GetFieldData()->AddArray(a);
  }
  tag("Degree", degree);
  tag("Role", role);
  auto r = vtkSmartPointer<vtkStringArray>::New();
  r->SetName("RoleName");
  r->InsertNextValue(role == 0 ? "approximation" : "detail");
  img->GetFieldData()->AddArray(r);
  return img;
}

/**
 * The input's checks before the pyramid is built: point scalars of one component and supported
 * type, positive finite spacing, no NaN or Inf, line integrals within float; the filter's degree and
 * output type. Fills dims and spacing; false (with the error reported on self) on any failure.
 */
bool CheckInput(vtkSplineWaveletPyramid* self, vtkImageData* input, int dims[3], double spacing[3], double& minimum)
{
  vtkDataArray* scalars = input->GetPointData()->GetScalars();
  input->GetDimensions(dims);
  const vtkIdType count = static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2];
  if (!scalars || count <= 0 || dims[0] <= 0 || dims[1] <= 0 || dims[2] <= 0)
  {
    vtkErrorWithObjectMacro(self, "Input image is empty (no points or no point scalars).");
    return false;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorWithObjectMacro(self, "Input scalars have " << scalars->GetNumberOfComponents()
                                                       << " components; the spline pyramid needs exactly 1.");
    return false;
  }
  if (scalars->GetNumberOfTuples() != count)
  {
    vtkErrorWithObjectMacro(
      self, "Input scalars have " << scalars->GetNumberOfTuples() << " tuples for " << count << " points.");
    return false;
  }
  if (self->GetSplineDegree() != 1 && self->GetSplineDegree() != 3 && self->GetSplineDegree() != 5)
  {
    vtkErrorWithObjectMacro(self, "SplineDegree must be 1, 3 or 5, not " << self->GetSplineDegree() << ".");
    return false;
  }
  if (self->GetOutputScalarType() != VTK_FLOAT && self->GetOutputScalarType() != VTK_DOUBLE)
  {
    vtkErrorWithObjectMacro(self, "OutputScalarType must be VTK_FLOAT or VTK_DOUBLE.");
    return false;
  }
  input->GetSpacing(spacing);
  for (int a = 0; a < 3; ++a)
  {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]))
    {
      vtkErrorWithObjectMacro(
        self, "Input spacing must be positive and finite (axis " << a << " has " << spacing[a] << ").");
      return false;
    }
  }
  vtkIdType bad = -1;
  bool nonFinite = false;
  double maxAbs = 0;
  switch (scalars->GetDataType())
  {
    vtkTemplateMacro(nonFinite =
        FirstNonFinite(static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), count, bad, maxAbs, minimum));
    default:
      vtkErrorWithObjectMacro(self, "Unsupported scalar type " << scalars->GetDataTypeAsString() << ".");
      return false;
  }
  if (nonFinite)
  {
    const double v = scalars->GetComponent(bad, 0);
    vtkErrorWithObjectMacro(self, "Input contains " << (std::isnan(v) ? "NaN" : "Inf") << " at point ("
                                                   << bad % dims[0] << ", " << (bad / dims[0]) % dims[1] << ", "
                                                   << bad / (static_cast<vtkIdType>(dims[0]) * dims[1])
                                                   << "); replace non-finite values before building the pyramid.");
    return false;
  }
  if (self->GetHounsfieldInput())
  {
    maxAbs = self->GetMuWater() * (1.0 + maxAbs / 1000.0); // the attenuation's largest value
  }
  // Coefficients and line integrals are floats: a value times the longest chord through the
  // volume, with a margin of 1e3 for the prefilter's gain and the sums, must stay below FLT_MAX.
  const double chord = std::max(1.0, std::sqrt(std::pow(dims[0] * spacing[0], 2) + std::pow(dims[1] * spacing[1], 2) +
                                       std::pow(dims[2] * spacing[2], 2)));
  if (maxAbs * chord * 1e3 > static_cast<double>(std::numeric_limits<float>::max()))
  {
    vtkErrorWithObjectMacro(self, "Input values reach "
        << maxAbs << ": their line integrals (chords up to " << chord
        << " world units) would overflow float; rescale the input to |values| below "
        << std::numeric_limits<float>::max() / (chord * 1e3) << ".");
    return false;
  }
  return true;
}
/// mu = W (1 + HU / 1000), clamped at 0, of every sample (wsplatHounsfield.h), as a float array.
vtkSmartPointer<vtkDataArray> Attenuation(vtkDataArray* hu, double muWater)
{
  auto mu = vtkSmartPointer<vtkFloatArray>::New();
  mu->SetNumberOfTuples(hu->GetNumberOfTuples());
  switch (hu->GetDataType())
  {
    vtkTemplateMacro(wsplat::HounsfieldToAttenuation(static_cast<const VTK_TT*>(hu->GetVoidPointer(0)), mu->GetPointer(0),
      static_cast<std::size_t>(hu->GetNumberOfTuples()), muWater, wsplat::SMPParallelFor()));
  }
  return mu;
}
} // namespace

vtkSplineWaveletPyramid::vtkSplineWaveletPyramid()
  : Internal(new Internals)
{
}

vtkSplineWaveletPyramid::~vtkSplineWaveletPyramid()
{
  delete this->Internal;
}

int vtkSplineWaveletPyramid::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkMultiBlockDataSet");
  return 1;
}

bool vtkSplineWaveletPyramid::IsPyramid(vtkDataObject* data)
{
  auto* mb = vtkMultiBlockDataSet::SafeDownCast(data);
  for (unsigned int b = 0; mb && b < mb->GetNumberOfBlocks(); ++b)
  {
    vtkInformation* md = mb->HasMetaData(b) ? mb->GetMetaData(b) : nullptr;
    auto* img = vtkImageData::SafeDownCast(mb->GetBlock(b));
    if (md && md->Has(vtkCompositeDataSet::NAME()) && std::string("approx_0") == md->Get(vtkCompositeDataSet::NAME()))
    {
      vtkFieldData* fd = img ? img->GetFieldData() : nullptr;
      return fd && fd->GetArray("Role") && fd->GetArray("Level") && fd->GetArray("Degree") &&
        fd->GetArray("LatticeFirst") && fd->GetArray("Log2Step");
    }
  }
  return false;
}

int vtkSplineWaveletPyramid::AdoptPyramid(vtkMultiBlockDataSet* input, vtkMultiBlockDataSet* output)
{
  // Pass a written pyramid through: the same blocks, the lattices and energies restored.
  if (!IsPyramid(input))
  {
    vtkErrorMacro("The multiblock input is not a pyramid of this filter (no tagged block approx_0).");
    return 0;
  }
  this->InputMinimum = VTK_DOUBLE_MAX;
  if (this->HounsfieldInput)
  {
    vtkErrorMacro("HounsfieldInput applies to a volume of Hounsfield units; a pyramid input holds "
                  "coefficients (build it from the attenuation instead).");
    return 0;
  }
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  output->ShallowCopy(input);
  auto tag = [](vtkImageData* img, const char* name, int k = 0) {
    vtkDataArray* a = img ? img->GetFieldData()->GetArray(name) : nullptr;
    return a && a->GetNumberOfTuples() > k ? static_cast<long long>(a->GetTuple1(k)) : -1LL;
  };
  auto lattice = [&](vtkImageData* img) {
    std::array<wsplat::pyramid::AxisLattice, 3> l;
    int d[3];
    img->GetDimensions(d);
    for (int a = 0; a < 3; ++a)
    {
      l[a] = { tag(img, "LatticeFirst", a), static_cast<std::size_t>(d[a]), static_cast<int>(tag(img, "Log2Step", a)) };
    }
    return l;
  };
  vtkImageData* a0 = this->GetLevelImage(0, 0);
  if (!a0 || !a0->GetPointData()->GetScalars())
  {
    vtkErrorMacro("The input pyramid has no coefficients in block approx_0.");
    output->Initialize();
    return 0;
  }
  if (tag(a0, "Degree") != this->SplineDegree)
  {
    vtkErrorMacro("The input pyramid was built with spline degree " << tag(a0, "Degree") << ", not "
                                                                  << this->SplineDegree << "; set SplineDegree (wsplat render --degree) to match.");
    output->Initialize();
    return 0;
  }
  int d0[3];
  a0->GetDimensions(d0);
  const wsplat::pyramid::Dims size{ { static_cast<std::size_t>(d0[0]), static_cast<std::size_t>(d0[1]),
    static_cast<std::size_t>(d0[2]) } };
  this->Internal->Domain = wsplat::pyramid::Domain::Of(size, this->SplineDegree);
  auto energy = [&](vtkImageData* img) {
    vtkDataArray* e = img->GetFieldData()->GetArray("SplineEnergy");
    if (e && e->GetNumberOfTuples() == 1)
    {
      return e->GetTuple1(0);
    }
    vtkDataArray* c = img->GetPointData()->GetScalars();
    std::vector<double> v(static_cast<std::size_t>(c->GetNumberOfTuples()));
    for (std::size_t i = 0; i < v.size(); ++i)
      v[i] = c->GetComponent(static_cast<vtkIdType>(i), 0);
    double sp[3];
    img->GetSpacing(sp);
    return sp[0] * sp[1] * sp[2] *
      wsplat::pyramid::SplineEnergy(v, lattice(img), this->Internal->Domain, this->SplineDegree, wsplat::SMPParallelFor());
  };
  for (int j = 0;; ++j)
  {
    vtkImageData* a = this->GetLevelImage(j, 0);
    if (!a)
    {
      break;
    }
    if (!a->GetPointData()->GetScalars() || tag(a, "Level") != j || tag(a, "Role") != 0)
    {
      vtkErrorMacro("The input pyramid's block approx_" << j << " has no coefficients or wrong tags.");
      output->Initialize();
      return 0;
    }
    this->Internal->Lattices.push_back(lattice(a));
    this->Internal->ApproximationEnergy.push_back(energy(a));
    vtkImageData* d = this->GetLevelImage(j, 1);
    if (d && d->GetPointData()->GetScalars())
    {
      this->Internal->DetailLattices.push_back(lattice(d));
      this->Internal->DetailEnergy.push_back(energy(d));
    }
    else
    {
      this->Internal->DetailLattices.push_back(lattice(a));
    }
  }
  this->Internal->Energy0 = this->Internal->ApproximationEnergy[0];
  timer->StopTimer();
  this->LastBuildSeconds = timer->GetElapsedTime();
  return 1;
}

int vtkSplineWaveletPyramid::FillOutputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkMultiBlockDataSet");
  return 1;
}

int vtkSplineWaveletPyramid::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector*)
{
  return 1; // the output is a composite of images whose geometry is known only after RequestData
}

int vtkSplineWaveletPyramid::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  // The pyramid of a piece is not a piece of the pyramid (the prefilter and every REDUCE reach
  // across the whole image): piece 0 of a parallel request builds the whole pyramid, the other
  // pieces leave the request as it came (an empty extent would hang some readers, VTK 9's NIfTI
  // reader among them) and are empty. Piece 0's request is an extent one, as piece 0 of 1, so
  // that the executive does not turn it back into the piece's own extent.
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int piece = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER())
    : 0;
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (piece == 0 && inInfo->Has(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()))
  {
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(),
      inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT()), 6);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER(), 0);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES(), 1);
    inInfo->Set(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), 0);
  }
  return 1;
}

vtkMultiBlockDataSet* vtkSplineWaveletPyramid::GetPyramid()
{
  return vtkMultiBlockDataSet::SafeDownCast(this->GetOutputDataObject(0));
}

int vtkSplineWaveletPyramid::GetNumberOfOutputLevels()
{
  vtkMultiBlockDataSet* mb = this->GetPyramid();
  if (!mb)
  {
    return 0;
  }
  int n = 0;
  while (this->GetLevelImage(n, 0))
  {
    ++n;
  }
  return n;
}

vtkImageData* vtkSplineWaveletPyramid::GetLevelImage(int level, int role)
{
  vtkMultiBlockDataSet* mb = this->GetPyramid();
  if (!mb || level < 0)
  {
    return nullptr;
  }
  const std::string name = (role == 0 ? "approx_" : "detail_") + std::to_string(level);
  for (unsigned int b = 0; b < mb->GetNumberOfBlocks(); ++b)
  {
    vtkInformation* md = mb->HasMetaData(b) ? mb->GetMetaData(b) : nullptr;
    if (md && md->Has(vtkCompositeDataSet::NAME()) && name == md->Get(vtkCompositeDataSet::NAME()))
    {
      return vtkImageData::SafeDownCast(mb->GetBlock(b));
    }
  }
  return nullptr;
}

double vtkSplineWaveletPyramid::GetTruncationError(int level)
{
  if (level <= 0 || this->Internal->Energy0 <= 0)
  {
    return 0.0;
  }
  double e = 0;
  for (int i = 0; i < level && i < static_cast<int>(this->Internal->DetailEnergy.size()); ++i)
  {
    e += this->Internal->DetailEnergy[i];
  }
  // Pythagoras of the nested orthogonal projections in L2 of the domain (at most 1).
  return std::min(1.0, std::sqrt(e / this->Internal->Energy0));
}

double vtkSplineWaveletPyramid::GetApproximationEnergy(int level)
{
  const auto& c = this->Internal->ApproximationEnergy;
  return level >= 0 && level < static_cast<int>(c.size()) ? c[level] : 0.0;
}

double vtkSplineWaveletPyramid::ComputeSliceEnergy(int level, int role, int firstSlice, int endSlice)
{
  vtkImageData* img = this->GetLevelImage(level, role);
  vtkDataArray* a = img ? img->GetPointData()->GetScalars() : nullptr;
  if (!a || level < 0 || level >= static_cast<int>(this->Internal->Lattices.size()) ||
    (role != 0 && level >= static_cast<int>(this->Internal->DetailLattices.size())))
  {
    return 0.0;
  }
  int d[3];
  img->GetDimensions(d);
  const int k0 = std::max(0, firstSlice), k1 = std::min(d[2], endSlice);
  if (k1 <= k0)
  {
    return 0.0;
  }
  const vtkIdType slab = static_cast<vtkIdType>(d[0]) * d[1];
  std::vector<double> c(static_cast<std::size_t>(slab * (k1 - k0)));
  for (std::size_t i = 0; i < c.size(); ++i)
  {
    c[i] = a->GetComponent(slab * k0 + static_cast<vtkIdType>(i), 0);
  }
  double sp[3];
  img->GetSpacing(sp);
  // The slices [k0, k1) of the level's lattice (their energy without the cross terms to the rest).
  std::array<wsplat::pyramid::AxisLattice, 3> part =
    (role == 0 ? this->Internal->Lattices : this->Internal->DetailLattices)[static_cast<std::size_t>(level)];
  part[2].First += k0;
  part[2].Count = static_cast<std::size_t>(k1 - k0);
  return sp[0] * sp[1] * sp[2] *
    wsplat::pyramid::SplineEnergy(c, part, this->Internal->Domain, this->SplineDegree, wsplat::SMPParallelFor());
}

double vtkSplineWaveletPyramid::GetDetailRatio(int level)
{
  const auto& d = this->Internal->DetailEnergy;
  const auto& c = this->Internal->ApproximationEnergy;
  if (level < 0 || level >= static_cast<int>(d.size()) || level >= static_cast<int>(c.size()) ||
    !(c[level] > 0))
  {
    return 1.0;
  }
  return std::min(1.0, std::sqrt(std::max(0.0, d[level]) / c[level]));
}

double vtkSplineWaveletPyramid::PredictError(int level, double splatError)
{
  const double t = this->GetTruncationError(level);
  const double g = splatError * this->GetDetailRatio(level);
  return std::sqrt(t * t + g * g);
}

int vtkSplineWaveletPyramid::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkMultiBlockDataSet* output = vtkMultiBlockDataSet::GetData(outputVector);
  output->Initialize();
  this->Internal->DetailEnergy.clear();
  this->Internal->ApproximationEnergy.clear();
  this->Internal->Energy0 = 0;
  this->Internal->Lattices.clear();
  this->Internal->DetailLattices.clear();
  if (auto* pyramid = vtkMultiBlockDataSet::GetData(inputVector[0]))
  {
    return this->AdoptPyramid(pyramid, output);
  }
  if (!input)
  {
    vtkErrorMacro("No input image.");
    return 0;
  }
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) &&
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) > 0)
  {
    return 1; // a parallel request's other pieces: piece 0 holds the whole pyramid
  }
  vtkDataArray* scalars = input->GetPointData()->GetScalars();
  int dims[3];
  double spacing[3];
  this->InputMinimum = VTK_DOUBLE_MAX;
  if (!CheckInput(this, input, dims, spacing, this->InputMinimum))
  {
    return 0;
  }
  // Hounsfield input: the pyramid of the attenuation (wsplatHounsfield.h), a float copy.
  vtkSmartPointer<vtkDataArray> attenuation;
  if (this->HounsfieldInput)
  {
    attenuation = Attenuation(scalars, this->MuWater);
    scalars = attenuation;
  }

  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  const wsplat::pyramid::Dims size{ { static_cast<std::size_t>(dims[0]),
    static_cast<std::size_t>(dims[1]), static_cast<std::size_t>(dims[2]) } };
  wsplat::pyramid::BuildOptions opt;
  opt.Degree = this->SplineDegree;
  opt.Levels = this->NumberOfLevels;
  opt.ComputeDetails = this->ComputeDetails != 0;
  opt.Parallel = wsplat::SMPParallelFor();
  opt.Progress = [this](double p) {
    this->UpdateProgress(p);
    return !this->GetAbortExecute();
  };
  int ext[6];
  input->GetExtent(ext);
  double origin[3];
  input->TransformIndexToPhysicalPoint(ext[0], ext[2], ext[4], origin);
  vtkMatrix3x3* direction = input->GetDirectionMatrix();

  const wsplat::pyramid::Domain domain = wsplat::pyramid::Domain::Of(size, this->SplineDegree);
  this->Internal->Domain = domain;
  this->Internal->Lattices.clear();
  this->Internal->DetailLattices.clear();
  auto emit = [&](auto& levels) {
    using T = typename std::decay<decltype(levels[0].Approximation[0])>::type;
    unsigned int block = 0;
    for (std::size_t j = 0; j < levels.size(); ++j)
    {
      double sp[3];
      for (int a = 0; a < 3; ++a)
      {
        sp[a] = spacing[a] * std::ldexp(1.0, levels[j].Log2Step[a]);
      }
      const double cell = sp[0] * sp[1] * sp[2];
      // Each array moves into its image (no copy).
      this->Internal->ApproximationEnergy.push_back(cell *
        wsplat::pyramid::SplineEnergy(levels[j].Approximation, levels[j].Lattice(), domain, this->SplineDegree, opt.Parallel));
      if (j == 0)
      {
        this->Internal->Energy0 = this->Internal->ApproximationEnergy[0];
      }
      auto img = MakeImage<T>(levels[j].Approximation, levels[j].Lattice(), levels[j].Fraction, origin, sp,
        direction, static_cast<int>(j), this->SplineDegree, 0);
      AddEnergy(img, this->Internal->ApproximationEnergy.back());
      output->SetBlock(block, img);
      output->GetMetaData(block)->Set(vtkCompositeDataSet::NAME(), ("approx_" + std::to_string(j)).c_str());
      ++block;
      if (!levels[j].Detail.empty())
      {
        this->Internal->DetailEnergy.push_back(cell *
          wsplat::pyramid::SplineEnergy(levels[j].Detail, levels[j].DetailLattice(), domain, this->SplineDegree, opt.Parallel));
        auto det = MakeImage<T>(levels[j].Detail, levels[j].DetailLattice(), levels[j].Fraction, origin, sp,
          direction, static_cast<int>(j), this->SplineDegree, 1);
        AddEnergy(det, this->Internal->DetailEnergy.back());
        output->SetBlock(block, det);
        output->GetMetaData(block)->Set(
          vtkCompositeDataSet::NAME(), ("detail_" + std::to_string(j)).c_str());
        ++block;
      }
      this->Internal->Lattices.push_back(levels[j].Lattice());
      this->Internal->DetailLattices.push_back(levels[j].DetailLattice());
    }
  };

  try
  {
    if (this->OutputScalarType == VTK_DOUBLE)
    {
      std::vector<wsplat::pyramid::Level<double>> levels;
      switch (scalars->GetDataType())
      {
        vtkTemplateMacro(levels = wsplat::pyramid::Build<double>(
                           static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), size, opt));
      }
      emit(levels);
    }
    else
    {
      std::vector<wsplat::pyramid::Level<float>> levels;
      switch (scalars->GetDataType())
      {
        vtkTemplateMacro(levels = wsplat::pyramid::Build<float>(
                           static_cast<const VTK_TT*>(scalars->GetVoidPointer(0)), size, opt));
      }
      emit(levels);
    }
  }
  catch (const wsplat::pyramid::Aborted&)
  {
    output->Initialize();
    return 1; // aborted on request: empty output, no error
  }
  catch (const std::bad_alloc&)
  {
    output->Initialize();
    vtkErrorMacro("Out of memory building the pyramid of a " << dims[0] << " x " << dims[1] << " x "
                                                             << dims[2] << " volume.");
    return 0;
  }
  catch (const std::exception& e)
  {
    output->Initialize();
    vtkErrorMacro("Pyramid build failed: " << e.what());
    return 0;
  }
  timer->StopTimer();
  this->LastBuildSeconds = timer->GetElapsedTime();
  return 1;
}

void vtkSplineWaveletPyramid::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "SplineDegree: " << this->SplineDegree << "\n";
  os << indent << "NumberOfLevels: " << this->NumberOfLevels << "\n";
  os << indent << "ComputeDetails: " << this->ComputeDetails << "\n";
  os << indent << "OutputScalarType: " << this->OutputScalarType << "\n";
  os << indent << "HounsfieldInput: " << this->HounsfieldInput << " MuWater: " << this->MuWater << "\n";
}
