// SPDX-License-Identifier: BSD-3-Clause
/**
 * BenchmarkPointConversion: point clouds (paper §3.2) to an O-buffer, against the build of
 * vtkStaticPointLocator on the same vtkPolyData in the same process.
 *
 * For every input (the aligned bunny scans, and 1M..10M points sampled on the bunny mesh, see
 * BenchmarkCommon.h) it times, as the median of --runs rounds after one warm-up round (a round
 * runs every configuration once, in an order that rotates from round to round, so that a
 * change of load from other jobs on the machine falls on every configuration alike):
 * - ours: vtkPolyDataToOBuffer::Update() (a new filter each run, so the pipeline re-executes),
 *   Nonuniform and Uniform, 8 bits per axis, resolution 512 and 1024;
 * - the peer: vtkStaticPointLocator::BuildLocator() (a new locator each run) with
 *   (a) its own automatic bins (its defaults: Automatic on, NumberOfPointsPerBucket and
 *       MaxNumberOfBuckets as constructed), and
 *   (b) bins equal to our grid: Automatic off, Divisions = the dimensions of the O-buffer's base
 *       grid at that resolution, so that it bins exactly the cells we bin (same count per axis,
 *       over the same bounds: our grid's cells span the input's bounds along the longest axis
 *       exactly, and cover them along the others).
 * Both sides do the same kind of work: assign every point to a cell, sort (cell, point id),
 * and build the cell -> first-point table; both run on vtkSMPTools with the same threads.
 * Ours also quantizes the offsets, checks for non-finite input, and stores the render form.
 * Wall time is the measure; process CPU time is reported too. Speed ratios are the locator's
 * time over ours, as a ratio of medians and as the median of the ratios within a round.
 *
 * Untimed, on a copy of the input carrying a point-id array, it checks the result: every
 * input point is a sample once (nonuniform), and the decode error of every sample against its
 * input point, in grid units, is within the bound of OBufferGrid.h (1/2^(b+1) per axis).
 *
 * Prints one JSON document to stdout. Options: --data DIR, --sizes 1000000,2000000,...,
 * --resolutions 512,1024, --runs N, --threads N (0: vtkSMPTools' default), --bits B,
 * --peers grid,automatic (which locator configurations to run), --heap cold|warm (see
 * BenchmarkCommon.h: glibc's default heap, or one that keeps freed pages), --no-scans.
 */
#include "BenchmarkCommon.h"

#include "OBufferGrid.h"
#include "vtkIdTypeArray.h"
#include "vtkOBuffer.h"
#include "vtkPointData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkStaticPointLocator.h"

#include <array>
#include <ctime>
#include <iostream>
#include <memory>

#ifndef OBUFFER_DATA_DIR
#define OBUFFER_DATA_DIR "Testing/Data"
#endif

namespace
{
using obench::Json;
using obench::Timing;

struct ErrorCheck
{
  vtkIdType Samples = 0;
  vtkIdType Bricks = 0;
  bool EveryPointOnce = false; // nonuniform: the ids are a permutation of the input
  bool IdsValid = true;
  double MaxAxisError = 0.0;   // grid units
  double MaxError = 0.0;       // Euclidean, grid units
  double MeanError = 0.0;
};

/// Convert a copy of `input` that carries point ids, and compare every sample with its point.
ErrorCheck CheckDecodeError(vtkPolyData* input, int resolution, int bits, bool uniform)
{
  const vtkIdType n = input->GetNumberOfPoints();
  vtkNew<vtkPolyData> withIds;
  withIds->ShallowCopy(input);
  vtkNew<vtkIdTypeArray> ids;
  ids->SetName("InputPointId");
  ids->SetNumberOfTuples(n);
  for (vtkIdType i = 0; i < n; ++i)
  {
    ids->SetValue(i, i);
  }
  withIds->GetPointData()->AddArray(ids);

  vtkNew<vtkPolyDataToOBuffer> filter;
  filter->SetInputData(withIds);
  filter->SetResolution(resolution);
  filter->SetBitsPerAxis(bits);
  if (uniform)
  {
    filter->SetModeToUniform();
  }
  else
  {
    filter->SetModeToNonuniform();
  }
  filter->Update();
  vtkOBuffer* ob = vtkOBuffer::SafeDownCast(filter->GetOutput());
  ErrorCheck e;
  if (!ob)
  {
    e.IdsValid = false;
    return e;
  }
  e.Samples = ob->GetNumberOfSamples();
  e.Bricks = ob->GetNumberOfBricks();
  auto* outIds = vtkIdTypeArray::SafeDownCast(ob->GetPointData()->GetArray("InputPointId"));
  if (!outIds || outIds->GetNumberOfTuples() != e.Samples)
  {
    e.IdsValid = false;
    return e;
  }
  double h[3];
  ob->GetSpacing(h);
  std::vector<char> seen(static_cast<size_t>(n), 0);
  double sum = 0.0;
  for (vtkIdType j = 0; j < e.Samples; ++j)
  {
    const vtkIdType id = outIds->GetValue(j);
    if (id < 0 || id >= n || seen[id])
    {
      e.IdsValid = false;
      continue;
    }
    seen[id] = 1;
    double x[3], p[3];
    ob->GetSamplePosition(j, x);
    input->GetPoint(id, p);
    double r2 = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      const double d = std::fabs(x[a] - p[a]) / h[a];
      e.MaxAxisError = std::max(e.MaxAxisError, d);
      r2 += d * d;
    }
    e.MaxError = std::max(e.MaxError, std::sqrt(r2));
    sum += std::sqrt(r2);
  }
  e.MeanError = e.Samples ? sum / static_cast<double>(e.Samples) : 0.0;
  e.EveryPointOnce = e.IdsValid && e.Samples == n;
  return e;
}

/// One configuration measured on one input: how to set it up, run it, and describe it.
struct Method
{
  std::string Name; // "obuffer_nonuniform", "obuffer_uniform" or "vtkStaticPointLocator"
  std::string Bins; // the locator's: "our_grid" or "automatic"
  int Resolution = 0;
  bool Uniform = false;
  std::function<void()> Prepare; // untimed: a fresh filter or locator
  std::function<void()> Run;     // timed
  std::function<void()> Release; // untimed, right after each run: note the result, free it
  std::function<void(Json&)> Describe; // at the end
  Timing Wall;
  Timing Cpu;
};

double ProcessCpuSeconds()
{
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/**
 * One untimed warm-up round, then `runs` rounds; each round runs every method once, starting
 * with a different one each round, so that a change of machine load (other jobs share these
 * cores) falls on every method alike. Paired ratios compare methods within a round.
 */
void MeasureInterleaved(std::vector<Method>& methods, int runs)
{
  const size_t count = methods.size();
  for (int round = -1; round < runs; ++round)
  {
    for (size_t k = 0; k < count; ++k)
    {
      Method& m = methods[(k + static_cast<size_t>(round + 1)) % count];
      m.Prepare();
      const double cpu0 = ProcessCpuSeconds();
      const double wall = obench::TimeOnce(m.Run);
      const double cpu = ProcessCpuSeconds() - cpu0;
      // Every result is freed before the next method runs, so that each starts from the same
      // heap (with a warm heap: pages every method can reuse).
      m.Release();
      if (round >= 0)
      {
        m.Wall.Seconds.push_back(wall);
        m.Cpu.Seconds.push_back(cpu);
      }
    }
  }
}

Method MakeOurs(vtkPolyData* input, int resolution, int bits, bool uniform)
{
  Method m;
  m.Name = std::string("obuffer_") + (uniform ? "uniform" : "nonuniform");
  m.Resolution = resolution;
  m.Uniform = uniform;
  auto filter = std::make_shared<vtkSmartPointer<vtkPolyDataToOBuffer>>();
  struct Result
  {
    int Dims[3] = { 0, 0, 0 };
    vtkIdType Samples = 0;
    vtkIdType Bricks = 0;
    unsigned long MemoryKiB = 0;
    double Spacing = 0.0;
  };
  auto result = std::make_shared<Result>();
  m.Prepare = [=]() {
    *filter = vtkSmartPointer<vtkPolyDataToOBuffer>::New();
    (*filter)->SetInputData(input);
    (*filter)->SetResolution(resolution);
    (*filter)->SetBitsPerAxis(bits);
    if (uniform)
    {
      (*filter)->SetModeToUniform();
    }
    else
    {
      (*filter)->SetModeToNonuniform();
    }
  };
  m.Run = [=]() { (*filter)->Update(); };
  m.Release = [=]() {
    if (vtkOBuffer* ob = vtkOBuffer::SafeDownCast((*filter)->GetOutput()))
    {
      ob->GetDimensions(result->Dims);
      result->Samples = ob->GetNumberOfSamples();
      result->Bricks = ob->GetNumberOfBricks();
      result->MemoryKiB = ob->GetActualMemorySize();
      result->Spacing = ob->GetSpacing()[0];
    }
    *filter = nullptr;
  };
  m.Describe = [=](Json& json) {
    const int* dims = result->Dims;
    const vtkIdType samples = result->Samples;
    const vtkIdType bricks = result->Bricks;
    const unsigned long memoryKiB = result->MemoryKiB;
    const double spacing = result->Spacing;
    json.Value("bits_per_axis", bits);
    json.BeginArray("grid_dimensions");
    for (int a = 0; a < 3; ++a)
    {
      json.Value("", dims[a]);
    }
    json.EndArray();
    json.Value("grid_spacing", spacing);
    json.Value("samples", static_cast<long long>(samples));
    json.Value("bricks", static_cast<long long>(bricks));
    json.Value("output_memory_bytes", static_cast<long long>(memoryKiB) * 1024);
    const ErrorCheck e = CheckDecodeError(input, resolution, bits, uniform);
    const double bound = obuffer::QuantizationErrorPerAxis(bits);
    json.BeginObject("check");
    json.Value("every_input_point_is_one_sample", e.EveryPointOnce);
    json.Value("sample_ids_valid", e.IdsValid);
    json.Value("same_samples_as_timed_run", e.Samples == samples);
    json.Value("max_axis_error_grid_units", e.MaxAxisError);
    json.Value("max_error_grid_units", e.MaxError);
    json.Value("mean_error_grid_units", e.MeanError);
    json.Value("axis_error_bound_grid_units", bound);
    json.Value("error_bound_grid_units", std::sqrt(3.0) * bound);
    // The bound is reached exactly by points on a level's edge; allow the rounding of the
    // double arithmetic on float32 input.
    json.Value("within_bound", e.MaxAxisError <= bound * (1.0 + 1e-6) + 1e-9);
    json.EndObject();
  };
  return m;
}

/// The locator; divisions == nullptr: its automatic bins.
Method MakePeer(vtkPolyData* input, const int* divisions, int resolution)
{
  Method m;
  m.Name = "vtkStaticPointLocator";
  m.Bins = divisions ? "our_grid" : "automatic";
  m.Resolution = resolution;
  std::array<int, 3> div = { 0, 0, 0 };
  if (divisions)
  {
    div = { divisions[0], divisions[1], divisions[2] };
  }
  const bool automatic = divisions == nullptr;
  auto locator = std::make_shared<vtkSmartPointer<vtkStaticPointLocator>>();
  struct Result
  {
    int Divisions[3] = { 0, 0, 0 };
    vtkIdType Buckets = 0;
    bool LargeIds = false;
    bool Automatic = false;
    int PointsPerBucket = 0;
    vtkIdType MaxBuckets = 0;
  };
  auto result = std::make_shared<Result>();
  m.Prepare = [=]() {
    *locator = vtkSmartPointer<vtkStaticPointLocator>::New();
    (*locator)->SetDataSet(input);
    if (!automatic)
    {
      (*locator)->AutomaticOff();
      (*locator)->SetDivisions(div[0], div[1], div[2]);
    }
  };
  m.Run = [=]() { (*locator)->BuildLocator(); };
  m.Release = [=]() {
    vtkStaticPointLocator* l = *locator;
    l->GetDivisions(result->Divisions);
    result->Buckets = l->GetNumberOfBuckets();
    result->LargeIds = l->GetLargeIds();
    result->Automatic = l->GetAutomatic();
    result->PointsPerBucket = l->GetNumberOfPointsPerBucket();
    result->MaxBuckets = l->GetMaxNumberOfBuckets();
    *locator = nullptr;
  };
  m.Describe = [=](Json& json) {
    json.BeginArray("divisions");
    for (int a = 0; a < 3; ++a)
    {
      json.Value("", result->Divisions[a]);
    }
    json.EndArray();
    const double buckets = static_cast<double>(result->Buckets);
    const double n = static_cast<double>(input->GetNumberOfPoints());
    json.Value("buckets", static_cast<long long>(result->Buckets));
    json.Value("large_ids", result->LargeIds);
    json.Value("automatic", result->Automatic);
    json.Value("number_of_points_per_bucket", result->PointsPerBucket);
    json.Value("max_number_of_buckets", static_cast<long long>(result->MaxBuckets));
    // Its two arrays: (point id, bucket) per point plus one, and an offset per bucket plus one.
    const double idBytes = result->LargeIds ? 8.0 : 4.0;
    json.Value("structure_bytes", idBytes * (2.0 * (n + 1.0) + buckets + 1.0));
  };
  return m;
}

} // namespace

int main(int argc, char* argv[])
{
  try
  {
    const std::string dataDir = obench::Option(argc, argv, "--data", OBUFFER_DATA_DIR);
    const auto sizes =
      obench::ParseSizes(obench::Option(argc, argv, "--sizes", "1000000,2000000,5000000,10000000"));
    const auto resolutions =
      obench::ParseInts(obench::Option(argc, argv, "--resolutions", "512,1024"));
    const int runs = std::max(1, std::stoi(obench::Option(argc, argv, "--runs", "5")));
    const int threads = std::stoi(obench::Option(argc, argv, "--threads", "0"));
    const int bits = std::stoi(obench::Option(argc, argv, "--bits", "8"));
    const std::string peers = obench::Option(argc, argv, "--peers", "grid,automatic");
    const bool peerGridOn = peers.find("grid") != std::string::npos;
    const bool peerAutoOn = peers.find("automatic") != std::string::npos;
    const std::uint64_t seed = 20030519;
    vtkSMPTools::Initialize(threads);
    obench::SetHeapPolicy(obench::Option(argc, argv, "--heap", "cold"));

    const auto inputs =
      obench::LoadInputs(dataDir, sizes, seed, !obench::Flag(argc, argv, "--no-scans"));

    Json json;
    json.BeginObject();
    json.Value("benchmark", "point_conversion");
    json.Value("description",
      "vtkPolyDataToOBuffer (nonuniform, uniform) vs vtkStaticPointLocator::BuildLocator on the "
      "same vtkPolyData, same process; medians of interleaved rounds after one warm-up round");
    obench::WriteEnvironment(json);
    json.Value("runs", runs);
    json.Value("bits_per_axis", bits);
    json.BeginArray("inputs");
    for (const obench::PointSet& set : inputs)
    {
      vtkPolyData* input = set.Data;
      const double n = static_cast<double>(input->GetNumberOfPoints());
      double bounds[6];
      input->GetBounds(bounds); // cached in the points for every method alike
      std::cerr << "[point_conversion] " << set.Name << " (" << input->GetNumberOfPoints()
                << " points)" << std::endl;
      json.BeginObject();
      json.Value("name", set.Name);
      json.Value("description", set.Description);
      json.Value("points", static_cast<long long>(input->GetNumberOfPoints()));
      json.BeginArray("bounds");
      for (double b : bounds)
      {
        json.Value("", b);
      }
      json.EndArray();
      json.Value("load_average_before", obench::LoadAverage());
      // Every configuration on this input, measured in interleaved rounds.
      std::vector<Method> methods;
      for (int resolution : resolutions)
      {
        methods.push_back(MakeOurs(input, resolution, bits, false));
        methods.push_back(MakeOurs(input, resolution, bits, true));
        if (peerGridOn)
        {
          // Our grid for this resolution, fitted the way the filter fits it.
          obuffer::Grid grid;
          if (const char* why = obuffer::FitGrid(bounds, resolution, nullptr, 3, bits, grid); *why)
          {
            throw std::runtime_error(std::string("cannot fit the grid: ") + why);
          }
          const int dims[3] = { static_cast<int>(grid.Dimensions[0]),
            static_cast<int>(grid.Dimensions[1]), static_cast<int>(grid.Dimensions[2]) };
          methods.push_back(MakePeer(input, dims, resolution));
        }
      }
      if (peerAutoOn)
      {
        methods.push_back(MakePeer(input, nullptr, 0));
      }
      MeasureInterleaved(methods, runs);
      json.Value("load_average_after", obench::LoadAverage());

      json.BeginArray("results");
      for (Method& m : methods)
      {
        json.BeginObject();
        json.Value("method", m.Name);
        if (!m.Bins.empty())
        {
          json.Value("bins", m.Bins);
        }
        if (m.Resolution > 0)
        {
          json.Value("resolution", m.Resolution);
        }
        json.Value("time", m.Wall);
        json.Value("cpu_time", m.Cpu);
        json.Value("points_per_second", n / m.Wall.Median());
        m.Describe(json);
        json.EndObject();
      }
      json.EndArray();

      // Speed ratios, ours against each locator configuration: the locator's time over ours
      // (>= 1: we convert at least as fast as it builds, the target). "of_medians"
      // divides the medians; "paired_median" is the median over rounds of the ratio within a
      // round, less sensitive to load that changes between rounds.
      auto ratio = [&](const Method& ours, const Method& peer, Json& out, const std::string& key) {
        std::vector<double> paired;
        for (size_t r = 0; r < ours.Wall.Seconds.size(); ++r)
        {
          paired.push_back(peer.Wall.Seconds[r] / ours.Wall.Seconds[r]);
        }
        Timing t;
        t.Seconds = paired;
        out.BeginObject(key);
        out.Value("of_medians", peer.Wall.Median() / ours.Wall.Median());
        out.Value("paired_median", t.Median());
        out.Value("cpu_of_medians", peer.Cpu.Median() / ours.Cpu.Median());
        out.EndObject();
        return peer.Wall.Median() / ours.Wall.Median();
      };
      json.BeginArray("speed_ratios");
      for (const Method& ours : methods)
      {
        if (!ours.Bins.empty())
        {
          continue;
        }
        json.BeginObject();
        json.Value("method", ours.Name);
        json.Value("resolution", ours.Resolution);
        bool met = true;
        int compared = 0;
        for (const Method& peer : methods)
        {
          if (peer.Bins == "automatic" ||
            (peer.Bins == "our_grid" && peer.Resolution == ours.Resolution))
          {
            met = ratio(ours, peer, json, "vs_locator_" + peer.Bins) >= 1.0 && met;
            ++compared;
          }
        }
        json.Value("target_met", compared > 0 && met);
        json.EndObject();
      }
      json.EndArray();
      json.EndObject();
    }
    json.EndArray();
    json.EndObject();
    std::cout << json.Str();
  }
  catch (const std::exception& e)
  {
    std::cerr << "BenchmarkPointConversion: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
