// SPDX-License-Identifier: BSD-3-Clause
#include "vtkRangeGridPLYReader.h"

#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"
#include "vtkUnsignedCharArray.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkRangeGridPLYReader);

namespace
{
struct ReadError
{
  std::string Message;
};

[[noreturn]] void Fail(const std::string& message)
{
  throw ReadError{ message };
}

/// The largest file the reader accepts.
constexpr std::uint64_t MaximumFileSize = std::uint64_t(1) << 31;
/// The largest header it looks for end_header in.
constexpr std::size_t MaximumHeaderSize = std::size_t(1) << 20;

enum class Type
{
  Int8,
  UInt8,
  Int16,
  UInt16,
  Int32,
  UInt32,
  Float32,
  Float64
};

bool ParseType(const std::string& name, Type& type, int& size)
{
  static const struct
  {
    const char* Name;
    Type T;
    int Size;
  } types[] = { { "char", Type::Int8, 1 }, { "int8", Type::Int8, 1 }, { "uchar", Type::UInt8, 1 },
    { "uint8", Type::UInt8, 1 }, { "short", Type::Int16, 2 }, { "int16", Type::Int16, 2 },
    { "ushort", Type::UInt16, 2 }, { "uint16", Type::UInt16, 2 }, { "int", Type::Int32, 4 },
    { "int32", Type::Int32, 4 }, { "uint", Type::UInt32, 4 }, { "uint32", Type::UInt32, 4 },
    { "float", Type::Float32, 4 }, { "float32", Type::Float32, 4 },
    { "double", Type::Float64, 8 }, { "float64", Type::Float64, 8 } };
  for (const auto& t : types)
  {
    if (name == t.Name)
    {
      type = t.T;
      size = t.Size;
      return true;
    }
  }
  return false;
}

bool IsInteger(Type t)
{
  return t != Type::Float32 && t != Type::Float64;
}

/// A little-endian value of type t at p (the caller checked the bytes are there).
double Decode(const unsigned char* p, Type t)
{
  auto le = [p](int n) {
    std::uint64_t v = 0;
    for (int k = n - 1; k >= 0; --k)
    {
      v = (v << 8) | p[k];
    }
    return v;
  };
  switch (t)
  {
    case Type::Int8:
      return static_cast<double>(static_cast<std::int8_t>(p[0]));
    case Type::UInt8:
      return static_cast<double>(p[0]);
    case Type::Int16:
      return static_cast<double>(static_cast<std::int16_t>(le(2)));
    case Type::UInt16:
      return static_cast<double>(static_cast<std::uint16_t>(le(2)));
    case Type::Int32:
      return static_cast<double>(static_cast<std::int32_t>(le(4)));
    case Type::UInt32:
      return static_cast<double>(static_cast<std::uint32_t>(le(4)));
    case Type::Float32:
    {
      const std::uint32_t bits = static_cast<std::uint32_t>(le(4));
      float f;
      std::memcpy(&f, &bits, 4);
      return static_cast<double>(f);
    }
    case Type::Float64:
    {
      const std::uint64_t bits = le(8);
      double d;
      std::memcpy(&d, &bits, 8);
      return d;
    }
  }
  return 0.0;
}

struct Property
{
  std::string Name;
  bool IsList = false;
  Type CountType = Type::UInt8;
  int CountSize = 0;
  Type ValueType = Type::UInt8;
  int ValueSize = 0;
};

struct Element
{
  std::string Name;
  std::uint64_t Count = 0;
  std::vector<Property> Properties;
  /// Bytes of one item without the list entries (its smallest possible size).
  std::uint64_t MinimumItemSize() const
  {
    std::uint64_t s = 0;
    for (const Property& p : this->Properties)
    {
      s += static_cast<std::uint64_t>(p.IsList ? p.CountSize : p.ValueSize);
    }
    return s;
  }
  bool HasLists() const
  {
    for (const Property& p : this->Properties)
    {
      if (p.IsList)
      {
        return true;
      }
    }
    return false;
  }
};

struct Header
{
  std::vector<Element> Elements;
  std::int64_t Columns = -1;
  std::int64_t Rows = -1;
  std::size_t BodyStart = 0;
  int Vertex = -1;    // index of the vertex element
  int RangeGrid = -1; // index of the range_grid element
};

std::vector<std::string> Split(const std::string& line)
{
  std::vector<std::string> tokens;
  std::istringstream in(line);
  std::string t;
  while (in >> t)
  {
    tokens.push_back(t);
  }
  return tokens;
}

bool ParseCount(const std::string& text, std::uint64_t& value)
{
  if (text.empty() || text.size() > 19 || text.find_first_not_of("0123456789") != std::string::npos)
  {
    return false;
  }
  value = std::stoull(text);
  return true;
}

/// Keep a name printable and short in messages.
std::string Printable(const std::string& s)
{
  std::string out;
  for (char c : s.substr(0, 64))
  {
    out += (c >= 32 && c < 127) ? c : '?';
  }
  return s.size() > 64 ? out + "..." : out;
}

/// Parse the header at the start of bytes (which must contain end_header).
Header ParseHeader(const std::string& bytes)
{
  Header h;
  std::size_t pos = 0;
  int lineNumber = 0;
  auto nextLine = [&](std::string& line) {
    const std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos || end > MaximumHeaderSize)
    {
      Fail(bytes.size() >= MaximumHeaderSize
          ? "no end_header line in the first 1 MiB: not a PLY file, or a damaged header"
          : "the header ends before its end_header line (truncated file?)");
    }
    line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    pos = end + 1;
    ++lineNumber;
  };
  std::string line;
  if (bytes.compare(0, 4, "ply\n") != 0 && bytes.compare(0, 5, "ply\r\n") != 0)
  {
    Fail("the file does not start with the PLY magic line \"ply\"");
  }
  nextLine(line);
  nextLine(line);
  std::vector<std::string> t = Split(line);
  if (t.size() != 3 || t[0] != "format")
  {
    Fail("line 2 must be the format line, e.g. \"format binary_little_endian 1.0\"");
  }
  if (t[1] == "ascii" || t[1] == "binary_big_endian")
  {
    Fail("the file is " + t[1] +
      " PLY; only binary_little_endian is supported (convert ASCII range scans with "
      "Testing/Data/ascii_ply_to_binary.py)");
  }
  if (t[1] != "binary_little_endian")
  {
    Fail("unknown PLY format '" + Printable(t[1]) + "'");
  }
  if (t[2] != "1.0")
  {
    Fail("unsupported PLY version '" + Printable(t[2]) + "' (1.0 is)");
  }
  for (;;)
  {
    nextLine(line);
    t = Split(line);
    const std::string where = " (header line " + std::to_string(lineNumber) + ")";
    if (t.empty())
    {
      continue;
    }
    if (t[0] == "end_header")
    {
      break;
    }
    if (t[0] == "comment")
    {
      continue;
    }
    if (t[0] == "obj_info")
    {
      if (t.size() >= 2 && (t[1] == "num_cols" || t[1] == "num_rows"))
      {
        std::uint64_t v = 0;
        if (t.size() != 3 || !ParseCount(t[2], v) || v == 0 || v > (1u << 30))
        {
          Fail("malformed obj_info " + t[1] + where + ": a count in 1..2^30 is expected");
        }
        (t[1] == "num_cols" ? h.Columns : h.Rows) = static_cast<std::int64_t>(v);
      }
      continue;
    }
    if (t[0] == "element")
    {
      Element e;
      if (t.size() != 3 || !ParseCount(t[2], e.Count))
      {
        Fail("malformed element line" + where + ": \"element <name> <count>\" is expected");
      }
      e.Name = t[1];
      h.Elements.push_back(e);
      continue;
    }
    if (t[0] == "property")
    {
      if (h.Elements.empty())
      {
        Fail("a property comes before any element" + where);
      }
      Property p;
      bool ok = false;
      if (t.size() == 5 && t[1] == "list")
      {
        p.IsList = true;
        ok = ParseType(t[2], p.CountType, p.CountSize) && IsInteger(p.CountType) &&
          ParseType(t[3], p.ValueType, p.ValueSize);
        p.Name = t[4];
      }
      else if (t.size() == 3)
      {
        ok = ParseType(t[1], p.ValueType, p.ValueSize);
        p.Name = t[2];
      }
      if (!ok)
      {
        Fail("malformed property line '" + Printable(line) + "'" + where);
      }
      h.Elements.back().Properties.push_back(p);
      continue;
    }
    Fail("unknown header keyword '" + Printable(t[0]) + "'" + where);
  }
  h.BodyStart = pos;
  for (std::size_t i = 0; i < h.Elements.size(); ++i)
  {
    const std::string& name = h.Elements[i].Name;
    if (name != "vertex" && name != "range_grid")
    {
      continue;
    }
    int& slot = name == "vertex" ? h.Vertex : h.RangeGrid;
    if (slot >= 0)
    {
      Fail("the header declares two '" + name + "' elements");
    }
    slot = static_cast<int>(i);
  }
  if (h.Vertex < 0)
  {
    Fail("no vertex element");
  }
  if (h.RangeGrid < 0)
  {
    Fail("no range_grid element: a plain point cloud or mesh (use vtkPLYReader)");
  }
  const Element& vertex = h.Elements[static_cast<size_t>(h.Vertex)];
  for (const char* axis : { "x", "y", "z" })
  {
    bool found = false;
    for (const Property& p : vertex.Properties)
    {
      if (p.Name == axis)
      {
        if (p.IsList)
        {
          Fail(std::string("vertex property ") + axis + " is a list");
        }
        found = true;
      }
    }
    if (!found)
    {
      Fail(std::string("the vertex element has no ") + axis + " property");
    }
  }
  const Element& grid = h.Elements[static_cast<size_t>(h.RangeGrid)];
  int lists = 0;
  for (const Property& p : grid.Properties)
  {
    if (p.IsList)
    {
      ++lists;
      if (!IsInteger(p.ValueType))
      {
        Fail(
          "the range_grid list holds " + std::string("floating-point values, not vertex indices"));
      }
    }
  }
  if (lists != 1)
  {
    Fail("the range_grid element must have exactly one list property (the vertex indices)");
  }
  if (h.Columns < 0 || h.Rows < 0)
  {
    Fail("the header gives no grid size (obj_info num_cols and num_rows)");
  }
  if (static_cast<std::uint64_t>(h.Columns * h.Rows) != grid.Count)
  {
    Fail("the range_grid has " + std::to_string(grid.Count) + " cells, but num_cols x num_rows = " +
      std::to_string(h.Columns) + " x " + std::to_string(h.Rows));
  }
  return h;
}

/// Read a file to its end in chunks (tellg() is not trusted: directories, /proc, pipes),
/// stopping after `limit` bytes (the rest is not needed) or failing beyond MaximumFileSize.
std::string ReadFile(const char* fileName, std::size_t limit, bool headerOnly)
{
  if (!fileName || !*fileName)
  {
    Fail("no FileName was set");
  }
  std::error_code ec;
  if (std::filesystem::is_directory(fileName, ec))
  {
    Fail("it is a directory");
  }
  std::ifstream file(fileName, std::ios::binary);
  if (!file)
  {
    Fail("it cannot be opened");
  }
  std::string bytes;
  std::vector<char> chunk(std::size_t(1) << 16);
  do
  {
    file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    bytes.append(chunk.data(), static_cast<size_t>(file.gcount()));
    if (headerOnly && (bytes.find("end_header") != std::string::npos || bytes.size() >= limit))
    {
      return bytes;
    }
    if (bytes.size() > MaximumFileSize)
    {
      Fail("it is larger than 2 GiB");
    }
  } while (file);
  if (file.bad() || !file.eof())
  {
    Fail("reading it failed");
  }
  return bytes;
}

struct Scan
{
  std::vector<double> XYZ;                 // 3 per vertex
  std::vector<std::string> ExtraNames;     // other scalar vertex properties
  std::vector<std::vector<float>> Extra;   // their values per vertex
  std::vector<std::int64_t> Cell;          // vertex of each grid cell, or -1
};

/// Walk the body of the file, element by element, with a bounds check before every read.
Scan ParseBody(const std::string& bytes, const Header& h)
{
  Scan scan;
  const unsigned char* data = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::uint64_t size = bytes.size();
  std::uint64_t pos = h.BodyStart;
  auto need = [&](std::uint64_t n, const std::string& what) {
    if (n > size - pos)
    {
      Fail("the file ends inside " + what + " (truncated file?)");
    }
  };
  for (std::size_t ei = 0; ei < h.Elements.size(); ++ei)
  {
    const Element& e = h.Elements[ei];
    const std::uint64_t minimum = e.MinimumItemSize();
    const std::string what = "element '" + Printable(e.Name) + "'";
    if (minimum == 0)
    {
      continue; // no properties: the items occupy no bytes
    }
    if (e.Count > (size - pos) / minimum)
    {
      Fail(what + " declares " + std::to_string(e.Count) + " items of at least " +
        std::to_string(minimum) + " bytes, more than the " + std::to_string(size - pos) +
        " bytes left in the file (truncated file?)");
    }
    const bool isVertex = static_cast<int>(ei) == h.Vertex;
    const bool isGrid = static_cast<int>(ei) == h.RangeGrid;
    if (!isVertex && !isGrid && !e.HasLists())
    {
      pos += e.Count * minimum;
      continue;
    }
    const std::size_t n = static_cast<std::size_t>(e.Count);
    int slot[3] = { -1, -1, -1 };
    std::vector<int> extraSlot(e.Properties.size(), -1);
    if (isVertex)
    {
      scan.XYZ.assign(3 * n, 0.0);
      for (std::size_t k = 0; k < e.Properties.size(); ++k)
      {
        const Property& p = e.Properties[k];
        if (p.IsList)
        {
          continue;
        }
        if (p.Name == "x" || p.Name == "y" || p.Name == "z")
        {
          slot[p.Name[0] - 'x'] = static_cast<int>(k);
        }
        else
        {
          extraSlot[k] = static_cast<int>(scan.Extra.size());
          scan.ExtraNames.push_back(p.Name);
          scan.Extra.emplace_back(n, 0.0f);
        }
      }
    }
    if (isGrid)
    {
      scan.Cell.assign(n, -1);
    }
    const std::uint64_t vertices = h.Elements[static_cast<size_t>(h.Vertex)].Count;
    for (std::size_t item = 0; item < n; ++item)
    {
      for (std::size_t k = 0; k < e.Properties.size(); ++k)
      {
        const Property& p = e.Properties[k];
        if (!p.IsList)
        {
          need(static_cast<std::uint64_t>(p.ValueSize), what);
          if (isVertex)
          {
            const double v = Decode(data + pos, p.ValueType);
            for (int a = 0; a < 3; ++a)
            {
              if (slot[a] == static_cast<int>(k))
              {
                scan.XYZ[3 * item + static_cast<size_t>(a)] = v;
              }
            }
            if (extraSlot[k] >= 0)
            {
              scan.Extra[static_cast<size_t>(extraSlot[k])][item] = static_cast<float>(v);
            }
          }
          pos += static_cast<std::uint64_t>(p.ValueSize);
          continue;
        }
        need(static_cast<std::uint64_t>(p.CountSize), what);
        const double count = Decode(data + pos, p.CountType);
        pos += static_cast<std::uint64_t>(p.CountSize);
        if (count < 0)
        {
          Fail(what + " has a list with a negative length");
        }
        const std::uint64_t entries = static_cast<std::uint64_t>(count);
        if (entries > (size - pos) / static_cast<std::uint64_t>(p.ValueSize))
        {
          Fail("the file ends inside " + what + " (truncated file?)");
        }
        if (isGrid)
        {
          if (entries > 1)
          {
            Fail("range_grid cell " + std::to_string(item) + " lists " + std::to_string(entries) +
              " vertices; a range image has 0 or 1 per cell");
          }
          if (entries == 1)
          {
            const double v = Decode(data + pos, p.ValueType);
            if (v < 0 || v >= static_cast<double>(vertices))
            {
              Fail("range_grid cell " + std::to_string(item) + " refers to vertex " +
                std::to_string(static_cast<long long>(v)) + ", but the file has " +
                std::to_string(vertices) + " vertices");
            }
            scan.Cell[item] = static_cast<std::int64_t>(v);
          }
        }
        pos += entries * static_cast<std::uint64_t>(p.ValueSize);
      }
    }
  }
  if (pos != size)
  {
    Fail(std::to_string(size - pos) + " bytes follow the last element (a damaged file, or a "
                                      "header that does not describe it)");
  }
  return scan;
}

std::string BaseName(const std::string& path)
{
  const std::size_t slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string WithoutPly(const std::string& name)
{
  const std::size_t n = name.size();
  if (n > 4 && (name.compare(n - 4, 4, ".ply") == 0 || name.compare(n - 4, 4, ".PLY") == 0))
  {
    return name.substr(0, n - 4);
  }
  return name;
}
} // namespace

vtkRangeGridPLYReader::vtkRangeGridPLYReader()
{
  this->SetNumberOfInputPorts(0);
  for (int i = 0; i < 16; ++i)
  {
    this->ScanToWorld[i] = (i % 5 == 0) ? 1.0 : 0.0;
  }
}

vtkRangeGridPLYReader::~vtkRangeGridPLYReader()
{
  this->SetFileName(nullptr);
  this->SetConfFileName(nullptr);
  this->SetScanName(nullptr);
}

int vtkRangeGridPLYReader::CanReadFile(const char* fileName)
{
  try
  {
    const std::string bytes = ReadFile(fileName, MaximumHeaderSize, true);
    ParseHeader(bytes);
    return 1;
  }
  catch (const ReadError&)
  {
    return 0;
  }
}

int vtkRangeGridPLYReader::RequestInformation(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  this->LastError.clear();
  Header h;
  try
  {
    h = ParseHeader(ReadFile(this->FileName, MaximumHeaderSize, true));
  }
  catch (const ReadError& e)
  {
    this->LastError = e.Message;
    vtkErrorMacro("Cannot read '" << (this->FileName ? Printable(this->FileName) : "")
                                  << "': " << e.Message << ".");
    return 0;
  }
  const int extent[6] = { 0, static_cast<int>(h.Columns - 1), 0, static_cast<int>(h.Rows - 1), 0,
    0 };
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), extent, 6);
  const double origin[3] = { 0.0, 0.0, 0.0 };
  const double spacing[3] = { 1.0, 1.0, 1.0 };
  outInfo->Set(vtkDataObject::ORIGIN(), origin, 3);
  outInfo->Set(vtkDataObject::SPACING(), spacing, 3);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, VTK_UNSIGNED_CHAR, 1);
  return 1;
}

bool vtkRangeGridPLYReader::ReadPose()
{
  const std::string scan = this->ScanName && *this->ScanName ? std::string(this->ScanName)
                                                             : BaseName(this->FileName);
  std::error_code ec;
  if (std::filesystem::is_directory(this->ConfFileName, ec))
  {
    this->LastError = "the conf file '" + Printable(this->ConfFileName) + "' is a directory";
    return false;
  }
  std::ifstream conf(this->ConfFileName);
  if (!conf)
  {
    this->LastError = "cannot open the conf file '" + Printable(this->ConfFileName) + "'";
    return false;
  }
  std::string line;
  int lineNumber = 0;
  while (std::getline(conf, line))
  {
    ++lineNumber;
    if (line.size() > 4096)
    {
      this->LastError = "conf file line " + std::to_string(lineNumber) + " is too long";
      return false;
    }
    const std::vector<std::string> t = Split(line);
    if (t.empty() || t[0] != "bmesh")
    {
      continue;
    }
    double v[7];
    bool ok = t.size() == 9;
    for (int k = 0; ok && k < 7; ++k)
    {
      char* end = nullptr;
      v[k] = std::strtod(t[2 + static_cast<size_t>(k)].c_str(), &end);
      ok = end && *end == '\0' && std::isfinite(v[k]);
    }
    if (!ok)
    {
      this->LastError = "conf file line " + std::to_string(lineNumber) +
        ": \"bmesh <file> tx ty tz q0 q1 q2 q3\" with finite numbers is expected";
      return false;
    }
    if (WithoutPly(BaseName(t[1])) != WithoutPly(scan))
    {
      continue;
    }
    // R from the quaternion (x, y, z, w) = (q0, q1, q2, q3), normalized; world = R^T p + t.
    const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(norm > 1e-12))
    {
      this->LastError = "conf file line " + std::to_string(lineNumber) + ": the quaternion is zero";
      return false;
    }
    const double x = v[3] / norm, y = v[4] / norm, z = v[5] / norm, w = v[6] / norm;
    const double R[3][3] = { { 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w) },
      { 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w) },
      { 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y) } };
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        this->ScanToWorld[4 * r + c] = R[c][r];
      }
      this->ScanToWorld[4 * r + 3] = v[r];
    }
    return true;
  }
  this->LastError = "the conf file '" + Printable(this->ConfFileName) +
    "' has no bmesh line for '" + Printable(scan) + "'";
  return false;
}

int vtkRangeGridPLYReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkImageData* output = vtkImageData::GetData(outputVector);
  output->Initialize();
  this->LastError.clear();
  this->NumberOfValidPixels = 0;
  for (int i = 0; i < 16; ++i)
  {
    this->ScanToWorld[i] = (i % 5 == 0) ? 1.0 : 0.0;
  }
  Header h;
  Scan scan;
  try
  {
    const std::string bytes = ReadFile(this->FileName, 0, false);
    h = ParseHeader(bytes);
    scan = ParseBody(bytes, h);
  }
  catch (const ReadError& e)
  {
    this->LastError = e.Message;
  }
  catch (const std::bad_alloc&)
  {
    this->LastError = "not enough memory for the data the file describes";
  }
  if (this->LastError.empty() && this->ConfFileName && *this->ConfFileName)
  {
    this->ReadPose();
  }
  if (!this->LastError.empty())
  {
    vtkErrorMacro("Cannot read '" << (this->FileName ? Printable(this->FileName) : "")
                                  << "': " << this->LastError << ".");
    output->Initialize();
    return 0;
  }

  const vtkIdType cells = static_cast<vtkIdType>(scan.Cell.size());
  output->SetExtent(0, static_cast<int>(h.Columns - 1), 0, static_cast<int>(h.Rows - 1), 0, 0);
  output->SetOrigin(0.0, 0.0, 0.0);
  output->SetSpacing(1.0, 1.0, 1.0);
  vtkNew<vtkFloatArray> points;
  points->SetName(PointsArrayName());
  points->SetNumberOfComponents(3);
  points->SetNumberOfTuples(cells);
  vtkNew<vtkUnsignedCharArray> valid;
  valid->SetName(ValidArrayName());
  valid->SetNumberOfTuples(cells);
  std::vector<vtkSmartPointer<vtkFloatArray>> extra;
  for (std::size_t k = 0; k < scan.Extra.size(); ++k)
  {
    auto a = vtkSmartPointer<vtkFloatArray>::New();
    a->SetName(scan.ExtraNames[k].c_str());
    a->SetNumberOfTuples(cells);
    extra.push_back(a);
  }
  const double* M = this->ScanToWorld;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  vtkIdType count = 0;
  for (vtkIdType c = 0; c < cells; ++c)
  {
    const std::int64_t v = scan.Cell[static_cast<size_t>(c)];
    if (v < 0)
    {
      points->SetTypedComponent(c, 0, nan);
      points->SetTypedComponent(c, 1, nan);
      points->SetTypedComponent(c, 2, nan);
      valid->SetValue(c, 0);
      for (auto& a : extra)
      {
        a->SetValue(c, nan);
      }
      continue;
    }
    const double* p = scan.XYZ.data() + 3 * v;
    for (int r = 0; r < 3; ++r)
    {
      points->SetTypedComponent(c, r,
        static_cast<float>(
          M[4 * r] * p[0] + M[4 * r + 1] * p[1] + M[4 * r + 2] * p[2] + M[4 * r + 3]));
    }
    valid->SetValue(c, 1);
    for (std::size_t k = 0; k < extra.size(); ++k)
    {
      extra[k]->SetValue(c, scan.Extra[k][static_cast<size_t>(v)]);
    }
    ++count;
  }
  output->GetPointData()->AddArray(points);
  output->GetPointData()->SetScalars(valid);
  for (auto& a : extra)
  {
    output->GetPointData()->AddArray(a);
  }
  vtkNew<vtkDoubleArray> pose;
  pose->SetName(ScanToWorldArrayName());
  pose->SetNumberOfComponents(16);
  pose->SetNumberOfTuples(1);
  for (int i = 0; i < 16; ++i)
  {
    pose->SetTypedComponent(0, i, this->ScanToWorld[i]);
  }
  output->GetFieldData()->AddArray(pose);
  vtkNew<vtkStringArray> name;
  name->SetName(ScanNameArrayName());
  name->InsertNextValue(
    this->ScanName && *this->ScanName ? std::string(this->ScanName) : BaseName(this->FileName));
  output->GetFieldData()->AddArray(name);
  this->NumberOfValidPixels = count;
  return 1;
}

void vtkRangeGridPLYReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "ConfFileName: " << (this->ConfFileName ? this->ConfFileName : "(none)") << "\n";
  os << indent << "ScanName: " << (this->ScanName ? this->ScanName : "(file's base name)") << "\n";
  os << indent << "NumberOfValidPixels: " << this->NumberOfValidPixels << "\n";
  os << indent << "ScanToWorld:";
  for (int i = 0; i < 16; ++i)
  {
    os << " " << this->ScanToWorld[i];
  }
  os << "\n";
}
