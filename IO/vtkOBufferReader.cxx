// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferReader.h"

#include "OBufferFileFormat.h"
#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkOBuffer.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"
#include "vtk_zlib.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

vtkStandardNewMacro(vtkOBufferReader);

namespace
{
namespace fmt = obuffer::file;

/// Bytes from a file or a string, with the count of what is left.
class Input
{
public:
  Input(const unsigned char* data, std::uint64_t size)
    : Data(data)
    , Size(size)
  {
  }
  std::uint64_t Remaining() const { return this->Size - this->Position; }
  bool Read(unsigned char* out, std::uint64_t n)
  {
    if (n > this->Remaining())
    {
      return false;
    }
    if (n > 0)
    {
      std::memcpy(out, this->Data + this->Position, static_cast<size_t>(n));
    }
    this->Position += n;
    return true;
  }

private:
  const unsigned char* Data;
  std::uint64_t Size;
  std::uint64_t Position = 0;
};

struct ReadError
{
  std::string Message;
};

[[noreturn]] void Fail(const std::string& message)
{
  throw ReadError{ message };
}

/// The decoded sizes a section may have, from the counts read before it.
struct SizeRange
{
  std::uint64_t Minimum = 0;
  std::uint64_t Maximum = std::numeric_limits<std::uint64_t>::max();
};
SizeRange Exactly(std::uint64_t size)
{
  return { size, size };
}

/// Read the next section, which must carry `tag` and a decoded size in `sizes`.
void ReadSection(Input& in, const char tag[4], SizeRange sizes, std::vector<unsigned char>& payload)
{
  const std::string name(tag, 4);
  unsigned char header[fmt::SectionHeaderSize];
  if (!in.Read(header, sizeof(header)))
  {
    Fail("the file is truncated before section " + name);
  }
  if (fmt::GetU32(header + 28) != static_cast<std::uint32_t>(crc32(0L, header, 28)))
  {
    Fail("the header of section " + name + " fails its checksum");
  }
  if (std::memcmp(header, tag, 4) != 0)
  {
    Fail("section " + name + " is missing or out of order");
  }
  const std::uint16_t codec = fmt::GetU16(header + 4);
  const std::uint16_t shuffle = fmt::GetU16(header + 6);
  const std::uint64_t decoded = fmt::GetU64(header + 8);
  const std::uint64_t stored = fmt::GetU64(header + 16);
  if (codec != fmt::Raw && codec != fmt::Zlib)
  {
    Fail("section " + name + " uses an unknown codec");
  }
  if (shuffle != 1 && shuffle != 2 && shuffle != 4 && shuffle != 8)
  {
    Fail("section " + name + " has an invalid shuffle size");
  }
  if (decoded < sizes.Minimum || decoded > sizes.Maximum)
  {
    Fail("section " + name + " has the wrong size for the counts in the header");
  }
  if (stored > in.Remaining())
  {
    Fail("the file is truncated inside section " + name);
  }
  if ((codec == fmt::Raw && stored != decoded) ||
    (codec == fmt::Zlib && decoded > stored * fmt::MaximumZlibRatio + 64))
  {
    Fail("section " + name + " claims more data than it holds");
  }
  std::vector<unsigned char> raw(static_cast<size_t>(stored));
  in.Read(raw.data(), stored);
  if (codec == fmt::Zlib)
  {
    std::vector<unsigned char> inflated(static_cast<size_t>(decoded));
    uLongf size = static_cast<uLongf>(decoded);
    if (uncompress(inflated.data(), &size, raw.data(), static_cast<uLong>(stored)) != Z_OK ||
      size != decoded)
    {
      Fail("section " + name + " is not a valid zlib stream of its stated size");
    }
    raw.swap(inflated);
  }
  if (shuffle > 1)
  {
    fmt::Unshuffle(raw.data(), decoded, shuffle, payload);
  }
  else
  {
    payload.swap(raw);
  }
  if (fmt::GetU32(header + 24) !=
    static_cast<std::uint32_t>(crc32_z(0L, payload.data(), static_cast<z_size_t>(decoded))))
  {
    Fail("section " + name + " fails its checksum");
  }
}

/// The bits after the last value of a packed section must be zero, so that a file has one
/// encoding of its values and reading then writing it gives the same bytes.
void CheckPadding(const std::vector<unsigned char>& payload, std::uint64_t bits, const char* name)
{
  const unsigned used = static_cast<unsigned>(bits % 8);
  if (used != 0 && !payload.empty() && (payload.back() >> used) != 0)
  {
    Fail(std::string("section ") + name + " has bits set after its last value");
  }
}

/// A name from the file as an error message may show it: printable ASCII, other bytes as \xNN,
/// at most 64 characters (a hostile name can hold 64 KiB of control characters).
std::string Printable(const std::string& name)
{
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < name.size() && i < 64; ++i)
  {
    const auto c = static_cast<unsigned char>(name[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\')
    {
      out += static_cast<char>(c);
    }
    else
    {
      out += std::string("\\x") + hex[c >> 4] + hex[c & 15];
    }
  }
  return name.size() > 64 ? out + "..." : out;
}

/// A VTK array that could not allocate says so by returning false, not by throwing.
void CheckAllocated(vtkAbstractArray* array, std::uint64_t values)
{
  if (static_cast<std::uint64_t>(array->GetNumberOfValues()) != values ||
    (values > 0 && !array->GetVoidPointer(0)))
  {
    Fail("not enough memory for the data the file describes");
  }
}

std::uint64_t Checked(std::uint64_t a, std::uint64_t b)
{
  std::uint64_t r = 0;
  if (!fmt::MultiplyChecked(a, b, r))
  {
    Fail("a count in the header is too large");
  }
  return r;
}

/// Parse a whole .obuf image into `output`.
/// `progress` is told the share of the file's sections read so far.
void Parse(Input& in, vtkOBuffer* output, const std::function<void(double)>& progress)
{
  unsigned char header[fmt::HeaderSize];
  if (!in.Read(header, sizeof(header)))
  {
    Fail("the file is shorter than the .obuf header");
  }
  if (std::memcmp(header, fmt::Magic, 8) != 0)
  {
    Fail("not an .obuf file (wrong magic)");
  }
  const std::uint32_t version = fmt::GetU32(header + 8);
  if (version < fmt::OldestVersion || version > fmt::Version)
  {
    Fail("unsupported .obuf version " + std::to_string(version) + " (this reader knows " +
      std::to_string(fmt::OldestVersion) + " to " + std::to_string(fmt::Version) + ")");
  }
  if (fmt::GetU32(header + 124) != static_cast<std::uint32_t>(crc32(0L, header, 124)))
  {
    Fail("the header fails its checksum");
  }
  const std::uint32_t flags = fmt::GetU32(header + 116);
  const bool adaptive = (flags & fmt::FlagAdaptive) != 0;
  if (fmt::GetU32(header + 12) != fmt::HeaderSize || (flags & ~fmt::FlagAdaptive) != 0 ||
    fmt::GetU32(header + 120) != 0)
  {
    Fail("the header has an unknown size or flags");
  }
  obuffer::Grid grid;
  grid.Dimension = static_cast<int>(fmt::GetU32(header + 16));
  grid.BitsPerAxis = static_cast<int>(fmt::GetU32(header + 20) & 0xff);
  if (fmt::GetU32(header + 20) > 16)
  {
    Fail("the header's bits per axis is out of range");
  }
  for (int a = 0; a < 3; ++a)
  {
    grid.Origin[a] = fmt::GetF64(header + 24 + 8 * a);
    grid.Spacing[a] = fmt::GetF64(header + 48 + 8 * a);
    grid.Dimensions[a] = static_cast<std::int64_t>(fmt::GetU64(header + 72 + 8 * a));
  }
  if (const char* bad = grid.Validate(); *bad)
  {
    Fail(std::string("the header's base grid is invalid: ") + bad);
  }
  for (int a = 0; a < grid.Dimension; ++a)
  {
    // Finite origin and spacing can still put the far side of the grid's box beyond the
    // largest double (every sample position there would be infinite), or beyond VTK_DOUBLE_MAX
    // (1e299), where VTK's bounds and ranges, which start from +-VTK_DOUBLE_MAX, come out wrong.
    const double lo = grid.Origin[a] - 0.5 * grid.Spacing[a];
    const double hi =
      grid.Origin[a] + (static_cast<double>(grid.Dimensions[a]) - 0.5) * grid.Spacing[a];
    if (!(lo >= VTK_DOUBLE_MIN && hi <= VTK_DOUBLE_MAX))
    {
      Fail("the header's base grid is invalid: its box does not fit in +-1e299 (VTK_DOUBLE_MAX)");
    }
  }
  const std::uint64_t n = fmt::GetU64(header + 96);
  const std::uint64_t nb = fmt::GetU64(header + 104);
  const std::uint32_t arrays = fmt::GetU32(header + 112);
  if (n > (std::uint64_t(1) << 48) || nb > n ||
    nb > static_cast<std::uint64_t>(grid.NumberOfBricks()) || (n > 0 && nb == 0))
  {
    Fail("the header's sample or brick count is impossible");
  }
  if (arrays > fmt::MaximumAttributeArrays)
  {
    Fail("the header claims too many attribute arrays");
  }
  const int d = grid.Dimension;

  // Bricks.
  std::vector<unsigned char> payload;
  ReadSection(in, "BKEY", Exactly(Checked(nb, 8)), payload);
  vtkNew<vtkTypeInt64Array> keys;
  keys->SetNumberOfValues(static_cast<vtkIdType>(nb));
  CheckAllocated(keys, nb);
  if (nb > 0)
  {
    std::memcpy(keys->GetPointer(0), payload.data(), payload.size());
  }
  progress(0.1);
  ReadSection(in, "BCNT", Exactly(Checked(nb, 4)), payload);
  vtkNew<vtkIdTypeArray> starts;
  starts->SetNumberOfValues(static_cast<vtkIdType>(nb + 1));
  CheckAllocated(starts, nb + 1);
  std::uint64_t total = 0;
  for (std::uint64_t b = 0; b < nb; ++b)
  {
    starts->SetValue(static_cast<vtkIdType>(b), static_cast<vtkIdType>(total));
    const std::uint32_t count = fmt::GetU32(payload.data() + 4 * b);
    if (count == 0)
    {
      Fail("a brick is empty");
    }
    total += count;
    if (total > n)
    {
      Fail("the bricks hold more samples than the header says");
    }
  }
  if (total != n)
  {
    Fail("the bricks hold fewer samples than the header says");
  }
  starts->SetValue(static_cast<vtkIdType>(nb), static_cast<vtkIdType>(n));

  // Local indices.
  vtkNew<vtkUnsignedShortArray> local;
  local->SetNumberOfValues(static_cast<vtkIdType>(n));
  CheckAllocated(local, n);
  unsigned short* l = local->GetPointer(0);
  if (version == 1)
  {
    ReadSection(in, "LOCI", Exactly(fmt::PackedSize(n, obuffer::LocalIndexBits)), payload);
    fmt::BitReader bits(payload.data(), payload.size());
    for (std::uint64_t i = 0; i < n; ++i)
    {
      l[i] = static_cast<unsigned short>(bits.Get(obuffer::LocalIndexBits));
    }
    CheckPadding(payload, n * obuffer::LocalIndexBits, "LOCI");
  }
  else
  {
    // One or two bytes a difference.
    ReadSection(in, "LOCI", { n, Checked(n, 2) }, payload);
    const unsigned char* p = payload.data();
    const unsigned char* end = p + payload.size();
    const vtkIdType* s = starts->GetPointer(0);
    for (std::uint64_t b = 0; b < nb; ++b)
    {
      unsigned index = 0;
      for (vtkIdType i = s[b]; i < s[b + 1]; ++i)
      {
        unsigned difference;
        if (!fmt::GetIndexDifference(p, end, difference))
        {
          Fail("section LOCI ends early or holds a difference in a form the format does not use");
        }
        index += difference;
        if (index > obuffer::LocalIndexMask)
        {
          Fail("section LOCI gives a sample a local index above 4095");
        }
        l[i] = static_cast<unsigned short>(index);
      }
    }
    if (p != end)
    {
      Fail("section LOCI holds more than the samples' local indices");
    }
  }

  // Levels (adaptive files): each sample's offsets then have bits + level bits per axis.
  vtkSmartPointer<vtkUnsignedCharArray> levels;
  std::uint64_t offsetBits = 0; // total bits of the packed offsets
  int storageBits = grid.BitsPerAxis;
  if (adaptive)
  {
    ReadSection(in, "LEVL", Exactly(n), payload);
    levels = vtkSmartPointer<vtkUnsignedCharArray>::New();
    levels->SetNumberOfValues(static_cast<vtkIdType>(n));
    CheckAllocated(levels, n);
    for (std::uint64_t i = 0; i < n; ++i)
    {
      if (payload[i] > obuffer::MaximumLevel)
      {
        Fail("a sample's level is above 8");
      }
      levels->SetValue(static_cast<vtkIdType>(i), payload[i]);
      const int bits = obuffer::SampleBits(grid.BitsPerAxis, payload[i]);
      offsetBits += static_cast<std::uint64_t>(bits) * static_cast<std::uint64_t>(grid.Dimension);
      storageBits = std::max(storageBits, bits);
    }
  }

  // Offsets.
  const std::uint64_t values = Checked(n, static_cast<std::uint64_t>(d));
  if (!adaptive)
  {
    offsetBits = Checked(values, static_cast<std::uint64_t>(grid.BitsPerAxis));
  }
  const unsigned char* sampleLevels = levels ? levels->GetPointer(0) : nullptr;
  progress(0.4);
  auto bitsOf = [&](std::uint64_t v) {
    return obuffer::SampleBits(grid.BitsPerAxis, sampleLevels ? sampleLevels[v / d] : 0);
  };
  vtkSmartPointer<vtkDataArray> offsets;
  if (grid.BitsPerAxis == 0)
  {
    ReadSection(in, "OFFS", Exactly(Checked(values, 4)), payload);
    auto floats = vtkSmartPointer<vtkFloatArray>::New();
    floats->SetNumberOfComponents(d);
    floats->SetNumberOfTuples(static_cast<vtkIdType>(n));
    CheckAllocated(floats, values);
    if (values > 0)
    {
      std::memcpy(floats->GetPointer(0), payload.data(), payload.size());
    }
    offsets = floats;
  }
  else
  {
    ReadSection(in, "OFFS", Exactly((offsetBits + 7) / 8), payload);
    CheckPadding(payload, offsetBits, "OFFS");
    fmt::BitReader bits(payload.data(), payload.size());
    if (storageBits <= 8)
    {
      auto bytes = vtkSmartPointer<vtkUnsignedCharArray>::New();
      bytes->SetNumberOfComponents(d);
      bytes->SetNumberOfTuples(static_cast<vtkIdType>(n));
      CheckAllocated(bytes, values);
      unsigned char* o = bytes->GetPointer(0);
      for (std::uint64_t v = 0; v < values; ++v)
      {
        o[v] = static_cast<unsigned char>(bits.Get(bitsOf(v)));
      }
      offsets = bytes;
    }
    else
    {
      auto shorts = vtkSmartPointer<vtkUnsignedShortArray>::New();
      shorts->SetNumberOfComponents(d);
      shorts->SetNumberOfTuples(static_cast<vtkIdType>(n));
      CheckAllocated(shorts, values);
      unsigned short* o = shorts->GetPointer(0);
      for (std::uint64_t v = 0; v < values; ++v)
      {
        o[v] = static_cast<unsigned short>(bits.Get(bitsOf(v)));
      }
      offsets = shorts;
    }
  }

  progress(0.6);

  // Attributes.
  vtkPointData* pd = output->GetPointData();
  std::set<std::string> names;
  for (std::uint32_t i = 0; i < arrays; ++i)
  {
    ReadSection(in, "ATTR", SizeRange(), payload);
    if (payload.size() < 2)
    {
      Fail("an attribute section is too short");
    }
    const std::uint16_t nameLength = fmt::GetU16(payload.data());
    if (payload.size() < 2u + nameLength + 20u)
    {
      Fail("an attribute section is too short for its name");
    }
    if (nameLength > fmt::MaximumNameLength)
    {
      // The writer skips such arrays, so a file with one would not survive a rewrite.
      Fail("an attribute name is longer than " + std::to_string(fmt::MaximumNameLength) +
        " bytes");
    }
    const std::string name(reinterpret_cast<const char*>(payload.data() + 2), nameLength);
    const unsigned char* p = payload.data() + 2 + nameLength;
    const int type = static_cast<int>(fmt::GetU32(p));
    const std::uint32_t components = fmt::GetU32(p + 4);
    const std::uint64_t tuples = fmt::GetU64(p + 8);
    const std::int32_t role = static_cast<std::int32_t>(fmt::GetU32(p + 16));
    if (!fmt::IsAttributeType(type) || components < 1 || components > fmt::MaximumComponents)
    {
      Fail("attribute '" + Printable(name) + "' has an unknown type or component count");
    }
    if (tuples != n)
    {
      Fail("attribute '" + Printable(name) + "' does not have one tuple per sample");
    }
    if (name.empty() || name.find('\0') != std::string::npos || !names.insert(name).second ||
      vtkOBuffer::IsStructurePointArrayName(name.c_str()))
    {
      Fail("attribute name '" + Printable(name) + "' is empty, repeated or reserved");
    }
    if (role < -1 || role >= vtkDataSetAttributes::NUM_ATTRIBUTES)
    {
      Fail("attribute '" + Printable(name) + "' has an invalid role");
    }
    vtkSmartPointer<vtkDataArray> array =
      vtk::TakeSmartPointer(vtkDataArray::CreateDataArray(type));
    const std::uint64_t bytes =
      Checked(Checked(tuples, components), static_cast<std::uint64_t>(array->GetDataTypeSize()));
    if (payload.size() != 2u + nameLength + 20u + bytes)
    {
      Fail("attribute '" + Printable(name) + "' has the wrong size");
    }
    array->SetName(name.c_str());
    array->SetNumberOfComponents(static_cast<int>(components));
    array->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
    CheckAllocated(array, tuples * components);
    if (bytes > 0)
    {
      std::memcpy(array->GetVoidPointer(0), p + 20, static_cast<size_t>(bytes));
    }
    pd->AddArray(array);
    if (role >= 0)
    {
      pd->SetActiveAttribute(name.c_str(), role);
    }
    progress(0.6 + 0.3 * (i + 1.0) / arrays);
  }
  ReadSection(in, "END ", Exactly(0), payload);
  if (in.Remaining() != 0)
  {
    Fail("the file has bytes after its END section");
  }

  std::string why;
  if (levels)
  {
    levels->SetName(vtkOBuffer::LevelsArrayName());
    pd->AddArray(levels);
  }
  if (!output->SetStructure(grid, offsets, local, keys, starts, &why))
  {
    Fail("the O-buffer in the file is inconsistent: " + why);
  }
}
} // namespace

vtkOBufferReader::vtkOBufferReader()
{
  this->SetNumberOfInputPorts(0);
}

vtkOBufferReader::~vtkOBufferReader()
{
  this->SetFileName(nullptr);
}

void vtkOBufferReader::SetInputString(const char* data, int length)
{
  // A negative length (from a wrapped caller) reads nothing rather than past the data.
  this->InputString.assign(data ? data : "", data && length > 0 ? static_cast<size_t>(length) : 0);
  this->Modified();
}

void vtkOBufferReader::SetInputString(const std::string& data)
{
  this->InputString = data;
  this->Modified();
}

int vtkOBufferReader::CanReadFile(const char* fileName)
{
  if (!fileName)
  {
    return 0;
  }
  std::ifstream file(fileName, std::ios::binary);
  char magic[8] = {};
  file.read(magic, 8);
  return file && std::memcmp(magic, fmt::Magic, 8) == 0 ? 1 : 0;
}

int vtkOBufferReader::RequestData(
  vtkInformation*, vtkInformationVector**, vtkInformationVector* outputVector)
{
  vtkOBuffer* output = vtkOBuffer::GetData(outputVector);
  output->Initialize();
  this->LastError.clear();
  std::string bytes;
  if (!this->ReadFromInputString)
  {
    if (!this->FileName || !*this->FileName)
    {
      this->LastError = "no FileName was set";
      vtkErrorMacro("Cannot read: " << this->LastError << ".");
      return 0;
    }
    std::error_code ec;
    if (std::filesystem::is_directory(this->FileName, ec))
    {
      this->LastError = std::string("'") + this->FileName + "' is a directory";
      vtkErrorMacro("Cannot read: " << this->LastError << ".");
      return 0;
    }
    std::ifstream file(this->FileName, std::ios::binary);
    if (!file)
    {
      this->LastError = std::string("cannot open '") + this->FileName + "'";
      vtkErrorMacro("Cannot read: " << this->LastError << ".");
      return 0;
    }
    // Read to the end in chunks rather than trusting tellg(), which says 2^63 - 1 for a
    // directory and 0 for /proc files and pipes.
    try
    {
      std::vector<char> chunk(std::size_t(1) << 20);
      do
      {
        file.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        bytes.append(chunk.data(), static_cast<size_t>(file.gcount()));
      } while (file);
    }
    catch (const std::exception&)
    {
      this->LastError = std::string("not enough memory to read '") + this->FileName + "'";
      vtkErrorMacro("Cannot read: " << this->LastError << ".");
      return 0;
    }
    if (file.bad() || !file.eof())
    {
      this->LastError = std::string("reading '") + this->FileName + "' failed";
      vtkErrorMacro("Cannot read: " << this->LastError << ".");
      return 0;
    }
  }
  this->UpdateProgress(0.05);
  const std::string& data = this->ReadFromInputString ? this->InputString : bytes;
  Input in(reinterpret_cast<const unsigned char*>(data.data()), data.size());
  vtkNew<vtkOBuffer> result;
  try
  {
    Parse(in, result, [this](double share) { this->UpdateProgress(0.05 + 0.9 * share); });
  }
  catch (const ReadError& e)
  {
    this->LastError = e.Message;
  }
  catch (const std::bad_alloc&)
  {
    this->LastError = "not enough memory for the data the file describes";
  }
  catch (const std::exception& e)
  {
    this->LastError = std::string("internal error while reading: ") + e.what();
  }
  if (!this->LastError.empty())
  {
    vtkErrorMacro("Cannot read "
      << (this->ReadFromInputString ? std::string("the input string")
                                    : std::string("'") + this->FileName + "'")
      << ": " << this->LastError << ".");
    return 0;
  }
  output->ShallowCopy(result);
  this->UpdateProgress(1.0);
  return 1;
}

void vtkOBufferReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "ReadFromInputString: " << this->ReadFromInputString << "\n";
}
