// SPDX-License-Identifier: BSD-3-Clause
// vtkRangeGridPLYReader on the Stanford bunny range scans (Testing/Data/bunny_scans), checked
// against vtkPLYReader's points, an independent application of the bun.conf pose, the zippered
// reconstruction, and hand-made files for every way a file can be wrong.
#include "OBufferTestUtilities.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkKdTreePointLocator.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkOBJReader.h"
#include "vtkPLYReader.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkRangeGridPLYReader.h"
#include "vtkStringArray.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace
{
const std::string Data = OBUFFER_DATA_DIR;
const std::string Scans = Data + "/bunny_scans/";
const std::string Temp = OBUFFER_TEMP_DIR;

struct Read
{
  vtkSmartPointer<vtkImageData> Image;
  int Errors = 0;
  std::string Message;
};

Read ReadScan(const std::string& file, const std::string& conf = "", const char* scanName = nullptr)
{
  vtkNew<vtkRangeGridPLYReader> reader;
  vtkNew<obuffer_test::ErrorObserver> errors;
  errors->Watch(reader);
  errors->Watch(reader->GetExecutive());
  reader->SetFileName(file.c_str());
  if (!conf.empty())
  {
    reader->SetConfFileName(conf.c_str());
  }
  reader->SetScanName(scanName);
  reader->Update();
  Read r;
  r.Image = reader->GetOutput();
  r.Errors = errors->Errors;
  r.Message = reader->GetLastError();
  return r;
}

vtkSmartPointer<vtkPolyData> ReadPLYPoints(const std::string& file)
{
  vtkNew<vtkPLYReader> ply;
  ply->SetFileName(file.c_str());
  ply->Update();
  return ply->GetOutput();
}

/// R^T p + t with R from the quaternion (x, y, z, w), written out independently of the reader.
void Pose(const double t[3], const double q[4], const double p[3], double out[3])
{
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const double x = q[0] / n, y = q[1] / n, z = q[2] / n, w = q[3] / n;
  // Rotation of a vector by a unit quaternion is R v; R^T v is the rotation by its conjugate.
  const double cx = -x, cy = -y, cz = -z;
  // v' = v + 2 w' (u x v) + 2 u x (u x v), u = (cx, cy, cz), w' = w.
  const double u[3] = { cx, cy, cz };
  double uv[3], uuv[3];
  vtkMath::Cross(u, p, uv);
  vtkMath::Cross(u, uv, uuv);
  for (int a = 0; a < 3; ++a)
  {
    out[a] = p[a] + 2.0 * w * uv[a] + 2.0 * uuv[a] + t[a];
  }
}

void WriteFile(const std::string& path, const std::string& bytes)
{
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string ReadBytes(const std::string& path)
{
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

template <typename T>
void Append(std::string& bytes, T value)
{
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T)); // the test machine is little-endian (x86-64)
  bytes.append(b, sizeof(T));
}

/// A 3 x 2 range image: cells 0, 2, 3, 5 hold vertices 0..3, in that order.
std::string SmallFile(const std::string& header)
{
  std::string bytes = header;
  for (int v = 0; v < 4; ++v)
  {
    Append<float>(bytes, static_cast<float>(v));
    Append<float>(bytes, static_cast<float>(10 + v));
    Append<float>(bytes, static_cast<float>(20 + v));
  }
  const int cell[6] = { 0, -1, 1, 2, -1, 3 };
  for (int c : cell)
  {
    Append<std::uint8_t>(bytes, c < 0 ? 0 : 1);
    if (c >= 0)
    {
      Append<std::int32_t>(bytes, c);
    }
  }
  return bytes;
}

const char* SmallHeader = "ply\nformat binary_little_endian 1.0\nobj_info num_cols 3\n"
                          "obj_info num_rows 2\nelement vertex 4\nproperty float x\n"
                          "property float y\nproperty float z\nelement range_grid 6\n"
                          "property list uchar int vertex_indices\nend_header\n";
} // namespace

// bun000: a 512 x 400 point image whose valid pixels, in row-major order, are vtkPLYReader's
// points in file order (for these files the grid lists the vertices in that order).
TEST(RangeGridReader, Bun000MatchesPLYReader)
{
  Read r = ReadScan(Scans + "bun000.ply");
  ASSERT_EQ(r.Errors, 0) << r.Message;
  vtkImageData* image = r.Image;
  int dims[3];
  image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 512);
  EXPECT_EQ(dims[1], 400);
  EXPECT_EQ(dims[2], 1);
  vtkDataArray* points = image->GetPointData()->GetArray("Points");
  vtkDataArray* valid = image->GetPointData()->GetArray("Valid");
  ASSERT_NE(points, nullptr);
  ASSERT_NE(valid, nullptr);
  EXPECT_EQ(points->GetNumberOfComponents(), 3);
  EXPECT_EQ(image->GetPointData()->GetScalars(), valid);
  auto ply = ReadPLYPoints(Scans + "bun000.ply");
  ASSERT_EQ(ply->GetNumberOfPoints(), 40256);
  vtkIdType next = 0;
  for (vtkIdType p = 0; p < 512 * 400; ++p)
  {
    double x[3];
    points->GetTuple(p, x);
    if (valid->GetComponent(p, 0) == 0.0)
    {
      ASSERT_TRUE(std::isnan(x[0]) && std::isnan(x[1]) && std::isnan(x[2])) << p;
      continue;
    }
    ASSERT_LT(next, ply->GetNumberOfPoints());
    double y[3];
    ply->GetPoint(next++, y);
    ASSERT_EQ(x[0], y[0]) << p; // the same float32 values, bit for bit
    ASSERT_EQ(x[1], y[1]) << p;
    ASSERT_EQ(x[2], y[2]) << p;
  }
  EXPECT_EQ(next, 40256);
  vtkDataArray* pose =
    vtkDataArray::SafeDownCast(image->GetFieldData()->GetAbstractArray("ScanToWorld"));
  ASSERT_NE(pose, nullptr);
  ASSERT_EQ(pose->GetNumberOfComponents(), 16);
  for (int i = 0; i < 16; ++i)
  {
    EXPECT_EQ(pose->GetComponent(0, i), i % 5 == 0 ? 1.0 : 0.0);
  }
  auto* name = vtkStringArray::SafeDownCast(image->GetFieldData()->GetAbstractArray("ScanName"));
  ASSERT_NE(name, nullptr);
  EXPECT_EQ(name->GetValue(0), "bun000.ply");
  EXPECT_EQ(vtkRangeGridPLYReader::CanReadFile((Scans + "bun000.ply").c_str()), 1);
  EXPECT_EQ(vtkRangeGridPLYReader::CanReadFile((Data + "/meshes/stanford-bunny.obj").c_str()), 0);
}

// The pose of bun.conf: every point is R^T p + t (numbers of bun.conf copied here), and with it
// bun045 lands on the zippered reconstruction, where R p + t does not.
TEST(RangeGridReader, PoseFromConf)
{
  Read raw = ReadScan(Scans + "bun045.ply");
  Read posed = ReadScan(Scans + "bun045.ply", Scans + "bun.conf");
  ASSERT_EQ(raw.Errors + posed.Errors, 0) << posed.Message;
  const double t[3] = { -0.0520211, -0.000383981, -0.0109223 };
  const double q[4] = { 0.00548449, -0.294635, -0.0038555, 0.955586 };
  vtkDataArray* a = raw.Image->GetPointData()->GetArray("Points");
  vtkDataArray* b = posed.Image->GetPointData()->GetArray("Points");
  vtkDataArray* valid = posed.Image->GetPointData()->GetArray("Valid");
  std::vector<double> world;
  double worst = 0.0;
  for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
  {
    double x[3], y[3], expected[3];
    a->GetTuple(p, x);
    b->GetTuple(p, y);
    if (valid->GetComponent(p, 0) == 0.0)
    {
      ASSERT_TRUE(std::isnan(y[0]));
      continue;
    }
    Pose(t, q, x, expected);
    worst = std::max(worst, std::sqrt(vtkMath::Distance2BetweenPoints(y, expected)));
    world.insert(world.end(), y, y + 3);
  }
  EXPECT_LE(worst, 1e-7); // float rounding of coordinates below 0.2 m: at most ~1.5e-8 per axis
  EXPECT_EQ(static_cast<vtkIdType>(world.size() / 3), 40097);
  vtkDataArray* pose =
    vtkDataArray::SafeDownCast(posed.Image->GetFieldData()->GetAbstractArray("ScanToWorld"));
  double R[3][3];
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      R[r][c] = pose->GetComponent(0, 4 * r + c);
    }
    EXPECT_NEAR(pose->GetComponent(0, 4 * r + 3), t[r], 1e-15);
  }
  EXPECT_NEAR(vtkMath::Determinant3x3(R), 1.0, 1e-12);

  // Against the reconstruction's vertices (stanford-bunny.obj, the zippered mesh): median
  // nearest-vertex distance below 1 mm with R^T p + t (the data README measured 0.52-0.57 mm),
  // above 5 mm with R p + t.
  vtkNew<vtkOBJReader> obj;
  obj->SetFileName((Data + "/meshes/stanford-bunny.obj").c_str());
  obj->Update();
  vtkNew<vtkKdTreePointLocator> locator;
  locator->SetDataSet(obj->GetOutput());
  locator->BuildLocator();
  auto median = [&](bool transpose) {
    std::vector<double> d;
    double qq[4] = { q[0], q[1], q[2], q[3] };
    if (!transpose)
    {
      for (int k = 0; k < 3; ++k)
      {
        qq[k] = -qq[k]; // the conjugate rotation: R p instead of R^T p
      }
    }
    for (vtkIdType p = 0; p < a->GetNumberOfTuples(); p += 7)
    {
      if (valid->GetComponent(p, 0) == 0.0)
      {
        continue;
      }
      double x[3], y[3];
      a->GetTuple(p, x);
      Pose(t, qq, x, y);
      double dist2;
      locator->FindClosestPointWithinRadius(1.0, y, dist2);
      d.push_back(std::sqrt(dist2));
    }
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    return d[d.size() / 2];
  };
  EXPECT_LT(median(true), 1.0e-3);
  EXPECT_GT(median(false), 5.0e-3);

  // The identity pose of bun000 leaves its points unchanged; ScanName finds a scan with or
  // without ".ply".
  Read bun000 = ReadScan(Scans + "bun000.ply", Scans + "bun.conf");
  Read plain = ReadScan(Scans + "bun000.ply");
  vtkDataArray* u = bun000.Image->GetPointData()->GetArray("Points");
  vtkDataArray* v = plain.Image->GetPointData()->GetArray("Points");
  for (vtkIdType p = 0; p < u->GetNumberOfTuples(); p += 13)
  {
    for (int c = 0; c < 3; ++c)
    {
      const double x = u->GetComponent(p, c), y = v->GetComponent(p, c);
      ASSERT_TRUE(x == y || (std::isnan(x) && std::isnan(y)));
    }
  }
  Read named = ReadScan(Scans + "bun045.ply", Scans + "bun.conf", "bun045");
  ASSERT_EQ(named.Errors, 0) << named.Message;
  vtkDataArray* n = named.Image->GetPointData()->GetArray("Points");
  for (vtkIdType p = 0; p < n->GetNumberOfTuples(); p += 101)
  {
    if (valid->GetComponent(p, 0) != 0.0)
    {
      ASSERT_EQ(n->GetComponent(p, 0), b->GetComponent(p, 0)) << p;
    }
  }
}

// A hand-made file: other properties become arrays, other elements (with lists) are skipped,
// double coordinates and \r\n header lines are read.
TEST(RangeGridReader, OtherPropertiesAndElements)
{
  std::string header = "ply\r\nformat binary_little_endian 1.0\r\ncomment made by the test\r\n"
                       "obj_info num_cols 3\r\nobj_info num_rows 2\r\nelement face 2\r\n"
                       "property list uchar int vertex_indices\r\nproperty short tag\r\n"
                       "element vertex 4\r\nproperty double x\r\nproperty double y\r\n"
                       "property double z\r\nproperty float confidence\r\n"
                       "element range_grid 6\r\nproperty list uchar int vertex_indices\r\n"
                       "end_header\r\n";
  std::string bytes = header;
  for (int f = 0; f < 2; ++f) // two faces: a triangle and a quad, then a tag
  {
    const int n = 3 + f;
    Append<std::uint8_t>(bytes, static_cast<std::uint8_t>(n));
    for (int k = 0; k < n; ++k)
    {
      Append<std::int32_t>(bytes, k);
    }
    Append<std::int16_t>(bytes, static_cast<std::int16_t>(-7));
  }
  for (int v = 0; v < 4; ++v)
  {
    Append<double>(bytes, 0.125 + v);
    Append<double>(bytes, 1.0 / 3.0 + v);
    Append<double>(bytes, -2.5 * v);
    Append<float>(bytes, 0.25f * static_cast<float>(v));
  }
  const int cell[6] = { 3, -1, 0, -1, 2, 1 };
  for (int c : cell)
  {
    Append<std::uint8_t>(bytes, c < 0 ? 0 : 1);
    if (c >= 0)
    {
      Append<std::int32_t>(bytes, c);
    }
  }
  const std::string path = Temp + "/rangegrid_other.ply";
  WriteFile(path, bytes);
  Read r = ReadScan(path);
  ASSERT_EQ(r.Errors, 0) << r.Message;
  int dims[3];
  r.Image->GetDimensions(dims);
  EXPECT_EQ(dims[0], 3);
  EXPECT_EQ(dims[1], 2);
  vtkDataArray* points = r.Image->GetPointData()->GetArray("Points");
  vtkDataArray* confidence = r.Image->GetPointData()->GetArray("confidence");
  ASSERT_NE(confidence, nullptr);
  for (int p = 0; p < 6; ++p)
  {
    if (cell[p] < 0)
    {
      EXPECT_TRUE(std::isnan(points->GetComponent(p, 0)));
      EXPECT_TRUE(std::isnan(confidence->GetComponent(p, 0)));
      continue;
    }
    const int v = cell[p];
    EXPECT_EQ(points->GetComponent(p, 0), static_cast<double>(static_cast<float>(0.125 + v)));
    EXPECT_EQ(points->GetComponent(p, 1), static_cast<double>(static_cast<float>(1.0 / 3.0 + v)));
    EXPECT_EQ(points->GetComponent(p, 2), -2.5 * v);
    EXPECT_EQ(confidence->GetComponent(p, 0), 0.25 * v);
  }
  vtkNew<vtkRangeGridPLYReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  EXPECT_EQ(reader->GetNumberOfValidPixels(), 4);
}

// Every kind of bad file or conf is a clear error with an empty output.
TEST(RangeGridReader, BadFilesAreClearErrors)
{
  struct Case
  {
    const char* Name;
    std::string Bytes;
    const char* Expect; // a word the message must contain
    bool Header;        // a problem of the header alone, which CanReadFile sees too
  };
  const std::string good = SmallFile(SmallHeader);
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string h = SmallHeader;
    h.replace(h.find(from), from.size(), to);
    return SmallFile(h);
  };
  const std::string bun = ReadBytes(Scans + "bun000.ply");
  std::vector<Case> cases = {
    { "ascii", replaced("binary_little_endian", "ascii"), "ascii", true },
    { "bigendian", replaced("binary_little_endian", "binary_big_endian"), "binary_big_endian",
      true },
    { "version", replaced("1.0", "2.0"), "version", true },
    { "magic", "plx\n" + good.substr(4), "magic", true },
    { "truncated", bun.substr(0, bun.size() / 2), "truncated", false },
    { "truncated-end", bun.substr(0, bun.size() - 3), "ends inside element 'range_grid'", false },
    { "truncated-header", bun.substr(0, 200), "end_header", true },
    { "trailing", good + "xyz", "follow the last element", false },
    { "gridsize", replaced("num_rows 2", "num_rows 3"), "num_cols x num_rows", true },
    { "nogridsize", replaced("obj_info num_rows 2\n", ""), "grid size", true },
    { "nox", replaced("property float x", "property float w"), "no x", true },
    { "nogrid", replaced("element range_grid 6\nproperty list uchar int vertex_indices\n", ""),
      "range_grid", true },
    { "huge", replaced("element vertex 4", "element vertex 999999999999999"), "bytes left", false },
    { "keyword", replaced("end_header", "bogus line\nend_header"), "bogus", true },
    { "floatlist", replaced("list uchar int", "list uchar float"), "floating-point", true },
  };
  // A cell listing two vertices, and a vertex index out of range.
  {
    std::string bytes = SmallHeader;
    bytes += good.substr(std::strlen(SmallHeader), 48);
    Append<std::uint8_t>(bytes, 2);
    Append<std::int32_t>(bytes, 0);
    Append<std::int32_t>(bytes, 1);
    for (int c = 0; c < 5; ++c)
    {
      Append<std::uint8_t>(bytes, 0);
    }
    cases.push_back({ "twovertices", bytes, "lists 2 vertices", false });
    std::string out = SmallHeader;
    out += good.substr(std::strlen(SmallHeader), 48);
    Append<std::uint8_t>(out, 1);
    Append<std::int32_t>(out, 4);
    for (int c = 0; c < 5; ++c)
    {
      Append<std::uint8_t>(out, 0);
    }
    cases.push_back({ "index", out, "refers to vertex 4", false });
  }
  // The small file itself is good.
  WriteFile(Temp + "/rangegrid_good.ply", good);
  Read ok = ReadScan(Temp + "/rangegrid_good.ply");
  ASSERT_EQ(ok.Errors, 0) << ok.Message;
  EXPECT_EQ(ok.Image->GetNumberOfPoints(), 6);
  for (const Case& c : cases)
  {
    const std::string path = Temp + "/rangegrid_bad_" + c.Name + ".ply";
    WriteFile(path, c.Bytes);
    Read r = ReadScan(path);
    EXPECT_GT(r.Errors, 0) << c.Name;
    EXPECT_EQ(r.Image->GetNumberOfPoints(), 0) << c.Name;
    EXPECT_NE(r.Message.find(c.Expect), std::string::npos) << c.Name << ": " << r.Message;
    EXPECT_EQ(vtkRangeGridPLYReader::CanReadFile(path.c_str()), c.Header ? 0 : 1) << c.Name;
  }
  // Files that are not there, or are directories.
  for (const std::string& path : { Temp + "/no_such_file.ply", Temp })
  {
    Read r = ReadScan(path);
    EXPECT_GT(r.Errors, 0) << path;
    EXPECT_EQ(r.Image->GetNumberOfPoints(), 0) << path;
  }
  // Conf files: no line for the scan, a malformed bmesh line, a zero quaternion.
  const std::vector<std::pair<std::string, const char*>> confs = {
    { "bmesh other.ply 0 0 0 0 0 0 1\n", "no bmesh line" },
    { "bmesh rangegrid_good.ply 0 0 zero 0 0 0 1\n", "finite numbers" },
    { "bmesh rangegrid_good.ply 0 0 0 0 0 0 0\n", "quaternion is zero" },
  };
  for (const auto& conf : confs)
  {
    WriteFile(Temp + "/rangegrid.conf", conf.first);
    Read r = ReadScan(Temp + "/rangegrid_good.ply", Temp + "/rangegrid.conf");
    EXPECT_GT(r.Errors, 0) << conf.first;
    EXPECT_EQ(r.Image->GetNumberOfPoints(), 0) << conf.first;
    EXPECT_NE(r.Message.find(conf.second), std::string::npos) << r.Message;
  }
}
