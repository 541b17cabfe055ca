// SPDX-License-Identifier: BSD-3-Clause
#include "vtkOBufferWriter.h"

#include "OBufferFileFormat.h"
#include "OBufferGrid.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkOBuffer.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedShortArray.h"
#include "vtk_zlib.h"

#include <fstream>
#include <sstream>

vtkStandardNewMacro(vtkOBufferWriter);

namespace
{
namespace fmt = obuffer::file;

/// Append one section (header and payload) to `out`.
bool AppendSection(std::string& out, const char tag[4], const unsigned char* raw,
  std::uint64_t size, unsigned elementSize, int level)
{
  std::vector<unsigned char> shuffled;
  const unsigned char* input = raw;
  std::uint16_t shuffle = 1;
  if (level > 0 && elementSize > 1 && size > 0)
  {
    fmt::Shuffle(raw, size, elementSize, shuffled);
    input = shuffled.data();
    shuffle = static_cast<std::uint16_t>(elementSize);
  }
  std::vector<unsigned char> compressed;
  std::uint16_t codec = fmt::Raw;
  const unsigned char* payload = raw;
  std::uint64_t stored = size;
  if (level > 0 && size > 0)
  {
    uLongf bound = compressBound(static_cast<uLong>(size));
    compressed.resize(bound);
    if (compress2(compressed.data(), &bound, input, static_cast<uLong>(size), level) != Z_OK)
    {
      return false;
    }
    if (bound < size)
    {
      codec = fmt::Zlib;
      payload = compressed.data();
      stored = bound;
    }
    else
    {
      shuffle = 1; // stored raw: unshuffled
    }
  }
  unsigned char header[fmt::SectionHeaderSize];
  std::memcpy(header, tag, 4);
  fmt::PutU16(header + 4, codec);
  fmt::PutU16(header + 6, codec == fmt::Raw ? 1 : shuffle);
  fmt::PutU64(header + 8, size);
  fmt::PutU64(header + 16, stored);
  fmt::PutU32(
    header + 24, static_cast<std::uint32_t>(crc32_z(0L, raw, static_cast<z_size_t>(size))));
  fmt::PutU32(header + 28, static_cast<std::uint32_t>(crc32(0L, header, 28)));
  out.append(reinterpret_cast<const char*>(header), sizeof(header));
  out.append(reinterpret_cast<const char*>(payload), static_cast<size_t>(stored));
  return true;
}
} // namespace

vtkOBufferWriter::vtkOBufferWriter() = default;

vtkOBufferWriter::~vtkOBufferWriter()
{
  this->SetFileName(nullptr);
}

int vtkOBufferWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

void vtkOBufferWriter::WriteData()
{
  this->OutputString.clear();
  vtkNew<vtkOBuffer> input;
  std::string why;
  if (!input->Adopt(vtkPolyData::SafeDownCast(this->GetInput()), &why))
  {
    vtkErrorMacro("The input is not an O-buffer: " << why);
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  if (!this->WriteToOutputString && (!this->FileName || !*this->FileName))
  {
    vtkErrorMacro("No FileName to write to.");
    this->SetErrorCode(vtkErrorCode::NoFileNameError);
    return;
  }
  obuffer::Grid grid;
  input->GetGrid(grid);
  const vtkIdType n = input->GetNumberOfSamples();
  const vtkIdType nb = input->GetNumberOfBricks();
  const int d = grid.Dimension;
  const int level = this->CompressionLevel;
  vtkPointData* pd = input->GetPointData();

  std::vector<vtkDataArray*> attributes;
  for (int i = 0; i < pd->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* array = pd->GetAbstractArray(i);
    const char* name = array->GetName() ? array->GetName() : "";
    if (vtkOBuffer::IsStructurePointArrayName(name))
    {
      continue;
    }
    auto* data = vtkDataArray::SafeDownCast(array);
    if (!data || !fmt::IsAttributeType(data->GetDataType()) ||
      strlen(name) > fmt::MaximumNameLength ||
      data->GetNumberOfComponents() > static_cast<int>(fmt::MaximumComponents))
    {
      vtkWarningMacro("Skipping array '" << name << "': only numeric arrays are written.");
      continue;
    }
    attributes.push_back(data);
  }

  std::string out;
  unsigned char header[fmt::HeaderSize] = {};
  std::memcpy(header, fmt::Magic, 8);
  fmt::PutU32(header + 8, fmt::Version);
  fmt::PutU32(header + 12, fmt::HeaderSize);
  fmt::PutU32(header + 16, static_cast<std::uint32_t>(d));
  fmt::PutU32(header + 20, static_cast<std::uint32_t>(grid.BitsPerAxis));
  for (int a = 0; a < 3; ++a)
  {
    fmt::PutF64(header + 24 + 8 * a, grid.Origin[a]);
    fmt::PutF64(header + 48 + 8 * a, grid.Spacing[a]);
    fmt::PutU64(header + 72 + 8 * a, static_cast<std::uint64_t>(grid.Dimensions[a]));
  }
  fmt::PutU64(header + 96, static_cast<std::uint64_t>(n));
  fmt::PutU64(header + 104, static_cast<std::uint64_t>(nb));
  fmt::PutU32(header + 112, static_cast<std::uint32_t>(attributes.size()));
  vtkUnsignedCharArray* levels = input->GetLevelsArray();
  fmt::PutU32(header + 116, levels ? fmt::FlagAdaptive : 0u);
  fmt::PutU32(header + 124, static_cast<std::uint32_t>(crc32(0L, header, 124)));
  out.append(reinterpret_cast<const char*>(header), sizeof(header));

  bool ok = true;
  // Brick keys and counts.
  const vtkTypeInt64* keys = input->GetBrickKeysArray()->GetPointer(0);
  const vtkIdType* starts = input->GetBrickStartsArray()->GetPointer(0);
  std::vector<std::uint32_t> counts(static_cast<size_t>(nb));
  for (vtkIdType b = 0; b < nb; ++b)
  {
    if (starts[b + 1] - starts[b] > static_cast<vtkIdType>(UINT32_MAX))
    {
      vtkErrorMacro("A brick holds more than 2^32 samples; the .obuf format cannot store it.");
      this->SetErrorCode(vtkErrorCode::UnknownError);
      return;
    }
    counts[b] = static_cast<std::uint32_t>(starts[b + 1] - starts[b]);
  }
  ok = ok &&
    AppendSection(out, "BKEY", reinterpret_cast<const unsigned char*>(keys), 8u * nb, 8, level);
  ok = ok &&
    AppendSection(out, "BCNT", reinterpret_cast<const unsigned char*>(counts.data()), 4u * nb, 4,
      level);
  this->UpdateProgress(0.2);

  // Local indices as differences inside each brick; offsets bit-packed.
  {
    std::vector<unsigned char> differences;
    differences.reserve(static_cast<size_t>(n));
    const unsigned short* local = input->GetLocalIndexArray()->GetPointer(0);
    for (vtkIdType b = 0; b < nb; ++b)
    {
      // Sorted inside a brick, below 4096: Adopt checked the structure.
      unsigned previous = 0;
      for (vtkIdType i = starts[b]; i < starts[b + 1]; ++i)
      {
        fmt::PutIndexDifference(differences, local[i] - previous);
        previous = local[i];
      }
    }
    ok = ok && AppendSection(out, "LOCI", differences.data(), differences.size(), 1, level);
  }
  if (levels)
  {
    ok = ok &&
      AppendSection(out, "LEVL", levels->GetPointer(0), static_cast<std::uint64_t>(n), 1, level);
  }
  {
    vtkDataArray* offsets = input->GetOffsetsArray();
    std::vector<unsigned char> packed;
    if (grid.BitsPerAxis > 0)
    {
      packed.reserve(static_cast<size_t>(fmt::PackedSize(n * d, grid.BitsPerAxis)));
      fmt::BitWriter bits(packed);
      const unsigned char* l = levels ? levels->GetPointer(0) : nullptr;
      for (vtkIdType v = 0; v < n * d; ++v)
      {
        const vtkIdType i = v / d;
        bits.Put(static_cast<std::uint32_t>(offsets->GetComponent(i, static_cast<int>(v % d))),
          obuffer::SampleBits(grid.BitsPerAxis, l ? l[i] : 0));
      }
      bits.Flush();
      ok = ok && AppendSection(out, "OFFS", packed.data(), packed.size(), 1, level);
    }
    else
    {
      ok = ok &&
        AppendSection(out, "OFFS", static_cast<const unsigned char*>(offsets->GetVoidPointer(0)),
          4u * static_cast<std::uint64_t>(n * d), 4, level);
    }
  }
  this->UpdateProgress(0.5);

  // Attributes.
  for (vtkDataArray* array : attributes)
  {
    const std::string name = array->GetName() ? array->GetName() : "";
    int role = -1;
    for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
    {
      if (pd->GetAbstractAttribute(t) == array)
      {
        role = t;
        break;
      }
    }
    const unsigned typeSize = static_cast<unsigned>(array->GetDataTypeSize());
    const std::uint64_t valuesSize =
      static_cast<std::uint64_t>(array->GetNumberOfValues()) * typeSize;
    std::vector<unsigned char> payload(2 + name.size() + 20 + valuesSize);
    unsigned char* p = payload.data();
    fmt::PutU16(p, static_cast<std::uint16_t>(name.size()));
    std::memcpy(p + 2, name.data(), name.size());
    p += 2 + name.size();
    fmt::PutU32(p, static_cast<std::uint32_t>(array->GetDataType()));
    fmt::PutU32(p + 4, static_cast<std::uint32_t>(array->GetNumberOfComponents()));
    fmt::PutU64(p + 8, static_cast<std::uint64_t>(array->GetNumberOfTuples()));
    fmt::PutU32(p + 16, static_cast<std::uint32_t>(role));
    if (valuesSize > 0)
    {
      std::memcpy(p + 20, array->GetVoidPointer(0), static_cast<size_t>(valuesSize));
    }
    ok = ok && AppendSection(out, "ATTR", payload.data(), payload.size(), 1, level);
  }
  ok = ok && AppendSection(out, "END ", nullptr, 0, 1, level);
  if (!ok)
  {
    vtkErrorMacro("zlib failed to compress a section.");
    this->SetErrorCode(vtkErrorCode::UnknownError);
    return;
  }
  this->UpdateProgress(0.9);

  if (this->WriteToOutputString)
  {
    this->OutputString.swap(out);
    return;
  }
  std::ofstream file(this->FileName, std::ios::binary | std::ios::trunc);
  if (!file)
  {
    vtkErrorMacro("Cannot open '" << this->FileName << "' for writing.");
    this->SetErrorCode(vtkErrorCode::CannotOpenFileError);
    return;
  }
  file.write(out.data(), static_cast<std::streamsize>(out.size()));
  file.close();
  if (!file)
  {
    vtkErrorMacro("Writing '" << this->FileName << "' failed (disk full?).");
    this->SetErrorCode(vtkErrorCode::OutOfDiskSpaceError);
    return;
  }
  this->UpdateProgress(1.0);
}

void vtkOBufferWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "CompressionLevel: " << this->CompressionLevel << "\n";
  os << indent << "WriteToOutputString: " << this->WriteToOutputString << "\n";
}
