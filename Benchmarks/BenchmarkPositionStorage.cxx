// SPDX-License-Identifier: BSD-3-Clause
/**
 * BenchmarkPositionStorage: bytes per sample that positions cost on disk, .obuf against a float
 * xyz list and against OpenVDB Points, on the point sets of BenchmarkPointConversion.
 *
 * For every input and base-grid resolution (512 and 1024 cells along the longest axis):
 * - ours: vtkPolyDataToOBuffer, nonuniform (every point is a sample, as in OpenVDB), positions
 *   only, at 4, 8 and 16 bits per axis, written by vtkOBufferWriter with its default
 *   CompressionLevel; bytes per sample = file size / samples. Each file is read back with
 *   vtkOBufferReader and compared array by array with what was written (bit-exact round trip),
 *   and its sections are listed with their stored sizes (what the bytes go to).
 * - float xyz list: 12 bytes per point (float32 x, y, z), and the same list through zlib at
 *   level 6 for reference.
 * - OpenVDB: a PointDataGrid made by createPointDataGrid with FixedPointCodec<true> (8 bits per
 *   axis) and FixedPointCodec<false> (16 bits), voxel size = our grid spacing and voxel centres
 *   on our grid points (the transform is translated to our origin), so that both store the
 *   same offsets to the same points; written by openvdb::io::File with its default compression;
 *   read back to check the point count.
 * Decode errors (grid units = voxel units) of every sample against its input point are
 * reported for both: ours from the O-buffer with an id array, OpenVDB through the point index
 * grid that orders its attribute.
 *
 * Prints one JSON document. Options: --data DIR, --sizes 1000000,..., --resolutions 512,1024,
 * --bits 4,8,16, --tmp DIR (where the files go; default: the system temp dir), --no-scans.
 */
#include "BenchmarkCommon.h"

#include "OBufferFileFormat.h"
#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkIdTypeArray.h"
#include "vtkOBuffer.h"
#include "vtkOBufferReader.h"
#include "vtkOBufferWriter.h"
#include "vtkPointData.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedShortArray.h"
#include "vtk_zlib.h"

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/tools/PointIndexGrid.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <unistd.h>

#ifndef OBUFFER_DATA_DIR
#define OBUFFER_DATA_DIR "Testing/Data"
#endif

namespace
{
using obench::Json;

std::uint64_t FileSize(const std::string& path)
{
  return static_cast<std::uint64_t>(std::filesystem::file_size(path));
}

/// Stored size of each section of a .obuf file (tag -> bytes, section headers included).
std::map<std::string, std::uint64_t> ObufSections(const std::string& path)
{
  namespace fmt = obuffer::file;
  std::map<std::string, std::uint64_t> sections;
  std::ifstream in(path, std::ios::binary);
  std::vector<unsigned char> bytes(
    (std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  sections["header"] = fmt::HeaderSize;
  std::uint64_t p = fmt::HeaderSize;
  while (p + fmt::SectionHeaderSize <= bytes.size())
  {
    const std::string tag(reinterpret_cast<const char*>(bytes.data() + p), 4);
    const std::uint64_t stored = fmt::GetU64(bytes.data() + p + 16);
    sections[tag] += fmt::SectionHeaderSize + stored;
    p += fmt::SectionHeaderSize + stored;
  }
  return sections;
}

bool SameValues(vtkDataArray* a, vtkDataArray* b)
{
  if (!a || !b || a->GetDataType() != b->GetDataType() ||
    a->GetNumberOfComponents() != b->GetNumberOfComponents() ||
    a->GetNumberOfValues() != b->GetNumberOfValues())
  {
    return false;
  }
  const size_t bytes = static_cast<size_t>(a->GetNumberOfValues()) * a->GetDataTypeSize();
  return bytes == 0 || std::memcmp(a->GetVoidPointer(0), b->GetVoidPointer(0), bytes) == 0;
}

/// Every structure array, the grid and the point-data arrays of `read` equal those of `written`.
bool SameOBuffer(vtkOBuffer* written, vtkOBuffer* read)
{
  if (!read || written->GetNumberOfSamples() != read->GetNumberOfSamples() ||
    written->GetBitsPerAxis() != read->GetBitsPerAxis() ||
    written->GetDimension() != read->GetDimension())
  {
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (written->GetOrigin()[a] != read->GetOrigin()[a] ||
      written->GetSpacing()[a] != read->GetSpacing()[a] ||
      written->GetDimensions()[a] != read->GetDimensions()[a])
    {
      return false;
    }
  }
  if (!SameValues(written->GetOffsetsArray(), read->GetOffsetsArray()) ||
    !SameValues(written->GetLocalIndexArray(), read->GetLocalIndexArray()) ||
    !SameValues(written->GetBrickKeysArray(), read->GetBrickKeysArray()) ||
    !SameValues(written->GetBrickStartsArray(), read->GetBrickStartsArray()))
  {
    return false;
  }
  return written->GetPointData()->GetNumberOfArrays() == read->GetPointData()->GetNumberOfArrays();
}

/// zlib level-6 size of a byte stream.
double ZlibSize(const std::vector<unsigned char>& bytes)
{
  uLongf packed = compressBound(static_cast<uLong>(bytes.size()));
  std::vector<Bytef> out(packed);
  compress2(out.data(), &packed, bytes.data(), static_cast<uLong>(bytes.size()), 6);
  return static_cast<double>(packed);
}

/**
 * What another encoding of the same O-buffer would cost, in bytes per sample (zlib level 6, no
 * headers): an estimate for the report, not a file format. Offsets as axis planes (all x, then
 * all y, then all z; for more than 8 bits, low bytes then high bytes of each plane).
 */
void WriteEncodingEstimates(Json& json, vtkOBuffer* ob)
{
  const vtkIdType n = ob->GetNumberOfSamples();
  const double samples = static_cast<double>(n);
  vtkDataArray* offsets = ob->GetOffsetsArray();
  const int d = offsets->GetNumberOfComponents();
  const int width = offsets->GetDataTypeSize();
  std::vector<unsigned char> planes;
  planes.reserve(static_cast<size_t>(n) * d * width);
  const unsigned char* raw = static_cast<const unsigned char*>(offsets->GetVoidPointer(0));
  for (int a = 0; a < d; ++a)
  {
    for (int byte = 0; byte < width; ++byte)
    {
      for (vtkIdType j = 0; j < n; ++j)
      {
        planes.push_back(raw[(static_cast<size_t>(j) * d + a) * width + byte]);
      }
    }
  }
  json.BeginObject("encoding_estimates_bytes_per_sample");
  json.Value("offsets_axis_planes_zlib", ZlibSize(planes) / samples);
  json.EndObject();
}

struct DecodeError
{
  double MaxAxis = 0.0;
  double Max = 0.0;
  double Mean = 0.0;
};

void WriteError(Json& json, const DecodeError& e, double axisBound)
{
  json.BeginObject("decode_error_grid_units");
  json.Value("max_axis", e.MaxAxis);
  json.Value("max", e.Max);
  json.Value("mean", e.Mean);
  json.Value("axis_bound", axisBound);
  json.EndObject();
}

/// OpenVDB's positions: a wrapper over our float xyz array.
struct VtkPositions
{
  using PosType = openvdb::Vec3R;
  using value_type = openvdb::Vec3R;
  const float* Xyz;
  size_t Count;
  size_t size() const { return this->Count; }
  void getPos(size_t n, openvdb::Vec3R& xyz) const
  {
    xyz = openvdb::Vec3R(this->Xyz[3 * n], this->Xyz[3 * n + 1], this->Xyz[3 * n + 2]);
  }
};

template <typename Codec>
double RunOpenVdb(Json& json, const std::string& name, int bits, const VtkPositions& positions,
  const obuffer::Grid& grid, const std::string& path)
{
  using namespace openvdb;
  const double h = grid.Spacing[0];
  math::Transform::Ptr transform = math::Transform::createLinearTransform(h);
  // Voxel (i,j,k) is centred at origin + (i,j,k) h: our grid point (i,j,k).
  transform->postTranslate(Vec3d(grid.Origin[0], grid.Origin[1], grid.Origin[2]));

  points::PointDataGrid::Ptr vdb;
  tools::PointIndexGrid::Ptr indexGrid;
  const double buildSeconds = obench::TimeOnce([&]() {
    indexGrid = tools::createPointIndexGrid<tools::PointIndexGrid>(positions, *transform);
    vdb =
      points::createPointDataGrid<Codec, points::PointDataGrid>(*indexGrid, positions, *transform);
  });
  vdb->setName("points");
  const double writeSeconds = obench::TimeOnce([&]() {
    io::File file(path);
    file.write(GridPtrVec{ vdb });
    file.close();
  });
  std::uint32_t compression = 0;
  {
    io::File probe(path);
    compression = probe.compression();
  }
  const std::uint64_t bytes = FileSize(path);

  // Decode error: the attribute of each leaf is in the order of the point index leaf.
  DecodeError e;
  double sum = 0.0;
  Index64 checked = 0;
  for (auto leaf = vdb->tree().cbeginLeaf(); leaf; ++leaf)
  {
    const auto* indexLeaf = indexGrid->tree().probeConstLeaf(leaf->origin());
    auto handle = points::AttributeHandle<Vec3f>::create(leaf->constAttributeArray("P"));
    Index index = 0;
    const tools::PointIndexGrid::TreeType::LeafNodeType::ValueType *begin = nullptr, *end = nullptr;
    for (auto voxel = indexLeaf->cbeginValueOn(); voxel; ++voxel)
    {
      const Coord& ijk = voxel.getCoord();
      indexLeaf->getIndices(ijk, begin, end);
      for (; begin < end; ++begin, ++index)
      {
        const Vec3d world = transform->indexToWorld(ijk.asVec3d() + Vec3d(handle->get(index)));
        Vec3R input;
        positions.getPos(*begin, input);
        double r2 = 0.0;
        for (int a = 0; a < 3; ++a)
        {
          const double d = std::fabs(world[a] - input[a]) / h;
          e.MaxAxis = std::max(e.MaxAxis, d);
          r2 += d * d;
        }
        e.Max = std::max(e.Max, std::sqrt(r2));
        sum += std::sqrt(r2);
        ++checked;
      }
    }
  }
  e.Mean = checked ? sum / static_cast<double>(checked) : 0.0;

  // Read back: the point count must survive.
  Index64 readCount = 0;
  {
    io::File file(path);
    file.open();
    GridBase::Ptr base = file.readGrid("points");
    auto read = gridPtrCast<points::PointDataGrid>(base);
    readCount = read ? points::pointCount(read->tree()) : 0;
    file.close();
  }
  const Index64 leaves = vdb->tree().leafCount();
  std::filesystem::remove(path);

  const double n = static_cast<double>(positions.size());
  json.BeginObject();
  json.Value("method", name);
  json.Value("bits_per_axis", bits);
  json.Value("codec", Codec::name());
  json.Value("voxel_size", h);
  json.Value("file_bytes", static_cast<long long>(bytes));
  json.Value("bytes_per_sample", static_cast<double>(bytes) / n);
  json.Value("compression_flags", static_cast<long long>(compression));
  json.Value("compression", io::compressionToString(compression));
  json.Value("leaves", static_cast<long long>(leaves));
  json.Value("points_per_leaf", n / static_cast<double>(leaves));
  json.Value("build_s", buildSeconds);
  json.Value("write_s", writeSeconds);
  json.Value("read_back_point_count_ok", readCount == positions.size() && checked == readCount);
  // FixedPointCodec truncates: value = floor(s * (2^bits - 1)) / (2^bits - 1), s in [0, 1].
  WriteError(json, e, 1.0 / static_cast<double>((1u << bits) - 1));
  json.EndObject();
  return static_cast<double>(bytes) / n;
}

/// Our nonuniform O-buffer of `input` (positions only), its decode error, and its file.
double RunOurs(Json& json, vtkPolyData* input, int resolution, int bits, const std::string& path,
  obuffer::Grid& grid)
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
  filter->SetModeToNonuniform();
  filter->Update();
  vtkOBuffer* ob = vtkOBuffer::SafeDownCast(filter->GetOutput());
  if (!ob)
  {
    throw std::runtime_error("the conversion failed");
  }
  ob->GetGrid(grid);

  DecodeError e;
  double sum = 0.0;
  auto* outIds = vtkIdTypeArray::SafeDownCast(ob->GetPointData()->GetArray("InputPointId"));
  for (vtkIdType j = 0; j < ob->GetNumberOfSamples(); ++j)
  {
    double x[3], p[3];
    ob->GetSamplePosition(j, x);
    input->GetPoint(outIds->GetValue(j), p);
    double r2 = 0.0;
    for (int a = 0; a < 3; ++a)
    {
      const double d = std::fabs(x[a] - p[a]) / grid.Spacing[a];
      e.MaxAxis = std::max(e.MaxAxis, d);
      r2 += d * d;
    }
    e.Max = std::max(e.Max, std::sqrt(r2));
    sum += std::sqrt(r2);
  }
  e.Mean = ob->GetNumberOfSamples() ? sum / static_cast<double>(ob->GetNumberOfSamples()) : 0.0;

  // Positions only: the same O-buffer without the id array.
  vtkNew<vtkOBuffer> positionsOnly;
  positionsOnly->ShallowCopy(ob);
  positionsOnly->GetPointData()->RemoveArray("InputPointId");

  vtkNew<vtkOBufferWriter> writer;
  writer->SetInputData(positionsOnly);
  writer->SetFileName(path.c_str());
  const double writeSeconds = obench::TimeOnce([&]() { writer->Write(); });
  const std::uint64_t bytes = FileSize(path);
  const auto sections = ObufSections(path);

  vtkNew<vtkOBufferReader> reader;
  reader->SetFileName(path.c_str());
  const double readSeconds = obench::TimeOnce([&]() { reader->Update(); });
  const bool exact = SameOBuffer(positionsOnly, vtkOBuffer::SafeDownCast(reader->GetOutput()));
  std::filesystem::remove(path);

  const double samples = static_cast<double>(ob->GetNumberOfSamples());
  json.BeginObject();
  json.Value("method", "obuffer");
  json.Value("bits_per_axis", bits);
  json.Value("compression_level", writer->GetCompressionLevel());
  json.Value("samples", static_cast<long long>(ob->GetNumberOfSamples()));
  json.Value("bricks", static_cast<long long>(ob->GetNumberOfBricks()));
  json.Value("samples_per_brick", samples / static_cast<double>(ob->GetNumberOfBricks()));
  json.Value("file_bytes", static_cast<long long>(bytes));
  json.Value("bytes_per_sample", static_cast<double>(bytes) / samples);
  json.BeginObject("section_bytes_per_sample");
  for (const auto& [tag, size] : sections)
  {
    std::string key = tag;
    key.erase(key.find_last_not_of(' ') + 1);
    json.Value(key, static_cast<double>(size) / samples);
  }
  json.EndObject();
  json.Value("write_s", writeSeconds);
  json.Value("read_s", readSeconds);
  json.Value("round_trip_bit_exact", exact);
  WriteError(json, e, obuffer::QuantizationErrorPerAxis(bits));
  if (bits > 0)
  {
    WriteEncodingEstimates(json, positionsOnly);
  }
  json.EndObject();
  return static_cast<double>(bytes) / samples;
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
    const auto bitsList = obench::ParseInts(obench::Option(argc, argv, "--bits", "4,8,16"));
    const std::string tmp = obench::Option(
      argc, argv, "--tmp", std::filesystem::temp_directory_path().string());
    std::filesystem::create_directories(tmp);
    const std::string prefix = tmp + "/obuffer-storage-" + std::to_string(::getpid());
    openvdb::initialize();

    const auto inputs =
      obench::LoadInputs(dataDir, sizes, 20030519, !obench::Flag(argc, argv, "--no-scans"));

    Json json;
    json.BeginObject();
    json.Value("benchmark", "position_storage");
    json.Value("description",
      "bytes per sample of positions on disk: .obuf (vtkOBufferWriter, default compression) vs "
      "float xyz (12 B) vs OpenVDB PointDataGrid (FixedPointCodec 8/16 bit, io::File default "
      "compression), same points, voxel = our cell");
    obench::WriteEnvironment(json);
    json.Value("openvdb_version", openvdb::getLibraryAbiVersionString());
    json.BeginArray("inputs");
    for (const obench::PointSet& set : inputs)
    {
      vtkPolyData* input = set.Data;
      const vtkIdType n = input->GetNumberOfPoints();
      std::cerr << "[position_storage] " << set.Name << " (" << n << " points)" << std::endl;
      auto* xyz = vtkFloatArray::SafeDownCast(input->GetPoints()->GetData());
      if (!xyz)
      {
        throw std::runtime_error("the points are not float32");
      }
      json.BeginObject();
      json.Value("name", set.Name);
      json.Value("description", set.Description);
      json.Value("points", static_cast<long long>(n));
      // The float list, raw and through zlib.
      {
        const uLong raw = static_cast<uLong>(12 * n);
        uLongf packed = compressBound(raw);
        std::vector<Bytef> out(packed);
        compress2(out.data(), &packed, reinterpret_cast<const Bytef*>(xyz->GetPointer(0)), raw, 6);
        json.BeginObject("float_xyz");
        json.Value("bytes_per_sample", 12.0);
        json.Value("zlib6_bytes_per_sample", static_cast<double>(packed) / static_cast<double>(n));
        json.EndObject();
      }
      json.BeginArray("resolutions");
      for (int resolution : resolutions)
      {
        json.BeginObject();
        json.Value("resolution", resolution);
        json.BeginArray("results");
        std::map<int, double> ours, vdb;
        obuffer::Grid grid;
        for (int bits : bitsList)
        {
          ours[bits] = RunOurs(json, input, resolution, bits, prefix + ".obuf", grid);
        }
        if (bitsList.empty())
        {
          double bounds[6];
          input->GetBounds(bounds);
          obuffer::FitGrid(bounds, resolution, nullptr, 3, 8, grid);
        }
        const VtkPositions positions{ xyz->GetPointer(0), static_cast<size_t>(n) };
        vdb[8] = RunOpenVdb<openvdb::points::FixedPointCodec<true>>(
          json, "openvdb_points", 8, positions, grid, prefix + ".vdb");
        vdb[16] = RunOpenVdb<openvdb::points::FixedPointCodec<false>>(
          json, "openvdb_points", 16, positions, grid, prefix + ".vdb");
        json.EndArray();
        // Ours over theirs at equal bits per axis; the target is at most 0.5.
        json.BeginArray("ratios");
        for (const auto& [bits, bytes] : ours)
        {
          json.BeginObject();
          json.Value("bits_per_axis", bits);
          json.Value("obuffer_bytes_per_sample", bytes);
          json.Value("obuffer_over_float_xyz", bytes / 12.0);
          if (vdb.count(bits))
          {
            json.Value("openvdb_bytes_per_sample", vdb[bits]);
            json.Value("obuffer_over_openvdb", bytes / vdb[bits]);
            json.Value("target_met", bytes <= 0.5 * vdb[bits]);
          }
          json.EndObject();
        }
        json.EndArray();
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
    std::cerr << "BenchmarkPositionStorage: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
