// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferErrorMetrics.h"

#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkGenericCell.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMath.h"
#include "vtkOBuffer.h"
#include "vtkOBufferToPolyData.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPThreadLocalObject.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkStaticCellLocator.h"
#include "vtkStaticPointLocator.h"
#include "vtkTriangleFilter.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkOBufferErrorMetrics);

namespace
{
/// Mesh samples beyond this many are refused: the coverage pass would take hours.
constexpr double MaximumMeshSamples = 1e11;
/// Largest number of subdivisions of one triangle edge (k^2 sub-triangles).
constexpr double MaximumSubdivisions = 1 << 20;
/// Work units: the sums of one block are taken in order by one thread, the block sums in
/// block order, so that the results do not depend on the number of threads.
constexpr vtkIdType SamplesPerBlock = 1024;
constexpr vtkIdType TrianglesPerBlock = 256;
/// Progress is reported (from the calling thread) between this many rounds per pass.
constexpr vtkIdType ProgressRounds = 20;

/// Sum, sum of squares, maximum and count of distances.
struct Stats
{
  double Sum = 0.0;
  double SumOfSquares = 0.0;
  double Max = 0.0;
  vtkIdType Count = 0;

  void Add(double d)
  {
    this->Sum += d;
    this->SumOfSquares += d * d;
    this->Max = std::max(this->Max, d);
    ++this->Count;
  }
  void Merge(const Stats& o)
  {
    this->Sum += o.Sum;
    this->SumOfSquares += o.SumOfSquares;
    this->Max = std::max(this->Max, o.Max);
    this->Count += o.Count;
  }
  double Mean() const { return this->Count ? this->Sum / static_cast<double>(this->Count) : 0.0; }
  double Rms() const
  {
    return this->Count ? std::sqrt(this->SumOfSquares / static_cast<double>(this->Count)) : 0.0;
  }
};

/// The reference mesh as triangles, with a copy of its coordinates for the sampling threads.
struct TriangleMesh
{
  vtkSmartPointer<vtkPolyData> Data; // triangles only, for the cell locator
  std::vector<double> Points;        // xyz of every input point
  std::vector<std::array<vtkIdType, 3>> Triangles;
  std::vector<vtkIdType> UsedPoints; // points used by a triangle, increasing

  const double* Point(vtkIdType id) const { return this->Points.data() + 3 * id; }
};

/// The polygons and strips of `input` as triangles; false, with `why`, when there are none.
bool PrepareMesh(vtkPolyData* input, TriangleMesh& mesh, std::string& why)
{
  if (!input || input->GetNumberOfPoints() == 0)
  {
    why = "the mesh (input port 1) is empty";
    return false;
  }
  if (input->GetNumberOfPolys() + input->GetNumberOfStrips() == 0)
  {
    std::ostringstream s;
    s << "the mesh (input port 1) has no polygons or triangle strips (" << input->GetNumberOfVerts()
      << " vertex and " << input->GetNumberOfLines() << " line cells): there is no surface";
    why = s.str();
    return false;
  }
  mesh.Data = vtkSmartPointer<vtkPolyData>::New();
  if (input->GetNumberOfStrips() == 0 && input->GetPolys()->IsHomogeneous() == 3)
  {
    mesh.Data->SetPoints(input->GetPoints());
    mesh.Data->SetPolys(input->GetPolys());
  }
  else
  {
    vtkNew<vtkPolyData> surface;
    surface->SetPoints(input->GetPoints());
    surface->SetPolys(input->GetPolys());
    surface->SetStrips(input->GetStrips());
    vtkNew<vtkTriangleFilter> triangulate;
    triangulate->SetInputData(surface);
    triangulate->PassVertsOff();
    triangulate->PassLinesOff();
    triangulate->Update();
    mesh.Data->SetPoints(triangulate->GetOutput()->GetPoints());
    mesh.Data->SetPolys(triangulate->GetOutput()->GetPolys());
  }
  vtkCellArray* polys = mesh.Data->GetPolys();
  if (!mesh.Data->GetPoints() || polys->GetNumberOfCells() == 0)
  {
    why = "the polygons of the mesh (input port 1) give no triangles";
    return false;
  }

  const vtkIdType numberOfPoints = mesh.Data->GetNumberOfPoints();
  mesh.Points.resize(3 * numberOfPoints);
  vtkDataArray* xyz = mesh.Data->GetPoints()->GetData();
  vtkSMPTools::For(0, numberOfPoints, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType i = begin; i < end; ++i)
    {
      xyz->GetTuple(i, mesh.Points.data() + 3 * i);
    }
  });

  mesh.Triangles.reserve(polys->GetNumberOfCells());
  std::vector<char> used(numberOfPoints, 0);
  auto it = vtk::TakeSmartPointer(polys->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    mesh.Triangles.push_back({ ids[0], ids[1], ids[2] });
    used[ids[0]] = used[ids[1]] = used[ids[2]] = 1;
  }
  bool anyArea = false;
  for (vtkIdType i = 0; i < numberOfPoints; ++i)
  {
    if (!used[i])
    {
      continue;
    }
    const double* x = mesh.Point(i);
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2]))
    {
      std::ostringstream s;
      s << "point " << i << " of the mesh (input port 1) has a NaN or infinite coordinate";
      why = s.str();
      return false;
    }
    mesh.UsedPoints.push_back(i);
  }
  for (const auto& t : mesh.Triangles)
  {
    double u[3], v[3], n[3];
    vtkMath::Subtract(mesh.Point(t[1]), mesh.Point(t[0]), u);
    vtkMath::Subtract(mesh.Point(t[2]), mesh.Point(t[0]), v);
    vtkMath::Cross(u, v, n);
    if (n[0] != 0.0 || n[1] != 0.0 || n[2] != 0.0)
    {
      anyArea = true;
      break;
    }
  }
  if (!anyArea)
  {
    why = "every triangle of the mesh (input port 1) has zero area";
    return false;
  }
  return true;
}

/// The unit of the numbers: the smallest spacing over the grid's axes (see the header).
double GridUnitOf(vtkOBuffer* ob)
{
  double unit = ob->GetSpacing()[0];
  for (int a = 1; a < ob->GetDimension(); ++a)
  {
    unit = std::min(unit, ob->GetSpacing()[a]);
  }
  return unit;
}

/// Subdivisions k of a triangle's edges (see the header), or -1 beyond MaximumSubdivisions.
vtkIdType Subdivisions(
  const double* a, const double* b, const double* c, double unit, double density)
{
  double u[3], v[3], w[3], n[3];
  vtkMath::Subtract(b, a, u);
  vtkMath::Subtract(c, a, v);
  vtkMath::Subtract(c, b, w);
  vtkMath::Cross(u, v, n);
  const double area = 0.5 * vtkMath::Norm(n) / (unit * unit);
  const double longest = std::max({ vtkMath::Norm(u), vtkMath::Norm(v), vtkMath::Norm(w) }) / unit;
  const double k = std::max({ 1.0, std::ceil(std::sqrt(density * area)),
    std::ceil(longest * std::sqrt(density) / 2.0) });
  return k <= MaximumSubdivisions ? static_cast<vtkIdType>(k) : -1;
}

vtkIdType SamplesOfTriangle(vtkIdType k)
{
  return k * k + (k % 3 == 0 ? 1 : 0);
}

/// Call f(x) for each mesh sample of triangle abc cut into k x k sub-triangles (their
/// centroids, and the triangle's centroid when it is not one of them), in a fixed order.
template <typename F>
void ForEachTriangleSample(const double* a, const double* b, const double* c, vtkIdType k, F&& f)
{
  double u[3], v[3], x[3];
  vtkMath::Subtract(b, a, u);
  vtkMath::Subtract(c, a, v);
  const double dk = static_cast<double>(k);
  auto emit = [&](double s, double t) {
    for (int i = 0; i < 3; ++i)
    {
      x[i] = a[i] + s * u[i] + t * v[i];
    }
    f(x);
  };
  for (vtkIdType i = 0; i < k; ++i)
  {
    for (vtkIdType j = 0; i + j < k; ++j)
    {
      emit((static_cast<double>(i) + 1.0 / 3.0) / dk, (static_cast<double>(j) + 1.0 / 3.0) / dk);
      if (i + j + 1 < k)
      {
        emit((static_cast<double>(i) + 2.0 / 3.0) / dk, (static_cast<double>(j) + 2.0 / 3.0) / dk);
      }
    }
  }
  if (k % 3 == 0)
  {
    emit(1.0 / 3.0, 1.0 / 3.0);
  }
}

/**
 * Run blockStats[b] = work(b) for every block b in vtkSMPTools threads, in ProgressRounds
 * rounds, reporting progress in [p0, p1] after each round from this thread. Returns the
 * sum of the blocks in block order, or false when the algorithm was aborted.
 */
template <typename F>
bool RunBlocks(vtkAlgorithm* self, vtkIdType blocks, double p0, double p1, F&& work, Stats& total)
{
  std::vector<Stats> blockStats(blocks);
  const vtkIdType rounds = std::max<vtkIdType>(1, std::min(blocks, ProgressRounds));
  for (vtkIdType r = 0; r < rounds; ++r)
  {
    const vtkIdType first = blocks * r / rounds;
    const vtkIdType last = blocks * (r + 1) / rounds;
    vtkSMPTools::For(first, last, 1, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType b = begin; b < end; ++b)
      {
        blockStats[b] = work(b);
      }
    });
    self->UpdateProgress(p0 + (p1 - p0) * static_cast<double>(r + 1) / static_cast<double>(rounds));
    if (self->GetAbortExecute())
    {
      return false;
    }
  }
  total = Stats();
  for (const Stats& s : blockStats)
  {
    total.Merge(s);
  }
  return true;
}

/// Distance of every sample to the mesh (grid units) into `distances`; their statistics.
bool SampleToMesh(vtkAlgorithm* self, vtkPoints* samples, TriangleMesh& mesh, double unit,
  vtkDoubleArray* distances, Stats& total, std::string& why)
{
  vtkNew<vtkStaticCellLocator> locator;
  locator->SetDataSet(mesh.Data);
  // Built once here, from this thread: afterwards FindClosestPoint only reads the locator and
  // the mesh (its queues and weights are local to the call; the vtkGenericCell is ours).
  locator->BuildLocator();
  const vtkIdType n = samples->GetNumberOfPoints();
  distances->SetName(vtkOBufferErrorMetrics::SampleToMeshDistanceArrayName());
  distances->SetNumberOfTuples(n);
  const double* xyz = static_cast<vtkDoubleArray*>(samples->GetData())->GetPointer(0);
  double* out = distances->GetPointer(0);
  vtkSMPThreadLocalObject<vtkGenericCell> cells;
  std::vector<char> failed((n + SamplesPerBlock - 1) / SamplesPerBlock, 0);
  auto work = [&](vtkIdType block) {
    Stats s;
    vtkGenericCell* cell = cells.Local();
    const vtkIdType end = std::min(n, (block + 1) * SamplesPerBlock);
    for (vtkIdType i = block * SamplesPerBlock; i < end; ++i)
    {
      double closest[3], dist2 = 0.0;
      vtkIdType cellId = -1;
      int subId;
      locator->FindClosestPoint(xyz + 3 * i, closest, cell, cellId, subId, dist2);
      if (cellId < 0)
      {
        failed[block] = 1;
        continue;
      }
      out[i] = std::sqrt(dist2) / unit;
      s.Add(out[i]);
    }
    return s;
  };
  if (!RunBlocks(self, static_cast<vtkIdType>(failed.size()), 0.1, 0.5, work, total))
  {
    return false;
  }
  if (std::find(failed.begin(), failed.end(), 1) != failed.end())
  {
    why = "the cell locator found no triangle for some samples";
    return false;
  }
  return true;
}

/// Distance (grid units) from the mesh samples to the nearest sample; their statistics.
bool MeshToSample(vtkAlgorithm* self, vtkPolyData* samples, const TriangleMesh& mesh, double unit,
  double density, Stats& total, std::string& why)
{
  const vtkIdType numberOfTriangles = static_cast<vtkIdType>(mesh.Triangles.size());
  std::vector<vtkIdType> k(numberOfTriangles);
  vtkSMPTools::For(0, numberOfTriangles, [&](vtkIdType begin, vtkIdType end) {
    for (vtkIdType t = begin; t < end; ++t)
    {
      const auto& tri = mesh.Triangles[t];
      k[t] =
        Subdivisions(mesh.Point(tri[0]), mesh.Point(tri[1]), mesh.Point(tri[2]), unit, density);
    }
  });
  double count = static_cast<double>(mesh.UsedPoints.size());
  for (vtkIdType t = 0; t < numberOfTriangles; ++t)
  {
    count += k[t] < 0 ? MaximumMeshSamples + 1.0 : static_cast<double>(SamplesOfTriangle(k[t]));
  }
  if (count > MaximumMeshSamples)
  {
    std::ostringstream s;
    s << "the coverage pass would need " << count << " mesh samples (at most "
      << MaximumMeshSamples << "): lower MeshSamplesPerCellArea";
    why = s.str();
    return false;
  }

  vtkNew<vtkStaticPointLocator> locator;
  locator->SetDataSet(samples);
  locator->BuildLocator(); // once, from this thread: FindClosestPoint is then thread safe
  const double* xyz =
    static_cast<vtkDoubleArray*>(samples->GetPoints()->GetData())->GetPointer(0);
  auto distance = [&](const double x[3]) {
    const vtkIdType nearest = locator->FindClosestPoint(x);
    return std::sqrt(vtkMath::Distance2BetweenPoints(x, xyz + 3 * nearest)) / unit;
  };

  // Blocks: the used points first, then the triangles.
  const vtkIdType points = static_cast<vtkIdType>(mesh.UsedPoints.size());
  const vtkIdType pointBlocks = (points + SamplesPerBlock - 1) / SamplesPerBlock;
  const vtkIdType triangleBlocks = (numberOfTriangles + TrianglesPerBlock - 1) / TrianglesPerBlock;
  auto work = [&](vtkIdType block) {
    Stats s;
    if (block < pointBlocks)
    {
      const vtkIdType end = std::min(points, (block + 1) * SamplesPerBlock);
      for (vtkIdType i = block * SamplesPerBlock; i < end; ++i)
      {
        s.Add(distance(mesh.Point(mesh.UsedPoints[i])));
      }
      return s;
    }
    const vtkIdType first = (block - pointBlocks) * TrianglesPerBlock;
    const vtkIdType end = std::min(numberOfTriangles, first + TrianglesPerBlock);
    for (vtkIdType t = first; t < end; ++t)
    {
      const auto& tri = mesh.Triangles[t];
      ForEachTriangleSample(mesh.Point(tri[0]), mesh.Point(tri[1]), mesh.Point(tri[2]), k[t],
        [&](const double x[3]) { s.Add(distance(x)); });
    }
    return s;
  };
  return RunBlocks(self, pointBlocks + triangleBlocks, 0.5, 1.0, work, total);
}

/// A field array of one tuple (mean, rms, max).
void AddSummary(vtkFieldData* fd, const char* name, const Stats& s)
{
  vtkNew<vtkDoubleArray> a;
  a->SetName(name);
  a->SetNumberOfComponents(3);
  a->SetComponentName(0, "Mean");
  a->SetComponentName(1, "RMS");
  a->SetComponentName(2, "Max");
  a->InsertNextTuple3(s.Mean(), s.Rms(), s.Max);
  fd->AddArray(a);
}
} // namespace

vtkOBufferErrorMetrics::vtkOBufferErrorMetrics()
{
  this->SetNumberOfInputPorts(2);
}

vtkOBufferErrorMetrics::~vtkOBufferErrorMetrics() = default;

void vtkOBufferErrorMetrics::SetMeshConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

void vtkOBufferErrorMetrics::SetMeshData(vtkDataObject* mesh)
{
  this->SetInputData(1, mesh);
}

int vtkOBufferErrorMetrics::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

double vtkOBufferErrorMetrics::GetHoleThreshold()
{
  return std::sqrt(3.0);
}

bool vtkOBufferErrorMetrics::GetHasHole()
{
  return this->MeshToSampleMax > GetHoleThreshold();
}

void vtkOBufferErrorMetrics::ResetResults()
{
  this->SampleToMeshMean = this->SampleToMeshRms = this->SampleToMeshMax = 0.0;
  this->MeshToSampleMean = this->MeshToSampleRms = this->MeshToSampleMax = 0.0;
  this->NumberOfMeshSamples = 0;
  this->GridUnit = 0.0;
}

int vtkOBufferErrorMetrics::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  output->Initialize();
  this->ResetResults();
  std::string why;
  vtkNew<vtkOBuffer> ob;
  if (!ob->Adopt(vtkPolyData::GetData(inputVector[0]), &why))
  {
    vtkErrorMacro("Input port 0 is not an O-buffer: " << why);
    return 0;
  }
  if (ob->GetNumberOfSamples() == 0)
  {
    vtkErrorMacro("The O-buffer (input port 0) has no samples: there is nothing to measure.");
    return 0;
  }
  TriangleMesh mesh;
  if (!PrepareMesh(vtkPolyData::GetData(inputVector[1]), mesh, why))
  {
    vtkErrorMacro("Cannot measure against the mesh: " << why << ".");
    return 0;
  }

  vtkNew<vtkOBufferToPolyData> decode; // double positions, vertex cells, per-sample arrays
  decode->SetInputData(ob);
  decode->SetOutputPointsPrecision(vtkAlgorithm::DOUBLE_PRECISION);
  decode->Update();
  vtkNew<vtkPolyData> samples;
  samples->ShallowCopy(decode->GetOutput());
  this->UpdateProgress(0.1);

  const double unit = GridUnitOf(ob);
  vtkNew<vtkDoubleArray> distances;
  Stats toMesh, toSample;
  if (!SampleToMesh(this, samples->GetPoints(), mesh, unit, distances, toMesh, why) ||
    !MeshToSample(this, samples, mesh, unit, this->MeshSamplesPerCellArea, toSample, why))
  {
    if (!why.empty())
    {
      vtkErrorMacro("Cannot measure against the mesh: " << why << ".");
    }
    return 0;
  }

  output->ShallowCopy(samples);
  output->GetPointData()->AddArray(distances);
  AddSummary(output->GetFieldData(), SampleToMeshErrorArrayName(), toMesh);
  AddSummary(output->GetFieldData(), MeshToSampleErrorArrayName(), toSample);
  this->SampleToMeshMean = toMesh.Mean();
  this->SampleToMeshRms = toMesh.Rms();
  this->SampleToMeshMax = toMesh.Max;
  this->MeshToSampleMean = toSample.Mean();
  this->MeshToSampleRms = toSample.Rms();
  this->MeshToSampleMax = toSample.Max;
  this->NumberOfMeshSamples = toSample.Count;
  this->GridUnit = unit;
  return 1;
}

void vtkOBufferErrorMetrics::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "MeshSamplesPerCellArea: " << this->MeshSamplesPerCellArea << "\n";
  os << indent << "GridUnit: " << this->GridUnit << "\n";
  os << indent << "SampleToMesh (mean, rms, max): " << this->SampleToMeshMean << ", "
     << this->SampleToMeshRms << ", " << this->SampleToMeshMax << "\n";
  os << indent << "MeshToSample (mean, rms, max): " << this->MeshToSampleMean << ", "
     << this->MeshToSampleRms << ", " << this->MeshToSampleMax << "\n";
  os << indent << "NumberOfMeshSamples: " << this->NumberOfMeshSamples << "\n";
}
