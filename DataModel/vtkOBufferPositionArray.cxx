// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferPositionArray.h"

#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkObjectFactory.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <array>

vtkStandardNewMacro(vtkOBufferPositionArray);

vtkOBufferPositionArray::vtkOBufferPositionArray()
{
  // Through SetNumberOfComponents: vtkGenericDataArray sizes its tuple buffer for the
  // pointer-returning GetTuple(id) there (found by AddressSanitizer).
  this->SetNumberOfComponents(3);
}

vtkOBufferPositionArray::~vtkOBufferPositionArray() = default;

void vtkOBufferPositionArray::SetEncoding(const obuffer::Grid& grid, vtkDataArray* offsets,
  vtkUnsignedShortArray* local, vtkTypeInt64Array* brickKeys, vtkIdTypeArray* brickStarts,
  vtkUnsignedCharArray* levels)
{
  std::lock_guard<std::mutex> lock(this->MaterializeMutex);
  this->Grid = grid;
  this->Offsets = offsets;
  this->Local = local;
  this->BrickKeys = brickKeys;
  this->BrickStarts = brickStarts;
  this->Levels = levels;
  this->LevelData = levels ? levels->GetPointer(0) : nullptr;
  this->Offsets8 = nullptr;
  this->Offsets16 = nullptr;
  this->OffsetsFloat = nullptr;
  if (auto* a8 = vtkUnsignedCharArray::SafeDownCast(offsets))
  {
    this->Offsets8 = a8->GetPointer(0);
  }
  else if (auto* a16 = vtkUnsignedShortArray::SafeDownCast(offsets))
  {
    this->Offsets16 = a16->GetPointer(0);
  }
  else if (auto* af = vtkFloatArray::SafeDownCast(offsets))
  {
    this->OffsetsFloat = af->GetPointer(0);
  }
  this->LocalData = local->GetPointer(0);
  this->BrickKeyData = brickKeys->GetPointer(0);
  this->BrickStartData = brickStarts->GetPointer(0);
  this->NumberOfBricks = brickKeys->GetNumberOfTuples();

  this->Buffer.clear();
  this->Buffer.shrink_to_fit();
  this->SetNumberOfComponents(3);
  const vtkIdType n = local->GetNumberOfTuples();
  this->Size = 3 * n;
  this->MaxId = 3 * n - 1;
  this->Materialized.store(false, std::memory_order_release);
  this->DataChanged();
  this->Modified();
}

void vtkOBufferPositionArray::DecodeTuple(vtkIdType tupleIdx, double x[3]) const
{
  // The brick holding the sample: the last brick whose first sample is <= tupleIdx.
  const vtkIdType* starts = this->BrickStartData;
  const vtkIdType brick =
    static_cast<vtkIdType>(std::upper_bound(starts, starts + this->NumberOfBricks, tupleIdx) -
      starts) -
    1;
  this->DecodeInBrick(brick, tupleIdx, x);
}

namespace
{
template <typename T>
void DecodeInto(const vtkOBufferPositionArray* array, vtkIdType bricks, const vtkIdType* starts,
  const std::vector<double>& buffer, T* out)
{
  if (!array->IsDecoding())
  {
    std::copy(buffer.begin(), buffer.end(), out);
    return;
  }
  vtkSMPTools::For(0, bricks, [&](vtkIdType b0, vtkIdType b1) {
    double x[3];
    for (vtkIdType b = b0; b < b1; ++b)
    {
      for (vtkIdType i = starts[b]; i < starts[b + 1]; ++i)
      {
        array->DecodeInBrick(b, i, x);
        out[3 * i] = static_cast<T>(x[0]);
        out[3 * i + 1] = static_cast<T>(x[1]);
        out[3 * i + 2] = static_cast<T>(x[2]);
      }
    }
  });
}
} // namespace

void vtkOBufferPositionArray::DecodeAll(double* out) const
{
  DecodeInto(this, this->NumberOfBricks, this->BrickStartData, this->Buffer, out);
}

void vtkOBufferPositionArray::DecodeAll(float* out) const
{
  DecodeInto(this, this->NumberOfBricks, this->BrickStartData, this->Buffer, out);
}

bool vtkOBufferPositionArray::ComputeScalarRange(double* ranges)
{
  if (!this->IsDecoding())
  {
    return this->Superclass::ComputeScalarRange(ranges);
  }
  const vtkIdType n = this->GetNumberOfTuples();
  if (n == 0)
  {
    return false;
  }
  vtkSMPThreadLocal<std::array<double, 6>> local(std::array<double, 6>{ VTK_DOUBLE_MAX,
    -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX });
  vtkSMPTools::For(0, this->NumberOfBricks, [&](vtkIdType b0, vtkIdType b1) {
    std::array<double, 6>& r = local.Local();
    double x[3];
    for (vtkIdType b = b0; b < b1; ++b)
    {
      for (vtkIdType i = this->BrickStartData[b]; i < this->BrickStartData[b + 1]; ++i)
      {
        this->DecodeInBrick(b, i, x);
        for (int a = 0; a < 3; ++a)
        {
          r[2 * a] = std::min(r[2 * a], x[a]);
          r[2 * a + 1] = std::max(r[2 * a + 1], x[a]);
        }
      }
    }
  });
  for (int a = 0; a < 3; ++a)
  {
    ranges[2 * a] = VTK_DOUBLE_MAX;
    ranges[2 * a + 1] = -VTK_DOUBLE_MAX;
  }
  for (const std::array<double, 6>& r : local)
  {
    for (int a = 0; a < 3; ++a)
    {
      ranges[2 * a] = std::min(ranges[2 * a], r[2 * a]);
      ranges[2 * a + 1] = std::max(ranges[2 * a + 1], r[2 * a + 1]);
    }
  }
  return true;
}

bool vtkOBufferPositionArray::ComputeFiniteScalarRange(double* ranges)
{
  return this->IsDecoding() ? this->ComputeScalarRange(ranges)
                            : this->Superclass::ComputeFiniteScalarRange(ranges);
}

void vtkOBufferPositionArray::DecodeInBrick(vtkIdType brick, vtkIdType tupleIdx, double x[3]) const
{
  std::int64_t ijk[3];
  this->Grid.GridPoint(this->BrickKeyData[brick], this->LocalData[tupleIdx], ijk);
  const int d = this->Grid.Dimension;
  const int bits =
    obuffer::SampleBits(this->Grid.BitsPerAxis, this->LevelData ? this->LevelData[tupleIdx] : 0);
  double o[3] = { 0.0, 0.0, 0.0 };
  for (int a = 0; a < d; ++a)
  {
    const vtkIdType v = d * tupleIdx + a;
    if (this->Offsets8)
    {
      o[a] = obuffer::DequantizeOffset(this->Offsets8[v], bits);
    }
    else if (this->Offsets16)
    {
      o[a] = obuffer::DequantizeOffset(this->Offsets16[v], bits);
    }
    else
    {
      o[a] = this->OffsetsFloat[v];
    }
  }
  this->Grid.Position(ijk, o, x);
}

void vtkOBufferPositionArray::Materialize()
{
  std::lock_guard<std::mutex> lock(this->MaterializeMutex);
  if (this->Materialized.load(std::memory_order_acquire))
  {
    return;
  }
  const vtkIdType n = this->GetNumberOfTuples();
  std::vector<double> buffer(static_cast<size_t>(3 * n));
  this->DecodeAll(buffer.data());
  this->Buffer.swap(buffer);
  this->Offsets = nullptr;
  this->Local = nullptr;
  this->BrickKeys = nullptr;
  this->BrickStarts = nullptr;
  this->Levels = nullptr;
  this->LevelData = nullptr;
  this->Materialized.store(true, std::memory_order_release);
}

void vtkOBufferPositionArray::SetTypedTuple(vtkIdType tupleIdx, const ValueType* tuple)
{
  this->Materialize();
  std::copy(tuple, tuple + 3, this->Buffer.data() + 3 * tupleIdx);
}

void vtkOBufferPositionArray::SetTypedComponent(vtkIdType tupleIdx, int comp, ValueType value)
{
  this->Materialize();
  this->Buffer[3 * tupleIdx + comp] = value;
}

void* vtkOBufferPositionArray::GetVoidPointer(vtkIdType valueIdx)
{
  this->Materialize();
  return this->Buffer.data() + valueIdx;
}

bool vtkOBufferPositionArray::AllocateTuples(vtkIdType numTuples)
{
  this->Materialize();
  this->Buffer.assign(static_cast<size_t>(numTuples * this->NumberOfComponents), 0.0);
  return true;
}

bool vtkOBufferPositionArray::ReallocateTuples(vtkIdType numTuples)
{
  this->Materialize();
  this->Buffer.resize(static_cast<size_t>(numTuples * this->NumberOfComponents), 0.0);
  return true;
}

void vtkOBufferPositionArray::Squeeze()
{
  if (this->IsDecoding())
  {
    return;
  }
  this->Superclass::Squeeze();
}

void vtkOBufferPositionArray::Initialize()
{
  {
    std::lock_guard<std::mutex> lock(this->MaterializeMutex);
    this->Offsets = nullptr;
    this->Local = nullptr;
    this->BrickKeys = nullptr;
    this->BrickStarts = nullptr;
    this->Levels = nullptr;
    this->LevelData = nullptr;
    this->Buffer.clear();
    this->Materialized.store(true, std::memory_order_release);
  }
  this->Superclass::Initialize();
}

void vtkOBufferPositionArray::DeepCopy(vtkDataArray* other)
{
  auto* source = vtkOBufferPositionArray::SafeDownCast(other);
  if (!source || source == this || !source->IsDecoding())
  {
    this->Superclass::DeepCopy(other);
    return;
  }
  // Copy the encoding, not 24 bytes a sample of decoded doubles.
  vtkSmartPointer<vtkDataArray> offsets = vtk::TakeSmartPointer(source->Offsets->NewInstance());
  offsets->DeepCopy(source->Offsets);
  auto local = vtkSmartPointer<vtkUnsignedShortArray>::New();
  local->DeepCopy(source->Local);
  auto keys = vtkSmartPointer<vtkTypeInt64Array>::New();
  keys->DeepCopy(source->BrickKeys);
  auto starts = vtkSmartPointer<vtkIdTypeArray>::New();
  starts->DeepCopy(source->BrickStarts);
  vtkSmartPointer<vtkUnsignedCharArray> levels;
  if (source->Levels)
  {
    levels = vtkSmartPointer<vtkUnsignedCharArray>::New();
    levels->DeepCopy(source->Levels);
  }
  this->SetName(source->GetName());
  this->SetEncoding(source->Grid, offsets, local, keys, starts, levels);
}

unsigned long vtkOBufferPositionArray::GetActualMemorySize() const
{
  if (this->IsDecoding())
  {
    return 1; // the object itself; the encoded arrays are counted by their owner
  }
  return static_cast<unsigned long>(
    (this->Buffer.capacity() * sizeof(double) + 1023) / 1024);
}

void vtkOBufferPositionArray::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Decoding: " << (this->IsDecoding() ? "yes" : "no (materialized)") << "\n";
  os << indent << "Bricks: " << this->NumberOfBricks << "\n";
}
