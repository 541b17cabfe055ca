// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBuffer.h"

#include "OBufferGrid.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkOBufferPositionArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <sstream>

vtkStandardNewMacro(vtkOBuffer);

bool vtkOBuffer::IsStructurePointArrayName(const char* name)
{
  return name &&
    (!strcmp(name, OffsetsArrayName()) || !strcmp(name, LocalIndexArrayName()) ||
      !strcmp(name, LevelsArrayName()));
}

bool vtkOBuffer::IsStructureFieldArrayName(const char* name)
{
  return name &&
    (!strcmp(name, OriginArrayName()) || !strcmp(name, SpacingArrayName()) ||
      !strcmp(name, DimensionsArrayName()) || !strcmp(name, BitsPerAxisArrayName()) ||
      !strcmp(name, BrickKeysArrayName()) || !strcmp(name, BrickStartsArrayName()));
}

namespace
{
bool Fail(std::string* why, const std::string& message)
{
  if (why)
  {
    *why = message;
  }
  return false;
}

/// Everything that must hold for the arrays of `data` to be an O-buffer. Fills `grid`.
bool CheckStructure(vtkPolyData* data, obuffer::Grid& grid, std::string* why)
{
  if (!data)
  {
    return Fail(why, "no data");
  }
  vtkFieldData* fd = data->GetFieldData();
  vtkPointData* pd = data->GetPointData();
  auto* origin = vtkDoubleArray::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::OriginArrayName()));
  auto* spacing =
    vtkDoubleArray::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::SpacingArrayName()));
  auto* dims =
    vtkTypeInt64Array::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::DimensionsArrayName()));
  auto* bits = vtkIntArray::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::BitsPerAxisArrayName()));
  auto* keys =
    vtkTypeInt64Array::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::BrickKeysArrayName()));
  auto* starts =
    vtkIdTypeArray::SafeDownCast(fd->GetAbstractArray(vtkOBuffer::BrickStartsArrayName()));
  auto* offsets = vtkDataArray::SafeDownCast(pd->GetAbstractArray(vtkOBuffer::OffsetsArrayName()));
  auto* local =
    vtkUnsignedShortArray::SafeDownCast(pd->GetAbstractArray(vtkOBuffer::LocalIndexArrayName()));
  vtkAbstractArray* levelsArray = pd->GetAbstractArray(vtkOBuffer::LevelsArrayName());
  auto* levels = vtkUnsignedCharArray::SafeDownCast(levelsArray);
  if (levelsArray && !levels)
  {
    return Fail(why, "OBufferLevels must be a vtkUnsignedCharArray");
  }
  if (!origin || !spacing || !dims || !bits || !keys || !starts || !offsets || !local)
  {
    return Fail(why, "the O-buffer arrays (OBufferOrigin, OBufferSpacing, OBufferDimensions, "
                     "OBufferBitsPerAxis, OBufferBrickKeys, OBufferBrickStarts, OBufferOffsets, "
                     "OBufferLocalIndex) are missing or of the wrong type");
  }
  if (origin->GetNumberOfValues() != 3 || spacing->GetNumberOfValues() != 3 ||
    dims->GetNumberOfValues() != 3 || bits->GetNumberOfValues() != 1)
  {
    return Fail(why, "the grid arrays have the wrong number of values");
  }
  for (int a = 0; a < 3; ++a)
  {
    grid.Origin[a] = origin->GetValue(a);
    grid.Spacing[a] = spacing->GetValue(a);
    grid.Dimensions[a] = dims->GetValue(a);
  }
  grid.BitsPerAxis = bits->GetValue(0);
  grid.Dimension = offsets->GetNumberOfComponents();
  if (const char* bad = grid.Validate(); *bad)
  {
    return Fail(why, std::string("invalid base grid: ") + bad);
  }
  const vtkIdType n = local->GetNumberOfTuples();
  // Adaptive O-buffers: levels in 0..8, and the offsets' type holds b + L bits for every level.
  int storageBits = grid.BitsPerAxis;
  if (levels)
  {
    if (levels->GetNumberOfComponents() != 1 || levels->GetNumberOfTuples() != n)
    {
      return Fail(why, "OBufferLevels does not have one value per sample");
    }
    const unsigned char* l = levels->GetPointer(0);
    for (vtkIdType i = 0; i < n; ++i)
    {
      if (l[i] > obuffer::MaximumLevel)
      {
        return Fail(why, "a sample's level exceeds 8");
      }
      storageBits = std::max(storageBits, obuffer::SampleBits(grid.BitsPerAxis, l[i]));
    }
  }
  const bool typeOk = grid.BitsPerAxis == 0 ? offsets->GetDataType() == VTK_FLOAT
    : storageBits <= 8
    ? (offsets->GetDataType() == VTK_UNSIGNED_CHAR ||
        (levels && offsets->GetDataType() == VTK_UNSIGNED_SHORT))
    : offsets->GetDataType() == VTK_UNSIGNED_SHORT;
  if (!typeOk)
  {
    return Fail(why, "OBufferOffsets has the wrong type for the bits per axis");
  }
  if (offsets->GetNumberOfTuples() != n || local->GetNumberOfComponents() != 1 ||
    (data->GetPoints() && data->GetNumberOfPoints() != n))
  {
    return Fail(why, "the sample arrays and the points disagree on the number of samples");
  }
  const vtkIdType nb = keys->GetNumberOfTuples();
  if (keys->GetNumberOfComponents() != 1 || starts->GetNumberOfComponents() != 1 ||
    starts->GetNumberOfTuples() != nb + 1)
  {
    return Fail(why, "the brick table is inconsistent");
  }
  const vtkTypeInt64* k = keys->GetPointer(0);
  const vtkIdType* s = starts->GetPointer(0);
  if (s[0] != 0 || s[nb] != n)
  {
    return Fail(why, "the brick table does not cover the samples");
  }
  const std::int64_t numberOfBricks = grid.NumberOfBricks();
  const unsigned short* l = local->GetPointer(0);
  const std::int64_t m = grid.BrickEdge() - 1;
  const int shift = grid.BrickShift();
  for (vtkIdType b = 0; b < nb; ++b)
  {
    if (k[b] < 0 || k[b] >= numberOfBricks || (b > 0 && k[b] <= k[b - 1]) || s[b + 1] <= s[b])
    {
      return Fail(why, "the brick table is not sorted, repeats a brick, or has an empty one");
    }
  }
  // The starts now rise from 0 to n: every brick's samples are in range. The samples are
  // checked in parallel (an O-buffer is adopted by every filter and mapper it passes through);
  // where one fails, a serial pass finds the first failure for the message.
  auto inParallel = [](vtkIdType count, const auto& problem) -> const char* {
    std::atomic<bool> bad(false);
    vtkSMPTools::For(0, count, [&](vtkIdType b0, vtkIdType b1) {
      for (vtkIdType b = b0; b < b1 && !bad.load(std::memory_order_relaxed); ++b)
      {
        if (problem(b))
        {
          bad = true;
        }
      }
    });
    for (vtkIdType b = 0; bad && b < count; ++b)
    {
      if (const char* p = problem(b))
      {
        return p;
      }
    }
    return nullptr;
  };
  const char* problem = inParallel(nb, [&](vtkIdType b) -> const char* {
    std::int64_t corner[3];
    grid.GridPoint(k[b], 0, corner);
    for (vtkIdType i = s[b]; i < s[b + 1]; ++i)
    {
      if (l[i] > obuffer::LocalIndexMask || (i > s[b] && l[i] < l[i - 1]))
      {
        return "OBufferLocalIndex is out of range or not sorted inside a brick";
      }
      const std::int64_t li[3] = { l[i] & m, (l[i] >> shift) & m, l[i] >> (2 * shift) };
      if ((grid.Dimension == 2 && li[2] != 0))
      {
        return "OBufferLocalIndex is out of range for a 2D grid";
      }
      for (int a = 0; a < grid.Dimension; ++a)
      {
        if (corner[a] + li[a] >= grid.Dimensions[a])
        {
          return "a sample lies outside the base grid";
        }
      }
    }
    return nullptr;
  });
  if (problem)
  {
    return Fail(why, problem);
  }
  // Offsets, by blocks of samples, read through their type.
  constexpr vtkIdType Block = 65536;
  const vtkIdType blocks = (n + Block - 1) / Block;
  const int dimension = grid.Dimension;
  if (grid.BitsPerAxis > 0)
  {
    const unsigned char* lv = levels ? levels->GetPointer(0) : nullptr;
    auto check = [&](const auto* o, std::uint32_t largest) -> const char* {
      if (!lv && largest <= (1u << grid.BitsPerAxis) - 1)
      {
        return nullptr; // the type cannot hold a larger offset
      }
      return inParallel(blocks, [&](vtkIdType block) -> const char* {
        for (vtkIdType i = block * Block; i < std::min(n, (block + 1) * Block); ++i)
        {
          const std::uint32_t top = (1u << obuffer::SampleBits(grid.BitsPerAxis, lv ? lv[i] : 0)) - 1;
          for (int a = 0; a < dimension; ++a)
          {
            if (o[dimension * i + a] > top)
            {
              return "a quantized offset exceeds the bits per axis";
            }
          }
        }
        return nullptr;
      });
    };
    problem = offsets->GetDataType() == VTK_UNSIGNED_CHAR
      ? check(static_cast<vtkUnsignedCharArray*>(offsets)->GetPointer(0), 255u)
      : check(static_cast<vtkUnsignedShortArray*>(offsets)->GetPointer(0), 65535u);
  }
  else
  {
    const float* o = static_cast<vtkFloatArray*>(offsets)->GetPointer(0);
    problem = inParallel(blocks, [&](vtkIdType block) -> const char* {
      for (vtkIdType v = dimension * block * Block; v < dimension * std::min(n, (block + 1) * Block);
           ++v)
      {
        if (!(o[v] >= -0.5f && o[v] <= 0.5f))
        {
          return "a float offset is outside [-1/2, 1/2] or not finite";
        }
      }
      return nullptr;
    });
  }
  if (problem)
  {
    return Fail(why, problem);
  }
  return true;
}

void SetFieldArray(vtkFieldData* fd, vtkAbstractArray* array) { fd->AddArray(array); }
} // namespace

vtkOBuffer::vtkOBuffer()
{
  this->ClearGrid();
}

vtkOBuffer::~vtkOBuffer() = default;

void vtkOBuffer::ClearGrid()
{
  for (int a = 0; a < 3; ++a)
  {
    this->Origin[a] = 0.0;
    this->Spacing[a] = 1.0;
    this->Dimensions[a] = 0;
  }
  this->BitsPerAxis = 0;
  this->Dimension = 3;
}

void vtkOBuffer::Initialize()
{
  this->Superclass::Initialize();
  this->ClearGrid();
}

bool vtkOBuffer::HasOBufferStructure(vtkPolyData* data, std::string* why)
{
  obuffer::Grid grid;
  return CheckStructure(data, grid, why);
}

bool vtkOBuffer::UpdateFromArrays(std::string* why)
{
  obuffer::Grid grid;
  if (!CheckStructure(this, grid, why))
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    this->Origin[a] = grid.Origin[a];
    this->Spacing[a] = grid.Spacing[a];
    this->Dimensions[a] = static_cast<int>(grid.Dimensions[a]);
  }
  this->BitsPerAxis = grid.BitsPerAxis;
  this->Dimension = grid.Dimension;

  // Decode from the arrays unless the points already do exactly that.
  auto* current =
    this->Points ? vtkOBufferPositionArray::SafeDownCast(this->Points->GetData()) : nullptr;
  if (!current || !current->IsDecoding() ||
    current->GetNumberOfTuples() != this->GetNumberOfPoints())
  {
    vtkNew<vtkOBufferPositionArray> positions;
    positions->SetName("Points");
    positions->SetEncoding(grid, this->GetOffsetsArray(), this->GetLocalIndexArray(),
      this->GetBrickKeysArray(), this->GetBrickStartsArray(), this->GetLevelsArray());
    vtkNew<vtkPoints> points;
    points->SetData(positions);
    this->SetPoints(points);
  }
  return true;
}

bool vtkOBuffer::SetStructure(const obuffer::Grid& grid, vtkDataArray* offsets,
  vtkUnsignedShortArray* localIndex, vtkTypeInt64Array* brickKeys, vtkIdTypeArray* brickStarts,
  std::string* why)
{
  if (!offsets || !localIndex || !brickKeys || !brickStarts)
  {
    return Fail(why, "missing arrays");
  }
  vtkFieldData* fd = this->GetFieldData();
  vtkNew<vtkDoubleArray> origin;
  origin->SetName(OriginArrayName());
  vtkNew<vtkDoubleArray> spacing;
  spacing->SetName(SpacingArrayName());
  vtkNew<vtkTypeInt64Array> dims;
  dims->SetName(DimensionsArrayName());
  for (int a = 0; a < 3; ++a)
  {
    origin->InsertNextValue(grid.Origin[a]);
    spacing->InsertNextValue(grid.Spacing[a]);
    dims->InsertNextValue(grid.Dimensions[a]);
  }
  vtkNew<vtkIntArray> bits;
  bits->SetName(BitsPerAxisArrayName());
  bits->InsertNextValue(grid.BitsPerAxis);
  offsets->SetName(OffsetsArrayName());
  localIndex->SetName(LocalIndexArrayName());
  brickKeys->SetName(BrickKeysArrayName());
  brickStarts->SetName(BrickStartsArrayName());
  SetFieldArray(fd, origin);
  SetFieldArray(fd, spacing);
  SetFieldArray(fd, dims);
  SetFieldArray(fd, bits);
  SetFieldArray(fd, brickKeys);
  SetFieldArray(fd, brickStarts);
  this->GetPointData()->AddArray(offsets);
  this->GetPointData()->AddArray(localIndex);

  this->SetPoints(nullptr); // UpdateFromArrays decodes them from the arrays
  if (!this->UpdateFromArrays(why))
  {
    this->Initialize();
    return false;
  }
  this->Modified();
  return true;
}

bool vtkOBuffer::Adopt(vtkPolyData* data, std::string* why)
{
  if (data == this)
  {
    return this->UpdateFromArrays(why);
  }
  // Checked once, after the copy (which shares the arrays); on failure nothing is kept.
  this->vtkPolyData::ShallowCopy(data);
  if (!this->UpdateFromArrays(why))
  {
    this->Initialize();
    return false;
  }
  return true;
}

void vtkOBuffer::ShallowCopy(vtkDataObject* src)
{
  this->Superclass::ShallowCopy(src);
  if (!this->UpdateFromArrays(nullptr))
  {
    this->ClearGrid();
  }
}

void vtkOBuffer::DeepCopy(vtkDataObject* src)
{
  auto* pd = vtkPolyData::SafeDownCast(src);
  if (!pd || !HasOBufferStructure(pd, nullptr))
  {
    this->Superclass::DeepCopy(src);
    this->ClearGrid();
    return;
  }
  // vtkPointSet::DeepCopy would decode the points into 24 bytes a sample; copy everything but
  // the points, and decode from the copied arrays.
  vtkNew<vtkPolyData> withoutPoints;
  withoutPoints->ShallowCopy(pd);
  withoutPoints->SetPoints(nullptr);
  this->vtkPolyData::DeepCopy(withoutPoints);
  this->SetPoints(nullptr);
  if (!this->UpdateFromArrays(nullptr))
  {
    this->ClearGrid();
  }
}

vtkDataArray* vtkOBuffer::GetOffsetsArray()
{
  return vtkDataArray::SafeDownCast(this->GetPointData()->GetAbstractArray(OffsetsArrayName()));
}

vtkUnsignedShortArray* vtkOBuffer::GetLocalIndexArray()
{
  return vtkUnsignedShortArray::SafeDownCast(
    this->GetPointData()->GetAbstractArray(LocalIndexArrayName()));
}

vtkUnsignedCharArray* vtkOBuffer::GetLevelsArray()
{
  return vtkUnsignedCharArray::SafeDownCast(
    this->GetPointData()->GetAbstractArray(LevelsArrayName()));
}

vtkTypeInt64Array* vtkOBuffer::GetBrickKeysArray()
{
  return vtkTypeInt64Array::SafeDownCast(
    this->GetFieldData()->GetAbstractArray(BrickKeysArrayName()));
}

vtkIdTypeArray* vtkOBuffer::GetBrickStartsArray()
{
  return vtkIdTypeArray::SafeDownCast(
    this->GetFieldData()->GetAbstractArray(BrickStartsArrayName()));
}

void vtkOBuffer::GetGrid(obuffer::Grid& grid)
{
  for (int a = 0; a < 3; ++a)
  {
    grid.Origin[a] = this->Origin[a];
    grid.Spacing[a] = this->Spacing[a];
    grid.Dimensions[a] = this->Dimensions[a];
  }
  grid.BitsPerAxis = this->BitsPerAxis;
  grid.Dimension = this->Dimension;
}

vtkIdType vtkOBuffer::GetNumberOfBricks()
{
  vtkTypeInt64Array* keys = this->GetBrickKeysArray();
  return keys ? keys->GetNumberOfTuples() : 0;
}

void vtkOBuffer::GetBrickSampleRange(vtkIdType brick, vtkIdType range[2])
{
  vtkIdTypeArray* starts = this->GetBrickStartsArray();
  range[0] = starts->GetValue(brick);
  range[1] = starts->GetValue(brick + 1);
}

int vtkOBuffer::GetBrickEdge()
{
  return this->Dimension == 3 ? 16 : 64;
}

void vtkOBuffer::GetBrickGridOrigin(vtkIdType brick, int ijk[3])
{
  obuffer::Grid grid;
  this->GetGrid(grid);
  std::int64_t p[3];
  grid.GridPoint(this->GetBrickKeysArray()->GetValue(brick), 0, p);
  for (int a = 0; a < 3; ++a)
  {
    ijk[a] = static_cast<int>(p[a]);
  }
}

void vtkOBuffer::GetSampleGridPoint(vtkIdType sample, int ijk[3])
{
  obuffer::Grid grid;
  this->GetGrid(grid);
  vtkIdTypeArray* starts = this->GetBrickStartsArray();
  const vtkIdType* s = starts->GetPointer(0);
  const vtkIdType nb = starts->GetNumberOfTuples() - 1;
  const vtkIdType brick = static_cast<vtkIdType>(std::upper_bound(s, s + nb, sample) - s) - 1;
  std::int64_t p[3];
  grid.GridPoint(this->GetBrickKeysArray()->GetValue(brick),
    this->GetLocalIndexArray()->GetValue(sample), p);
  for (int a = 0; a < 3; ++a)
  {
    ijk[a] = static_cast<int>(p[a]);
  }
}

void vtkOBuffer::GetSampleOffset(vtkIdType sample, double offset[3])
{
  vtkDataArray* offsets = this->GetOffsetsArray();
  vtkUnsignedCharArray* levels = this->GetLevelsArray();
  const int bits =
    obuffer::SampleBits(this->BitsPerAxis, levels ? levels->GetValue(sample) : 0);
  for (int a = 0; a < 3; ++a)
  {
    if (a >= this->Dimension)
    {
      offset[a] = 0.0;
    }
    else if (this->BitsPerAxis == 0)
    {
      offset[a] = offsets->GetComponent(sample, a);
    }
    else
    {
      offset[a] = obuffer::DequantizeOffset(
        static_cast<std::uint32_t>(offsets->GetComponent(sample, a)), bits);
    }
  }
}

void vtkOBuffer::GetSamplePosition(vtkIdType sample, double x[3])
{
  this->GetPoints()->GetPoint(sample, x);
}

bool vtkOBuffer::FindCellSamples(const int ijk[3], vtkIdType range[2])
{
  range[0] = range[1] = 0;
  obuffer::Grid grid;
  this->GetGrid(grid);
  for (int a = 0; a < grid.Dimension; ++a)
  {
    if (ijk[a] < 0 || ijk[a] >= this->Dimensions[a])
    {
      return false;
    }
  }
  vtkTypeInt64Array* keysArray = this->GetBrickKeysArray();
  if (!keysArray)
  {
    return false;
  }
  const std::int64_t p[3] = { ijk[0], ijk[1], grid.Dimension == 3 ? ijk[2] : 0 };
  const std::uint64_t key = grid.SortKey(p);
  const std::int64_t brickKey = static_cast<std::int64_t>(key >> obuffer::LocalIndexBits);
  const auto local = static_cast<unsigned short>(key & obuffer::LocalIndexMask);
  const vtkTypeInt64* keys = keysArray->GetPointer(0);
  const vtkIdType nb = keysArray->GetNumberOfTuples();
  const vtkTypeInt64* found =
    std::lower_bound(keys, keys + nb, static_cast<vtkTypeInt64>(brickKey));
  if (found == keys + nb || *found != brickKey)
  {
    return false;
  }
  const vtkIdType* starts = this->GetBrickStartsArray()->GetPointer(0);
  const unsigned short* l = this->GetLocalIndexArray()->GetPointer(0);
  const vtkIdType b = static_cast<vtkIdType>(found - keys);
  const auto cell = std::equal_range(l + starts[b], l + starts[b + 1], local);
  range[0] = static_cast<vtkIdType>(cell.first - l);
  range[1] = static_cast<vtkIdType>(cell.second - l);
  return range[1] > range[0];
}

vtkOBuffer* vtkOBuffer::GetData(vtkInformation* info)
{
  return info ? vtkOBuffer::SafeDownCast(info->Get(DATA_OBJECT())) : nullptr;
}

vtkOBuffer* vtkOBuffer::GetData(vtkInformationVector* v, int i)
{
  return vtkOBuffer::GetData(v->GetInformationObject(i));
}

void vtkOBuffer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimension: " << this->Dimension << "\n";
  os << indent << "Origin: (" << this->Origin[0] << ", " << this->Origin[1] << ", "
     << this->Origin[2] << ")\n";
  os << indent << "Spacing: (" << this->Spacing[0] << ", " << this->Spacing[1] << ", "
     << this->Spacing[2] << ")\n";
  os << indent << "Dimensions: (" << this->Dimensions[0] << ", " << this->Dimensions[1] << ", "
     << this->Dimensions[2] << ")\n";
  os << indent << "BitsPerAxis: " << this->BitsPerAxis
     << (this->BitsPerAxis == 0 ? " (float offsets)" : "") << "\n";
  os << indent << "NumberOfSamples: " << this->GetNumberOfPoints() << "\n";
  os << indent << "NumberOfBricks: " << this->GetNumberOfBricks() << "\n";
  os << indent << "Adaptive: " << (this->IsAdaptive() ? "yes" : "no") << "\n";
}
