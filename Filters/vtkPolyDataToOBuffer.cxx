// SPDX-License-Identifier: BSD-3-Clause
#include "vtkPolyDataToOBuffer.h"

#include "OBufferGrid.h"
#include "OBufferMeshSampler.h"
#include "vtkArrayDispatch.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFloatArray.h"
#include "vtkMath.h"
#include "vtkDataArrayRange.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"

#include <algorithm>
#include <atomic>
#include <cmath>

vtkStandardNewMacro(vtkPolyDataToOBuffer);

namespace
{
/// Runs body(points, begin, end) on parallel chunks of the points, `points` being the tuple
/// range of their array's own type: float and double points are read without a virtual call
/// per point (vtkArrayDispatch), others through vtkDataArray.
template <typename Body>
void ForPointChunks(vtkPoints* points, const Body& body)
{
  auto worker = [&](auto* array) {
    const auto range = vtk::DataArrayTupleRange<3>(array);
    vtkSMPTools::For(0, static_cast<vtkIdType>(range.size()),
      [&](vtkIdType begin, vtkIdType end) { body(range, begin, end); });
  };
  if (!vtkArrayDispatch::DispatchByValueType<vtkArrayDispatch::Reals>::Execute(
        points->GetData(), worker))
  {
    worker(points->GetData());
  }
}

/// Runs body(source, target) with the tuple ranges of two arrays of one value type (`target`
/// made by source->NewInstance()): of their own type for the arrays vtkArrayDispatch knows,
/// so that the samples' attributes are read and written without two virtual calls per value
/// (copying M1's cell array to 0.9 M samples took 9 ms that way); through vtkDataArray for
/// others.
template <typename Body>
void WithTypedRanges(vtkDataArray* source, vtkDataArray* target, const Body& body)
{
  auto worker = [&](auto* typedSource, auto* typedTarget) {
    body(vtk::DataArrayTupleRange(typedSource), vtk::DataArrayTupleRange(typedTarget));
  };
  if (!vtkArrayDispatch::Dispatch2SameValueType::Execute(source, target, worker))
  {
    body(vtk::DataArrayTupleRange(source), vtk::DataArrayTupleRange(target));
  }
}

/// Whether every cell of the array has three points (its connectivity is a triangle list):
/// checked on the offsets, since sizes that only add up to three a cell (a quad and a
/// two-point polygon) are no triangle list.
bool IsTriangleList(vtkCellArray* cells)
{
  const vtkIdType n = cells->GetNumberOfCells();
  if (cells->GetNumberOfConnectivityIds() != 3 * n)
  {
    return false;
  }
  std::atomic<bool> triangles(true);
  cells->Visit([&](auto& state) {
    const auto* offsets = state.GetOffsets()->GetPointer(0);
    vtkSMPTools::For(0, n, [&](vtkIdType begin, vtkIdType end) {
      bool ok = true;
      for (vtkIdType c = begin; c < end && ok; ++c)
      {
        ok = offsets[c + 1] - offsets[c] == 3;
      }
      if (!ok)
      {
        triangles = false;
      }
    });
  });
  return triangles;
}

/// Index of the first point with a non-finite coordinate, or -1.
vtkIdType FirstNonFinitePoint(vtkPoints* points)
{
  const vtkIdType n = points->GetNumberOfPoints();
  std::atomic<vtkIdType> first(n);
  ForPointChunks(points, [&](const auto& range, vtkIdType begin, vtkIdType end) {
    for (vtkIdType i = begin; i < end && i < first.load(std::memory_order_relaxed); ++i)
    {
      const auto x = range[i];
      if (!std::isfinite(static_cast<double>(x[0])) || !std::isfinite(static_cast<double>(x[1])) ||
        !std::isfinite(static_cast<double>(x[2])))
      {
        vtkIdType seen = first.load();
        while (i < seen && !first.compare_exchange_weak(seen, i))
        {
        }
        return;
      }
    }
  });
  return first.load() == n ? -1 : first.load();
}
} // namespace

vtkPolyDataToOBuffer::vtkPolyDataToOBuffer() = default;
vtkPolyDataToOBuffer::~vtkPolyDataToOBuffer() = default;

int vtkPolyDataToOBuffer::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0]);
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  this->NumberOfDroppedPoints = 0;
  if (!input || !output)
  {
    vtkErrorMacro("Missing input or output.");
    return 0;
  }
  vtkPoints* points = input->GetPoints();
  const vtkIdType n = points ? points->GetNumberOfPoints() : 0;
  if (n == 0)
  {
    vtkErrorMacro("The input has no points: there is nothing to convert.");
    return 0;
  }
  const bool surface = input->GetNumberOfPolys() > 0 || input->GetNumberOfStrips() > 0;
  if (this->Mode == ADAPTIVE && !surface)
  {
    vtkErrorMacro("Adaptive mode refines cells against a surface; a point cloud has none. "
                  "Use uniform or nonuniform mode.");
    return 0;
  }
  const vtkIdType bad = FirstNonFinitePoint(points);
  if (bad >= 0)
  {
    vtkErrorMacro("Input point " << bad << " has a NaN or infinite coordinate.");
    return 0;
  }
  obuffer::Grid grid;
  if (!this->FitBaseGrid(points, grid))
  {
    return 0;
  }
  this->UpdateProgress(0.1);
  const bool ok = surface ? this->ConvertSurface(input, grid, output)
                          : this->ConvertPoints(input, grid, output);
  if (!ok)
  {
    output->Initialize();
    return 0;
  }
  this->UpdateProgress(1.0);
  return 1;
}

bool vtkPolyDataToOBuffer::FitBaseGrid(vtkPoints* points, obuffer::Grid& grid)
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
  double bounds[6];
  if (explicitBounds)
  {
    std::copy(this->Bounds, this->Bounds + 6, bounds);
  }
  else
  {
    points->GetBounds(bounds);
  }
  if (const char* why = obuffer::FitGrid(bounds, this->Resolution,
        spacingUnset ? nullptr : this->Spacing, 3, this->BitsPerAxis, grid);
      *why)
  {
    vtkErrorMacro("Cannot fit a base grid to " << (explicitBounds ? "Bounds" : "the input")
                                               << ": " << why << ".");
    return false;
  }
  return true;
}

bool vtkPolyDataToOBuffer::ConvertPoints(
  vtkPolyData* input, const obuffer::Grid& grid, vtkOBuffer* output)
{
  vtkPoints* points = input->GetPoints();
  const vtkIdType n = points->GetNumberOfPoints();
  vtkNew<vtkOBufferBuilder> builder;
  builder->SetGrid(grid);
  builder->SetCellRule(
    this->Mode == UNIFORM ? vtkOBufferBuilder::KEEP_NEAREST : vtkOBufferBuilder::KEEP_ALL);
  builder->SetNumberOfSamples(n);
  std::atomic<vtkIdType> dropped(0);
  ForPointChunks(points, [&](const auto& range, vtkIdType begin, vtkIdType end) {
    vtkIdType out = 0;
    for (vtkIdType i = begin; i < end; ++i)
    {
      const auto p = range[i];
      const double x[3] = { static_cast<double>(p[0]), static_cast<double>(p[1]),
        static_cast<double>(p[2]) };
      out += builder->SetSample(i, x) ? 0 : 1;
    }
    dropped += out;
  });
  this->NumberOfDroppedPoints = dropped.load();
  if (this->NumberOfDroppedPoints > 0)
  {
    vtkWarningMacro(<< this->NumberOfDroppedPoints << " of " << n
                    << " points lie outside the base grid and were dropped.");
  }
  this->UpdateProgress(0.5);
  builder->GetSampleData()->ShallowCopy(input->GetPointData());
  if (!builder->Finalize(output))
  {
    vtkErrorMacro("Could not build the O-buffer.");
    return false;
  }
  return true;
}

bool vtkPolyDataToOBuffer::ConvertSurface(
  vtkPolyData* input, const obuffer::Grid& grid, vtkOBuffer* output)
{
  // Triangles on the fly: polygons as fans (quads split on the shorter diagonal), strips with
  // alternating winding. Each triangle remembers its cell, for cell-data attributes. The
  // arrays get their exact sizes first: grown by push_back, their blocks of every size in
  // between would be taken from the bulk cache and leave later requests fresh pages.
  vtkPoints* points = input->GetPoints();
  vtkCellArray* polys = input->GetPolys();
  vtkCellArray* strips = input->GetStrips();
  const vtkIdType np = points->GetNumberOfPoints();
  const vtkIdType numberOfVerts = input->GetNumberOfVerts() + input->GetNumberOfLines();
  const vtkIdType numberOfPolys = polys->GetNumberOfCells();
  obuffer::BulkVector<std::int64_t> triangles;
  obuffer::BulkVector<vtkIdType> sourceCell;
  bool badId = false;
  if (strips->GetNumberOfCells() == 0 && IsTriangleList(polys))
  {
    // Only triangles: the connectivity array is the triangle list, copied by the threads.
    triangles.resize(static_cast<size_t>(3 * numberOfPolys));
    sourceCell.resize(static_cast<size_t>(numberOfPolys));
    std::atomic<bool> bads(false);
    polys->Visit([&](auto& state) {
      const auto* connectivity = state.GetConnectivity()->GetPointer(0);
      vtkSMPTools::For(0, numberOfPolys, [&](vtkIdType begin, vtkIdType end) {
        bool bad = false;
        for (vtkIdType c = begin; c < end; ++c)
        {
          for (int k = 0; k < 3; ++k)
          {
            const std::int64_t id = connectivity[3 * c + k];
            triangles[static_cast<size_t>(3 * c + k)] = id;
            bad = bad || id < 0 || id >= np;
          }
          sourceCell[static_cast<size_t>(c)] = numberOfVerts + c;
        }
        if (bad)
        {
          bads = true;
        }
      });
    });
    badId = bads;
  }
  else
  {
    vtkIdType count = 0;
    vtkIdType npts;
    const vtkIdType* pts;
    for (vtkCellArray* cells : { polys, strips })
    {
      for (cells->InitTraversal(); cells->GetNextCell(npts, pts);)
      {
        count += std::max<vtkIdType>(0, npts - 2);
      }
    }
    triangles.reserve(static_cast<size_t>(3 * count));
    sourceCell.reserve(static_cast<size_t>(count));
    vtkIdType cellId = numberOfVerts;
    auto add = [&](vtkIdType a, vtkIdType b, vtkIdType c, vtkIdType cell) {
      triangles.push_back(a);
      triangles.push_back(b);
      triangles.push_back(c);
      sourceCell.push_back(cell);
      badId = badId || std::min({ a, b, c }) < 0 || std::max({ a, b, c }) >= np;
    };
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++cellId)
    {
      if (npts == 4 && std::max({ pts[0], pts[1], pts[2], pts[3] }) < np &&
        std::min({ pts[0], pts[1], pts[2], pts[3] }) >= 0)
      {
        double p[4][3];
        for (int k = 0; k < 4; ++k)
        {
          points->GetPoint(pts[k], p[k]);
        }
        if (vtkMath::Distance2BetweenPoints(p[0], p[2]) <=
          vtkMath::Distance2BetweenPoints(p[1], p[3]))
        {
          add(pts[0], pts[1], pts[2], cellId);
          add(pts[0], pts[2], pts[3], cellId);
        }
        else
        {
          add(pts[0], pts[1], pts[3], cellId);
          add(pts[1], pts[2], pts[3], cellId);
        }
        continue;
      }
      for (vtkIdType k = 1; k + 1 < npts; ++k)
      {
        add(pts[0], pts[k], pts[k + 1], cellId);
      }
    }
    for (strips->InitTraversal(); strips->GetNextCell(npts, pts); ++cellId)
    {
      for (vtkIdType k = 0; k + 2 < npts; ++k)
      {
        if (k % 2 == 0)
        {
          add(pts[k], pts[k + 1], pts[k + 2], cellId);
        }
        else
        {
          add(pts[k + 1], pts[k], pts[k + 2], cellId);
        }
      }
    }
  }
  if (badId)
  {
    vtkErrorMacro("A cell refers to a point id outside [0, " << np << ").");
    return false;
  }
  obuffer::BulkVector<double> xyz(static_cast<size_t>(3 * np));
  vtkSMPTools::For(0, np, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType i = begin; i < end; ++i)
    {
      points->GetPoint(i, xyz.data() + 3 * i);
    }
  });

  obuffer::MeshSamplerInput mesh;
  mesh.Points = xyz.data();
  mesh.NumberOfPoints = np;
  mesh.Triangles = triangles.data();
  mesh.NumberOfTriangles = static_cast<std::int64_t>(sourceCell.size());
  obuffer::MeshSamplerOptions options;
  options.BaseGrid = grid;
  options.Mode = this->Mode;
  options.MaximumError = this->MaximumError;
  options.MaximumLevel = this->MaximumLevel;
  obuffer::MeshSampleVector samples;
  const std::string why = obuffer::SampleMesh(mesh, options, samples, nullptr,
    [](void* self, double value) {
      static_cast<vtkPolyDataToOBuffer*>(self)->UpdateProgress(0.1 + 0.8 * value);
    },
    this);
  if (!why.empty())
  {
    vtkErrorMacro("Cannot convert the surface: " << why << ".");
    return false;
  }
  if (samples.empty())
  {
    vtkErrorMacro("The surface has no area inside the base grid: every triangle is degenerate "
                  "or outside the grid.");
    return false;
  }

  const vtkIdType m = static_cast<vtkIdType>(samples.size());
  vtkNew<vtkOBufferBuilder> builder;
  builder->SetGrid(grid);
  builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL);
  if (this->Mode == ADAPTIVE && grid.BitsPerAxis > 0)
  {
    builder->SetMaximumLevel(this->MaximumLevel);
  }
  builder->SetNumberOfSamples(m);
  vtkNew<vtkFloatArray> normals;
  normals->SetName("Normals");
  normals->SetNumberOfComponents(3);
  obuffer::AllocateBulkTuples(normals.GetPointer(), m);
  // The splat error is what the refining modes bound; a uniform O-buffer does not carry it.
  vtkSmartPointer<vtkFloatArray> errors;
  if (this->Mode != UNIFORM)
  {
    errors = vtkSmartPointer<vtkFloatArray>::New();
    errors->SetName("SplatError");
    obuffer::AllocateBulkTuples(errors.Get(), m);
  }
  vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType i = begin; i < end; ++i)
    {
      const obuffer::MeshSample& s = samples[static_cast<size_t>(i)];
      const std::int64_t ijk[3] = { s.GridPoint[0], s.GridPoint[1], s.GridPoint[2] };
      const double offset[3] = { s.Offset[0], s.Offset[1], s.Offset[2] };
      builder->SetSample(i, ijk, offset, builder->GetMaximumLevel() > 0 ? s.Level : 0);
      normals->SetTypedTuple(i, s.Normal);
      if (errors)
      {
        errors->SetValue(i, s.Error);
      }
    }
  });
  vtkPointData* sampleData = builder->GetSampleData();
  sampleData->AddArray(normals);
  sampleData->SetActiveNormals("Normals");
  if (errors)
  {
    sampleData->AddArray(errors);
  }
  this->InterpolateAttributes(input, samples.data(), static_cast<vtkIdType>(samples.size()),
    triangles.data(), sourceCell.data(), sampleData);
  this->UpdateProgress(0.95);
  if (!builder->Finalize(output))
  {
    vtkErrorMacro("Could not build the O-buffer.");
    return false;
  }
  return true;
}

void vtkPolyDataToOBuffer::InterpolateAttributes(vtkPolyData* input,
  const obuffer::MeshSample* samples, vtkIdType numberOfSamples, const std::int64_t* triangles,
  const vtkIdType* sourceCell, vtkPointData* sampleData)
{
  const vtkIdType m = numberOfSamples;
  vtkPointData* pd = input->GetPointData();
  vtkDataArray* inputNormals = pd->GetNormals();
  // Point arrays: barycentric interpolation on the sample's triangle (integers rounded).
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    vtkDataArray* in = pd->GetArray(i);
    if (!in || in == inputNormals || !in->GetName() || sampleData->HasArray(in->GetName()))
    {
      continue; // the samples' normals come from the triangles themselves
    }
    vtkSmartPointer<vtkDataArray> out = vtk::TakeSmartPointer(in->NewInstance());
    out->SetName(in->GetName());
    const int nc = in->GetNumberOfComponents();
    out->SetNumberOfComponents(nc);
    out->SetNumberOfTuples(m);
    const bool integral = in->GetDataType() != VTK_FLOAT && in->GetDataType() != VTK_DOUBLE;
    WithTypedRanges(in, out, [&](const auto& source, auto target) {
      using Value = typename decltype(target)::ComponentType;
      vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
        for (vtkIdType s = begin; s < end; ++s)
        {
          const obuffer::MeshSample& sample = samples[static_cast<size_t>(s)];
          const std::int64_t* tri = triangles + 3 * sample.Triangle;
          const auto a = source[tri[0]], b = source[tri[1]], c = source[tri[2]];
          auto value = target[s];
          for (int k = 0; k < nc; ++k)
          {
            const double v = static_cast<double>(sample.Weights[0]) * static_cast<double>(a[k]) +
              static_cast<double>(sample.Weights[1]) * static_cast<double>(b[k]) +
              static_cast<double>(sample.Weights[2]) * static_cast<double>(c[k]);
            value[k] = static_cast<Value>(integral ? std::round(v) : v);
          }
        }
      });
    });
    sampleData->AddArray(out);
    for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
    {
      if (pd->GetAbstractAttribute(t) == in && t != vtkDataSetAttributes::NORMALS)
      {
        sampleData->SetActiveAttribute(in->GetName(), t);
      }
    }
  }
  // Cell arrays: the value of the cell the sample's triangle came from.
  vtkCellData* cd = input->GetCellData();
  for (int i = 0; i < cd->GetNumberOfArrays(); ++i)
  {
    vtkDataArray* in = cd->GetArray(i);
    if (!in || !in->GetName() || sampleData->HasArray(in->GetName()) ||
      in->GetNumberOfTuples() < input->GetNumberOfCells())
    {
      continue;
    }
    vtkSmartPointer<vtkDataArray> out = vtk::TakeSmartPointer(in->NewInstance());
    out->SetName(in->GetName());
    out->SetNumberOfComponents(in->GetNumberOfComponents());
    out->SetNumberOfTuples(m);
    WithTypedRanges(in, out, [&](const auto& source, auto target) {
      vtkSMPTools::For(0, m, [&](vtkIdType begin, vtkIdType end) {
        for (vtkIdType s = begin; s < end; ++s)
        {
          const std::int64_t triangle = samples[static_cast<size_t>(s)].Triangle;
          target[s] = source[sourceCell[static_cast<size_t>(triangle)]];
        }
      });
    });
    sampleData->AddArray(out);
  }
}

void vtkPolyDataToOBuffer::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Resolution: " << this->Resolution << "\n";
  os << indent << "NumberOfDroppedPoints: " << this->NumberOfDroppedPoints << "\n";
}
