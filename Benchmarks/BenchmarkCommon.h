// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   BenchmarkCommon.h
 * @brief  What the foundation benchmarks share: their inputs (the ten aligned Stanford bunny
 *         range scans, uniform samples of the bunny mesh), timing, decode errors and JSON output.
 *
 * Inputs:
 * - "bunny_scans": the ten scans of Testing/Data/bunny_scans (binary PLY, read with
 *   vtkPLYReader), each aligned with its line `bmesh <file> tx ty tz q0 q1 q2 q3` of bun.conf:
 *   world = R^T p + t, R the rotation matrix of the unit quaternion (x,y,z,w) = (q0,q1,q2,q3).
 *   362,272 points together, float32 like the files.
 * - "mesh_<n>": n points sampled uniformly by area on Testing/Data/meshes/stanford-bunny.obj:
 *   a triangle with probability proportional to its area, then a uniform point in it
 *   (barycentric (1 - sqrt(r1), sqrt(r1) (1 - r2), sqrt(r1) r2)). The generator is
 *   std::mt19937_64 with a fixed seed, turned into doubles by its top 53 bits, so the points
 *   are the same on every machine and run. The smaller sets are prefixes of the largest one,
 *   which is itself a uniform sample. float32 positions, as a scanner would give.
 */
#ifndef BenchmarkCommon_h
#define BenchmarkCommon_h

#include "vtkCellArray.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkPLYReader.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkTriangleFilter.h"
#include "vtkVersion.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <limits>
#include <fstream>
#include <functional>
#include <iomanip>
#include <malloc.h>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace obench
{
/// A named point set: positions only (no point data), float32.
struct PointSet
{
  std::string Name;
  std::string Description;
  vtkSmartPointer<vtkPolyData> Data;
};

inline vtkSmartPointer<vtkPolyData> MakePolyData(vtkFloatArray* xyz)
{
  vtkNew<vtkPoints> points;
  points->SetData(xyz);
  auto pd = vtkSmartPointer<vtkPolyData>::New();
  pd->SetPoints(points);
  return pd;
}

/// The ten Stanford bunny scans, aligned with bun.conf (see the file comment).
inline PointSet LoadBunnyScans(const std::string& dataDir)
{
  const std::string dir = dataDir + "/bunny_scans/";
  std::ifstream conf(dir + "bun.conf");
  if (!conf)
  {
    throw std::runtime_error("cannot open " + dir + "bun.conf");
  }
  vtkNew<vtkFloatArray> xyz;
  xyz->SetNumberOfComponents(3);
  std::string line;
  int scans = 0;
  while (std::getline(conf, line))
  {
    std::istringstream in(line);
    std::string word, file;
    double t[3], q[4];
    if (!(in >> word) || word != "bmesh")
    {
      continue;
    }
    if (!(in >> file >> t[0] >> t[1] >> t[2] >> q[0] >> q[1] >> q[2] >> q[3]))
    {
      throw std::runtime_error("bad bmesh line in bun.conf: " + line);
    }
    // Rotation matrix of the unit quaternion (x, y, z, w), normalized against rounding.
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    const double x = q[0] / qn, y = q[1] / qn, z = q[2] / qn, w = q[3] / qn;
    const double r[3][3] = { { 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w) },
      { 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w) },
      { 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y) } };
    vtkNew<vtkPLYReader> reader;
    reader->SetFileName((dir + file).c_str());
    reader->Update();
    vtkPoints* p = reader->GetOutput()->GetPoints();
    if (!p || p->GetNumberOfPoints() == 0)
    {
      throw std::runtime_error("no points in " + dir + file);
    }
    for (vtkIdType i = 0; i < p->GetNumberOfPoints(); ++i)
    {
      double v[3], o[3];
      p->GetPoint(i, v);
      for (int a = 0; a < 3; ++a)
      {
        // world = R^T v + t
        o[a] = r[0][a] * v[0] + r[1][a] * v[1] + r[2][a] * v[2] + t[a];
      }
      xyz->InsertNextTuple(o);
    }
    ++scans;
  }
  if (scans != 10)
  {
    throw std::runtime_error("bun.conf lists " + std::to_string(scans) + " scans, not 10");
  }
  return { "bunny_scans", "the 10 Stanford bunny range scans, aligned with bun.conf",
    MakePolyData(xyz) };
}

/// Uniform double in [0, 1) from the top 53 bits of the generator: the same on every platform.
inline double Uniform01(std::mt19937_64& rng)
{
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

/// n points uniform by area on the triangles of an OBJ mesh (see the file comment).
inline vtkSmartPointer<vtkFloatArray> SampleMesh(
  const std::string& objFile, vtkIdType n, std::uint64_t seed, vtkIdType* numberOfTriangles)
{
  vtkNew<vtkOBJReader> reader;
  reader->SetFileName(objFile.c_str());
  vtkNew<vtkTriangleFilter> triangles;
  triangles->SetInputConnection(reader->GetOutputPort());
  triangles->PassVertsOff();
  triangles->PassLinesOff();
  triangles->Update();
  vtkPolyData* mesh = triangles->GetOutput();
  vtkPoints* p = mesh->GetPoints();
  if (!p || mesh->GetNumberOfPolys() == 0)
  {
    throw std::runtime_error("no triangles in " + objFile);
  }
  std::vector<std::array<double, 9>> tris;
  std::vector<double> cumulative;
  tris.reserve(static_cast<size_t>(mesh->GetNumberOfPolys()));
  double total = 0.0;
  vtkCellArray* polys = mesh->GetPolys();
  vtkNew<vtkIdList> ids;
  for (polys->InitTraversal(); polys->GetNextCell(ids);)
  {
    std::array<double, 9> t;
    for (int v = 0; v < 3; ++v)
    {
      p->GetPoint(ids->GetId(v), t.data() + 3 * v);
    }
    const double e1[3] = { t[3] - t[0], t[4] - t[1], t[5] - t[2] };
    const double e2[3] = { t[6] - t[0], t[7] - t[1], t[8] - t[2] };
    const double c[3] = { e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
      e1[0] * e2[1] - e1[1] * e2[0] };
    const double area = 0.5 * std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (!(area > 0.0))
    {
      continue; // degenerate: never chosen
    }
    total += area;
    tris.push_back(t);
    cumulative.push_back(total);
  }
  if (numberOfTriangles)
  {
    *numberOfTriangles = static_cast<vtkIdType>(tris.size());
  }
  std::mt19937_64 rng(seed);
  auto xyz = vtkSmartPointer<vtkFloatArray>::New();
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(n);
  float* out = xyz->GetPointer(0);
  for (vtkIdType i = 0; i < n; ++i)
  {
    const double pick = Uniform01(rng) * total;
    size_t k = static_cast<size_t>(
      std::upper_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    k = std::min(k, tris.size() - 1);
    const std::array<double, 9>& t = tris[k];
    const double s = std::sqrt(Uniform01(rng));
    const double r2 = Uniform01(rng);
    const double b0 = 1.0 - s, b1 = s * (1.0 - r2), b2 = s * r2;
    for (int a = 0; a < 3; ++a)
    {
      out[3 * i + a] = static_cast<float>(b0 * t[a] + b1 * t[3 + a] + b2 * t[6 + a]);
    }
  }
  return xyz;
}

/// The first n points of xyz as a point set of its own (a copy).
inline vtkSmartPointer<vtkPolyData> Prefix(vtkFloatArray* xyz, vtkIdType n)
{
  vtkNew<vtkFloatArray> part;
  part->SetNumberOfComponents(3);
  part->SetNumberOfTuples(n);
  std::copy(xyz->GetPointer(0), xyz->GetPointer(0) + 3 * n, part->GetPointer(0));
  return MakePolyData(part);
}

/// The items of a comma-separated list; "none" is no item.
inline std::vector<std::string> SplitList(const std::string& text)
{
  std::vector<std::string> items;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ','))
  {
    if (!item.empty() && item != "none")
    {
      items.push_back(item);
    }
  }
  return items;
}

/// Parse "1000000,2000000" (or "1e6,2e6") into sizes.
inline std::vector<vtkIdType> ParseSizes(const std::string& text)
{
  std::vector<vtkIdType> sizes;
  for (const std::string& item : SplitList(text))
  {
    sizes.push_back(static_cast<vtkIdType>(std::stod(item)));
  }
  return sizes;
}

inline std::vector<int> ParseInts(const std::string& text)
{
  std::vector<int> v;
  for (const std::string& item : SplitList(text))
  {
    v.push_back(std::stoi(item));
  }
  return v;
}

inline bool Contains(const std::vector<int>& v, int x)
{
  return std::find(v.begin(), v.end(), x) != v.end();
}

/// All inputs of the foundation benchmarks: the scans, then the mesh samples of each size.
inline std::vector<PointSet> LoadInputs(const std::string& dataDir,
  const std::vector<vtkIdType>& meshSizes, std::uint64_t seed, bool withScans = true)
{
  std::vector<PointSet> sets;
  if (withScans)
  {
    sets.push_back(LoadBunnyScans(dataDir));
  }
  if (!meshSizes.empty())
  {
    const vtkIdType largest = *std::max_element(meshSizes.begin(), meshSizes.end());
    vtkIdType triangles = 0;
    auto all = SampleMesh(dataDir + "/meshes/stanford-bunny.obj", largest, seed, &triangles);
    for (vtkIdType n : meshSizes)
    {
      std::ostringstream desc;
      desc << n << " points uniform by area on stanford-bunny.obj (" << triangles
           << " triangles), mt19937_64 seed " << seed;
      sets.push_back({ "mesh_" + std::to_string(n), desc.str(), Prefix(all, n) });
    }
  }
  return sets;
}

/// Seconds since an arbitrary start: wall clock (steady), and CPU time of the process.
inline double WallSeconds()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
    .count();
}

inline double CpuSeconds()
{
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Seconds of wall-clock time of one call.
inline double TimeOnce(const std::function<void()>& f)
{
  const double start = WallSeconds();
  f();
  return WallSeconds() - start;
}

/// Seconds of a series of runs; NaN (null in the JSON) for none.
struct Timing
{
  std::vector<double> Seconds;
  double Median() const
  {
    std::vector<double> s = this->Seconds;
    std::sort(s.begin(), s.end());
    const size_t m = s.size() / 2;
    return s.empty() ? std::numeric_limits<double>::quiet_NaN()
                     : (s.size() % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]));
  }
  double Min() const
  {
    return this->Seconds.empty() ? std::numeric_limits<double>::quiet_NaN()
                                 : *std::min_element(this->Seconds.begin(), this->Seconds.end());
  }
  double Max() const
  {
    return this->Seconds.empty() ? std::numeric_limits<double>::quiet_NaN()
                                 : *std::max_element(this->Seconds.begin(), this->Seconds.end());
  }
};

/// One untimed warm-up call, then `runs` timed ones. `prepare` (untimed) runs before each.
inline Timing TimeRuns(int runs, const std::function<void()>& prepare,
  const std::function<void()>& f)
{
  Timing t;
  prepare();
  f();
  for (int r = 0; r < runs; ++r)
  {
    prepare();
    t.Seconds.push_back(TimeOnce(f));
  }
  return t;
}

/// A small JSON writer: nested objects and arrays, commas and escapes handled.
class Json
{
public:
  Json& BeginObject(const std::string& key = "") { return this->Open(key, '{'); }
  Json& EndObject() { return this->Close('}'); }
  Json& BeginArray(const std::string& key = "") { return this->Open(key, '['); }
  Json& EndArray() { return this->Close(']'); }
  Json& Value(const std::string& key, const std::string& v)
  {
    this->Prefix(key);
    this->Out << Quote(v);
    return *this;
  }
  Json& Value(const std::string& key, const char* v) { return this->Value(key, std::string(v)); }
  Json& Value(const std::string& key, bool v)
  {
    this->Prefix(key);
    this->Out << (v ? "true" : "false");
    return *this;
  }
  Json& Value(const std::string& key, double v)
  {
    this->Prefix(key);
    if (std::isfinite(v))
    {
      this->Out << std::setprecision(9) << v;
    }
    else
    {
      this->Out << "null";
    }
    return *this;
  }
  Json& Value(const std::string& key, long long v)
  {
    this->Prefix(key);
    this->Out << v;
    return *this;
  }
  Json& Value(const std::string& key, int v) { return this->Value(key, static_cast<long long>(v)); }
  Json& Value(const std::string& key, long v)
  {
    return this->Value(key, static_cast<long long>(v));
  }
  Json& Value(const std::string& key, unsigned long v)
  {
    return this->Value(key, static_cast<long long>(v));
  }
  Json& Value(const std::string& key, unsigned long long v)
  {
    return this->Value(key, static_cast<long long>(v));
  }
  template <typename T>
  Json& Value(const std::string& key, const std::vector<T>& v)
  {
    this->BeginArray(key);
    for (const T& x : v)
    {
      this->Value("", x);
    }
    return this->EndArray();
  }
  Json& Value(const std::string& key, const Timing& t)
  {
    this->BeginObject(key);
    this->Value("median_s", t.Median());
    this->Value("min_s", t.Min());
    this->Value("max_s", t.Max());
    this->Value("runs_s", t.Seconds);
    return this->EndObject();
  }
  std::string Str() const { return this->Out.str() + "\n"; }

  static std::string Quote(const std::string& s)
  {
    std::string q = "\"";
    for (char c : s)
    {
      switch (c)
      {
        case '"':
          q += "\\\"";
          break;
        case '\\':
          q += "\\\\";
          break;
        case '\n':
          q += "\\n";
          break;
        case '\t':
          q += "\\t";
          break;
        default:
          if (static_cast<unsigned char>(c) < 0x20)
          {
            char buf[8];
            std::snprintf(buf, sizeof(buf), "\\u%04x", c);
            q += buf;
          }
          else
          {
            q += c;
          }
      }
    }
    return q + "\"";
  }

private:
  Json& Open(const std::string& key, char bracket)
  {
    this->Prefix(key);
    this->Out << bracket;
    this->First.push_back(true);
    return *this;
  }
  Json& Close(char bracket)
  {
    this->First.pop_back();
    this->Out << "\n" << std::string(2 * this->First.size(), ' ') << bracket;
    return *this;
  }
  void Prefix(const std::string& key)
  {
    if (!this->First.empty())
    {
      if (!this->First.back())
      {
        this->Out << ",";
      }
      this->First.back() = false;
      this->Out << "\n" << std::string(2 * this->First.size(), ' ');
    }
    if (!key.empty())
    {
      this->Out << Quote(key) << ": ";
    }
  }
  std::ostringstream Out;
  std::vector<bool> First;
};

/**
 * Heap policy of the benchmark process, the same for every method measured in it:
 * - "cold" (glibc's default): blocks above 32 MiB are mmap()ed and returned to the system when
 *   freed, so every run pays the first-touch page faults of its large arrays again;
 * - "warm": mmap is off and freed memory stays in the heap, so repeated runs reuse pages that
 *   are already mapped and the time is the computation's.
 * On this project's benchmark machine (a Firecracker VM) a first-touch page fault costs tens of
 * microseconds, 100 MB/s of fresh memory, so "cold" times there mostly count fresh pages.
 */
inline std::string& HeapPolicy()
{
  static std::string policy = "cold";
  return policy;
}

inline void SetHeapPolicy(const std::string& policy)
{
  if (policy == "warm")
  {
    mallopt(M_MMAP_MAX, 0);
    mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
    HeapPolicy() = "warm";
  }
  else if (policy == "cold")
  {
    HeapPolicy() = "cold";
  }
  else
  {
    throw std::runtime_error("--heap must be cold or warm");
  }
}

/// Seconds to write `megabytes` of freshly allocated memory once (first-touch page faults).
inline double FirstTouchSeconds(size_t megabytes)
{
  const size_t bytes = megabytes << 20;
  void* p = std::malloc(bytes);
  if (!p)
  {
    return 0.0;
  }
  const double s = TimeOnce([&]() { std::memset(p, 1, bytes); });
  volatile unsigned char sink = static_cast<unsigned char*>(p)[bytes / 2];
  (void)sink;
  std::free(p);
  return s;
}

/// The 1-, 5- and 15-minute load averages (other jobs share the benchmark machine); NaN where
/// unknown.
inline std::vector<double> LoadAverage()
{
  std::ifstream in("/proc/loadavg");
  std::vector<double> load(3, std::numeric_limits<double>::quiet_NaN());
  in >> load[0] >> load[1] >> load[2];
  return load;
}

/// MemAvailable of /proc/meminfo, bytes (0 when unknown).
inline double MemAvailableBytes()
{
  std::ifstream in("/proc/meminfo");
  std::string key, unit;
  double kib = 0.0;
  while (in >> key >> kib >> unit)
  {
    if (key == "MemAvailable:")
    {
      return kib * 1024.0;
    }
  }
  return 0.0;
}

/// The "model name" of /proc/cpuinfo.
inline std::string CpuModel()
{
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpu, line))
  {
    if (line.rfind("model name", 0) == 0)
    {
      return line.substr(line.find(':') + 2);
    }
  }
  return "";
}

/// The commit and the modified tracked files of the source tree the programs were built from.
inline void WriteSourceState(Json& json)
{
#ifdef OBUFFER_SOURCE_DIR
  auto capture = [](const std::string& command) {
    std::string text;
    if (FILE* pipe = popen(command.c_str(), "r"))
    {
      char buffer[512];
      while (std::fgets(buffer, sizeof(buffer), pipe))
      {
        text += buffer;
      }
      pclose(pipe);
    }
    return text;
  };
  const std::string git = std::string("git -C '") + OBUFFER_SOURCE_DIR + "' ";
  std::string commit = capture(git + "rev-parse HEAD 2>/dev/null");
  commit.erase(commit.find_last_not_of("\n") + 1);
  json.BeginObject("source_state");
  json.Value("commit", commit);
  json.BeginArray("modified_files");
  std::istringstream modified(capture(git + "status --porcelain --untracked-files=no 2>/dev/null"));
  std::string line;
  while (std::getline(modified, line))
  {
    json.Value("", line);
  }
  json.EndArray();
  json.EndObject();
#else
  (void)json;
#endif
}

/// Facts about the machine and the build for the JSON header.
inline void WriteEnvironment(Json& json)
{
  json.BeginObject("environment");
  json.Value("vtk_version", vtkVersion::GetVTKVersion());
  json.Value("smp_backend", vtkSMPTools::GetBackend() ? vtkSMPTools::GetBackend() : "");
  json.Value("smp_threads", vtkSMPTools::GetEstimatedNumberOfThreads());
  json.Value("cpu", CpuModel());
  json.Value("load_average_at_start", LoadAverage());
  json.Value("heap_policy", HeapPolicy());
  // How expensive fresh memory is here (in the current heap policy, after the inputs exist).
  const double touch = FirstTouchSeconds(64);
  json.Value("first_touch_64MiB_s", touch);
  json.Value("first_touch_MB_per_s", touch > 0.0 ? 64.0 * 1.048576 / touch : 0.0);
#ifdef NDEBUG
  json.Value("build", "release (NDEBUG)");
#else
  json.Value("build", "debug (no NDEBUG)");
#endif
  json.EndObject();
  WriteSourceState(json);
}

/// Value of `--name value` on the command line, or `fallback`.
inline std::string Option(
  int argc, char* argv[], const std::string& name, const std::string& fallback)
{
  for (int i = 1; i + 1 < argc; ++i)
  {
    if (name == argv[i])
    {
      return argv[i + 1];
    }
  }
  return fallback;
}

inline bool Flag(int argc, char* argv[], const std::string& name)
{
  for (int i = 1; i < argc; ++i)
  {
    if (name == argv[i])
    {
      return true;
    }
  }
  return false;
}

} // namespace obench

#endif
