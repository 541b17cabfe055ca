// SPDX-License-Identifier: BSD-3-Clause
#include "vtkImageDataToOBuffer.h"

#include "OBufferBulkAllocator.h"
#include "OBufferGrid.h"
#include "vtkAppendPolyData.h"
#include "vtkCellArray.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkObjectFactory.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <limits>
#include <sstream>
#include <type_traits>
#include <vector>

vtkStandardNewMacro(vtkImageDataToOBuffer);
vtkCxxSetObjectMacro(vtkImageDataToOBuffer, OpacityFunction, vtkPiecewiseFunction);

namespace
{
// ------------------------------------------------------------------------------------------
// Volumes: plain C++ kernels over the raw scalar array (value type T, `stride` components per
// voxel, component `component`), in the TTK style of OBufferMeshSampler.
// ------------------------------------------------------------------------------------------

/// Which scalar values are kept: a range and/or "opacity > 0".
struct Selection
{
  bool UseRange = false;
  double Range[2] = { 0.0, 0.0 };
  vtkPiecewiseFunction* Opacity = nullptr;
};

/// Number of work blocks the voxel loops are cut into, for progress and abort checks.
constexpr vtkIdType ProgressBlocks = 20;

template <typename T>
struct VolumeKernels
{
  const T* Data;
  int Stride;
  int Component;
  vtkIdType Dimensions[3];

  double Value(vtkIdType voxel) const
  {
    return static_cast<double>(this->Data[voxel * this->Stride + this->Component]);
  }

  /**
   * flags[v] = 1 for every voxel whose value passes the selection; returns the number of
   * non-finite values (never kept). 8- and 16-bit integer types use a table over every
   * value; other types evaluate the opacity function through per-thread copies of it.
   */
  vtkIdType Classify(const Selection& selection, std::vector<unsigned char>& flags,
    const std::function<bool(double)>& progress) const
  {
    const vtkIdType n = this->Dimensions[0] * this->Dimensions[1] * this->Dimensions[2];
    flags.assign(static_cast<size_t>(n), 0);
    auto passes = [&selection](double s, vtkPiecewiseFunction* f) {
      if (selection.UseRange && !(s >= selection.Range[0] && s <= selection.Range[1]))
      {
        return false;
      }
      return !f || f->GetValue(s) > 0.0;
    };
    constexpr bool tabulated = std::is_integral<T>::value && sizeof(T) <= 2;
    std::vector<unsigned char> table;
    if constexpr (tabulated)
    {
      const long long lo = static_cast<long long>(std::numeric_limits<T>::lowest());
      const long long hi = static_cast<long long>(std::numeric_limits<T>::max());
      table.resize(static_cast<size_t>(hi - lo + 1));
      for (long long v = lo; v <= hi; ++v)
      {
        table[static_cast<size_t>(v - lo)] =
          passes(static_cast<double>(v), selection.Opacity) ? 1 : 0;
      }
    }
    vtkSMPThreadLocal<vtkSmartPointer<vtkPiecewiseFunction>> functions;
    std::atomic<vtkIdType> nonFinite(0);
    const vtkIdType block = std::max<vtkIdType>(1, (n + ProgressBlocks - 1) / ProgressBlocks);
    for (vtkIdType first = 0; first < n; first += block)
    {
      const vtkIdType last = std::min(n, first + block);
      vtkSMPTools::For(first, last, [&](vtkIdType begin, vtkIdType end) {
        vtkIdType bad = 0;
        vtkPiecewiseFunction* f = nullptr;
        if (!tabulated && selection.Opacity)
        {
          vtkSmartPointer<vtkPiecewiseFunction>& local = functions.Local();
          if (!local)
          {
            local = vtkSmartPointer<vtkPiecewiseFunction>::New();
            local->DeepCopy(selection.Opacity);
          }
          f = local;
        }
        for (vtkIdType v = begin; v < end; ++v)
        {
          const T raw = this->Data[v * this->Stride + this->Component];
          if constexpr (tabulated)
          {
            const long long lo = static_cast<long long>(std::numeric_limits<T>::lowest());
            flags[static_cast<size_t>(v)] =
              table[static_cast<size_t>(static_cast<long long>(raw) - lo)];
            continue;
          }
          const double s = static_cast<double>(raw);
          if (!std::isfinite(s))
          {
            ++bad;
            continue;
          }
          flags[static_cast<size_t>(v)] = passes(s, f) ? 1 : 0;
        }
        nonFinite += bad;
      });
      if (!progress(static_cast<double>(last) / static_cast<double>(n)))
      {
        break;
      }
    }
    return nonFinite.load();
  }

  /**
   * Gradient of the kept voxels by central differences (vtkImageGradient's boundary rule: a
   * missing or non-finite neighbour is the voxel itself), in world units through the inverse
   * transpose of the direction matrix; normals = -g/|g|.
   */
  void Gradient(const obuffer::BulkVector<vtkIdType>& kept, const double spacing[3],
    const double inverseTranspose[9], bool rotated, float* normals, float* magnitudes) const
  {
    const vtkIdType nx = this->Dimensions[0], ny = this->Dimensions[1], nz = this->Dimensions[2];
    const vtkIdType step[3] = { 1, nx, nx * ny };
    const vtkIdType size[3] = { nx, ny, nz };
    const double scale[3] = { 0.5 / spacing[0], 0.5 / spacing[1], 0.5 / spacing[2] };
    vtkSMPTools::For(0, static_cast<vtkIdType>(kept.size()), [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType s = begin; s < end; ++s)
      {
        const vtkIdType v = kept[static_cast<size_t>(s)];
        const vtkIdType index[3] = { v % nx, (v / nx) % ny, v / (nx * ny) };
        const double centre = this->Value(v);
        double g[3];
        for (int a = 0; a < 3; ++a)
        {
          double lower = centre, upper = centre;
          if (index[a] > 0)
          {
            const double x = this->Value(v - step[a]);
            lower = std::isfinite(x) ? x : centre;
          }
          if (index[a] + 1 < size[a])
          {
            const double x = this->Value(v + step[a]);
            upper = std::isfinite(x) ? x : centre;
          }
          g[a] = (upper - lower) * scale[a];
        }
        if (rotated)
        {
          const double local[3] = { g[0], g[1], g[2] };
          for (int r = 0; r < 3; ++r)
          {
            g[r] = inverseTranspose[3 * r] * local[0] + inverseTranspose[3 * r + 1] * local[1] +
              inverseTranspose[3 * r + 2] * local[2];
          }
        }
        const double length = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
        float* n = normals + 3 * s;
        for (int a = 0; a < 3; ++a)
        {
          n[a] = length > 0.0 ? static_cast<float>(-g[a] / length) : 0.0f;
        }
        magnitudes[s] = static_cast<float>(length);
      }
    });
  }
};

template <typename T>
VolumeKernels<T> MakeKernels(const void* data, int stride, int component, const vtkIdType dims[3])
{
  return VolumeKernels<T>{ static_cast<const T*>(data), stride, component,
    { dims[0], dims[1], dims[2] } };
}

/// A point-data array gathered at the kept voxels (types and components kept).
vtkSmartPointer<vtkAbstractArray> Gather(
  vtkAbstractArray* in, const obuffer::BulkVector<vtkIdType>& ids)
{
  const vtkIdType m = static_cast<vtkIdType>(ids.size());
  vtkSmartPointer<vtkAbstractArray> out = vtk::TakeSmartPointer(in->NewInstance());
  out->SetNumberOfComponents(in->GetNumberOfComponents());
  out->SetName(in->GetName());
  vtkDataArray* data = vtkDataArray::SafeDownCast(in);
  if (data && data->HasStandardMemoryLayout())
  {
    obuffer::AllocateBulkTuples(out.Get(), m);
    const size_t bytes =
      static_cast<size_t>(in->GetDataTypeSize()) * static_cast<size_t>(in->GetNumberOfComponents());
    const char* src = static_cast<const char*>(in->GetVoidPointer(0));
    char* dst = static_cast<char*>(out->GetVoidPointer(0));
    vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType s = begin; s < end; ++s)
      {
        std::memcpy(dst + s * bytes, src + ids[static_cast<size_t>(s)] * bytes, bytes);
      }
    });
    return out;
  }
  vtkNew<vtkIdList> source;
  vtkNew<vtkIdList> target;
  source->SetNumberOfIds(m);
  target->SetNumberOfIds(m);
  for (vtkIdType s = 0; s < m; ++s)
  {
    source->SetId(s, ids[static_cast<size_t>(s)]);
    target->SetId(s, s);
  }
  out->InsertTuples(target, source, in);
  return out;
}

bool IsIdentity(vtkMatrix3x3* m)
{
  if (!m)
  {
    return true;
  }
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      if (m->GetElement(r, c) != (r == c ? 1.0 : 0.0))
      {
        return false;
      }
    }
  }
  return true;
}

/// A field-data array's values (any numeric type), or empty when it is missing.
std::vector<double> FieldValues(vtkImageData* image, const char* name)
{
  std::vector<double> values;
  vtkFieldData* fd = image->GetFieldData();
  vtkDataArray* a = fd ? vtkDataArray::SafeDownCast(fd->GetAbstractArray(name)) : nullptr;
  if (!a)
  {
    return values;
  }
  const vtkIdType n = a->GetNumberOfValues();
  const int nc = a->GetNumberOfComponents();
  for (vtkIdType k = 0; k < n; ++k)
  {
    values.push_back(a->GetComponent(k / nc, static_cast<int>(k % nc)));
  }
  return values;
}

/// Forwards a helper filter's errors, warnings and progress to this filter.
class Forwarder : public vtkCommand
{
public:
  static Forwarder* New() { return new Forwarder; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (event == vtkCommand::ProgressEvent && this->Progress)
    {
      this->Progress(*static_cast<double*>(data));
      return;
    }
    const std::string text = data ? static_cast<const char*>(data) : "";
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings).push_back(text);
  }
  std::vector<std::string> Errors;
  std::vector<std::string> Warnings;
  std::function<void(double)> Progress;
};

/// The message part of a VTK error text ("ERROR: In file, line N\nclass (ptr): message").
std::string MessageOf(const std::string& text)
{
  const std::size_t colon = text.find("): ");
  std::string m = colon == std::string::npos ? text : text.substr(colon + 3);
  while (!m.empty() && (m.back() == '\n' || m.back() == ' '))
  {
    m.pop_back();
  }
  return m;
}

/// Median of a vector (reorders it); 0 when empty.
double Median(std::vector<double>& v)
{
  if (v.empty())
  {
    return 0.0;
  }
  const auto middle = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), middle, v.end());
  return *middle;
}
} // namespace

vtkImageDataToOBuffer::vtkImageDataToOBuffer()
{
  for (int i = 0; i < 16; ++i)
  {
    this->CameraToWorld[i] = (i % 5 == 0) ? 1.0 : 0.0;
  }
  this->SetPointsArrayName("Points");
  this->SetValidArrayName("Valid");
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
  this->DepthMesh = vtkSmartPointer<vtkPolyData>::New();
}

vtkImageDataToOBuffer::~vtkImageDataToOBuffer()
{
  this->SetOpacityFunction(nullptr);
  this->SetPointsArrayName(nullptr);
  this->SetValidArrayName(nullptr);
}

vtkPolyData* vtkImageDataToOBuffer::GetDepthMesh()
{
  return this->DepthMesh;
}

vtkMTimeType vtkImageDataToOBuffer::GetMTime()
{
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->OpacityFunction)
  {
    t = std::max(t, this->OpacityFunction->GetMTime());
  }
  return t;
}

int vtkImageDataToOBuffer::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  info->Set(vtkAlgorithm::INPUT_IS_REPEATABLE(), 1);
  return 1;
}

int vtkImageDataToOBuffer::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  using SDDP = vtkStreamingDemandDrivenPipeline;
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const int piece = outInfo->Has(SDDP::UPDATE_PIECE_NUMBER())
    ? outInfo->Get(SDDP::UPDATE_PIECE_NUMBER())
    : 0;
  for (int k = 0; k < inputVector[0]->GetNumberOfInformationObjects(); ++k)
  {
    vtkInformation* inInfo = inputVector[0]->GetInformationObject(k);
    int extent[6] = { 0, -1, 0, -1, 0, -1 };
    if (piece == 0 && inInfo->Has(SDDP::WHOLE_EXTENT()))
    {
      inInfo->Get(SDDP::WHOLE_EXTENT(), extent);
    }
    inInfo->Set(SDDP::UPDATE_EXTENT(), extent, 6);
    inInfo->Set(SDDP::EXACT_EXTENT(), 1);
  }
  return 1;
}

std::string vtkImageDataToOBuffer::CheckImage(vtkImageData* image)
{
  std::ostringstream why;
  const int* e = image->GetExtent();
  if (e[1] < e[0] || e[3] < e[2] || e[5] < e[4])
  {
    why << "the image is empty (extent [" << e[0] << ", " << e[1] << "] x [" << e[2] << ", "
        << e[3] << "] x [" << e[4] << ", " << e[5] << "])";
    return why.str();
  }
  const double* h = image->GetSpacing();
  const double* o = image->GetOrigin();
  for (int a = 0; a < 3; ++a)
  {
    if (!(h[a] > 0.0) || !std::isfinite(h[a]))
    {
      why << "the image's spacing (" << h[0] << ", " << h[1] << ", " << h[2]
          << ") must be positive and finite on every axis";
      return why.str();
    }
    if (!std::isfinite(o[a]))
    {
      why << "the image's origin (" << o[0] << ", " << o[1] << ", " << o[2] << ") is not finite";
      return why.str();
    }
  }
  vtkMatrix3x3* d = image->GetDirectionMatrix();
  for (int k = 0; d && k < 9; ++k)
  {
    if (!std::isfinite(d->GetData()[k]))
    {
      return "the image's direction matrix is not finite";
    }
  }
  if (d && !(std::fabs(d->Determinant()) > 1e-12))
  {
    return "the image's direction matrix is singular";
  }
  return "";
}

bool vtkImageDataToOBuffer::IsDepthImage(vtkImageData* image)
{
  if (this->InputType != AUTOMATIC)
  {
    return this->InputType == DEPTH_IMAGE;
  }
  const int* e = image->GetExtent();
  if (e[4] != e[5])
  {
    return false;
  }
  vtkDataArray* points =
    this->PointsArrayName ? image->GetPointData()->GetArray(this->PointsArrayName) : nullptr;
  if (points && points->GetNumberOfComponents() == 3)
  {
    return true;
  }
  return (this->CameraIntrinsics[0] != 0.0 && this->CameraIntrinsics[1] != 0.0) ||
    !FieldValues(image, "CameraIntrinsics").empty();
}

int vtkImageDataToOBuffer::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  this->NumberOfVoxels = this->NumberOfKeptSamples = this->NumberOfNonFiniteValues = 0;
  this->NumberOfDroppedVoxels = this->NumberOfValidPixels = 0;
  this->NumberOfTriangles = this->NumberOfBrokenTriangles = 0;
  this->DepthMesh = vtkSmartPointer<vtkPolyData>::New();
  if (!output)
  {
    vtkErrorMacro("Missing output.");
    return 0;
  }
  output->Initialize();
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  if (outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) &&
    outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER()) > 0)
  {
    return 1; // piece 0 converts everything (see the class comment)
  }
  const int inputs = inputVector[0]->GetNumberOfInformationObjects();
  if (inputs == 0)
  {
    vtkErrorMacro("No input image.");
    return 0;
  }
  int volumes = 0;
  vtkImageData* first = nullptr;
  for (int k = 0; k < inputs; ++k)
  {
    vtkImageData* image = vtkImageData::GetData(inputVector[0], k);
    if (!image)
    {
      vtkErrorMacro("Input " << k << " is not a vtkImageData.");
      return 0;
    }
    const std::string why = this->CheckImage(image);
    if (!why.empty())
    {
      vtkErrorMacro("Cannot convert input " << k << ": " << why << ".");
      return 0;
    }
    volumes += this->IsDepthImage(image) ? 0 : 1;
    first = first ? first : image;
  }
  bool ok = false;
  if (volumes > 0)
  {
    if (inputs > 1)
    {
      vtkErrorMacro("Several inputs are merged only when they are all depth images; "
        << volumes << " of the " << inputs << " inputs are volumes. Convert each volume on its "
        << "own and merge the O-buffers.");
      return 0;
    }
    int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    vtkDataArray* scalars = this->GetInputArrayToProcess(0, first, association);
    if (scalars && association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
    {
      vtkErrorMacro("The selected array '" << (scalars->GetName() ? scalars->GetName() : "")
                                           << "' is cell data; a volume's samples are its "
                                              "voxels (point data).");
      return 0;
    }
    ok = this->ConvertVolume(first, scalars, output);
  }
  else
  {
    ok = this->ConvertDepthImages(inputVector[0], output);
  }
  if (!ok)
  {
    output->Initialize();
    return 0;
  }
  this->NumberOfKeptSamples = output->GetNumberOfSamples();
  this->UpdateProgress(1.0);
  return 1;
}

bool vtkImageDataToOBuffer::FitVolumeGrid(vtkImageData* image, bool& ownGrid, obuffer::Grid& grid)
{
  bool spacingSet = false, explicitBounds = false;
  if (const char* why =
        obuffer::CheckGridRequest(this->Spacing, this->Bounds, spacingSet, explicitBounds);
      *why)
  {
    vtkErrorMacro(<< why << ".");
    return false;
  }
  const bool spacingUnset = !spacingSet;
  const int* e = image->GetExtent();
  const double* h = image->GetSpacing();
  const double* o = image->GetOrigin();
  const bool requested = this->Resolution > 0 || !spacingUnset || explicitBounds;
  vtkMatrix3x3* direction = image->GetDirectionMatrix();
  if (!requested)
  {
    if (!IsIdentity(direction))
    {
      vtkErrorMacro("The image has a direction matrix other than the identity, and an "
                    "O-buffer's grid is axis-aligned: set Spacing, Resolution or Bounds to "
                    "place its voxels on such a grid.");
      return false;
    }
    grid.Dimension = 3;
    grid.BitsPerAxis = this->BitsPerAxis;
    for (int a = 0; a < 3; ++a)
    {
      grid.Origin[a] = o[a] + e[2 * a] * h[a];
      grid.Spacing[a] = h[a];
      grid.Dimensions[a] = static_cast<std::int64_t>(e[2 * a + 1]) - e[2 * a] + 1;
    }
    if (const char* why = grid.Validate(); *why)
    {
      vtkErrorMacro("Cannot use the image's grid: " << why << ".");
      return false;
    }
    ownGrid = true;
    return true;
  }
  double bounds[6];
  if (explicitBounds)
  {
    std::copy(this->Bounds, this->Bounds + 6, bounds);
  }
  else
  {
    // The box of the voxels' cells: the corners of [e - 1/2, e + 1/2] in physical space.
    for (int a = 0; a < 3; ++a)
    {
      bounds[2 * a] = VTK_DOUBLE_MAX;
      bounds[2 * a + 1] = -VTK_DOUBLE_MAX;
    }
    for (int corner = 0; corner < 8; ++corner)
    {
      double ijk[3], x[3];
      for (int a = 0; a < 3; ++a)
      {
        ijk[a] = ((corner >> a) & 1) ? e[2 * a + 1] + 0.5 : e[2 * a] - 0.5;
      }
      image->TransformContinuousIndexToPhysicalPoint(ijk, x);
      for (int a = 0; a < 3; ++a)
      {
        bounds[2 * a] = std::min(bounds[2 * a], x[a]);
        bounds[2 * a + 1] = std::max(bounds[2 * a + 1], x[a]);
      }
    }
  }
  const double* spacing = spacingUnset ? (this->Resolution > 0 ? nullptr : h) : this->Spacing;
  if (const char* why = obuffer::FitGrid(bounds, this->Resolution, spacing, 3, this->BitsPerAxis,
        grid);
      *why)
  {
    vtkErrorMacro("Cannot fit a base grid to " << (explicitBounds ? "Bounds" : "the image")
                                               << ": " << why << ".");
    return false;
  }
  ownGrid = false;
  return true;
}

bool vtkImageDataToOBuffer::ConvertVolume(
  vtkImageData* image, vtkDataArray* scalars, vtkOBuffer* output)
{
  const int* e = image->GetExtent();
  const vtkIdType dims[3] = { static_cast<vtkIdType>(e[1]) - e[0] + 1,
    static_cast<vtkIdType>(e[3]) - e[2] + 1, static_cast<vtkIdType>(e[5]) - e[4] + 1 };
  const vtkIdType n = dims[0] * dims[1] * dims[2];
  this->NumberOfVoxels = n;
  if (!scalars)
  {
    vtkErrorMacro("The volume has no point scalars to convert (select a point array with "
                  "SetInputArrayToProcess, or give the image scalars).");
    return false;
  }
  const std::string name = scalars->GetName() ? scalars->GetName() : "";
  if (scalars->GetNumberOfTuples() < n)
  {
    vtkErrorMacro("The scalar array '" << name << "' has " << scalars->GetNumberOfTuples()
                                       << " values for " << n << " voxels.");
    return false;
  }
  const int stride = scalars->GetNumberOfComponents();
  if (this->ArrayComponent >= stride)
  {
    vtkErrorMacro("ArrayComponent is " << this->ArrayComponent << ", but the scalar array '"
                                       << name << "' has " << stride << " component(s).");
    return false;
  }
  if (std::isnan(this->ScalarRange[0]) || std::isnan(this->ScalarRange[1]))
  {
    vtkErrorMacro("ScalarRange has a NaN; (min, max) with min > max means unset.");
    return false;
  }
  if (this->Mode == ADAPTIVE)
  {
    vtkErrorMacro("Adaptive mode refines cells against a surface; a volume has none. Use "
                  "uniform or nonuniform mode.");
    return false;
  }
  obuffer::Grid grid;
  bool ownGrid = true;
  if (!this->FitVolumeGrid(image, ownGrid, grid))
  {
    return false;
  }
  this->UpdateProgress(0.02);

  // Raw access: the array's own memory when it has the standard layout, else a copy of the
  // selected component.
  obuffer::BulkVector<double> copy;
  int dataType = scalars->GetDataType();
  const void* data = nullptr;
  int readStride = stride;
  int readComponent = this->ArrayComponent;
  if (scalars->HasStandardMemoryLayout())
  {
    data = scalars->GetVoidPointer(0);
  }
  else
  {
    copy.resize(static_cast<size_t>(n));
    vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType v = begin; v < end; ++v)
      {
        copy[static_cast<size_t>(v)] = scalars->GetComponent(v, this->ArrayComponent);
      }
    });
    data = copy.data();
    dataType = VTK_DOUBLE;
    readStride = 1;
    readComponent = 0;
  }

  Selection selection;
  selection.UseRange = this->ScalarRange[0] <= this->ScalarRange[1];
  selection.Range[0] = this->ScalarRange[0];
  selection.Range[1] = this->ScalarRange[1];
  selection.Opacity = this->OpacityFunction;
  std::vector<unsigned char> flags;
  bool aborted = false;
  auto progress = [&](double f) {
    this->UpdateProgress(0.02 + 0.38 * f);
    aborted = this->GetAbortExecute() != 0;
    return !aborted;
  };
  vtkIdType nonFinite = 0;
  bool typeKnown = true;
  switch (dataType)
  {
    vtkTemplateMacro(nonFinite = MakeKernels<VTK_TT>(data, readStride, readComponent, dims)
                                   .Classify(selection, flags, progress));
    default:
      typeKnown = false;
  }
  if (!typeKnown)
  {
    vtkErrorMacro("The scalar array '" << name << "' has a type (" << scalars->GetDataTypeAsString()
                                       << ") that is not a number.");
    return false;
  }
  if (aborted)
  {
    vtkErrorMacro("Aborted.");
    return false;
  }
  this->NumberOfNonFiniteValues = nonFinite;
  if (nonFinite > 0)
  {
    vtkWarningMacro(<< nonFinite << " of " << n << " voxels have a NaN or infinite value in '"
                    << name << "'; they are invisible and were dropped.");
  }

  // The kept voxels in id order: counts per row, offsets, then the ids.
  const vtkIdType rows = dims[1] * dims[2];
  std::vector<vtkIdType> start(static_cast<size_t>(rows) + 1, 0);
  vtkSMPTools::For(0, rows, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType r = begin; r < end; ++r)
    {
      vtkIdType c = 0;
      const unsigned char* f = flags.data() + r * dims[0];
      for (vtkIdType i = 0; i < dims[0]; ++i)
      {
        c += f[i];
      }
      start[static_cast<size_t>(r) + 1] = c;
    }
  });
  for (vtkIdType r = 0; r < rows; ++r)
  {
    start[static_cast<size_t>(r) + 1] += start[static_cast<size_t>(r)];
  }
  const vtkIdType m = start.back();
  obuffer::BulkVector<vtkIdType> kept(static_cast<size_t>(m));
  vtkSMPTools::For(0, rows, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType r = begin; r < end; ++r)
    {
      vtkIdType out = start[static_cast<size_t>(r)];
      const unsigned char* f = flags.data() + r * dims[0];
      for (vtkIdType i = 0; i < dims[0]; ++i)
      {
        if (f[i])
        {
          kept[static_cast<size_t>(out++)] = r * dims[0] + i;
        }
      }
    }
  });
  std::vector<unsigned char>().swap(flags);
  this->UpdateProgress(0.45);

  // Samples: grid points of the image's own grid with zero offsets, or the voxels' physical
  // positions on the requested grid.
  vtkNew<vtkOBufferBuilder> builder;
  if (!builder->SetGrid(grid))
  {
    vtkErrorMacro("Cannot use the base grid.");
    return false;
  }
  builder->SetCellRule(ownGrid || this->Mode == NONUNIFORM ? vtkOBufferBuilder::KEEP_ALL
                                                          : vtkOBufferBuilder::KEEP_NEAREST);
  builder->SetNumberOfSamples(m);
  std::atomic<vtkIdType> dropped(0);
  vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
    vtkIdType out = 0;
    for (vtkIdType s = begin; s < end; ++s)
    {
      const vtkIdType v = kept[static_cast<size_t>(s)];
      const std::int64_t ijk[3] = { static_cast<std::int64_t>(v % dims[0]),
        static_cast<std::int64_t>((v / dims[0]) % dims[1]),
        static_cast<std::int64_t>(v / (dims[0] * dims[1])) };
      if (ownGrid)
      {
        const double zero[3] = { 0.0, 0.0, 0.0 };
        builder->SetSample(s, ijk, zero);
        continue;
      }
      // The voxel's physical position (origin, direction and spacing; read-only, so safe
      // from every thread).
      double x[3];
      image->TransformIndexToPhysicalPoint(static_cast<int>(ijk[0] + e[0]),
        static_cast<int>(ijk[1] + e[2]), static_cast<int>(ijk[2] + e[4]), x);
      out += builder->SetSample(s, x) ? 0 : 1;
    }
    dropped += out;
  });
  this->NumberOfDroppedVoxels = dropped.load();
  if (this->NumberOfDroppedVoxels > 0)
  {
    vtkWarningMacro(<< this->NumberOfDroppedVoxels << " of " << m
                    << " kept voxels lie outside the base grid and were dropped.");
  }
  this->UpdateProgress(0.6);

  // Attributes: every point array at the kept voxels, then the gradient.
  vtkPointData* in = image->GetPointData();
  vtkPointData* sampleData = builder->GetSampleData();
  for (int k = 0; k < in->GetNumberOfArrays(); ++k)
  {
    vtkAbstractArray* a = in->GetAbstractArray(k);
    if (!a)
    {
      continue;
    }
    std::string arrayName = a->GetName() ? a->GetName() : "";
    if (arrayName.empty())
    {
      arrayName = a == scalars ? "Scalars" : "Array" + std::to_string(k);
    }
    if (arrayName == NormalsArrayName() || arrayName == GradientMagnitudeArrayName() ||
      arrayName.compare(0, 7, "OBuffer") == 0)
    {
      vtkWarningMacro("The image's point array '" << arrayName << "' has the name of an array "
                                                  << "the O-buffer makes; it is left out.");
      continue;
    }
    if (a->GetNumberOfTuples() < n)
    {
      vtkWarningMacro("The point array '" << arrayName << "' has " << a->GetNumberOfTuples()
                                          << " tuples for " << n << " voxels; it is left out.");
      continue;
    }
    vtkSmartPointer<vtkAbstractArray> gathered = Gather(a, kept);
    gathered->SetName(arrayName.c_str());
    sampleData->AddArray(gathered);
    for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
    {
      if (t != vtkDataSetAttributes::NORMALS && in->GetAbstractAttribute(t) == a)
      {
        sampleData->SetActiveAttribute(arrayName.c_str(), t);
      }
    }
  }
  this->UpdateProgress(0.7);
  vtkNew<vtkFloatArray> normals;
  normals->SetName(NormalsArrayName());
  normals->SetNumberOfComponents(3);
  obuffer::AllocateBulkTuples(normals.GetPointer(), m);
  vtkNew<vtkFloatArray> magnitudes;
  magnitudes->SetName(GradientMagnitudeArrayName());
  obuffer::AllocateBulkTuples(magnitudes.GetPointer(), m);
  // Gradients are taken along the index axes; a rotated image's turn into world axes by the
  // inverse transpose of its direction matrix.
  const double* h = image->GetSpacing();
  const bool rotated = !IsIdentity(image->GetDirectionMatrix());
  double inverseTranspose[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  if (rotated)
  {
    vtkMatrix3x3::Invert(image->GetDirectionMatrix()->GetData(), inverseTranspose);
    vtkMatrix3x3::Transpose(inverseTranspose, inverseTranspose);
  }
  switch (dataType)
  {
    vtkTemplateMacro(MakeKernels<VTK_TT>(data, readStride, readComponent, dims)
                       .Gradient(kept, h, inverseTranspose, rotated, normals->GetPointer(0),
                         magnitudes->GetPointer(0)));
  }
  sampleData->AddArray(normals);
  sampleData->SetActiveNormals(NormalsArrayName());
  sampleData->AddArray(magnitudes);
  obuffer::BulkVector<vtkIdType>().swap(kept);
  this->UpdateProgress(0.85);
  if (!builder->Finalize(output))
  {
    vtkErrorMacro("Could not build the O-buffer.");
    return false;
  }
  if (output->GetNumberOfSamples() == 0)
  {
    vtkWarningMacro("No voxel passed the selection (ScalarRange, OpacityFunction): the "
                    "O-buffer is empty.");
  }
  return true;
}

bool vtkImageDataToOBuffer::BuildDepthMesh(vtkImageData* image, int source, vtkPolyData* mesh)
{
  const int* e = image->GetExtent();
  if (e[4] != e[5])
  {
    vtkErrorMacro("Input " << source << " is a depth image with " << (e[5] - e[4] + 1)
                           << " z slices; a depth image has one.");
    return false;
  }
  const vtkIdType nx = static_cast<vtkIdType>(e[1]) - e[0] + 1;
  const vtkIdType ny = static_cast<vtkIdType>(e[3]) - e[2] + 1;
  const vtkIdType n = nx * ny;
  vtkPointData* pd = image->GetPointData();

  // The camera: the filter's, else the image's field data.
  double K[4] = { 0, 0, 0, 0 };
  double M[16];
  std::copy(this->CameraToWorld, this->CameraToWorld + 16, M);
  bool hasCamera = false;
  if (this->CameraIntrinsics[0] != 0.0 || this->CameraIntrinsics[1] != 0.0)
  {
    std::copy(this->CameraIntrinsics, this->CameraIntrinsics + 4, K);
    hasCamera = true;
  }
  else
  {
    const std::vector<double> k = FieldValues(image, "CameraIntrinsics");
    if (!k.empty())
    {
      if (k.size() != 4)
      {
        vtkErrorMacro("Input " << source << ": the field array CameraIntrinsics has " << k.size()
                               << " values; fx, fy, cx, cy are expected.");
        return false;
      }
      std::copy(k.begin(), k.end(), K);
      hasCamera = true;
      const std::vector<double> pose = FieldValues(image, "CameraToWorld");
      if (!pose.empty() && pose.size() != 16)
      {
        vtkErrorMacro("Input " << source << ": the field array CameraToWorld has " << pose.size()
                               << " values; a row-major 4x4 matrix (16) is expected.");
        return false;
      }
      for (int i = 0; i < 16; ++i)
      {
        M[i] = pose.empty() ? ((i % 5 == 0) ? 1.0 : 0.0) : pose[static_cast<size_t>(i)];
      }
    }
  }
  double worldToCamera[16];
  if (hasCamera)
  {
    for (int i = 0; i < 4; ++i)
    {
      if (!std::isfinite(K[i]))
      {
        vtkErrorMacro("Input " << source << ": the camera intrinsics are not finite.");
        return false;
      }
    }
    if (K[0] == 0.0 || K[1] == 0.0)
    {
      vtkErrorMacro("Input " << source << ": the camera intrinsics need fx and fy other than 0 "
                             << "(got " << K[0] << ", " << K[1] << ").");
      return false;
    }
    for (int i = 0; i < 16; ++i)
    {
      if (!std::isfinite(M[i]))
      {
        vtkErrorMacro("Input " << source << ": CameraToWorld is not finite.");
        return false;
      }
    }
    if (M[12] != 0.0 || M[13] != 0.0 || M[14] != 0.0 || M[15] != 1.0)
    {
      vtkErrorMacro("Input " << source << ": CameraToWorld's last row must be (0, 0, 0, 1).");
      return false;
    }
    const double det3 = vtkMath::Determinant3x3(
      M[0], M[1], M[2], M[4], M[5], M[6], M[8], M[9], M[10]);
    const double scale = std::max({ std::fabs(M[0]), std::fabs(M[1]), std::fabs(M[2]),
      std::fabs(M[4]), std::fabs(M[5]), std::fabs(M[6]), std::fabs(M[8]), std::fabs(M[9]),
      std::fabs(M[10]) });
    if (!(std::fabs(det3) > 1e-12 * scale * scale * scale) || !(scale > 0.0))
    {
      vtkErrorMacro("Input " << source << ": CameraToWorld is not invertible.");
      return false;
    }
    vtkMatrix4x4::Invert(M, worldToCamera);
  }

  // Every pixel's world point (and camera depth, with a camera).
  std::vector<double> P(static_cast<size_t>(3 * n));
  std::vector<double> depth(hasCamera ? static_cast<size_t>(n) : 0);
  std::vector<unsigned char> valid(static_cast<size_t>(n), 0);
  vtkDataArray* points = this->PointsArrayName ? pd->GetArray(this->PointsArrayName) : nullptr;
  if (points && points->GetNumberOfComponents() != 3)
  {
    points = nullptr;
  }
  vtkDataArray* mask =
    points && this->ValidArrayName ? pd->GetArray(this->ValidArrayName) : nullptr;
  vtkDataArray* depths = nullptr;
  if (points)
  {
    if (points->GetNumberOfTuples() < n || (mask && mask->GetNumberOfTuples() < n))
    {
      vtkErrorMacro("Input " << source << ": the point image's arrays are shorter than its "
                             << n << " pixels.");
      return false;
    }
  }
  else
  {
    if (!hasCamera)
    {
      vtkErrorMacro("Input " << source << " is a depth image without a camera: give the filter "
                             << "CameraIntrinsics (and CameraToWorld), or the image field arrays "
                             << "CameraIntrinsics and CameraToWorld; or a 3-component point "
                             << "array '" << (this->PointsArrayName ? this->PointsArrayName : "")
                             << "'.");
      return false;
    }
    int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
    depths = this->GetInputArrayToProcess(0, image, association);
    if (!depths || association != vtkDataObject::FIELD_ASSOCIATION_POINTS)
    {
      vtkErrorMacro("Input " << source << " is a depth image without point scalars (depths).");
      return false;
    }
    if (this->ArrayComponent >= depths->GetNumberOfComponents() || depths->GetNumberOfTuples() < n)
    {
      vtkErrorMacro("Input " << source << ": the depth array has "
                             << depths->GetNumberOfComponents() << " component(s) and "
                             << depths->GetNumberOfTuples() << " tuples; component "
                             << this->ArrayComponent << " of " << n << " pixels is needed.");
      return false;
    }
  }
  const int component = this->ArrayComponent;
  vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType p = begin; p < end; ++p)
    {
      double* x = P.data() + 3 * p;
      if (points)
      {
        points->GetTuple(p, x);
        if (mask && mask->GetComponent(p, 0) == 0.0)
        {
          continue;
        }
      }
      else
      {
        const double d = depths->GetComponent(p, component);
        if (!std::isfinite(d) || !(d > 0.0))
        {
          continue;
        }
        const double i = static_cast<double>(e[0] + p % nx);
        const double j = static_cast<double>(e[2] + p / nx);
        const double c[3] = { (i - K[2]) * d / K[0], (j - K[3]) * d / K[1], d };
        for (int r = 0; r < 3; ++r)
        {
          x[r] = M[4 * r] * c[0] + M[4 * r + 1] * c[1] + M[4 * r + 2] * c[2] + M[4 * r + 3];
        }
      }
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
      {
        continue;
      }
      if (hasCamera)
      {
        depth[static_cast<size_t>(p)] = worldToCamera[8] * x[0] + worldToCamera[9] * x[1] +
          worldToCamera[10] * x[2] + worldToCamera[11];
      }
      valid[static_cast<size_t>(p)] = 1;
    }
  });
  vtkIdType validCount = 0;
  for (unsigned char v : valid)
  {
    validCount += v;
  }
  this->NumberOfValidPixels += validCount;

  // Footprints: from the camera, or the medians of the neighbour distances.
  auto distance = [&P](vtkIdType a, vtkIdType b) {
    return std::sqrt(vtkMath::Distance2BetweenPoints(P.data() + 3 * a, P.data() + 3 * b));
  };
  double hx = 0.0, hy = 0.0;
  if (!hasCamera)
  {
    std::vector<double> along[2];
    for (vtkIdType j = 0; j < ny; ++j)
    {
      for (vtkIdType i = 0; i < nx; ++i)
      {
        const vtkIdType p = j * nx + i;
        if (!valid[static_cast<size_t>(p)])
        {
          continue;
        }
        if (i + 1 < nx && valid[static_cast<size_t>(p + 1)])
        {
          along[0].push_back(distance(p, p + 1));
        }
        if (j + 1 < ny && valid[static_cast<size_t>(p + nx)])
        {
          along[1].push_back(distance(p, p + nx));
        }
      }
    }
    hx = Median(along[0]);
    hy = Median(along[1]);
    hx = hx > 0.0 ? hx : hy;
    hy = hy > 0.0 ? hy : hx;
  }
  const double k = this->DepthDiscontinuity;
  auto edgeBreaks = [&](vtkIdType a, vtkIdType b) {
    const double du = static_cast<double>(std::llabs(static_cast<long long>(a % nx - b % nx)));
    const double dv = static_cast<double>(std::llabs(static_cast<long long>(a / nx - b / nx)));
    double footprint;
    if (hasCamera)
    {
      const double z = std::min(depth[static_cast<size_t>(a)], depth[static_cast<size_t>(b)]);
      footprint = z * std::sqrt((du / K[0]) * (du / K[0]) + (dv / K[1]) * (dv / K[1]));
    }
    else
    {
      footprint = std::sqrt((du * hx) * (du * hx) + (dv * hy) * (dv * hy));
    }
    return !(footprint > 0.0) || !(distance(a, b) <= k * footprint);
  };
  double centre[3] = { 0.0, 0.0, 0.0 };
  if (hasCamera)
  {
    centre[0] = M[3];
    centre[1] = M[7];
    centre[2] = M[11];
  }

  // Triangles: two per full quad (shorter diagonal), one per quad with three points.
  std::vector<vtkIdType> triangles;
  vtkIdType broken = 0;
  auto add = [&](vtkIdType a, vtkIdType b, vtkIdType c) {
    if (edgeBreaks(a, b) || edgeBreaks(b, c) || edgeBreaks(c, a))
    {
      ++broken;
      return;
    }
    if (hasCamera)
    {
      const double* pa = P.data() + 3 * a;
      double u[3], w[3], normal[3], toCamera[3];
      for (int r = 0; r < 3; ++r)
      {
        u[r] = P[static_cast<size_t>(3 * b + r)] - pa[r];
        w[r] = P[static_cast<size_t>(3 * c + r)] - pa[r];
        toCamera[r] = centre[r] -
          (pa[r] + P[static_cast<size_t>(3 * b + r)] + P[static_cast<size_t>(3 * c + r)]) / 3.0;
      }
      vtkMath::Cross(u, w, normal);
      if (vtkMath::Dot(normal, toCamera) < 0.0)
      {
        std::swap(b, c);
      }
    }
    triangles.push_back(a);
    triangles.push_back(b);
    triangles.push_back(c);
  };
  for (vtkIdType j = 0; j + 1 < ny; ++j)
  {
    for (vtkIdType i = 0; i + 1 < nx; ++i)
    {
      const vtkIdType a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      const bool va = valid[static_cast<size_t>(a)] != 0, vb = valid[static_cast<size_t>(b)] != 0;
      const bool vc = valid[static_cast<size_t>(c)] != 0, vd = valid[static_cast<size_t>(d)] != 0;
      const int count = int(va) + int(vb) + int(vc) + int(vd);
      if (count == 4)
      {
        if (distance(a, d) <= distance(b, c))
        {
          add(a, b, d);
          add(a, d, c);
        }
        else
        {
          add(a, b, c);
          add(b, d, c);
        }
      }
      else if (count == 3)
      {
        if (!va)
        {
          add(b, d, c);
        }
        else if (!vb)
        {
          add(a, d, c);
        }
        else if (!vc)
        {
          add(a, b, d);
        }
        else
        {
          add(a, b, c);
        }
      }
    }
  }
  this->NumberOfBrokenTriangles += broken;

  // The mesh: only the pixels the triangles use, with the image's point arrays.
  std::vector<vtkIdType> pointOf(static_cast<size_t>(n), -1);
  obuffer::BulkVector<vtkIdType> pixels;
  for (vtkIdType& t : triangles)
  {
    vtkIdType& id = pointOf[static_cast<size_t>(t)];
    if (id < 0)
    {
      id = static_cast<vtkIdType>(pixels.size());
      pixels.push_back(t);
    }
    t = id;
  }
  const vtkIdType np = static_cast<vtkIdType>(pixels.size());
  vtkNew<vtkPoints> meshPoints;
  meshPoints->SetDataTypeToDouble();
  meshPoints->SetNumberOfPoints(np);
  for (vtkIdType q = 0; q < np; ++q)
  {
    meshPoints->SetPoint(q, P.data() + 3 * pixels[static_cast<size_t>(q)]);
  }
  vtkNew<vtkCellArray> polys;
  const vtkIdType nt = static_cast<vtkIdType>(triangles.size() / 3);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    polys->InsertNextCell(3, triangles.data() + 3 * t);
  }
  mesh->SetPoints(meshPoints);
  mesh->SetPolys(polys);
  vtkPointData* meshData = mesh->GetPointData();
  for (int a = 0; a < pd->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = pd->GetAbstractArray(a);
    if (!array || !array->GetName() || array->GetNumberOfTuples() < n ||
      (points && array == points) || (mask && array == mask))
    {
      continue;
    }
    vtkSmartPointer<vtkAbstractArray> gathered = Gather(array, pixels);
    meshData->AddArray(gathered);
    for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
    {
      if (pd->GetAbstractAttribute(t) == array)
      {
        meshData->SetActiveAttribute(array->GetName(), t);
      }
    }
  }
  return true;
}

bool vtkImageDataToOBuffer::ConvertDepthImages(vtkInformationVector* inputs, vtkOBuffer* output)
{
  const int count = inputs->GetNumberOfInformationObjects();
  std::vector<vtkSmartPointer<vtkPolyData>> parts;
  for (int k = 0; k < count; ++k)
  {
    auto part = vtkSmartPointer<vtkPolyData>::New();
    if (!this->BuildDepthMesh(vtkImageData::GetData(inputs, k), k, part))
    {
      return false;
    }
    if (count > 1)
    {
      vtkNew<vtkIntArray> sourceId;
      sourceId->SetName("SourceId");
      sourceId->SetNumberOfTuples(part->GetNumberOfPoints());
      sourceId->FillValue(k);
      part->GetPointData()->AddArray(sourceId);
    }
    parts.push_back(part);
    this->UpdateProgress(0.3 * (k + 1) / count);
  }
  if (count == 1)
  {
    this->DepthMesh = parts[0];
  }
  else
  {
    vtkNew<vtkAppendPolyData> append;
    append->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
    for (auto& part : parts)
    {
      append->AddInputData(part);
    }
    append->Update();
    this->DepthMesh = append->GetOutput();
  }
  this->NumberOfTriangles = this->DepthMesh->GetNumberOfPolys();
  if (this->NumberOfTriangles == 0)
  {
    vtkErrorMacro("The depth image" << (count > 1 ? "s give" : " gives") << " no triangle: "
                  << this->NumberOfValidPixels << " pixels have a point, and "
                  << this->NumberOfBrokenTriangles << " triangles broke at depth "
                  << "discontinuities (DepthDiscontinuity " << this->DepthDiscontinuity << ").");
    return false;
  }

  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputData(this->DepthMesh);
  convert->SetResolution(this->Resolution > 0 ? this->Resolution : 256);
  convert->SetSpacing(this->Spacing);
  convert->SetBounds(this->Bounds);
  convert->SetBitsPerAxis(this->BitsPerAxis);
  convert->SetMode(this->Mode);
  convert->SetMaximumError(this->MaximumError);
  convert->SetMaximumLevel(this->MaximumLevel);
  vtkNew<Forwarder> forward;
  forward->Progress = [this](double p) { this->UpdateProgress(0.3 + 0.69 * p); };
  convert->AddObserver(vtkCommand::ErrorEvent, forward);
  convert->AddObserver(vtkCommand::WarningEvent, forward);
  convert->AddObserver(vtkCommand::ProgressEvent, forward);
  convert->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, forward);
  convert->Update();
  for (const std::string& w : forward->Warnings)
  {
    vtkWarningMacro("Mesh conversion: " << MessageOf(w));
  }
  if (!forward->Errors.empty())
  {
    vtkErrorMacro("Cannot convert the depth mesh: " << MessageOf(forward->Errors.front()));
    return false;
  }
  output->ShallowCopy(convert->GetOutput());
  return true;
}

void vtkImageDataToOBuffer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* types[] = { "Automatic", "Volume", "DepthImage" };
  os << indent << "InputType: " << types[this->InputType] << "\n";
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "ArrayComponent: " << this->ArrayComponent << "\n";
  os << indent << "ScalarRange: (" << this->ScalarRange[0] << ", " << this->ScalarRange[1]
     << ")\n";
  os << indent << "OpacityFunction: " << this->OpacityFunction << "\n";
  os << indent << "DepthDiscontinuity: " << this->DepthDiscontinuity << "\n";
  os << indent << "CameraIntrinsics: (" << this->CameraIntrinsics[0] << ", "
     << this->CameraIntrinsics[1] << ", " << this->CameraIntrinsics[2] << ", "
     << this->CameraIntrinsics[3] << ")\n";
  os << indent << "CameraToWorld:";
  for (double v : this->CameraToWorld)
  {
    os << " " << v;
  }
  os << "\n";
  os << indent << "PointsArrayName: " << (this->PointsArrayName ? this->PointsArrayName : "")
     << "\n";
  os << indent << "ValidArrayName: " << (this->ValidArrayName ? this->ValidArrayName : "") << "\n";
  os << indent << "NumberOfVoxels: " << this->NumberOfVoxels << "\n";
  os << indent << "NumberOfKeptSamples: " << this->NumberOfKeptSamples << "\n";
  os << indent << "NumberOfNonFiniteValues: " << this->NumberOfNonFiniteValues << "\n";
  os << indent << "NumberOfDroppedVoxels: " << this->NumberOfDroppedVoxels << "\n";
  os << indent << "NumberOfValidPixels: " << this->NumberOfValidPixels << "\n";
  os << indent << "NumberOfTriangles: " << this->NumberOfTriangles << "\n";
  os << indent << "NumberOfBrokenTriangles: " << this->NumberOfBrokenTriangles << "\n";
}
