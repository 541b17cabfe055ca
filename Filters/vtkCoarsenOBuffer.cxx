// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCoarsenOBuffer.h"

#include "vtkIdTypeArray.h"

#include "OBufferBulkAllocator.h"
#include "OBufferGeometry.h"
#include "OBufferGrid.h"
#include "OBufferRadixSort.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferPositionArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkCoarsenOBuffer);

namespace
{
using obuffer::geometry::Quadric;
using obuffer::geometry::Vec3;

/// Normals facing away from a cell's first sample's by more than this (cos, 120 degrees) are
/// another sheet, as in the mesh conversion.
constexpr double SheetCosine = -0.5;
/// Eigenvalues below this fraction of the largest leave the position at the samples' mean
/// along their direction: sample normals are interpolated, so a flat patch's quadric is only
/// nearly rank-deficient.
constexpr double QuadricRankTolerance = 1e-3;
/// Largest RMS distance (coarse cells) of a coarse sample from its samples' tangent planes.
constexpr double PlaneErrorTolerance = 0.02;

/// One input sample on its way to the coarse grid: sorting these by Group gathers the samples
/// of a coarse cell and source, in input order (the sort is stable).
struct Entry
{
  std::uint64_t Group; // coarse sort key << source bits | source - lowest source
  vtkIdType Id;
};

int BitsFor(std::uint64_t v)
{
  int bits = 0;
  for (; v; v >>= 1)
  {
    ++bits;
  }
  return bits;
}

} // namespace

vtkCoarsenOBuffer::vtkCoarsenOBuffer()
{
  this->SetSourceArrayName("SourceId");
  this->SetGradientMagnitudeArrayName("GradientMagnitude");
}

vtkCoarsenOBuffer::~vtkCoarsenOBuffer()
{
  this->SetSourceArrayName(nullptr);
  this->SetGradientMagnitudeArrayName(nullptr);
}

int vtkCoarsenOBuffer::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* inputData = vtkPolyData::GetData(inputVector[0]);
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  this->FineToCoarseMap = nullptr;
  vtkNew<vtkOBuffer> input;
  std::string why;
  if (!input->Adopt(inputData, &why))
  {
    vtkErrorMacro("The input is not an O-buffer: " << why);
    return 0;
  }
  obuffer::Grid fine;
  input->GetGrid(fine);
  obuffer::Grid coarse = fine;
  const std::int64_t factor = std::int64_t(1) << this->Levels;
  for (int a = 0; a < fine.Dimension; ++a)
  {
    coarse.Spacing[a] = fine.Spacing[a] * static_cast<double>(factor);
    // Enough points that the coarse box, [-1/2, D - 1/2] coarse cells, holds the input's,
    // [-1/2, d - 1/2] input cells: D = ceil((d - 1/2) / factor + 1/2).
    coarse.Dimensions[a] = (2 * fine.Dimensions[a] - 1 + factor + 2 * factor - 1) / (2 * factor);
  }
  if (const char* problem = coarse.Validate(); *problem)
  {
    vtkErrorMacro("The coarse grid cannot be used: " << problem << ".");
    return 0;
  }

  const vtkIdType n = input->GetNumberOfSamples();
  vtkPointData* inPD = input->GetPointData();
  vtkDataArray* source =
    this->SourceArrayName ? inPD->GetArray(this->SourceArrayName) : nullptr;
  if (source && source->GetNumberOfComponents() != 1)
  {
    vtkWarningMacro("The source array '" << this->SourceArrayName
                                         << "' has several components; every sample is one source.");
    source = nullptr;
  }
  vtkDataArray* normals = fine.Dimension == 3 ? inPD->GetNormals() : nullptr;
  if (normals && normals->GetNumberOfComponents() != 3)
  {
    normals = nullptr;
  }
  auto* positions = vtkOBufferPositionArray::SafeDownCast(input->GetPoints()->GetData());
  if (n > 0 && !positions)
  {
    vtkErrorMacro("The input's points are not O-buffer positions.");
    return 0;
  }

  // 1. Each sample's coarse grid point and source, then the samples grouped by them.
  double sourceRange[2] = { 0.0, 0.0 };
  if (source && n > 0)
  {
    source->GetRange(sourceRange, 0);
    if (!(sourceRange[1] >= sourceRange[0])) // no finite value
    {
      sourceRange[0] = sourceRange[1] = 0.0;
    }
  }
  const int keyBits =
    BitsFor(static_cast<std::uint64_t>(coarse.NumberOfBricks()) << obuffer::LocalIndexBits);
  const double sourceSpan = sourceRange[1] - sourceRange[0];
  int sourceBits = 0;
  if (source && !(sourceSpan < std::ldexp(1.0, std::min(62, 64 - keyBits))))
  {
    vtkWarningMacro("The source array '" << this->SourceArrayName << "' spans too wide a range ("
                                         << sourceRange[0] << " .. " << sourceRange[1]
                                         << "); every sample is one source.");
    source = nullptr;
  }
  else if (source)
  {
    sourceBits = BitsFor(static_cast<std::uint64_t>(std::llround(sourceSpan)));
  }
  const double lowestSource = std::round(sourceRange[0]);
  const std::uint64_t invalid = std::numeric_limits<std::uint64_t>::max();
  // Bulk memory (obuffer::BulkVector): no zeroing of what is written next, and the blocks come
  // back from the allocator's cache on the next coarsening.
  obuffer::BulkVector<Entry> entries(static_cast<size_t>(n));
  vtkSMPTools::For(0, n, [&](vtkIdType b, vtkIdType e) {
    double x[3], offset[3];
    std::int64_t ijk[3];
    for (vtkIdType i = b; i < e; ++i)
    {
      Entry& entry = entries[static_cast<size_t>(i)];
      positions->GetTypedTuple(i, x);
      std::uint64_t rank = 0;
      if (source)
      {
        const double v = source->GetComponent(i, 0);
        // (NaN, a merged sample without a source id, counts as the lowest.)
        rank = std::isfinite(v)
          ? static_cast<std::uint64_t>(
              std::max(0.0, std::min(sourceSpan, std::round(v) - lowestSource)))
          : 0;
      }
      entry.Group =
        coarse.Locate(x, ijk, offset) ? (coarse.SortKey(ijk) << sourceBits) | rank : invalid;
      entry.Id = i;
    }
  });
  this->UpdateProgress(0.25);
  // (A valid O-buffer has no sample outside its grid, so none that the coarse grid misses.)
  entries.erase(std::remove_if(entries.begin(), entries.end(),
                  [&](const Entry& e) { return e.Group == invalid; }),
    entries.end());
  {
    obuffer::BulkVector<Entry> spare(entries.size());
    const Entry* sorted = obuffer::RadixSort(entries.data(), spare.data(),
      static_cast<std::int64_t>(entries.size()), keyBits + sourceBits,
      [](const Entry& e) { return e.Group; });
    if (sorted != entries.data())
    {
      entries.swap(spare);
    }
  }
  std::vector<size_t> groupStart;
  for (size_t k = 0; k < entries.size(); ++k)
  {
    if (k == 0 || entries[k].Group != entries[k - 1].Group)
    {
      groupStart.push_back(k);
    }
  }
  groupStart.push_back(entries.size());
  const vtkIdType groups = static_cast<vtkIdType>(groupStart.size()) - 1;
  this->UpdateProgress(0.5);

  // 2. One coarse sample per group and sheet (samples facing away from the group's first).
  auto normalOf = [&](vtkIdType id) {
    Vec3 v(0.0, 0.0, 0.0);
    for (int c = 0; c < 3; ++c)
    {
      const double value = normals->GetComponent(id, c);
      v[c] = std::isfinite(value) ? value : 0.0;
    }
    return v;
  };
  // Volume samples (a finite gradient magnitude) carry their gradient as normals: they are
  // averaged, never placed on tangent planes nor split into sheets.
  vtkDataArray* gradient = this->GradientMagnitudeArrayName && *this->GradientMagnitudeArrayName
    ? inPD->GetArray(this->GradientMagnitudeArrayName)
    : nullptr;
  auto isSurface = [&](vtkIdType id) {
    return normals && !(gradient && std::isfinite(gradient->GetComponent(id, 0)));
  };
  auto sheetOf = [&](const Vec3& first, vtkIdType id) {
    return isSurface(id) && obuffer::geometry::Dot(first, normalOf(id)) < SheetCosine ? 1 : 0;
  };
  std::vector<vtkIdType> firstOut(static_cast<size_t>(groups) + 1, 0);
  vtkSMPTools::For(0, groups, [&](vtkIdType g0, vtkIdType g1) {
    for (vtkIdType g = g0; g < g1; ++g)
    {
      const size_t s = groupStart[static_cast<size_t>(g)], e = groupStart[static_cast<size_t>(g) + 1];
      int sheets = 1;
      if (isSurface(entries[s].Id))
      {
        const Vec3 first = normalOf(entries[s].Id);
        for (size_t k = s + 1; k < e && sheets == 1; ++k)
        {
          sheets += sheetOf(first, entries[k].Id);
        }
      }
      firstOut[static_cast<size_t>(g) + 1] = sheets;
    }
  });
  for (vtkIdType g = 0; g < groups; ++g)
  {
    firstOut[static_cast<size_t>(g) + 1] += firstOut[static_cast<size_t>(g)];
  }
  const vtkIdType total = firstOut.back();

  vtkNew<vtkOBufferBuilder> builder;
  if (!builder->SetGrid(coarse))
  {
    return 0;
  }
  builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL);
  builder->SetNumberOfSamples(total);
  // The attributes: every numeric point array but the structure, with its roles.
  std::vector<vtkDataArray*> inArrays, outArrays;
  vtkPointData* outPD = builder->GetSampleData();
  for (int k = 0; k < inPD->GetNumberOfArrays(); ++k)
  {
    vtkAbstractArray* a = inPD->GetAbstractArray(k);
    const char* name = a ? a->GetName() : nullptr;
    if (!name || !*name || vtkOBuffer::IsStructurePointArrayName(name))
    {
      continue;
    }
    auto* data = vtkDataArray::SafeDownCast(a);
    if (!data)
    {
      vtkWarningMacro("Point array '" << name << "' is not numeric and is not carried.");
      continue;
    }
    vtkSmartPointer<vtkDataArray> out = vtk::TakeSmartPointer(data->NewInstance());
    out->SetName(name);
    out->SetNumberOfComponents(data->GetNumberOfComponents());
    out->SetNumberOfTuples(total);
    outPD->AddArray(out);
    inArrays.push_back(data);
    outArrays.push_back(out);
  }
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* active = inPD->GetAbstractAttribute(t);
    if (active && active->GetName() && outPD->GetAbstractArray(active->GetName()))
    {
      outPD->SetActiveAttribute(active->GetName(), t);
    }
  }
  size_t components = 0;
  for (vtkDataArray* a : inArrays)
  {
    components += static_cast<size_t>(a->GetNumberOfComponents());
  }
  const double spacing[3] = { coarse.Spacing[0], coarse.Spacing[1], coarse.Spacing[2] };
  // The quadric is in world units squared; its tolerance in coarse cells of the smallest edge.
  const double minimumSpacing2 = std::pow(
    std::min({ spacing[0], spacing[1], coarse.Dimension == 3 ? spacing[2] : spacing[0] }), 2);
  // The map: each group's samples are made in key order, one after the other, and Finalize
  // sorts stably by key, so output sample firstOut[g] + sheet is the one built for them.
  vtkIdType* map = nullptr;
  if (this->GenerateFineToCoarseMap)
  {
    this->FineToCoarseMap = vtkSmartPointer<vtkIdTypeArray>::New();
    this->FineToCoarseMap->SetNumberOfValues(n);
    map = this->FineToCoarseMap->GetPointer(0);
    if (static_cast<vtkIdType>(entries.size()) != n)
    {
      std::fill(map, map + n, vtkIdType(-1)); // (none in a valid O-buffer: see above)
    }
  }
  vtkSMPTools::For(0, groups, [&](vtkIdType g0, vtkIdType g1) {
    std::vector<double> sums(components);
    double x[3], offset[3];
    std::int64_t ijk[3];
    for (vtkIdType g = g0; g < g1; ++g)
    {
      const size_t s = groupStart[static_cast<size_t>(g)], e = groupStart[static_cast<size_t>(g) + 1];
      const std::uint64_t key = entries[s].Group >> sourceBits;
      coarse.GridPoint(static_cast<std::int64_t>(key >> obuffer::LocalIndexBits),
        static_cast<std::uint32_t>(key & obuffer::LocalIndexMask), ijk);
      const bool surface = isSurface(entries[s].Id);
      const Vec3 firstNormal = surface ? normalOf(entries[s].Id) : Vec3::Zero();
      const vtkIdType sheets = firstOut[static_cast<size_t>(g) + 1] - firstOut[static_cast<size_t>(g)];
      // A member's position in coarse grid units from the group's grid point; whether it is
      // on this sheet (a group of one sheet needs no test).
      auto local = [&](vtkIdType id) {
        positions->GetTypedTuple(id, x);
        Vec3 u = Vec3::Zero();
        for (int a = 0; a < coarse.Dimension; ++a)
        {
          u[a] = coarse.GridCoordinate(a, x[a]) - static_cast<double>(ijk[a]);
        }
        return u;
      };
      for (int sheet = 0; sheet < sheets; ++sheet)
      {
        auto onSheet = [&](vtkIdType id) { return sheets == 1 || sheetOf(firstNormal, id) == sheet; };
        // Positions in coarse grid units from the group's grid point.
        Vec3 mean = Vec3::Zero();
        Quadric quadric;
        std::fill(sums.begin(), sums.end(), 0.0);
        vtkIdType count = 0;
        const vtkIdType out = firstOut[static_cast<size_t>(g)] + sheet;
        for (size_t k = s; k < e; ++k)
        {
          const vtkIdType id = entries[k].Id;
          if (!onSheet(id))
          {
            continue;
          }
          if (map)
          {
            map[id] = out;
          }
          ++count;
          const Vec3 u = local(id);
          mean += u;
          if (surface)
          {
            // The tangent plane in grid units: n . (S (y - u)) = 0, S the coarse spacing, so
            // that the quadric measures world distances on anisotropic grids too.
            const Vec3 nw = normalOf(id);
            const Vec3 ng(nw[0] * spacing[0], nw[1] * spacing[1], nw[2] * spacing[2]);
            quadric.AddPlane(ng, obuffer::geometry::Dot(ng, u), 1.0);
          }
          size_t c = 0;
          for (vtkDataArray* a : inArrays)
          {
            for (int j = 0; j < a->GetNumberOfComponents(); ++j)
            {
              sums[c++] += a->GetComponent(id, j);
            }
          }
        }
        mean = mean * (1.0 / static_cast<double>(count));
        Vec3 p = mean;
        if (surface)
        {
          quadric.Minimize(mean, QuadricRankTolerance, p);
          for (int a = 0; a < 3; ++a)
          {
            p[a] = std::isfinite(p[a]) ? std::max(-0.5, std::min(0.5, p[a])) : mean[a];
          }
          // Where the samples' planes do not meet near one point inside the cell (a fold, a
          // crease seen by few samples, the point clamped), the point can leave the surface:
          // take the sample nearest to it instead, which lies on the surface.
          const double error = quadric.Evaluate(p) / static_cast<double>(count);
          if (!(error <= PlaneErrorTolerance * PlaneErrorTolerance * minimumSpacing2))
          {
            double best = VTK_DOUBLE_MAX;
            Vec3 nearest = p;
            for (size_t k = s; k < e; ++k)
            {
              const vtkIdType id = entries[k].Id;
              if (!onSheet(id))
              {
                continue;
              }
              const Vec3 u = local(id);
              const Vec3 d = u - p;
              const double d2 = obuffer::geometry::Dot(d, d);
              if (d2 < best)
              {
                best = d2;
                nearest = u;
              }
            }
            p = nearest;
          }
        }
        for (int a = 0; a < 3; ++a)
        {
          offset[a] = a < coarse.Dimension ? std::max(-0.5, std::min(0.5, p[a])) : 0.0;
        }
        builder->SetSample(out, ijk, offset);
        size_t c = 0;
        for (size_t k = 0; k < inArrays.size(); ++k)
        {
          vtkDataArray* a = outArrays[k];
          const int nc = a->GetNumberOfComponents();
          const bool integral = a->GetDataType() != VTK_FLOAT && a->GetDataType() != VTK_DOUBLE;
          const bool unit = inArrays[k] == normals;
          double length = 0.0;
          for (int j = 0; j < nc && unit; ++j)
          {
            length += sums[c + j] * sums[c + j];
          }
          length = std::sqrt(length);
          for (int j = 0; j < nc; ++j, ++c)
          {
            // (A merge fills NaN where a source lacks the array: the mean stays NaN.)
            double v = unit ? (length > 0.0 ? sums[c] / length : sums[c])
                            : sums[c] / static_cast<double>(count);
            if (integral)
            {
              v = std::round(v);
            }
            a->SetComponent(out, j, v);
          }
        }
      }
    }
  });
  this->UpdateProgress(0.8);

  if (!builder->Finalize(output))
  {
    this->FineToCoarseMap = nullptr;
    return 0;
  }
  // Field data that describes the samples rather than the grid (source names, ...).
  vtkFieldData* inFD = inputData->GetFieldData();
  for (int k = 0; inFD && k < inFD->GetNumberOfArrays(); ++k)
  {
    vtkAbstractArray* a = inFD->GetAbstractArray(k);
    if (a && a->GetName() && !vtkOBuffer::IsStructureFieldArrayName(a->GetName()) &&
      !output->GetFieldData()->GetAbstractArray(a->GetName()))
    {
      output->GetFieldData()->AddArray(a);
    }
  }
  this->UpdateProgress(1.0);
  return 1;
}

void vtkCoarsenOBuffer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Levels: " << this->Levels << "\n";
  os << indent << "SourceArrayName: " << (this->SourceArrayName ? this->SourceArrayName : "(none)")
     << "\n";
  os << indent << "GradientMagnitudeArrayName: "
     << (this->GradientMagnitudeArrayName ? this->GradientMagnitudeArrayName : "(none)") << "\n";
  os << indent << "GenerateFineToCoarseMap: " << this->GenerateFineToCoarseMap << "\n";
}
