// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferBuilder.h"

#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkIdTypeArray.h"
#include "vtkOBuffer.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSMPTools.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"

#include <algorithm>
#include <cmath>
#include <string>

vtkStandardNewMacro(vtkOBufferBuilder);

namespace
{
struct KeyedSample
{
  std::uint64_t Key;
  vtkIdType Id;
  bool operator<(const KeyedSample& o) const
  {
    return this->Key < o.Key || (this->Key == o.Key && this->Id < o.Id);
  }
};
} // namespace

vtkOBufferBuilder::vtkOBufferBuilder()
  : Grid(new obuffer::Grid)
  , SampleData(vtkSmartPointer<vtkPointData>::New())
{
}

vtkOBufferBuilder::~vtkOBufferBuilder()
{
  delete this->Grid;
  this->SetPriorityArrayName(nullptr);
}

void vtkOBufferBuilder::Reset()
{
  std::vector<std::uint64_t>().swap(this->Keys);
  std::vector<std::uint16_t>().swap(this->Quantized);
  std::vector<float>().swap(this->FloatOffsets);
  this->SampleData = vtkSmartPointer<vtkPointData>::New();
}

bool vtkOBufferBuilder::SetGrid(const obuffer::Grid& grid)
{
  this->Reset();
  if (const char* bad = grid.Validate(); *bad)
  {
    vtkErrorMacro("Invalid base grid: " << bad);
    this->HasGrid = false;
    return false;
  }
  *this->Grid = grid;
  this->HasGrid = true;
  this->Modified();
  return true;
}

bool vtkOBufferBuilder::SetGrid(const double origin[3], const double spacing[3],
  const int dimensions[3], int dimension, int bitsPerAxis)
{
  obuffer::Grid grid;
  for (int a = 0; a < 3; ++a)
  {
    grid.Origin[a] = origin[a];
    grid.Spacing[a] = spacing[a];
    grid.Dimensions[a] = dimensions[a];
  }
  grid.Dimension = dimension;
  grid.BitsPerAxis = bitsPerAxis;
  return this->SetGrid(grid);
}

vtkPointData* vtkOBufferBuilder::GetSampleData()
{
  return this->SampleData;
}

void vtkOBufferBuilder::SetNumberOfSamples(vtkIdType n)
{
  const int d = this->Grid->Dimension;
  this->Keys.assign(static_cast<size_t>(n), obuffer::InvalidKey);
  if (this->Grid->BitsPerAxis > 0)
  {
    this->Quantized.assign(static_cast<size_t>(n) * d, 0);
  }
  else
  {
    this->FloatOffsets.assign(static_cast<size_t>(n) * d, 0.0f);
  }
}

bool vtkOBufferBuilder::SetSample(vtkIdType id, const std::int64_t ijk[3], const double offset[3])
{
  const obuffer::Grid& g = *this->Grid;
  for (int a = 0; a < g.Dimension; ++a)
  {
    if (ijk[a] < 0 || ijk[a] >= g.Dimensions[a] || !(std::fabs(offset[a]) <= 0.5))
    {
      this->Keys[id] = obuffer::InvalidKey;
      return false;
    }
  }
  this->Keys[id] = g.SortKey(ijk);
  const size_t base = static_cast<size_t>(id) * g.Dimension;
  for (int a = 0; a < g.Dimension; ++a)
  {
    if (g.BitsPerAxis > 0)
    {
      this->Quantized[base + a] =
        static_cast<std::uint16_t>(obuffer::QuantizeOffset(offset[a], g.BitsPerAxis));
    }
    else
    {
      this->FloatOffsets[base + a] = obuffer::ClampFloatOffset(offset[a]);
    }
  }
  return true;
}

bool vtkOBufferBuilder::SetSample(vtkIdType id, const double x[3])
{
  std::int64_t ijk[3];
  double offset[3];
  if (!this->Grid->Locate(x, ijk, offset))
  {
    this->Keys[id] = obuffer::InvalidKey;
    return false;
  }
  return this->SetSample(id, ijk, offset);
}

vtkIdType vtkOBufferBuilder::InsertNextSample(const double x[3])
{
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before inserting samples.");
    return -1;
  }
  std::int64_t ijk[3];
  double offset[3];
  if (!this->Grid->Locate(x, ijk, offset))
  {
    return -1;
  }
  const vtkIdType id = this->GetNumberOfSamples();
  this->SetNumberOfSamplesKeeping(id + 1);
  this->SetSample(id, ijk, offset);
  return id;
}

vtkIdType vtkOBufferBuilder::InsertNextSample(const int ijk[3], const double offset[3])
{
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before inserting samples.");
    return -1;
  }
  const std::int64_t p[3] = { ijk[0], ijk[1], ijk[2] };
  const vtkIdType id = this->GetNumberOfSamples();
  this->SetNumberOfSamplesKeeping(id + 1);
  if (!this->SetSample(id, p, offset))
  {
    this->SetNumberOfSamplesKeeping(id);
    return -1;
  }
  return id;
}

void vtkOBufferBuilder::SetNumberOfSamplesKeeping(vtkIdType n)
{
  const int d = this->Grid->Dimension;
  this->Keys.resize(static_cast<size_t>(n), obuffer::InvalidKey);
  if (this->Grid->BitsPerAxis > 0)
  {
    this->Quantized.resize(static_cast<size_t>(n) * d, 0);
  }
  else
  {
    this->FloatOffsets.resize(static_cast<size_t>(n) * d, 0.0f);
  }
}

void vtkOBufferBuilder::DeleteSample(vtkIdType id)
{
  if (id >= 0 && id < this->GetNumberOfSamples())
  {
    this->Keys[id] = obuffer::InvalidKey;
  }
}

bool vtkOBufferBuilder::Finalize(vtkOBuffer* output)
{
  if (!output)
  {
    vtkErrorMacro("No output O-buffer.");
    return false;
  }
  output->Initialize();
  if (!this->HasGrid)
  {
    vtkErrorMacro("SetGrid must come before Finalize.");
    return false;
  }
  const obuffer::Grid& g = *this->Grid;
  const int d = g.Dimension;
  const vtkIdType n = this->GetNumberOfSamples();
  vtkPointData* inPD = this->SampleData;
  for (int i = 0; i < inPD->GetNumberOfArrays(); ++i)
  {
    if (inPD->GetAbstractArray(i)->GetNumberOfTuples() != n)
    {
      vtkErrorMacro("Sample attribute '" << (inPD->GetArrayName(i) ? inPD->GetArrayName(i) : "")
                                         << "' has " << inPD->GetAbstractArray(i)->GetNumberOfTuples()
                                         << " tuples for " << n << " samples.");
      return false;
    }
  }
  vtkDataArray* priority = nullptr;
  if (this->CellRule == KEEP_HIGHEST_PRIORITY)
  {
    priority = this->PriorityArrayName ? inPD->GetArray(this->PriorityArrayName) : nullptr;
    if (!priority)
    {
      vtkErrorMacro("CellRule KEEP_HIGHEST_PRIORITY needs the sample array PriorityArrayName.");
      return false;
    }
  }

  // Sort (key, id): ids are unique, so the order is total and the same on any thread count.
  std::vector<KeyedSample> sorted;
  sorted.reserve(static_cast<size_t>(n));
  for (vtkIdType i = 0; i < n; ++i)
  {
    if (this->Keys[i] != obuffer::InvalidKey)
    {
      sorted.push_back({ this->Keys[i], i });
    }
  }
  vtkSMPTools::Sort(sorted.begin(), sorted.end());

  auto distance2 = [&](vtkIdType id) {
    double r2 = 0.0;
    for (int a = 0; a < d; ++a)
    {
      const double o = g.BitsPerAxis > 0
        ? obuffer::DequantizeOffset(this->Quantized[static_cast<size_t>(id) * d + a], g.BitsPerAxis)
        : this->FloatOffsets[static_cast<size_t>(id) * d + a];
      r2 += o * o;
    }
    return r2;
  };

  // The samples kept, in render order.
  std::vector<size_t> kept;
  kept.reserve(sorted.size());
  if (this->CellRule == KEEP_ALL)
  {
    for (size_t s = 0; s < sorted.size(); ++s)
    {
      kept.push_back(s);
    }
  }
  else
  {
    for (size_t s = 0; s < sorted.size();)
    {
      size_t best = s;
      size_t e = s + 1;
      for (; e < sorted.size() && sorted[e].Key == sorted[s].Key; ++e)
      {
        const vtkIdType a = sorted[e].Id;
        const vtkIdType b = sorted[best].Id;
        if (priority)
        {
          const double pa = priority->GetComponent(a, 0);
          const double pb = priority->GetComponent(b, 0);
          if (pa != pb)
          {
            if (pa > pb)
            {
              best = e;
            }
            continue;
          }
        }
        if (distance2(a) < distance2(b))
        {
          best = e; // equal distance keeps the earlier, lower id
        }
      }
      kept.push_back(best);
      s = e;
    }
  }
  const vtkIdType m = static_cast<vtkIdType>(kept.size());

  // Encoded arrays of the render form.
  vtkNew<vtkUnsignedShortArray> local;
  local->SetNumberOfTuples(m);
  vtkNew<vtkTypeInt64Array> brickKeys;
  vtkNew<vtkIdTypeArray> brickStarts;
  vtkSmartPointer<vtkDataArray> offsets;
  if (g.BitsPerAxis == 0)
  {
    offsets = vtkSmartPointer<vtkFloatArray>::New();
  }
  else if (g.BitsPerAxis <= 8)
  {
    offsets = vtkSmartPointer<vtkUnsignedCharArray>::New();
  }
  else
  {
    offsets = vtkSmartPointer<vtkUnsignedShortArray>::New();
  }
  offsets->SetNumberOfComponents(d);
  offsets->SetNumberOfTuples(m);
  vtkNew<vtkIdList> ids;
  ids->SetNumberOfIds(m);

  std::uint64_t lastBrick = obuffer::InvalidKey;
  for (vtkIdType j = 0; j < m; ++j)
  {
    const KeyedSample& ks = sorted[kept[j]];
    const std::uint64_t brick = ks.Key >> obuffer::LocalIndexBits;
    if (brick != lastBrick)
    {
      brickKeys->InsertNextValue(static_cast<std::int64_t>(brick));
      brickStarts->InsertNextValue(j);
      lastBrick = brick;
    }
    local->SetValue(j, static_cast<unsigned short>(ks.Key & obuffer::LocalIndexMask));
    ids->SetId(j, ks.Id);
  }
  brickStarts->InsertNextValue(m);

  void* raw = offsets->GetVoidPointer(0);
  vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType j = begin; j < end; ++j)
    {
      const size_t src = static_cast<size_t>(ids->GetId(j)) * d;
      for (int a = 0; a < d; ++a)
      {
        const size_t dst = static_cast<size_t>(j) * d + a;
        if (g.BitsPerAxis == 0)
        {
          static_cast<float*>(raw)[dst] = this->FloatOffsets[src + a];
        }
        else if (g.BitsPerAxis <= 8)
        {
          static_cast<unsigned char*>(raw)[dst] =
            static_cast<unsigned char>(this->Quantized[src + a]);
        }
        else
        {
          static_cast<unsigned short*>(raw)[dst] = this->Quantized[src + a];
        }
      }
    }
  });

  // Attributes, reordered with the samples; active attributes keep their roles.
  vtkPointData* outPD = output->GetPointData();
  for (int i = 0; i < inPD->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* in = inPD->GetAbstractArray(i);
    vtkSmartPointer<vtkAbstractArray> out = vtk::TakeSmartPointer(in->NewInstance());
    out->SetName(in->GetName());
    out->SetNumberOfComponents(in->GetNumberOfComponents());
    out->SetNumberOfTuples(m);
    in->GetTuples(ids, out);
    outPD->AddArray(out);
  }
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* active = inPD->GetAbstractAttribute(t);
    if (active && active->GetName())
    {
      outPD->SetActiveAttribute(active->GetName(), t);
    }
  }

  std::string why;
  if (!output->SetStructure(g, offsets, local, brickKeys, brickStarts, &why))
  {
    vtkErrorMacro("Internal error, the render form is inconsistent: " << why);
    return false;
  }
  this->Reset();
  return true;
}

void vtkOBufferBuilder::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "HasGrid: " << this->HasGrid << "\n";
  os << indent << "NumberOfSamples: " << this->GetNumberOfSamples() << "\n";
  os << indent << "CellRule: " << this->CellRule << "\n";
  os << indent << "PriorityArrayName: "
     << (this->PriorityArrayName ? this->PriorityArrayName : "(none)") << "\n";
}
