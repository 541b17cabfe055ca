// SPDX-License-Identifier: BSD-3-Clause
/**
 * BenchmarkMeshConversion: triangle meshes (paper §3.1) to uniform O-buffers, against
 * vtkQuadricClustering (Lindstrom's clustering, the method our vertex cells use) and OpenVDB's
 * openvdb::tools::meshToLevelSet on the same mesh, the same grid and in the same process.
 *
 * Meshes (--meshes, names as below; positions and triangles only, no attribute arrays, so that
 * no method interpolates attributes):
 * - "bunny":   Testing/Data/meshes/stanford-bunny.obj as it is (69,451 triangles);
 * - "M1":      the bunny linearly subdivided twice (vtkLinearSubdivisionFilter), 1,111,216
 *              triangles, made here;
 * - "M1x4":    the bunny subdivided three times (4,444,864 triangles), the scaling input;
 * - "igea":    Testing/Data/meshes/igea_triangles.ply (vtkPLYReader);
 * - "fandisk": Testing/Data/meshes/fandisk.obj.
 *
 * For every mesh and resolution (--resolutions: cells along the longest axis of the mesh's
 * bounds; the grid is fitted as vtkPolyDataToOBuffer fits it, obuffer::FitGrid) it measures, in
 * interleaved rounds (one untimed warm-up round, then --runs rounds; each round runs every
 * method once, starting with a different one each round, so that a change of machine load
 * falls on every method alike):
 * - ours: vtkPolyDataToOBuffer::Update() on the loaded mesh (a new filter each run), uniform
 *   mode, at each of --bits bits per axis;
 * - vtkQuadricClustering::Update() (a new filter each run): AutoAdjustNumberOfDivisions off,
 *   DivisionOrigin = the minimum corner of the mesh's bounds and DivisionSpacing = our cell
 *   size, so that its bins are exactly our cells (our cell of grid point i is
 *   [origin + (i - 1/2) h, origin + (i + 1/2) h)); VTK then derives the number of bins per
 *   axis from the bounds, and the JSON checks that they equal our grid's dimensions. Serial
 *   code (one thread). It allocates a dense array of 88-byte quadrics per bin, so a grid whose
 *   array would not fit in --memory-fraction of MemAvailable is skipped, and the JSON says so;
 * - openvdb::tools::meshToLevelSet<FloatGrid> with voxel size = our cell size, voxel centres
 *   on our grid points, half width 3; TBB's default number of threads. The float vertex and
 *   index lists it takes are made once per mesh, untimed.
 * Untimed, after the last round:
 * - ours: samples, GetActualMemorySize of the O-buffer, the size of its .obuf (vtkOBufferWriter
 *   into a string, default compression) with all its arrays and with positions only, and
 *   vtkOBufferErrorMetrics: sample -> mesh (exact point-triangle distance) and mesh -> sample
 *   (coverage) mean / RMS / max in grid units;
 * - vtkQuadricClustering: the same error measure on its output vertices: they are put, every
 *   one of them, into an O-buffer with float offsets (bits 0, KEEP_ALL) on our grid padded by
 *   one cell on every side (its vertices may leave their bin by up to half a bin diagonal),
 *   so that vtkOBufferErrorMetrics measures exactly its vertex positions (float offsets of
 *   the grid point: the decoded position is within 1e-6 grid units of the vertex);
 * - OpenVDB: active voxels and memUsage() (a level set has no samples to measure).
 * Speed ratios: the peer's time over ours (ratio of medians, median of the ratios within a
 * round, ratio of CPU-time medians).
 *
 * Then:
 * - scaling: ours on M1 and on M1x4 at --scaling-resolution (8 bits), interleaved rounds; the
 *   ratio of the times against the ratio of triangles (4);
 * - nonuniform: ours in nonuniform mode on --nonuniform-mesh at --nonuniform-resolution with
 *   MaximumError --nonuniform-error and MaximumLevel --nonuniform-level (8 bits): samples, the
 *   largest "SplatError", sample -> mesh and coverage errors in base-grid units, next to the
 *   uniform O-buffers (8 bits) at twice the resolution (its errors halved into base-grid
 *   units) and at the same resolution.
 *
 * Prints one JSON document to stdout; progress goes to stderr. Options: --data DIR,
 * --meshes M1,igea,fandisk, --resolutions 128,256,512,1024, --bits 4,5,8, --runs N,
 * --qc-resolutions LIST and --vdb-resolutions LIST (where each peer runs; "none" for none),
 * --memory-fraction F, --heap warm|cold, --threads N (vtkSMPTools; 0: its default),
 * --metric-density D (vtkOBufferErrorMetrics::MeshSamplesPerCellArea), --scaling-resolution R
 * (0: off), --nonuniform-resolution R (0: off), --nonuniform-mesh NAME, --nonuniform-error E,
 * --nonuniform-level L, --source-state TEXT (recorded as is: which sources were built),
 * --settle-seconds S (idle before each run, default 0: see SettleSeconds).
 */
#include "BenchmarkCommon.h"

#include "OBufferGrid.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkDataArray.h"
#include "vtkLinearSubdivisionFilter.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkOBuffer.h"
#include "vtkOBufferBuilder.h"
#include "vtkOBufferErrorMetrics.h"
#include "vtkOBufferWriter.h"
#include "vtkPLYReader.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkQuadricClustering.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"
#include "vtkVersion.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <malloc.h>
#include <sys/resource.h>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#ifndef OBUFFER_DATA_DIR
#define OBUFFER_DATA_DIR "Testing/Data"
#endif

namespace
{
using obench::Contains;
using obench::CpuSeconds;
using obench::Json;
using obench::Option;
using obench::ParseInts;
using obench::SplitList;
using obench::Timing;
using obench::WallSeconds;

// ---------------------------------------------------------------------------------------------
// Meshes.

struct Mesh
{
  std::string Name;
  std::string Description;
  vtkSmartPointer<vtkPolyData> Data; // points and triangles only
  double Bounds[6];
  double SetupSeconds = 0.0; // reading and subdividing, untimed by the benchmark proper
  // The same mesh in the form openvdb::tools::meshToLevelSet takes (made once, untimed).
  std::vector<openvdb::Vec3s> VdbPoints;
  std::vector<openvdb::Vec3I> VdbTriangles;
};

/// Points and triangles of a surface, nothing else (attribute arrays, vertices, lines dropped).
vtkSmartPointer<vtkPolyData> TrianglesOnly(vtkPolyData* surface)
{
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputData(surface);
  triangles->PassVertsOff();
  triangles->PassLinesOff();
  triangles->Update();
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(triangles->GetOutput()->GetPoints());
  out->SetPolys(triangles->GetOutput()->GetPolys());
  return out;
}

vtkSmartPointer<vtkPolyData> ReadObj(const std::string& file)
{
  vtkNew<vtkOBJReader> reader;
  reader->SetFileName(file.c_str());
  reader->Update();
  return TrianglesOnly(reader->GetOutput());
}

vtkSmartPointer<vtkPolyData> Subdivide(vtkPolyData* mesh, int times)
{
  vtkNew<vtkLinearSubdivisionFilter> subdivide;
  subdivide->SetInputData(mesh);
  subdivide->SetNumberOfSubdivisions(times);
  subdivide->Update();
  return TrianglesOnly(subdivide->GetOutput());
}

Mesh LoadMesh(const std::string& name, const std::string& dataDir)
{
  Mesh m;
  m.Name = name;
  const double t0 = WallSeconds();
  const std::string bunny = dataDir + "/meshes/stanford-bunny.obj";
  if (name == "bunny")
  {
    m.Data = ReadObj(bunny);
    m.Description = "stanford-bunny.obj (vtkOBJReader)";
  }
  else if (name == "M1")
  {
    m.Data = Subdivide(ReadObj(bunny), 2);
    m.Description = "stanford-bunny.obj subdivided twice by vtkLinearSubdivisionFilter";
  }
  else if (name == "M1x4")
  {
    m.Data = Subdivide(ReadObj(bunny), 3);
    m.Description = "stanford-bunny.obj subdivided three times by vtkLinearSubdivisionFilter "
                    "(4x the triangles of M1, the same surface)";
  }
  else if (name == "igea")
  {
    vtkNew<vtkPLYReader> reader;
    reader->SetFileName((dataDir + "/meshes/igea_triangles.ply").c_str());
    reader->Update();
    m.Data = TrianglesOnly(reader->GetOutput());
    m.Description = "igea_triangles.ply (vtkPLYReader)";
  }
  else if (name == "fandisk")
  {
    m.Data = ReadObj(dataDir + "/meshes/fandisk.obj");
    m.Description = "fandisk.obj (vtkOBJReader)";
  }
  else
  {
    throw std::runtime_error("unknown mesh '" + name + "' (bunny, M1, M1x4, igea, fandisk)");
  }
  if (!m.Data->GetPoints() || m.Data->GetNumberOfPolys() == 0)
  {
    throw std::runtime_error("no triangles in mesh " + name);
  }
  m.Data->GetBounds(m.Bounds); // computed once, cached for every method alike
  vtkPoints* points = m.Data->GetPoints();
  m.VdbPoints.resize(static_cast<size_t>(points->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < points->GetNumberOfPoints(); ++i)
  {
    double x[3];
    points->GetPoint(i, x);
    m.VdbPoints[static_cast<size_t>(i)] = openvdb::Vec3s(
      static_cast<float>(x[0]), static_cast<float>(x[1]), static_cast<float>(x[2]));
  }
  m.VdbTriangles.reserve(static_cast<size_t>(m.Data->GetNumberOfPolys()));
  auto it = vtk::TakeSmartPointer(m.Data->GetPolys()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* ids;
    it->GetCurrentCell(n, ids);
    m.VdbTriangles.emplace_back(static_cast<openvdb::Index32>(ids[0]),
      static_cast<openvdb::Index32>(ids[1]), static_cast<openvdb::Index32>(ids[2]));
  }
  m.SetupSeconds = WallSeconds() - t0;
  return m;
}

// ---------------------------------------------------------------------------------------------
// Measurements.

struct Errors
{
  bool Valid = false;
  double SampleToMesh[3] = { 0, 0, 0 }; // mean, RMS, max (grid units)
  double Coverage[3] = { 0, 0, 0 };     // mesh -> sample: mean, RMS, max
  long long MeshSamples = 0;
  bool HasHole = false;
  double Seconds = 0.0; // how long the measurement took (untimed by the benchmark)
};

Errors MeasureErrors(vtkPolyData* obuffer, vtkPolyData* mesh, double density)
{
  Errors e;
  const double t0 = WallSeconds();
  vtkNew<vtkOBufferErrorMetrics> metrics;
  metrics->SetInputData(obuffer);
  metrics->SetMeshData(mesh);
  metrics->SetMeshSamplesPerCellArea(density);
  metrics->Update();
  e.Valid = metrics->GetOutput()->GetNumberOfPoints() > 0;
  e.SampleToMesh[0] = metrics->GetSampleToMeshMean();
  e.SampleToMesh[1] = metrics->GetSampleToMeshRms();
  e.SampleToMesh[2] = metrics->GetSampleToMeshMax();
  e.Coverage[0] = metrics->GetMeshToSampleMean();
  e.Coverage[1] = metrics->GetMeshToSampleRms();
  e.Coverage[2] = metrics->GetMeshToSampleMax();
  e.MeshSamples = static_cast<long long>(metrics->GetNumberOfMeshSamples());
  e.HasHole = metrics->GetHasHole();
  e.Seconds = WallSeconds() - t0;
  return e;
}

void WriteErrors(Json& json, const Errors& e, double scale = 1.0)
{
  json.BeginObject("errors");
  json.Value("valid", e.Valid);
  json.BeginObject("sample_to_mesh");
  json.Value("mean", e.SampleToMesh[0] * scale);
  json.Value("rms", e.SampleToMesh[1] * scale);
  json.Value("max", e.SampleToMesh[2] * scale);
  json.EndObject();
  json.BeginObject("coverage");
  json.Value("mean", e.Coverage[0] * scale);
  json.Value("rms", e.Coverage[1] * scale);
  json.Value("max", e.Coverage[2] * scale);
  json.EndObject();
  json.Value("has_hole", e.HasHole);
  json.Value("mesh_samples", e.MeshSamples);
  json.Value("measure_seconds", e.Seconds);
  json.EndObject();
}

/// Size of a .obuf of `ob` written into a string; positionsOnly drops every attribute array.
unsigned long long ObufBytes(vtkOBuffer* ob, bool positionsOnly)
{
  vtkNew<vtkOBuffer> copy;
  copy->ShallowCopy(ob);
  if (positionsOnly)
  {
    vtkPointData* pd = copy->GetPointData();
    for (int i = pd->GetNumberOfArrays() - 1; i >= 0; --i)
    {
      const char* name = pd->GetArrayName(i);
      if (!name ||
        (std::string(name) != vtkOBuffer::OffsetsArrayName() &&
          std::string(name) != vtkOBuffer::LocalIndexArrayName()))
      {
        pd->RemoveArray(i);
      }
    }
  }
  vtkNew<vtkOBufferWriter> writer;
  writer->SetInputData(copy);
  writer->WriteToOutputStringOn();
  if (!writer->Write())
  {
    return 0;
  }
  return static_cast<unsigned long long>(writer->GetOutputString().size());
}

/// What the rest of the document (targets, nonuniform comparison) needs of a result.
struct Summary
{
  double Median = std::numeric_limits<double>::quiet_NaN();
  long long Samples = 0;
  double SplatErrorMax = std::numeric_limits<double>::quiet_NaN();
  Errors Err;
};

/// One configuration measured on one mesh and grid.
struct Method
{
  std::string Name; // "obuffer_uniform", "obuffer_nonuniform", "vtkQuadricClustering", ...
  int Bits = -1;    // ours only
  std::function<void()> Prepare;                 // untimed, before each run
  std::function<void()> Run;                     // timed
  std::function<void(Json&, Summary&)> Describe; // untimed, after the last round
  Timing Wall;
  Timing Cpu;
  Timing System;                    // the kernel's share of Cpu (page faults, mostly)
  std::vector<double> MinorFaults;  // per run
  Summary Result;
  std::string Failure; // what a run threw (std::bad_alloc, ...); the method stops there
};

/// Seconds of idle before each run (--settle-seconds, default 0): whether what a method leaves
/// behind (vtkQuadricClustering frees a 9 GB bin array) slows the next one.
double SettleSeconds = 0.0;

/// One untimed warm-up round, then `runs` rounds, each starting with a different method.
void MeasureInterleaved(std::vector<Method>& methods, int runs)
{
  const size_t count = methods.size();
  for (int round = -1; round < runs; ++round)
  {
    for (size_t k = 0; k < count; ++k)
    {
      Method& m = methods[(k + static_cast<size_t>(round + 1)) % count];
      if (!m.Failure.empty())
      {
        continue;
      }
      double wall = 0.0, cpu = 0.0, system = 0.0, faults = 0.0;
      try
      {
        if (SettleSeconds > 0.0)
        {
          std::this_thread::sleep_for(std::chrono::duration<double>(SettleSeconds));
        }
        m.Prepare();
        rusage u0, u1;
        getrusage(RUSAGE_SELF, &u0);
        const double c0 = CpuSeconds();
        const double t0 = WallSeconds();
        m.Run();
        wall = WallSeconds() - t0;
        cpu = CpuSeconds() - c0;
        getrusage(RUSAGE_SELF, &u1);
        system = static_cast<double>(u1.ru_stime.tv_sec - u0.ru_stime.tv_sec) +
          1e-6 * static_cast<double>(u1.ru_stime.tv_usec - u0.ru_stime.tv_usec);
        faults = static_cast<double>(u1.ru_minflt - u0.ru_minflt);
      }
      catch (const std::exception& e)
      {
        m.Failure = e.what();
        m.Wall.Seconds.clear();
        m.Cpu.Seconds.clear();
        m.System.Seconds.clear();
        m.MinorFaults.clear();
        std::cerr << "[mesh] " << m.Name << " failed: " << m.Failure << std::endl;
        continue;
      }
      if (round >= 0)
      {
        m.Wall.Seconds.push_back(wall);
        m.Cpu.Seconds.push_back(cpu);
        m.System.Seconds.push_back(system);
        m.MinorFaults.push_back(faults);
      }
    }
  }
  for (Method& m : methods)
  {
    m.Result.Median = m.Wall.Median();
  }
}

/// Time, then describe, every method; one JSON object each in the current array.
void MeasureAndDescribe(Json& json, std::vector<Method>& methods, int runs)
{
  MeasureInterleaved(methods, runs);
  for (Method& m : methods)
  {
    json.BeginObject();
    json.Value("method", m.Name);
    json.Value("time", m.Wall);
    json.Value("cpu_time", m.Cpu);
    json.Value("system_time", m.System);
    json.Value("minor_faults", m.MinorFaults);
    if (m.Failure.empty())
    {
      m.Describe(json, m.Result);
    }
    else
    {
      json.Value("failed", m.Failure);
    }
    json.EndObject();
  }
}

struct Settings
{
  std::string DataDir;
  int Runs = 3;
  double MetricDensity = 16.0;
  double MemoryFraction = 0.6;
};

/// vtkPolyDataToOBuffer on the mesh: uniform, or nonuniform with an error bound and a depth.
Method MakeOurs(Mesh& mesh, int resolution, int bits, int mode, double maxError, int maxLevel,
  const Settings& settings)
{
  Method m;
  m.Name = mode == vtkPolyDataToOBuffer::UNIFORM ? "obuffer_uniform" : "obuffer_nonuniform";
  m.Bits = bits;
  auto filter = std::make_shared<vtkSmartPointer<vtkPolyDataToOBuffer>>();
  vtkPolyData* input = mesh.Data;
  m.Prepare = [=]() {
    *filter = nullptr; // frees the previous output outside the timed region
    *filter = vtkSmartPointer<vtkPolyDataToOBuffer>::New();
    (*filter)->SetInputData(input);
    (*filter)->SetResolution(resolution);
    (*filter)->SetBitsPerAxis(bits);
    (*filter)->SetMode(mode);
    if (mode != vtkPolyDataToOBuffer::UNIFORM)
    {
      (*filter)->SetMaximumError(maxError);
      (*filter)->SetMaximumLevel(maxLevel);
    }
  };
  m.Run = [=]() { (*filter)->Update(); };
  const double density = settings.MetricDensity;
  m.Describe = [=](Json& json, Summary& summary) {
    vtkOBuffer* ob = vtkOBuffer::SafeDownCast((*filter)->GetOutput());
    json.Value("bits_per_axis", bits);
    json.Value("mode", mode == vtkPolyDataToOBuffer::UNIFORM ? "uniform" : "nonuniform");
    if (mode != vtkPolyDataToOBuffer::UNIFORM)
    {
      json.Value("maximum_error", maxError);
      json.Value("maximum_level", maxLevel);
    }
    if (!ob || ob->GetNumberOfSamples() == 0)
    {
      json.Value("failed", true);
      *filter = nullptr;
      return;
    }
    int dims[3];
    ob->GetDimensions(dims);
    json.Value("grid_dimensions", std::vector<int>(dims, dims + 3));
    json.Value("grid_spacing", ob->GetSpacing()[0]);
    summary.Samples = static_cast<long long>(ob->GetNumberOfSamples());
    json.Value("samples", summary.Samples);
    json.Value("bricks", static_cast<long long>(ob->GetNumberOfBricks()));
    const unsigned long long memory =
      static_cast<unsigned long long>(ob->GetActualMemorySize()) * 1024ull;
    json.Value("memory_bytes", memory);
    json.Value("obuf_bytes", ObufBytes(ob, false));
    json.Value("obuf_positions_only_bytes", ObufBytes(ob, true));
    std::vector<std::string> arrays;
    for (int i = 0; i < ob->GetPointData()->GetNumberOfArrays(); ++i)
    {
      const char* name = ob->GetPointData()->GetArrayName(i);
      arrays.push_back(name ? name : "");
    }
    json.Value("arrays", arrays);
    if (vtkDataArray* splat = ob->GetPointData()->GetArray("SplatError"))
    {
      summary.SplatErrorMax = splat->GetRange(0)[1];
      json.Value("splat_error_max", summary.SplatErrorMax);
    }
    summary.Err = MeasureErrors(ob, input, density);
    WriteErrors(json, summary.Err);
    *filter = nullptr;
  };
  return m;
}

/// The grid vtkPolyDataToOBuffer fits at this resolution.
obuffer::Grid OurGrid(const Mesh& mesh, int resolution)
{
  obuffer::Grid grid;
  if (const char* why = obuffer::FitGrid(mesh.Bounds, resolution, nullptr, 3, 8, grid); *why)
  {
    throw std::runtime_error(std::string("cannot fit the grid: ") + why);
  }
  return grid;
}

/// The layout of vtkQuadricClustering's private per-bin struct in VTK 9.1 (an id, a flag,
/// nine doubles), for the size of its dense bin array.
struct QuadricBinLayout
{
  vtkIdType VertexId;
  unsigned char Dimension;
  double Quadric[9];
};

/**
 * The bins vtkQuadricClustering derives from DivisionOrigin/DivisionSpacing (its StartAppend:
 * the bounds extended to whole bins from the origin, then the ceiling of extent / spacing).
 */
void QuadricClusteringDivisions(
  const double bounds[6], const double origin[3], double h, long long d[3])
{
  for (int a = 0; a < 3; ++a)
  {
    const double low = origin[a] + std::floor((bounds[2 * a] - origin[a]) / h) * h;
    const double n = std::ceil((bounds[2 * a + 1] - low) / h);
    d[a] = n > 0 ? static_cast<long long>(n) : 1;
  }
}

Method MakeQuadricClustering(
  Mesh& mesh, const obuffer::Grid& grid, double divisionSpacing, const Settings& settings)
{
  Method m;
  m.Name = "vtkQuadricClustering";
  auto filter = std::make_shared<vtkSmartPointer<vtkQuadricClustering>>();
  vtkPolyData* input = mesh.Data;
  const int dims[3] = { static_cast<int>(grid.Dimensions[0]),
    static_cast<int>(grid.Dimensions[1]), static_cast<int>(grid.Dimensions[2]) };
  const std::vector<double> origin = { mesh.Bounds[0], mesh.Bounds[2], mesh.Bounds[4] };
  const std::vector<double> bounds(mesh.Bounds, mesh.Bounds + 6);
  m.Prepare = [=]() {
    *filter = nullptr;
    *filter = vtkSmartPointer<vtkQuadricClustering>::New();
    vtkQuadricClustering* qc = *filter;
    qc->SetInputData(input);
    qc->AutoAdjustNumberOfDivisionsOff();
    qc->SetNumberOfDivisions(dims[0], dims[1], dims[2]);
    // Origin and spacing switch it to bins of exactly this origin and size (VTK's
    // ComputeNumberOfDivisions); the counts it derives from them are checked in Describe.
    qc->SetDivisionOrigin(origin[0], origin[1], origin[2]);
    qc->SetDivisionSpacing(divisionSpacing, divisionSpacing, divisionSpacing);
  };
  m.Run = [=]() { (*filter)->Update(); };
  const obuffer::Grid ourGrid = grid;
  const double density = settings.MetricDensity;
  m.Describe = [=](Json& json, Summary& summary) {
    vtkPolyData* out = (*filter)->GetOutput();
    long long d[3];
    QuadricClusteringDivisions(bounds.data(), origin.data(), divisionSpacing, d);
    json.Value("divisions", std::vector<long long>(d, d + 3));
    json.Value("divisions_equal_our_grid",
      d[0] == ourGrid.Dimensions[0] && d[1] == ourGrid.Dimensions[1] &&
        d[2] == ourGrid.Dimensions[2]);
    json.Value("division_origin", origin);
    json.Value("division_spacing", divisionSpacing);
    json.Value("division_spacing_minus_our_spacing", divisionSpacing - ourGrid.Spacing[0]);
    json.Value("auto_adjust_number_of_divisions",
      static_cast<bool>((*filter)->GetAutoAdjustNumberOfDivisions()));
    json.Value("bin_array_bytes",
      static_cast<double>(sizeof(QuadricBinLayout)) * static_cast<double>(d[0]) *
        static_cast<double>(d[1]) * static_cast<double>(d[2]));
    json.Value("threads", 1);
    json.Value("output_points", static_cast<long long>(out->GetNumberOfPoints()));
    json.Value("output_triangles", static_cast<long long>(out->GetNumberOfPolys()));
    json.Value(
      "memory_bytes", static_cast<unsigned long long>(out->GetActualMemorySize()) * 1024ull);
    // Every output vertex as a float-offset sample on our grid padded by one cell.
    obuffer::Grid padded = ourGrid;
    padded.BitsPerAxis = 0;
    for (int a = 0; a < 3; ++a)
    {
      padded.Origin[a] -= padded.Spacing[a];
      padded.Dimensions[a] += 2;
    }
    vtkNew<vtkOBufferBuilder> builder;
    builder->SetGrid(padded);
    builder->SetCellRule(vtkOBufferBuilder::KEEP_ALL);
    long long dropped = 0;
    double outsideOurGrid = 0.0; // largest distance (grid units) of a vertex outside our box
    vtkPoints* p = out->GetPoints();
    for (vtkIdType i = 0; p && i < p->GetNumberOfPoints(); ++i)
    {
      double x[3];
      p->GetPoint(i, x);
      dropped += builder->InsertNextSample(x) < 0 ? 1 : 0;
      double o2 = 0.0;
      for (int a = 0; a < 3; ++a)
      {
        const double u = ourGrid.GridCoordinate(a, x[a]);
        const double top = static_cast<double>(ourGrid.Dimensions[a]) - 0.5;
        const double o = u < -0.5 ? -0.5 - u : (u > top ? u - top : 0.0);
        o2 += o * o;
      }
      outsideOurGrid = std::max(outsideOurGrid, std::sqrt(o2));
    }
    vtkNew<vtkOBuffer> measured;
    builder->Finalize(measured);
    summary.Samples = static_cast<long long>(measured->GetNumberOfSamples());
    json.Value("measured_vertices", summary.Samples);
    json.Value("vertices_not_measured", dropped);
    json.Value("farthest_vertex_outside_our_grid_box", outsideOurGrid);
    json.Value("error_measure",
      "vtkOBufferErrorMetrics on an O-buffer holding every output vertex of "
      "vtkQuadricClustering as a float-offset sample (bits 0, KEEP_ALL) on our grid padded by "
      "one cell per side (same spacing, so the same grid units): its vertex positions to float "
      "precision, no O-buffer quantization");
    if (summary.Samples > 0)
    {
      summary.Err = MeasureErrors(measured, input, density);
    }
    WriteErrors(json, summary.Err);
    *filter = nullptr;
  };
  return m;
}

Method MakeOpenVdb(Mesh& mesh, const obuffer::Grid& grid)
{
  Method m;
  m.Name = "openvdb_meshToLevelSet";
  auto result = std::make_shared<openvdb::FloatGrid::Ptr>();
  const Mesh* meshPtr = &mesh;
  const double h = grid.Spacing[0];
  const openvdb::Vec3d origin(grid.Origin[0], grid.Origin[1], grid.Origin[2]);
  m.Prepare = [=]() { *result = nullptr; };
  m.Run = [=]() {
    // Voxel size = our cell, voxel (0,0,0) centred on our grid point 0.
    openvdb::math::Transform::Ptr xform = openvdb::math::Transform::createLinearTransform(h);
    xform->postTranslate(origin);
    *result = openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(
      *xform, meshPtr->VdbPoints, meshPtr->VdbTriangles, 3.0f);
  };
  m.Describe = [=](Json& json, Summary& summary) {
    json.Value("voxel_size", h);
    json.Value("half_width_voxels", 3.0);
    json.Value("threads", tbb::this_task_arena::max_concurrency());
    json.Value("input", "float vertex and triangle index lists made once per mesh, untimed");
    if (*result)
    {
      summary.Samples = static_cast<long long>((*result)->activeVoxelCount());
      json.Value("active_voxels", summary.Samples);
      json.Value("leaf_nodes", static_cast<long long>((*result)->tree().leafCount()));
      json.Value("memory_bytes", static_cast<long long>((*result)->memUsage()));
    }
    *result = nullptr;
  };
  return m;
}

/// The peer's time over ours: ratio of medians, median of the ratios within a round, and the
/// ratio of CPU-time medians. Returns the ratio of medians.
double WriteRatio(Json& json, const std::string& key, const Method& ours, const Method& peer)
{
  Timing paired;
  for (size_t r = 0; r < ours.Wall.Seconds.size() && r < peer.Wall.Seconds.size(); ++r)
  {
    paired.Seconds.push_back(peer.Wall.Seconds[r] / ours.Wall.Seconds[r]);
  }
  const double ofMedians = peer.Wall.Median() / ours.Wall.Median();
  json.BeginObject(key);
  json.Value("of_medians", ofMedians);
  json.Value("paired_median", paired.Median());
  json.Value("cpu_of_medians", peer.Cpu.Median() / ours.Cpu.Median());
  json.EndObject();
  return ofMedians;
}

using Key = std::tuple<std::string, int, int>; // mesh, resolution, bits

/// The error targets of the mesh issue (8 bits per axis), as booleans.
void WriteErrorTargets(Json& json, const Errors& e)
{
  json.BeginObject("targets");
  json.Value("sample_to_mesh_mean_le_0.01", e.Valid && e.SampleToMesh[0] <= 0.01);
  json.Value("sample_to_mesh_max_le_0.05", e.Valid && e.SampleToMesh[2] <= 0.05);
  json.Value("coverage_mean_le_0.45", e.Valid && e.Coverage[0] <= 0.45);
  json.Value("coverage_max_lt_sqrt3", e.Valid && e.Coverage[2] < std::sqrt(3.0));
  json.EndObject();
}

} // namespace

int main(int argc, char* argv[])
{
  try
  {
    Settings settings;
    settings.DataDir = Option(argc, argv, "--data", OBUFFER_DATA_DIR);
    const auto meshNames = SplitList(Option(argc, argv, "--meshes", "M1,igea,fandisk"));
    const std::string resolutionText = Option(argc, argv, "--resolutions", "128,256,512,1024");
    const auto resolutions = ParseInts(resolutionText);
    const auto bitsList = ParseInts(Option(argc, argv, "--bits", "4,5,8"));
    settings.Runs = std::max(1, std::stoi(Option(argc, argv, "--runs", "3")));
    SettleSeconds = std::max(0.0, std::stod(Option(argc, argv, "--settle-seconds", "0")));
    const auto qcResolutions = ParseInts(Option(argc, argv, "--qc-resolutions", resolutionText));
    const auto vdbResolutions = ParseInts(Option(argc, argv, "--vdb-resolutions", resolutionText));
    settings.MemoryFraction = std::stod(Option(argc, argv, "--memory-fraction", "0.6"));
    settings.MetricDensity = std::stod(Option(argc, argv, "--metric-density", "16"));
    const std::string heap = Option(argc, argv, "--heap", "warm");
    const int threads = std::stoi(Option(argc, argv, "--threads", "0"));
    const int scalingResolution = std::stoi(Option(argc, argv, "--scaling-resolution", "512"));
    const int nonuniformResolution =
      std::stoi(Option(argc, argv, "--nonuniform-resolution", "512"));
    const std::string nonuniformMesh = Option(argc, argv, "--nonuniform-mesh", "M1");
    const double nonuniformError = std::stod(Option(argc, argv, "--nonuniform-error", "0.02"));
    const int nonuniformLevel = std::stoi(Option(argc, argv, "--nonuniform-level", "3"));
    const int targetBits = 8; // the bits of the accuracy targets, the scaling and nonuniform runs
    vtkSMPTools::Initialize(threads);
    obench::SetHeapPolicy(heap);
    openvdb::initialize();

    const double startWall = WallSeconds();
    Json json;
    json.BeginObject();
    json.Value("benchmark", "mesh_conversion");
    json.Value("description",
      "triangle mesh -> uniform O-buffer (vtkPolyDataToOBuffer) vs vtkQuadricClustering and "
      "openvdb::tools::meshToLevelSet on the same mesh and grid, same process; median of runs "
      "after one warm-up round, in interleaved rounds; errors in grid units, untimed");
    json.BeginObject("environment");
    json.Value("vtk_version", vtkVersion::GetVTKVersion());
    json.Value("openvdb_version", openvdb::getLibraryVersionString());
    json.Value("smp_backend", vtkSMPTools::GetBackend() ? vtkSMPTools::GetBackend() : "");
    json.Value("smp_threads", vtkSMPTools::GetEstimatedNumberOfThreads());
    json.Value("tbb_threads", tbb::this_task_arena::max_concurrency());
    json.Value("cpu", obench::CpuModel());
    json.Value("heap_policy", heap);
    json.Value("source_state", Option(argc, argv, "--source-state", ""));
    const double touch = obench::FirstTouchSeconds(64);
    json.Value("first_touch_64MiB_s", touch);
    json.Value("first_touch_MB_per_s", touch > 0 ? 64.0 * 1.048576 / touch : 0.0);
    json.Value("mem_available_bytes_at_start", obench::MemAvailableBytes());
    json.Value("load_average_at_start", obench::LoadAverage());
#ifdef NDEBUG
    json.Value("build", "release (NDEBUG)");
#else
    json.Value("build", "debug (no NDEBUG)");
#endif
    json.EndObject();
    json.BeginObject("options");
    json.Value("meshes", meshNames);
    json.Value("resolutions", resolutions);
    json.Value("bits", bitsList);
    json.Value("runs", settings.Runs);
    json.Value("settle_seconds", SettleSeconds);
    json.Value("qc_resolutions", qcResolutions);
    json.Value("vdb_resolutions", vdbResolutions);
    json.Value("memory_fraction", settings.MemoryFraction);
    json.Value("metric_mesh_samples_per_cell_area", settings.MetricDensity);
    json.Value("scaling_resolution", scalingResolution);
    json.Value("nonuniform_resolution", nonuniformResolution);
    json.Value("nonuniform_mesh", nonuniformMesh);
    json.Value("nonuniform_maximum_error", nonuniformError);
    json.Value("nonuniform_maximum_level", nonuniformLevel);
    json.EndObject();

    std::map<std::string, std::unique_ptr<Mesh>> meshes;
    auto getMesh = [&](const std::string& name) -> Mesh& {
      auto it = meshes.find(name);
      if (it == meshes.end())
      {
        std::cerr << "[mesh] loading " << name << std::endl;
        it = meshes.emplace(name, std::make_unique<Mesh>(LoadMesh(name, settings.DataDir))).first;
      }
      return *it->second;
    };
    auto writeMeshFacts = [&](const Mesh& mesh) {
      json.Value("name", mesh.Name);
      json.Value("description", mesh.Description);
      json.Value("triangles", static_cast<long long>(mesh.Data->GetNumberOfPolys()));
      json.Value("points", static_cast<long long>(mesh.Data->GetNumberOfPoints()));
      json.Value("bounds", std::vector<double>(mesh.Bounds, mesh.Bounds + 6));
      json.Value("setup_seconds", mesh.SetupSeconds);
    };
    std::map<Key, Summary> oursByKey; // uniform results by (mesh, resolution, bits)
    // Ratio of medians (peer / ours) by (mesh, resolution, bits, peer).
    std::map<std::tuple<std::string, int, int, std::string>, double> ratioByKey;
    std::vector<std::string> skippedEverywhere;

    json.BeginArray("meshes");
    for (const std::string& name : meshNames)
    {
      Mesh& mesh = getMesh(name);
      json.BeginObject();
      writeMeshFacts(mesh);
      json.BeginArray("resolutions");
      for (int resolution : resolutions)
      {
        std::cerr << "[mesh] " << name << " at " << resolution << "^3" << std::endl;
        const obuffer::Grid grid = OurGrid(mesh, resolution);
        json.BeginObject();
        json.Value("resolution", resolution);
        json.Value(
          "grid_dimensions", std::vector<long long>(grid.Dimensions, grid.Dimensions + 3));
        json.Value("grid_spacing", grid.Spacing[0]);
        json.Value("grid_origin", std::vector<double>(grid.Origin, grid.Origin + 3));
        json.Value("load_average_before", obench::LoadAverage());

        std::vector<Method> methods;
        for (int bits : bitsList)
        {
          methods.push_back(MakeOurs(
            mesh, resolution, bits, vtkPolyDataToOBuffer::UNIFORM, 0.0, 0, settings));
        }
        const size_t ourCount = methods.size();
        std::vector<std::pair<std::string, std::string>> skipped;
        if (Contains(qcResolutions, resolution))
        {
          // DivisionSpacing = our cell, nudged up by ulps in case the division of the longest
          // extent by it rounds above our cell count (VTK takes the ceiling).
          double h = grid.Spacing[0];
          const double origin[3] = { mesh.Bounds[0], mesh.Bounds[2], mesh.Bounds[4] };
          long long d[3];
          for (int k = 0; k < 64; ++k)
          {
            QuadricClusteringDivisions(mesh.Bounds, origin, h, d);
            if (d[0] <= grid.Dimensions[0] && d[1] <= grid.Dimensions[1] &&
              d[2] <= grid.Dimensions[2])
            {
              break;
            }
            h = std::nextafter(h, std::numeric_limits<double>::infinity());
          }
          const double bins =
            static_cast<double>(d[0]) * static_cast<double>(d[1]) * static_cast<double>(d[2]);
          const double need = static_cast<double>(sizeof(QuadricBinLayout)) * bins;
          const double available = obench::MemAvailableBytes();
          if (need > settings.MemoryFraction * available)
          {
            std::ostringstream why;
            why << "memory: its dense bin array needs " << need / 1e9 << " GB ("
                << sizeof(QuadricBinLayout) << " bytes x " << bins << " bins), more than "
                << settings.MemoryFraction << " of MemAvailable (" << available / 1e9 << " GB)";
            skipped.emplace_back("vtkQuadricClustering", why.str());
          }
          else
          {
            methods.push_back(MakeQuadricClustering(mesh, grid, h, settings));
          }
        }
        else
        {
          skipped.emplace_back(
            "vtkQuadricClustering", "not requested at this resolution (--qc-resolutions)");
        }
        if (Contains(vdbResolutions, resolution))
        {
          methods.push_back(MakeOpenVdb(mesh, grid));
        }
        else
        {
          skipped.emplace_back(
            "openvdb_meshToLevelSet", "not requested at this resolution (--vdb-resolutions)");
        }
        const double t0 = WallSeconds();
        json.BeginArray("results");
        MeasureAndDescribe(json, methods, settings.Runs);
        json.EndArray();
        json.Value("measure_and_describe_seconds", WallSeconds() - t0);
        json.Value("load_average_after", obench::LoadAverage());
        json.BeginArray("skipped");
        for (const auto& s : skipped)
        {
          json.BeginObject();
          json.Value("method", s.first);
          json.Value("reason", s.second);
          json.EndObject();
          std::ostringstream where;
          where << s.first << " on " << name << " at " << resolution << ": " << s.second;
          skippedEverywhere.push_back(where.str());
        }
        json.EndArray();
        // Ours against each peer that ran: the peer's time over ours.
        json.BeginArray("speed_ratios");
        for (size_t i = 0; i < ourCount; ++i)
        {
          const Method& o = methods[i];
          oursByKey[Key(name, resolution, o.Bits)] = o.Result;
          json.BeginObject();
          json.Value("bits_per_axis", o.Bits);
          for (size_t j = ourCount; j < methods.size(); ++j)
          {
            if (!methods[j].Failure.empty() || !o.Failure.empty())
            {
              continue;
            }
            ratioByKey[std::make_tuple(name, resolution, o.Bits, methods[j].Name)] =
              WriteRatio(json, "vs_" + methods[j].Name, o, methods[j]);
          }
          json.EndObject();
        }
        json.EndArray();
        json.BeginArray("accuracy_targets");
        for (size_t i = 0; i < ourCount; ++i)
        {
          if (methods[i].Bits == targetBits)
          {
            json.BeginObject();
            json.Value("bits_per_axis", methods[i].Bits);
            WriteErrorTargets(json, methods[i].Result.Err);
            json.EndObject();
          }
        }
        json.EndArray();
        json.EndObject();
      }
      json.EndArray();
      json.EndObject();
    }
    json.EndArray();
    json.Value("skipped_peers", skippedEverywhere);

    // Speed targets at 512^3 on M1: our time at most 1/10 of OpenVDB's, 1/50 of QC's.
    json.BeginArray("speed_targets_M1_512");
    for (int bits : bitsList)
    {
      json.BeginObject();
      json.Value("bits_per_axis", bits);
      const auto vdb = ratioByKey.find(std::make_tuple("M1", 512, bits, "openvdb_meshToLevelSet"));
      const auto qc = ratioByKey.find(std::make_tuple("M1", 512, bits, "vtkQuadricClustering"));
      if (vdb != ratioByKey.end())
      {
        json.Value("openvdb_over_ours", vdb->second);
        json.Value("at_most_1_10_of_openvdb", vdb->second >= 10.0);
      }
      if (qc != ratioByKey.end())
      {
        json.Value("quadric_clustering_over_ours", qc->second);
        json.Value("at_most_1_50_of_quadric_clustering", qc->second >= 50.0);
      }
      json.EndObject();
    }
    json.EndArray();

    // Scaling: 4x the triangles of the same surface.
    if (scalingResolution > 0)
    {
      std::cerr << "[mesh] scaling at " << scalingResolution << "^3" << std::endl;
      Mesh& small = getMesh("M1");
      Mesh& large = getMesh("M1x4");
      json.BeginObject("scaling");
      json.Value("resolution", scalingResolution);
      json.Value("bits_per_axis", targetBits);
      json.Value("load_average_before", obench::LoadAverage());
      json.BeginArray("meshes");
      for (const Mesh* m : { &small, &large })
      {
        json.BeginObject();
        writeMeshFacts(*m);
        json.EndObject();
      }
      json.EndArray();
      std::vector<Method> methods;
      methods.push_back(MakeOurs(small, scalingResolution, targetBits,
        vtkPolyDataToOBuffer::UNIFORM, 0.0, 0, settings));
      methods.push_back(MakeOurs(large, scalingResolution, targetBits,
        vtkPolyDataToOBuffer::UNIFORM, 0.0, 0, settings));
      json.BeginArray("results");
      MeasureAndDescribe(json, methods, settings.Runs);
      json.EndArray();
      json.Value("load_average_after", obench::LoadAverage());
      const double triangleRatio = static_cast<double>(large.Data->GetNumberOfPolys()) /
        static_cast<double>(small.Data->GetNumberOfPolys());
      json.Value("triangle_ratio", triangleRatio);
      const double timeRatio = WriteRatio(json, "time_ratio", methods[0], methods[1]);
      json.Value("sample_ratio",
        static_cast<double>(methods[1].Result.Samples) /
          static_cast<double>(std::max(1LL, methods[0].Result.Samples)));
      json.Value("target_time_ratio_at_most", 4.4);
      json.Value("target_met", timeRatio <= 4.4);
      json.EndObject();
    }

    // Nonuniform on the base grid against uniform at twice the resolution and at the same one.
    if (nonuniformResolution > 0)
    {
      std::cerr << "[mesh] nonuniform at " << nonuniformResolution << "^3" << std::endl;
      Mesh& mesh = getMesh(nonuniformMesh);
      json.BeginObject("nonuniform");
      writeMeshFacts(mesh);
      json.Value("base_resolution", nonuniformResolution);
      json.Value("maximum_error", nonuniformError);
      json.Value("maximum_level", nonuniformLevel);
      json.Value("bits_per_axis", targetBits);
      json.Value("load_average_before", obench::LoadAverage());
      std::vector<Method> methods;
      methods.push_back(MakeOurs(mesh, nonuniformResolution, targetBits,
        vtkPolyDataToOBuffer::NONUNIFORM, nonuniformError, nonuniformLevel, settings));
      // The uniform ones: from the table above when it has them, else measured here.
      const int fine = 2 * nonuniformResolution;
      for (int r : { fine, nonuniformResolution })
      {
        if (!oursByKey.count(Key(mesh.Name, r, targetBits)))
        {
          methods.push_back(
            MakeOurs(mesh, r, targetBits, vtkPolyDataToOBuffer::UNIFORM, 0.0, 0, settings));
          methods.back().Name += "_" + std::to_string(r);
        }
      }
      json.BeginArray("results");
      MeasureAndDescribe(json, methods, settings.Runs);
      json.EndArray();
      json.Value("load_average_after", obench::LoadAverage());
      size_t next = 1;
      Summary uniform[2]; // fine, base
      int k = 0;
      for (int r : { fine, nonuniformResolution })
      {
        auto it = oursByKey.find(Key(mesh.Name, r, targetBits));
        uniform[k++] = it != oursByKey.end() ? it->second : methods[next++].Result;
      }
      const Summary& nu = methods[0].Result;
      auto writeEntry = [&](const std::string& key, const Summary& s, int resolution,
                          double scale, bool splat) {
        json.BeginObject(key);
        json.Value("mode", splat ? "nonuniform" : "uniform");
        json.Value("resolution", resolution);
        json.Value("samples", s.Samples);
        json.Value("time_median_s", s.Median);
        json.Value("errors_scaled_to_base_grid_by", scale);
        if (splat)
        {
          json.Value("splat_error_max", s.SplatErrorMax);
        }
        WriteErrors(json, s.Err, scale);
        json.EndObject();
      };
      json.BeginObject("comparison");
      writeEntry("nonuniform_base", nu, nonuniformResolution, 1.0, true);
      writeEntry("uniform_fine", uniform[0], fine, 0.5, false);
      writeEntry("uniform_base", uniform[1], nonuniformResolution, 1.0, false);
      json.Value("fewer_samples_than_uniform_fine", nu.Samples < uniform[0].Samples);
      json.Value("samples_over_uniform_fine",
        static_cast<double>(nu.Samples) / static_cast<double>(std::max(1LL, uniform[0].Samples)));
      // Which error measures reach the bound (base-grid units).
      json.BeginObject("reaches_maximum_error");
      json.Value("splat_error_max", nu.SplatErrorMax <= nonuniformError);
      json.Value("sample_to_mesh_max", nu.Err.Valid && nu.Err.SampleToMesh[2] <= nonuniformError);
      json.Value("sample_to_mesh_mean", nu.Err.Valid && nu.Err.SampleToMesh[0] <= nonuniformError);
      json.Value("coverage_max", nu.Err.Valid && nu.Err.Coverage[2] <= nonuniformError);
      json.Value("coverage_mean", nu.Err.Valid && nu.Err.Coverage[0] <= nonuniformError);
      json.EndObject();
      json.BeginObject("uniform_fine_reaches_maximum_error");
      json.Value("sample_to_mesh_max",
        uniform[0].Err.Valid && 0.5 * uniform[0].Err.SampleToMesh[2] <= nonuniformError);
      json.Value("coverage_mean",
        uniform[0].Err.Valid && 0.5 * uniform[0].Err.Coverage[0] <= nonuniformError);
      json.EndObject();
      json.Value("note",
        "the bound MaximumError applies to SplatError (the deviation of the cell's surface "
        "from the sample's tangent plane); sample -> mesh measures where the samples are, "
        "coverage measures how far the surface is from the nearest sample");
      json.EndObject();
      json.EndObject();
    }

    json.Value("total_seconds", WallSeconds() - startWall);
    rusage usage;
    getrusage(RUSAGE_SELF, &usage);
    json.Value("peak_resident_bytes", static_cast<double>(usage.ru_maxrss) * 1024.0);
    json.Value("load_average_at_end", obench::LoadAverage());
    json.EndObject();
    std::cout << json.Str();
  }
  catch (const std::exception& e)
  {
    std::cerr << "BenchmarkMeshConversion: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
