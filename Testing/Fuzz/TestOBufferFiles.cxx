// SPDX-License-Identifier: BSD-3-Clause
// .obuf files: bit-exact round trips, and every kind of corrupt, truncated or hostile file made
// from a valid one, plus the committed fuzzer finds in Testing/Data/Corrupt/. A refused file
// must give a reason (GetLastError and an error event), an empty output, and no big allocation.
//
// The corruptions are made by editing fields that IO/OBufferFileFormat.h documents and then
// recomputing the CRCs (OBufferFileEditing.h), sections located by walking their headers, so
// that the tests follow changes of the payload encoding that keep the documented layout.
#include "OBufferFileEditing.h"
#include "OBufferTestUtilities.h"
#include "OBufferFileTestData.h"
#include "vtkAbstractArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkPLYReader.h"
#include "vtkPointSource.h"
#include "vtkPoints.h"
#include "vtkPolyDataToOBuffer.h"
#include "vtkUnsignedShortArray.h"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <limits>
#include <set>
#include <tuple>

namespace
{
using namespace obuffer_test;
using Buffer = std::vector<unsigned char>;

// ---------------------------------------------------------------------------------------------
// Comparing O-buffers bit for bit.

::testing::AssertionResult SameArray(vtkAbstractArray* a, vtkAbstractArray* b)
{
  if (!a || !b)
  {
    return ::testing::AssertionFailure() << "an array is missing";
  }
  const std::string name = a->GetName() ? a->GetName() : "";
  if (name != (b->GetName() ? b->GetName() : ""))
  {
    return ::testing::AssertionFailure() << "names differ: '" << name << "' and '"
                                         << (b->GetName() ? b->GetName() : "") << "'";
  }
  if (a->GetDataType() != b->GetDataType() ||
    a->GetNumberOfComponents() != b->GetNumberOfComponents() ||
    a->GetNumberOfTuples() != b->GetNumberOfTuples())
  {
    return ::testing::AssertionFailure()
      << "'" << name << "': type/components/tuples " << a->GetDataType() << "/"
      << a->GetNumberOfComponents() << "/" << a->GetNumberOfTuples() << " vs "
      << b->GetDataType() << "/" << b->GetNumberOfComponents() << "/" << b->GetNumberOfTuples();
  }
  const size_t bytes =
    static_cast<size_t>(a->GetNumberOfValues()) * static_cast<size_t>(a->GetDataTypeSize());
  if (bytes > 0 && std::memcmp(a->GetVoidPointer(0), b->GetVoidPointer(0), bytes) != 0)
  {
    return ::testing::AssertionFailure() << "'" << name << "': the values differ";
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameFieldData(vtkFieldData* a, vtkFieldData* b)
{
  if (a->GetNumberOfArrays() != b->GetNumberOfArrays())
  {
    return ::testing::AssertionFailure()
      << a->GetNumberOfArrays() << " arrays vs " << b->GetNumberOfArrays();
  }
  for (int i = 0; i < a->GetNumberOfArrays(); ++i)
  {
    // Same arrays in the same order (the writer writes them in order).
    auto same = SameArray(a->GetAbstractArray(i), b->GetAbstractArray(i));
    if (!same)
    {
      return same << " (array " << i << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult SameOBuffer(vtkOBuffer* a, vtkOBuffer* b)
{
  obuffer::Grid ga;
  obuffer::Grid gb;
  a->GetGrid(ga);
  b->GetGrid(gb);
  if (std::memcmp(ga.Origin, gb.Origin, sizeof(ga.Origin)) != 0 ||
    std::memcmp(ga.Spacing, gb.Spacing, sizeof(ga.Spacing)) != 0 ||
    std::memcmp(ga.Dimensions, gb.Dimensions, sizeof(ga.Dimensions)) != 0 ||
    ga.Dimension != gb.Dimension || ga.BitsPerAxis != gb.BitsPerAxis)
  {
    return ::testing::AssertionFailure() << "the grids differ";
  }
  if (a->GetNumberOfSamples() != b->GetNumberOfSamples() ||
    a->GetNumberOfBricks() != b->GetNumberOfBricks())
  {
    return ::testing::AssertionFailure() << "sample or brick counts differ";
  }
  auto pd = SameFieldData(a->GetPointData(), b->GetPointData());
  if (!pd)
  {
    return pd << " in the point data";
  }
  auto fd = SameFieldData(a->GetFieldData(), b->GetFieldData());
  if (!fd)
  {
    return fd << " in the field data";
  }
  for (int t = 0; t < vtkDataSetAttributes::NUM_ATTRIBUTES; ++t)
  {
    vtkAbstractArray* x = a->GetPointData()->GetAbstractAttribute(t);
    vtkAbstractArray* y = b->GetPointData()->GetAbstractAttribute(t);
    if ((x == nullptr) != (y == nullptr) || (x && std::strcmp(x->GetName(), y->GetName()) != 0))
    {
      return ::testing::AssertionFailure() << "active attribute " << t << " differs";
    }
  }
  for (vtkIdType i = 0; i < a->GetNumberOfSamples(); ++i)
  {
    double x[3];
    double y[3];
    a->GetSamplePosition(i, x);
    b->GetSamplePosition(i, y);
    if (std::memcmp(x, y, sizeof(x)) != 0)
    {
      return ::testing::AssertionFailure() << "sample " << i << " decodes elsewhere";
    }
  }
  return ::testing::AssertionSuccess();
}

bool IsEmptyOutput(vtkOBuffer* output)
{
  return output && output->GetNumberOfPoints() == 0 && output->GetNumberOfCells() == 0 &&
    output->GetPointData()->GetNumberOfArrays() == 0 &&
    output->GetFieldData()->GetNumberOfArrays() == 0 && output->GetNumberOfBricks() == 0;
}

/// Whether some grid cell holds more than one sample.
bool HasSharedCells(vtkOBuffer* ob)
{
  const unsigned short* l = ob->GetLocalIndexArray()->GetPointer(0);
  for (vtkIdType b = 0; b < ob->GetNumberOfBricks(); ++b)
  {
    vtkIdType range[2];
    ob->GetBrickSampleRange(b, range);
    for (vtkIdType i = range[0] + 1; i < range[1]; ++i)
    {
      if (l[i] == l[i - 1])
      {
        return true;
      }
    }
  }
  return false;
}

long PeakRssKiB()
{
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

// ---------------------------------------------------------------------------------------------
// Round trips.

class RoundTrip : public ::testing::TestWithParam<std::tuple<int, int, bool, bool, int>>
{
};

TEST_P(RoundTrip, IsBitExact)
{
  Spec spec;
  std::tie(spec.Dimension, spec.Bits, spec.Nonuniform, spec.Attributes, std::ignore) = GetParam();
  const int level = std::get<4>(GetParam());
  spec.Samples = 400;
  spec.Seed = static_cast<unsigned>(spec.Dimension * 1000 + spec.Bits * 10 + spec.Nonuniform);
  vtkSmartPointer<vtkOBuffer> ob = MakeOBuffer(spec);
  ASSERT_TRUE(ob);
  ASSERT_GT(ob->GetNumberOfSamples(), 100);
  ASSERT_GT(ob->GetNumberOfBricks(), 1);
  EXPECT_EQ(HasSharedCells(ob), spec.Nonuniform);
  EXPECT_EQ(ob->GetPointData()->GetNumberOfArrays(), spec.Attributes ? 7 : 2);

  std::string error;
  const std::string bytes = WriteToString(ob, level, &error);
  ASSERT_FALSE(bytes.empty()) << error;
  // The sections are as documented, and the level decides whether they are compressed.
  const std::vector<SectionInfo> sections = Sections(bytes);
  ASSERT_FALSE(sections.empty());
  EXPECT_EQ(sections.back().Tag, "END ");
  EXPECT_EQ(sections.back().End(), bytes.size());
  EXPECT_EQ(sections.size(), 5u + (spec.Attributes ? 5u : 0u));
  const bool anyZlib = std::any_of(sections.begin(), sections.end(),
    [](const SectionInfo& s) { return s.Codec == fmt::Zlib; });
  EXPECT_EQ(anyZlib, level > 0);

  const ReadResult read = ReadFromString(bytes);
  ASSERT_EQ(read.LastError, "");
  EXPECT_TRUE(read.Messages.empty());
  EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(read.Output));
  EXPECT_TRUE(SameOBuffer(ob, read.Output));
  // Writing what was read gives the same bytes.
  EXPECT_EQ(WriteToString(read.Output, level), bytes);
}

INSTANTIATE_TEST_SUITE_P(Files, RoundTrip,
  ::testing::Combine(::testing::Values(2, 3), ::testing::Values(0, 1, 4, 8, 9, 12, 16),
    ::testing::Bool(), ::testing::Bool(), ::testing::Values(0, 6)),
  [](const ::testing::TestParamInfo<RoundTrip::ParamType>& info) {
    return std::to_string(std::get<0>(info.param)) + "D_bits" +
      std::to_string(std::get<1>(info.param)) +
      (std::get<2>(info.param) ? "_nonuniform" : "_uniform") +
      (std::get<3>(info.param) ? "_attributes" : "_bare") + "_level" +
      std::to_string(std::get<4>(info.param));
  });

TEST(OBufferFiles, EmptyOBufferRoundTrips)
{
  for (int dimension : { 2, 3 })
  {
    for (int bits : { 0, 5, 16 })
    {
      for (int level : { 0, 6 })
      {
        SCOPED_TRACE(std::to_string(dimension) + "D, bits " + std::to_string(bits) + ", level " +
          std::to_string(level));
        vtkSmartPointer<vtkOBuffer> empty = MakeEmptyOBuffer(dimension, bits);
        ASSERT_TRUE(empty);
        ASSERT_EQ(empty->GetNumberOfSamples(), 0);
        const std::string bytes = WriteToString(empty, level);
        ASSERT_FALSE(bytes.empty());
        const ReadResult read = ReadFromString(bytes);
        ASSERT_EQ(read.LastError, "");
        EXPECT_EQ(read.Output->GetNumberOfSamples(), 0);
        EXPECT_EQ(read.Output->GetDimension(), dimension);
        EXPECT_EQ(read.Output->GetBitsPerAxis(), bits);
        EXPECT_TRUE(vtkOBuffer::HasOBufferStructure(read.Output));
        EXPECT_TRUE(SameOBuffer(empty, read.Output));
        EXPECT_EQ(WriteToString(read.Output, level), bytes);
      }
    }
  }
}

TEST(OBufferFiles, RealScanRoundTripsThroughAFile)
{
  vtkNew<vtkPLYReader> ply;
  ply->SetFileName(OBUFFER_DATA_DIR "/bunny_scans/bun000.ply");
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(ply->GetOutputPort());
  convert->SetResolution(200);
  convert->SetBitsPerAxis(8);
  convert->SetModeToNonuniform();
  convert->Update();
  vtkOBuffer* ob = convert->GetOBufferOutput();
  ASSERT_TRUE(ob);
  ASSERT_GT(ob->GetNumberOfSamples(), 30000);

  const std::string path = OBUFFER_TEMP_DIR "/TestOBufferFiles_bun000.obuf";
  vtkNew<vtkOBufferWriter> writer;
  writer->SetInputData(ob);
  writer->SetFileName(path.c_str());
  ASSERT_EQ(writer->Write(), 1);
  ASSERT_EQ(vtkOBufferReader::CanReadFile(path.c_str()), 1);

  vtkNew<vtkOBufferReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  ASSERT_STREQ(reader->GetLastError(), "");
  EXPECT_TRUE(SameOBuffer(ob, reader->GetOBufferOutput()));

  // The file holds exactly what the in-memory writer makes, and rewriting it reproduces it.
  std::ifstream file(path, std::ios::binary);
  const std::string onDisk(
    (std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  EXPECT_EQ(onDisk, WriteToString(ob, 6));
  EXPECT_EQ(WriteToString(reader->GetOBufferOutput(), 6), onDisk);
  std::remove(path.c_str());
}

// Progress events of the writer and the reader: several, increasing, ending at 1; the reader
// reports each attribute array it reads.
TEST(OBufferFiles, WriterAndReaderReportProgress)
{
  vtkNew<vtkPLYReader> ply;
  ply->SetFileName(OBUFFER_DATA_DIR "/bunny_scans/bun000.ply");
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(ply->GetOutputPort());
  convert->SetResolution(128);
  convert->SetBitsPerAxis(8);
  convert->Update();
  auto check = [](const std::vector<double>& progress) {
    EXPECT_GE(progress.size(), 4u);
    EXPECT_TRUE(std::is_sorted(progress.begin(), progress.end()));
    EXPECT_EQ(progress.empty() ? 0.0 : progress.back(), 1.0);
  };
  // The number of reader events for the O-buffer with `arrays` attribute arrays added.
  auto readerEvents = [&](int arrays) {
    vtkNew<vtkOBuffer> ob;
    ob->ShallowCopy(convert->GetOBufferOutput());
    for (int a = 0; a < arrays; ++a)
    {
      vtkNew<vtkFloatArray> values;
      values->SetName(("Attribute" + std::to_string(a)).c_str());
      values->SetNumberOfValues(ob->GetNumberOfSamples());
      values->Fill(a);
      ob->GetPointData()->AddArray(values);
    }
    vtkNew<obuffer_test::ProgressRecorder> written, read;
    vtkNew<vtkOBufferWriter> writer;
    writer->SetInputData(ob);
    writer->WriteToOutputStringOn();
    written->Watch(writer);
    EXPECT_EQ(writer->Write(), 1);
    vtkNew<vtkOBufferReader> reader;
    reader->ReadFromInputStringOn();
    reader->SetInputString(writer->GetOutputString());
    read->Watch(reader);
    reader->Update();
    EXPECT_STREQ(reader->GetLastError(), "");
    EXPECT_EQ(reader->GetOBufferOutput()->GetNumberOfSamples(), ob->GetNumberOfSamples());
    check(written->Values);
    check(read->Values);
    return read->Values.size();
  };
  EXPECT_EQ(readerEvents(3), readerEvents(0) + 3);
}

TEST(OBufferFiles, PointSourceRoundTrips)
{
  vtkNew<vtkPointSource> points;
  points->SetNumberOfPoints(5000);
  points->SetRadius(3.0);
  points->SetCenter(1.0, -2.0, 0.5);
  vtkNew<vtkPolyDataToOBuffer> convert;
  convert->SetInputConnection(points->GetOutputPort());
  convert->SetResolution(40);
  convert->SetBitsPerAxis(0);
  convert->Update();
  vtkOBuffer* ob = convert->GetOBufferOutput();
  ASSERT_GT(ob->GetNumberOfSamples(), 1000);
  for (int level : { 0, 9 })
  {
    const std::string bytes = WriteToString(ob, level);
    const ReadResult read = ReadFromString(bytes);
    ASSERT_EQ(read.LastError, "");
    EXPECT_TRUE(SameOBuffer(ob, read.Output));
    EXPECT_EQ(WriteToString(read.Output, level), bytes);
  }
}

// ---------------------------------------------------------------------------------------------
// Corrupt files.

/// The reader refuses `bytes`: a reason (containing `reason` unless it is null), reported as an
/// error event too, an empty output, and little memory.
::testing::AssertionResult Refused(const std::string& bytes, const char* reason = nullptr)
{
  const long before = PeakRssKiB();
  const ReadResult read = ReadFromString(bytes);
  const long grown = PeakRssKiB() - before;
  if (read.LastError.empty())
  {
    return ::testing::AssertionFailure() << "the reader accepted it";
  }
  if (reason && read.LastError.find(reason) == std::string::npos)
  {
    return ::testing::AssertionFailure()
      << "the error \"" << read.LastError << "\" does not mention \"" << reason << "\"";
  }
  if (!IsEmptyOutput(read.Output))
  {
    return ::testing::AssertionFailure() << "the output is not empty (" << read.LastError << ")";
  }
  const bool reported = std::any_of(read.Messages.begin(), read.Messages.end(),
    [&](const std::string& m) { return m.find(read.LastError) != std::string::npos; });
  if (!reported)
  {
    return ::testing::AssertionFailure() << "no error event carries \"" << read.LastError << "\"";
  }
  // A file of a few KiB must not make the reader allocate more than zlib's ratio allows.
  const long bound = 64 * 1024 + static_cast<long>(bytes.size() * fmt::MaximumZlibRatio / 1024);
  if (grown > bound)
  {
    return ::testing::AssertionFailure()
      << "peak RSS grew by " << grown << " KiB (bound " << bound << " KiB)";
  }
  return ::testing::AssertionSuccess() << read.LastError;
}

/// An attribute section's payload, parsed as OBufferFileFormat.h documents it.
struct Attribute
{
  std::string Name;
  std::uint32_t Type = 0;
  std::uint32_t Components = 0;
  std::uint64_t Tuples = 0;
  std::int32_t Role = -1;
  Buffer Values;

  static bool Parse(const Buffer& p, Attribute& a)
  {
    if (p.size() < 2)
    {
      return false;
    }
    const size_t length = fmt::GetU16(p.data());
    if (p.size() < 2 + length + 20)
    {
      return false;
    }
    a.Name.assign(reinterpret_cast<const char*>(p.data()) + 2, length);
    const unsigned char* q = p.data() + 2 + length;
    a.Type = fmt::GetU32(q);
    a.Components = fmt::GetU32(q + 4);
    a.Tuples = fmt::GetU64(q + 8);
    a.Role = static_cast<std::int32_t>(fmt::GetU32(q + 16));
    a.Values.assign(q + 20, p.data() + p.size());
    return true;
  }
  Buffer Build() const
  {
    Buffer p(2 + this->Name.size() + 20);
    fmt::PutU16(p.data(), static_cast<std::uint16_t>(this->Name.size()));
    std::memcpy(p.data() + 2, this->Name.data(), this->Name.size());
    unsigned char* q = p.data() + 2 + this->Name.size();
    fmt::PutU32(q, this->Type);
    fmt::PutU32(q + 4, this->Components);
    fmt::PutU64(q + 8, this->Tuples);
    fmt::PutU32(q + 16, static_cast<std::uint32_t>(this->Role));
    p.insert(p.end(), this->Values.begin(), this->Values.end());
    return p;
  }
};

/// A valid image to corrupt, with helpers to edit it field by field.
class Image
{
public:
  explicit Image(std::string bytes)
    : Bytes(std::move(bytes))
  {
  }
  std::string Bytes;

  std::vector<SectionInfo> All() const { return Sections(this->Bytes); }
  /// The nth section with this tag (the file must have it).
  SectionInfo Find(const std::string& tag, int nth = 0) const
  {
    for (const SectionInfo& s : this->All())
    {
      if (s.Tag == tag && nth-- == 0)
      {
        return s;
      }
    }
    ADD_FAILURE() << "no section " << tag;
    return SectionInfo();
  }
  Buffer Payload(const std::string& tag, int nth = 0) const
  {
    Buffer p;
    EXPECT_TRUE(DecodePayload(this->Bytes, this->Find(tag, nth), p)) << tag;
    return p;
  }
  Image& SetPayload(const std::string& tag, const Buffer& p, int nth = 0)
  {
    ReplacePayload(this->Bytes, this->Find(tag, nth), p);
    return *this;
  }
  Attribute GetAttribute(int nth) const
  {
    Attribute a;
    EXPECT_TRUE(Attribute::Parse(this->Payload("ATTR", nth), a));
    return a;
  }
  Image& SetAttribute(int nth, const Attribute& a)
  {
    return this->SetPayload("ATTR", a.Build(), nth);
  }

  std::uint64_t U64(size_t at) const { return GetU64At(this->Bytes, at); }
  std::uint32_t U32(size_t at) const { return GetU32At(this->Bytes, at); }
  /// Header edits, with the header CRC recomputed.
  Image& SetU32(size_t at, std::uint32_t v)
  {
    PutU32At(this->Bytes, at, v);
    FixHeaderCrc(this->Bytes);
    return *this;
  }
  Image& SetU64(size_t at, std::uint64_t v)
  {
    PutU64At(this->Bytes, at, v);
    FixHeaderCrc(this->Bytes);
    return *this;
  }
  Image& SetF64(size_t at, double v)
  {
    PutF64At(this->Bytes, at, v);
    FixHeaderCrc(this->Bytes);
    return *this;
  }
  /// A section-header field edit, with that header's CRC recomputed (not the payload's).
  Image& SetSectionU64(const std::string& tag, size_t field, std::uint64_t v, int nth = 0)
  {
    const SectionInfo s = this->Find(tag, nth);
    PutU64At(this->Bytes, s.Offset + field, v);
    PutU32At(this->Bytes, s.Offset + 28, Crc32(this->Bytes.data() + s.Offset, 28));
    return *this;
  }
  Image& SetSectionU16(const std::string& tag, size_t field, std::uint16_t v, int nth = 0)
  {
    const SectionInfo s = this->Find(tag, nth);
    PutU16At(this->Bytes, s.Offset + field, v);
    PutU32At(this->Bytes, s.Offset + 28, Crc32(this->Bytes.data() + s.Offset, 28));
    return *this;
  }
  std::string SectionBytes(const std::string& tag, int nth = 0) const
  {
    const SectionInfo s = this->Find(tag, nth);
    return this->Bytes.substr(s.Offset, s.End() - s.Offset);
  }
};

/// Packed values of `bits` bits (LSB first, OBufferFileFormat.h's BitReader/BitWriter).
std::vector<std::uint32_t> Unpack(const Buffer& p, std::uint64_t n, int bits)
{
  fmt::BitReader reader(p.data(), p.size());
  std::vector<std::uint32_t> v(static_cast<size_t>(n));
  for (auto& x : v)
  {
    x = reader.Get(bits);
  }
  return v;
}
Buffer Pack(const std::vector<std::uint32_t>& v, int bits)
{
  Buffer p;
  fmt::BitWriter writer(p);
  for (std::uint32_t x : v)
  {
    writer.Put(x, bits);
  }
  writer.Flush();
  return p;
}

/// LEB128 numbers (7 bits a byte, low first), any length: LOCI of version 2 is these, for the
/// differences of the local indices inside each brick (OBufferFileFormat.h), coded here from
/// the format's text and not with the library's helpers.
Buffer Leb128(const std::vector<std::uint32_t>& values)
{
  Buffer p;
  for (std::uint32_t v : values)
  {
    while (v >= 128)
    {
      p.push_back(static_cast<unsigned char>((v & 127) | 128));
      v >>= 7;
    }
    p.push_back(static_cast<unsigned char>(v));
  }
  return p;
}

/// The local-index differences of an O-buffer, brick by brick.
std::vector<std::uint32_t> LocalIndexDifferences(vtkOBuffer* ob)
{
  const unsigned short* l = ob->GetLocalIndexArray()->GetPointer(0);
  std::vector<std::uint32_t> d;
  for (vtkIdType b = 0; b < ob->GetNumberOfBricks(); ++b)
  {
    vtkIdType range[2];
    ob->GetBrickSampleRange(b, range);
    for (vtkIdType i = range[0]; i < range[1]; ++i)
    {
      d.push_back(i == range[0] ? l[i] : static_cast<std::uint32_t>(l[i] - l[i - 1]));
    }
  }
  return d;
}

class Corrupt : public ::testing::TestWithParam<int>
{
protected:
  void SetUp() override
  {
    Spec spec;
    spec.Dimension = 3;
    spec.Bits = 8;
    spec.Nonuniform = true;
    spec.Samples = 301; // odd: the 12-bit local indices end with 4 padding bits
    spec.Seed = 7;
    this->OB = MakeOBuffer(spec);
    ASSERT_TRUE(this->OB);
    this->Level = this->GetParam();
    this->Valid = WriteToString(this->OB, this->Level);
    ASSERT_FALSE(this->Valid.empty());
    // The base file reads, so every refusal below is the corruption's doing.
    const ReadResult read = ReadFromString(this->Valid);
    ASSERT_EQ(read.LastError, "");
    ASSERT_TRUE(SameOBuffer(this->OB, read.Output));
    this->N = static_cast<std::uint64_t>(this->OB->GetNumberOfSamples());
    ASSERT_EQ(this->N, 301u);
    this->NB = static_cast<std::uint64_t>(this->OB->GetNumberOfBricks());
    ASSERT_GT(this->NB, 2u);
    ASSERT_EQ(Image(this->Valid).U64(header::Samples), this->N);
  }
  Image Base() const { return Image(this->Valid); }

  vtkSmartPointer<vtkOBuffer> OB;
  int Level = 0;
  std::string Valid;
  std::uint64_t N = 0;
  std::uint64_t NB = 0;
};

TEST_P(Corrupt, WrongMagic)
{
  for (size_t i = 0; i < 8; ++i)
  {
    std::string bad = this->Valid;
    bad[i] = static_cast<char>(bad[i] ^ 0x20);
    EXPECT_TRUE(Refused(bad, "magic")) << "byte " << i;
  }
  // A text-mode transfer turns \r\n into \n.
  std::string text = this->Valid;
  text.erase(4, 1);
  EXPECT_TRUE(Refused(text, "magic"));
  EXPECT_TRUE(Refused(std::string(200, '\0'), "magic"));
  EXPECT_TRUE(Refused("ply\nformat binary_little_endian 1.0\n" + std::string(200, 'x'), "magic"));
}

TEST_P(Corrupt, UnsupportedVersion)
{
  for (std::uint32_t version : { 0u, fmt::Version + 1, 0x01000000u, 0xffffffffu })
  {
    EXPECT_TRUE(Refused(this->Base().SetU32(header::Version, version).Bytes, "version"))
      << version;
  }
}

TEST_P(Corrupt, UnknownHeaderSizeFlagsOrReserved)
{
  EXPECT_TRUE(Refused(this->Base().SetU32(header::HeaderSize, 160).Bytes, "header"));
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Flags, 1).Bytes, "flags"));
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Flags, FuzzFixupFlag).Bytes, "flags"));
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Reserved, 7).Bytes, "header"));
}

TEST_P(Corrupt, BadHeaderChecksum)
{
  // Every header byte after the version, changed without fixing the CRC (the CRC bytes too).
  for (size_t i = 12; i < fmt::HeaderSize; ++i)
  {
    std::string bad = this->Valid;
    bad[i] = static_cast<char>(bad[i] ^ 0x04);
    EXPECT_TRUE(Refused(bad, "checksum")) << "byte " << i;
  }
}

TEST_P(Corrupt, BadSectionChecksums)
{
  for (const SectionInfo& s : Sections(this->Valid))
  {
    SCOPED_TRACE(s.Tag + " at " + std::to_string(s.Offset));
    // The section header, field by field, then its CRC itself.
    for (size_t i = 0; i < fmt::SectionHeaderSize; i += 3)
    {
      std::string bad = this->Valid;
      bad[s.Offset + i] = static_cast<char>(bad[s.Offset + i] ^ 0x10);
      EXPECT_TRUE(Refused(bad, "checksum")) << "header byte " << i;
    }
    // The payload: first, middle and last byte. A stored payload fails its CRC; a zlib one
    // fails as a stream or by its CRC.
    if (s.Stored > 0)
    {
      for (std::uint64_t i : { std::uint64_t(0), s.Stored / 2, s.Stored - 1 })
      {
        std::string bad = this->Valid;
        bad[s.PayloadOffset() + i] = static_cast<char>(bad[s.PayloadOffset() + i] ^ 0x01);
        const ::testing::AssertionResult r = Refused(bad);
        EXPECT_TRUE(r) << "payload byte " << i;
        if (s.Codec == fmt::Raw)
        {
          EXPECT_TRUE(Refused(bad, "checksum")) << "payload byte " << i;
        }
      }
    }
    // A wrong payload CRC with the header CRC made consistent.
    std::string bad = this->Valid;
    PutU32At(bad, s.Offset + 24, GetU32At(bad, s.Offset + 24) ^ 0x80000000u);
    PutU32At(bad, s.Offset + 28, Crc32(bad.data() + s.Offset, 28));
    EXPECT_TRUE(Refused(bad, "checksum"));
  }
}

TEST_P(Corrupt, TruncatedAtEveryLength)
{
  // Every length short of the whole file: inside the header, at every section boundary, inside
  // every section header and payload. A smaller file than the fixture's, with all sections.
  Spec spec;
  spec.Nonuniform = true;
  spec.Samples = 61;
  const std::string valid = WriteToString(MakeOBuffer(spec), this->Level);
  ASSERT_EQ(ReadFromString(valid).LastError, "");
  std::set<size_t> boundaries;
  for (const SectionInfo& s : Sections(valid))
  {
    boundaries.insert(s.Offset);
    boundaries.insert(s.PayloadOffset());
  }
  ASSERT_EQ(boundaries.size(), 20u);
  for (size_t length = 0; length < valid.size(); ++length)
  {
    const ::testing::AssertionResult r = Refused(valid.substr(0, length));
    if (!r)
    {
      ADD_FAILURE() << "length " << length << ": " << r.message();
      continue;
    }
    const std::string why = r.message();
    const bool mentions = why.find("truncated") != std::string::npos ||
      why.find("shorter") != std::string::npos;
    EXPECT_TRUE(mentions) << "length " << length << (boundaries.count(length) ? " (boundary)" : "")
                          << ": " << why;
  }
}

TEST_P(Corrupt, LyingSampleCount)
{
  for (std::uint64_t n : { this->N + 1, this->N - 1, std::uint64_t(0), this->NB - 1,
         std::uint64_t(1) << 32, std::uint64_t(1) << 48, (std::uint64_t(1) << 48) + 1,
         std::uint64_t(1) << 62, std::numeric_limits<std::uint64_t>::max() })
  {
    EXPECT_TRUE(Refused(this->Base().SetU64(header::Samples, n).Bytes, "sample")) << n;
  }
  // A count that the brick table agrees with: the next section has the wrong size.
  Image image = this->Base();
  Buffer counts = image.Payload("BCNT");
  fmt::PutU32(counts.data(), fmt::GetU32(counts.data()) + 1);
  image.SetPayload("BCNT", counts).SetU64(header::Samples, this->N + 1);
  EXPECT_TRUE(Refused(image.Bytes, "LOCI"));
}

TEST_P(Corrupt, LyingBrickCount)
{
  for (std::uint64_t nb : { this->NB + 1, this->NB - 1, std::uint64_t(0), this->N + 1,
         std::uint64_t(1) << 40, std::numeric_limits<std::uint64_t>::max() })
  {
    EXPECT_TRUE(Refused(this->Base().SetU64(header::Bricks, nb).Bytes)) << nb;
  }
  // Both tables agree on one brick less: the samples do not add up.
  Image image = this->Base();
  Buffer keys = image.Payload("BKEY");
  Buffer counts = image.Payload("BCNT");
  keys.resize(keys.size() - 8);
  counts.resize(counts.size() - 4);
  image.SetPayload("BKEY", keys).SetPayload("BCNT", counts).SetU64(header::Bricks, this->NB - 1);
  EXPECT_TRUE(Refused(image.Bytes, "samples"));
}

TEST_P(Corrupt, BrickCounts)
{
  const Buffer counts = this->Base().Payload("BCNT");
  ASSERT_EQ(counts.size(), 4 * this->NB);
  Buffer zero = counts;
  fmt::PutU32(zero.data() + 4, 0);
  EXPECT_TRUE(Refused(this->Base().SetPayload("BCNT", zero).Bytes, "empty"));
  Buffer huge = counts;
  for (std::uint64_t b = 0; b < this->NB; ++b)
  {
    fmt::PutU32(huge.data() + 4 * b, 0xffffffffu);
  }
  EXPECT_TRUE(Refused(this->Base().SetPayload("BCNT", huge).Bytes, "samples"));
}

TEST_P(Corrupt, HugeDimensions)
{
  for (int axis = 0; axis < 3; ++axis)
  {
    for (std::uint64_t d : { std::uint64_t(1) << 40, (std::uint64_t(1) << 30) + 1,
           std::uint64_t(0), std::uint64_t(-1), std::uint64_t(1) << 63 })
    {
      EXPECT_TRUE(
        Refused(this->Base().SetU64(header::Dimensions + 8 * axis, d).Bytes, "grid"))
        << "axis " << axis << ": " << d;
    }
  }
  // Each axis allowed, the product not (it overflows int64 with 2^21 per axis, and exceeds
  // 4e18 points with 2^30).
  for (std::uint64_t d : { std::uint64_t(1) << 21, std::uint64_t(1) << 30 })
  {
    Image image = this->Base();
    for (int axis = 0; axis < 3; ++axis)
    {
      image.SetU64(header::Dimensions + 8 * axis, d);
    }
    EXPECT_TRUE(Refused(image.Bytes, "grid")) << d;
  }
  // A 2D file with more than one point along z.
  Spec spec;
  spec.Dimension = 2;
  spec.Samples = 50;
  Image flat(WriteToString(MakeOBuffer(spec), this->Level));
  ASSERT_EQ(flat.U32(header::Dimension), 2u);
  EXPECT_TRUE(Refused(flat.SetU64(header::Dimensions + 16, 2).Bytes, "grid"));
}

TEST_P(Corrupt, BadSpacingOrOrigin)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis)
  {
    for (double h : { 0.0, -0.0, -1.0, nan, inf, -inf, std::numeric_limits<double>::denorm_min() })
    {
      EXPECT_TRUE(Refused(this->Base().SetF64(header::Spacing + 8 * axis, h).Bytes, "spacing"))
        << "axis " << axis << ": " << h;
    }
    for (double o : { nan, inf, -inf })
    {
      EXPECT_TRUE(Refused(this->Base().SetF64(header::Origin + 8 * axis, o).Bytes, "origin"))
        << "axis " << axis << ": " << o;
    }
    // Finite origin and spacing whose box does not fit in doubles: positions would be infinite.
    EXPECT_TRUE(Refused(this->Base()
                          .SetF64(header::Origin + 8 * axis, 1e308)
                          .SetF64(header::Spacing + 8 * axis, 1e307)
                          .Bytes,
      "box"))
      << "axis " << axis;
    EXPECT_TRUE(Refused(this->Base()
                          .SetF64(header::Origin + 8 * axis, -1.7e308)
                          .SetF64(header::Spacing + 8 * axis, 1e308)
                          .Bytes,
      "box"))
      << "axis " << axis;
    // Finite, but beyond VTK_DOUBLE_MAX (1e299), where VTK computes bounds from: the fuzzer's
    // find (Testing/Data/Corrupt/grid-box-beyond-vtk-double-max.obuf) had y = -5.5e303, whose
    // bounds came out as [-5.5e303, -1e299].
    EXPECT_TRUE(Refused(this->Base().SetF64(header::Origin + 8 * axis, -5.5e303).Bytes, "box"))
      << "axis " << axis;
    EXPECT_TRUE(Refused(this->Base().SetF64(header::Origin + 8 * axis, 2e299).Bytes, "box"))
      << "axis " << axis;
    // Large but inside: read, and VTK's bounds hold every sample.
    const ReadResult large =
      ReadFromString(this->Base().SetF64(header::Origin + 8 * axis, -1e298).Bytes);
    EXPECT_EQ(large.LastError, "") << "axis " << axis;
    if (large.LastError.empty())
    {
      double bounds[6];
      large.Output->GetBounds(bounds);
      for (vtkIdType i = 0; i < large.Output->GetNumberOfSamples(); ++i)
      {
        double x[3];
        large.Output->GetSamplePosition(i, x);
        ASSERT_TRUE(x[axis] >= bounds[2 * axis] && x[axis] <= bounds[2 * axis + 1]) << i;
      }
    }
  }
}

TEST_P(Corrupt, BadDimensionOrBits)
{
  for (std::uint32_t d : { 0u, 1u, 4u, 0xffffffffu })
  {
    EXPECT_TRUE(Refused(this->Base().SetU32(header::Dimension, d).Bytes, "dimension")) << d;
  }
  for (std::uint32_t bits : { 17u, 32u, 256u, 264u, 0xffffffffu })
  {
    EXPECT_TRUE(Refused(this->Base().SetU32(header::Bits, bits).Bytes, "bits")) << bits;
  }
  // A valid number of bits that does not match the OFFS section.
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Bits, 9).Bytes, "OFFS"));
}

TEST_P(Corrupt, ZlibBombAndBadStreams)
{
  Image image = this->Base();
  std::map<std::string, int> seen;
  for (const SectionInfo& s : image.All())
  {
    const int nth = seen[s.Tag]++;
    SCOPED_TRACE(s.Tag + " " + std::to_string(nth));
    if (s.Codec == fmt::Zlib)
    {
      // Claims to decode to more than zlib's ratio allows: refused before allocating (a
      // section whose size the counts fix is refused for that first).
      EXPECT_TRUE(Refused(
        this->Base().SetSectionU64(s.Tag, 8, s.Stored * fmt::MaximumZlibRatio + 65, nth).Bytes,
        s.Tag == "ATTR" ? "claims more" : "size"));
      EXPECT_TRUE(Refused(
        this->Base().SetSectionU64(s.Tag, 8, std::uint64_t(1) << 62, nth).Bytes));
      // Within the ratio, but not what the stream holds.
      EXPECT_TRUE(Refused(this->Base().SetSectionU64(s.Tag, 8, s.Decoded + 1, nth).Bytes));
    }
    if (s.Codec == fmt::Raw && s.Stored > 0)
    {
      // A stored payload that says it is compressed.
      EXPECT_TRUE(Refused(this->Base().SetSectionU16(s.Tag, 4, fmt::Zlib, nth).Bytes));
    }
    EXPECT_TRUE(Refused(this->Base().SetSectionU16(s.Tag, 4, 2, nth).Bytes, "codec"));
    EXPECT_TRUE(Refused(this->Base().SetSectionU16(s.Tag, 6, 3, nth).Bytes, "shuffle"));
    EXPECT_TRUE(Refused(this->Base().SetSectionU16(s.Tag, 6, 0, nth).Bytes, "shuffle"));
    // Stored size past the end of the file.
    EXPECT_TRUE(Refused(this->Base().SetSectionU64(s.Tag, 16, this->Valid.size(), nth).Bytes));
    EXPECT_TRUE(Refused(this->Base().SetSectionU64(s.Tag, 16, std::uint64_t(-1), nth).Bytes));
  }

  // A real bomb: 64 MiB of zeros in a few KiB, in place of the first attribute, whose header
  // claims the size the counts imply. zlib stops at the claimed size; nothing big is allocated.
  const SectionInfo attr = image.Find("ATTR");
  std::vector<unsigned char> zeros(std::size_t(64) << 20, 0);
  uLongf bound = compressBound(static_cast<uLong>(zeros.size()));
  std::vector<unsigned char> bomb(bound);
  ASSERT_EQ(
    compress2(bomb.data(), &bound, zeros.data(), static_cast<uLong>(zeros.size()), 9), Z_OK);
  bomb.resize(bound);
  std::vector<unsigned char>().swap(zeros);
  ASSERT_LT(bomb.size(), std::size_t(1) << 17);
  for (std::uint64_t claimed : { attr.Decoded, std::uint64_t(64) << 20 })
  {
    std::string bad = image.Bytes.substr(0, attr.Offset);
    unsigned char h[fmt::SectionHeaderSize];
    std::memcpy(h, "ATTR", 4);
    fmt::PutU16(h + 4, fmt::Zlib);
    fmt::PutU16(h + 6, 1);
    fmt::PutU64(h + 8, claimed);
    fmt::PutU64(h + 16, bomb.size());
    fmt::PutU32(h + 24, 0);
    fmt::PutU32(h + 28, Crc32(h, 28));
    bad.append(reinterpret_cast<const char*>(h), sizeof(h));
    bad.append(reinterpret_cast<const char*>(bomb.data()), bomb.size());
    bad.append(image.Bytes, attr.End(), std::string::npos);
    EXPECT_TRUE(Refused(bad)) << "claimed " << claimed;
  }
}

TEST_P(Corrupt, SectionsOutOfOrderMissingOrRepeated)
{
  const Image image = this->Base();
  const std::string header = image.Bytes.substr(0, fmt::HeaderSize);
  std::vector<std::string> parts;
  for (const SectionInfo& s : image.All())
  {
    parts.push_back(image.Bytes.substr(s.Offset, s.End() - s.Offset));
  }
  auto join = [&](const std::vector<std::string>& p) {
    std::string out = header;
    for (const auto& x : p)
    {
      out += x;
    }
    return out;
  };
  for (size_t i = 0; i + 1 < parts.size(); ++i)
  {
    if (parts[i].compare(0, 4, parts[i + 1], 0, 4) != 0) // two attributes may come in any order
    {
      std::vector<std::string> swapped = parts;
      std::swap(swapped[i], swapped[i + 1]);
      EXPECT_TRUE(Refused(join(swapped), "order")) << "sections " << i << " and " << i + 1;
    }
    std::vector<std::string> missing = parts;
    missing.erase(missing.begin() + static_cast<long>(i));
    EXPECT_TRUE(Refused(join(missing))) << "without section " << i;
    std::vector<std::string> repeated = parts;
    repeated.insert(repeated.begin() + static_cast<long>(i), parts[i]);
    EXPECT_TRUE(Refused(join(repeated))) << "section " << i << " twice";
  }
  // An unknown section before END, with valid CRCs.
  std::vector<std::string> extra = parts;
  std::string unknown = parts.back();
  std::memcpy(&unknown[0], "XTRA", 4);
  PutU32At(unknown, 28, Crc32(unknown.data(), 28));
  extra.insert(extra.end() - 1, unknown);
  EXPECT_TRUE(Refused(join(extra), "order"));
  // A renamed section.
  Image renamed = this->Base();
  const SectionInfo loci = renamed.Find("LOCI");
  std::memcpy(&renamed.Bytes[loci.Offset], "LOCJ", 4);
  PutU32At(renamed.Bytes, loci.Offset + 28, Crc32(renamed.Bytes.data() + loci.Offset, 28));
  EXPECT_TRUE(Refused(renamed.Bytes, "LOCI"));
  // More or fewer attribute sections than the header says.
  const std::uint32_t arrays = image.U32(header::Arrays);
  ASSERT_EQ(arrays, 5u);
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Arrays, arrays + 1).Bytes, "ATTR"));
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Arrays, arrays - 1).Bytes, "END"));
  EXPECT_TRUE(Refused(this->Base().SetU32(header::Arrays, 0xffffffffu).Bytes, "attribute"));
  EXPECT_TRUE(Refused(
    this->Base().SetU32(header::Arrays, fmt::MaximumAttributeArrays + 1).Bytes, "attribute"));
}

TEST_P(Corrupt, TrailingBytes)
{
  EXPECT_TRUE(Refused(this->Valid + std::string(1, '\0'), "after"));
  EXPECT_TRUE(Refused(this->Valid + "\n", "after"));
  EXPECT_TRUE(Refused(this->Valid + this->Base().SectionBytes("END "), "after"));
  EXPECT_TRUE(Refused(this->Valid + this->Valid, "after"));
}

TEST_P(Corrupt, Attributes)
{
  const Image image = this->Base();
  const int arrays = static_cast<int>(image.U32(header::Arrays));
  ASSERT_EQ(arrays, 5);
  std::vector<Attribute> attributes;
  for (int i = 0; i < arrays; ++i)
  {
    attributes.push_back(image.GetAttribute(i));
    ASSERT_EQ(attributes.back().Tuples, this->N);
  }
  // The base attributes re-encoded unchanged still read: the edits below are what fails.
  EXPECT_EQ(ReadFromString(this->Base().SetAttribute(2, attributes[2]).Bytes).LastError, "");

  for (int i = 0; i < arrays; ++i)
  {
    const Attribute& a = attributes[static_cast<size_t>(i)];
    SCOPED_TRACE(a.Name);
    const size_t valueSize = a.Values.size() / (a.Tuples * a.Components);
    auto with = [&](const std::function<void(Attribute&)>& edit) {
      Attribute b = a;
      edit(b);
      return this->Base().SetAttribute(i, b).Bytes;
    };
    // Wrong tuple count, with the values to match it and without.
    EXPECT_TRUE(Refused(with([&](Attribute& b) {
      b.Tuples = this->N + 1;
      b.Values.resize(b.Values.size() + valueSize * b.Components);
    }), "tuple"));
    EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Tuples = this->N - 1; }), "tuple"));
    EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Tuples = std::uint64_t(1) << 60; }), "tuple"));
    // Values one byte short or long, or one tuple short.
    EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Values.pop_back(); }), "size"));
    EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Values.push_back(0); }), "size"));
    EXPECT_TRUE(Refused(with([&](Attribute& b) {
      b.Values.resize(b.Values.size() - valueSize * b.Components);
    }), "size"));
    // Unknown types (string, bit, variant, nonsense) and component counts.
    for (std::uint32_t type : { 0u, 1u, 13u, 20u, 999u, 0xffffffffu })
    {
      EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Type = type; }), "type")) << type;
    }
    for (std::uint32_t components : { 0u, fmt::MaximumComponents + 1, 0xffffffffu })
    {
      EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Components = components; }), "component"))
        << components;
    }
    // A valid type of another size: the values no longer fit.
    EXPECT_TRUE(Refused(with([&](Attribute& b) {
      b.Type = valueSize == 1 ? VTK_DOUBLE : VTK_CHAR;
    }), "size"));
    // Names: empty, reserved, with a NUL, or repeating another attribute's.
    const std::string other = attributes[static_cast<size_t>((i + 1) % arrays)].Name;
    for (const std::string& name : { std::string(), std::string(vtkOBuffer::OffsetsArrayName()),
           std::string(vtkOBuffer::LocalIndexArrayName()), std::string("Den\0sity", 8), other })
    {
      EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Name = name; }), "name")) << name;
    }
    // Roles outside vtkDataSetAttributes' list.
    for (std::int32_t role : { -2, int(vtkDataSetAttributes::NUM_ATTRIBUTES), 1000,
           std::numeric_limits<std::int32_t>::min() })
    {
      EXPECT_TRUE(Refused(with([&](Attribute& b) { b.Role = role; }), "role")) << role;
    }
    // A name length past the end of the section, and sections too short for their fields.
    Buffer p = a.Build();
    for (std::uint16_t length : { std::uint16_t(0xffff),
           static_cast<std::uint16_t>(p.size() - 2 - 20 + 1) })
    {
      Buffer q = p;
      fmt::PutU16(q.data(), length);
      EXPECT_TRUE(Refused(this->Base().SetPayload("ATTR", q, i).Bytes, "short")) << length;
    }
    for (size_t size : { size_t(0), size_t(1), size_t(2), 2 + a.Name.size() + 19 })
    {
      EXPECT_TRUE(Refused(this->Base().SetPayload("ATTR", Buffer(p.begin(), p.begin() + size), i)
                            .Bytes, "short")) << size;
    }
  }
}

TEST_P(Corrupt, HostileNamesDoNotFloodTheMessage)
{
  Attribute a = this->Base().GetAttribute(0);
  a.Name = std::string(3000, '\n') + "\x01\x1b[2J";
  a.Type = 999;
  const ::testing::AssertionResult r = Refused(this->Base().SetAttribute(0, a).Bytes, "type");
  ASSERT_TRUE(r);
  const std::string why = r.message();
  EXPECT_LT(why.size(), 400u);
  EXPECT_TRUE(std::all_of(why.begin(), why.end(),
    [](char c)
    { return static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f; }))
    << why;
}

TEST_P(Corrupt, NamesTheWriterCannotWrite)
{
  // The longest name the format allows round trips; one byte more is refused (the writer would
  // skip such an array, so the file would not survive a rewrite).
  Attribute a = this->Base().GetAttribute(0);
  a.Name = std::string(fmt::MaximumNameLength, 'n');
  const std::string longest = this->Base().SetAttribute(0, a).Bytes;
  const ReadResult read = ReadFromString(longest);
  ASSERT_EQ(read.LastError, "");
  ASSERT_TRUE(read.Output->GetPointData()->GetAbstractArray(a.Name.c_str()));
  const std::string rewritten = WriteToString(read.Output, 0);
  const ReadResult again = ReadFromString(rewritten);
  ASSERT_EQ(again.LastError, "");
  EXPECT_TRUE(SameOBuffer(read.Output, again.Output));
  a.Name += "n";
  EXPECT_TRUE(Refused(this->Base().SetAttribute(0, a).Bytes, "longer"));
}

TEST_P(Corrupt, UnsortedOrInvalidBrickKeys)
{
  const Buffer keys = this->Base().Payload("BKEY");
  ASSERT_EQ(keys.size(), 8 * this->NB);
  auto key = [&](const Buffer& k, size_t b)
  { return static_cast<std::int64_t>(fmt::GetU64(k.data() + 8 * b)); };
  auto withKeys = [&](const std::function<void(Buffer&)>& edit) {
    Buffer k = keys;
    edit(k);
    return this->Base().SetPayload("BKEY", k).Bytes;
  };
  // Two keys swapped, a key repeated, and keys outside the grid's bricks.
  EXPECT_TRUE(Refused(withKeys([&](Buffer& k) {
    std::swap_ranges(k.begin(), k.begin() + 8, k.begin() + 8);
  }), "sorted"));
  EXPECT_TRUE(Refused(
    withKeys([&](Buffer& k) { fmt::PutU64(k.data() + 8, fmt::GetU64(k.data())); }), "sorted"));
  obuffer::Grid grid;
  this->OB->GetGrid(grid);
  const std::int64_t bricks = grid.NumberOfBricks();
  ASSERT_LT(key(keys, this->NB - 1), bricks);
  for (std::int64_t k : { bricks, bricks + 1, std::int64_t(-1),
         std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max() })
  {
    EXPECT_TRUE(Refused(withKeys([&](Buffer& kk) {
      fmt::PutU64(kk.data() + 8 * (this->NB - 1), static_cast<std::uint64_t>(k));
    }), "brick")) << k;
    EXPECT_TRUE(
      Refused(withKeys([&](Buffer& kk) { fmt::PutU64(kk.data(), static_cast<std::uint64_t>(k)); }),
        "brick"))
      << k;
  }
}

TEST_P(Corrupt, LocalIndexOutsideTheGridOrBadlyCoded)
{
  // The writer codes the local indices as the format says.
  const std::vector<std::uint32_t> differences = LocalIndexDifferences(this->OB);
  const Buffer coded = this->Base().Payload("LOCI");
  ASSERT_EQ(coded, Leb128(differences));
  ASSERT_GT(coded.size(), this->N) << "the test data has differences of two bytes";
  auto withDifferences = [&](const std::function<void(std::vector<std::uint32_t>&)>& edit) {
    std::vector<std::uint32_t> v = differences;
    edit(v);
    return this->Base().SetPayload("LOCI", Leb128(v)).Bytes;
  };
  // The last brick is the grid's far corner (the test data puts a sample there), which the
  // grid only partly covers: its last point, local index 4095, lies outside.
  obuffer::Grid grid;
  this->OB->GetGrid(grid);
  ASSERT_EQ(this->OB->GetBrickKeysArray()->GetValue(static_cast<vtkIdType>(this->NB - 1)),
    grid.NumberOfBricks() - 1);
  ASSERT_NE(grid.Dimensions[0] % 16, 0);
  const unsigned short* l = this->OB->GetLocalIndexArray()->GetPointer(0);
  const std::uint32_t lastIndex = l[this->N - 1];
  ASSERT_LT(lastIndex, 4095u);
  EXPECT_TRUE(Refused(withDifferences([&](std::vector<std::uint32_t>& v) {
    v.back() += 4095 - lastIndex;
  }), "outside"));
  // Differences that add up past 4095 (the first brick has several samples), and one that is
  // past 4095 itself.
  vtkIdType range[2];
  this->OB->GetBrickSampleRange(0, range);
  ASSERT_GE(range[1] - range[0], 2);
  EXPECT_TRUE(Refused(withDifferences([&](std::vector<std::uint32_t>& v) {
    v[0] = 4000;
    v[1] = 96;
  }), "above 4095"));
  EXPECT_TRUE(
    Refused(withDifferences([&](std::vector<std::uint32_t>& v) { v[0] = 4096; }), "LOCI"));
  EXPECT_TRUE(
    Refused(withDifferences([&](std::vector<std::uint32_t>& v) { v[0] = 1u << 20; }), "LOCI"));
  // The first difference in a longer form than the shortest (a last byte of 0 added).
  {
    const std::uint32_t first = differences[0];
    Buffer nonMinimal = first < 128
      ? Buffer{ static_cast<unsigned char>(first | 128), 0 }
      : Buffer{ static_cast<unsigned char>((first & 127) | 128),
          static_cast<unsigned char>((first >> 7) | 128), 0 };
    const std::vector<std::uint32_t> rest(differences.begin() + 1, differences.end());
    const Buffer tail = Leb128(rest);
    nonMinimal.insert(nonMinimal.end(), tail.begin(), tail.end());
    EXPECT_TRUE(Refused(this->Base().SetPayload("LOCI", nonMinimal).Bytes, "LOCI"));
  }
  // Ends inside a two-byte difference, or before the last sample's; a byte after the last.
  {
    Buffer cut = coded;
    size_t i = cut.size();
    while (i > 0 && !(cut[i - 1] & 128))
    {
      --i;
    }
    ASSERT_GT(i, 0u) << "a two-byte difference";
    cut.resize(i);
    EXPECT_TRUE(Refused(this->Base().SetPayload("LOCI", cut).Bytes, "LOCI"));
  }
  EXPECT_TRUE(
    Refused(this->Base().SetPayload("LOCI", Buffer(coded.begin(), coded.end() - 1)).Bytes, "LOCI"));
  Buffer longer = coded;
  longer.push_back(0);
  EXPECT_TRUE(Refused(this->Base().SetPayload("LOCI", longer).Bytes, "LOCI"));
  // Shorter than a byte a sample, longer than two: the size alone refuses it.
  EXPECT_TRUE(Refused(
    this->Base().SetPayload("LOCI", Buffer(static_cast<size_t>(this->N - 1), 0)).Bytes, "size"));
  EXPECT_TRUE(Refused(
    this->Base().SetPayload("LOCI", Buffer(static_cast<size_t>(2 * this->N + 1), 0)).Bytes,
    "size"));
}

TEST_P(Corrupt, VersionOneFilesRead)
{
  // Version 1 differs in LOCI only: the indices bit-packed, 12 bits each.
  const unsigned short* l = this->OB->GetLocalIndexArray()->GetPointer(0);
  const std::vector<std::uint32_t> local(l, l + this->N);
  auto versionOne = [&](const Buffer& loci) {
    return this->Base().SetU32(header::Version, 1).SetPayload("LOCI", loci).Bytes;
  };
  const Buffer packed = Pack(local, obuffer::LocalIndexBits);
  const ReadResult read = ReadFromString(versionOne(packed));
  ASSERT_EQ(read.LastError, "");
  EXPECT_TRUE(SameOBuffer(this->OB, read.Output));
  // What is read is written as version 2, the file the O-buffer makes.
  EXPECT_EQ(WriteToString(read.Output, this->Level), this->Valid);
  // Not sorted inside a brick (version 2 cannot say it: its differences are >= 0).
  vtkIdType range[2];
  this->OB->GetBrickSampleRange(0, range);
  vtkIdType i = range[0];
  while (i + 1 < range[1] && local[static_cast<size_t>(i)] == local[static_cast<size_t>(i + 1)])
  {
    ++i;
  }
  ASSERT_LT(i + 1, range[1]) << "the first brick has one cell only";
  std::vector<std::uint32_t> swapped = local;
  std::swap(swapped[static_cast<size_t>(i)], swapped[static_cast<size_t>(i + 1)]);
  EXPECT_TRUE(Refused(versionOne(Pack(swapped, obuffer::LocalIndexBits)), "sorted"));
  // Bits set after the last index (the packed stream is padded with zeros).
  ASSERT_NE((this->N * obuffer::LocalIndexBits) % 8, 0u);
  Buffer stray = packed;
  stray.back() = static_cast<unsigned char>(stray.back() | 0x80);
  EXPECT_TRUE(Refused(versionOne(stray), "LOCI"));
  // A section longer or shorter than the count needs.
  Buffer longer = packed;
  longer.push_back(0);
  EXPECT_TRUE(Refused(versionOne(longer), "size"));
  EXPECT_TRUE(Refused(versionOne(Buffer(packed.begin(), packed.end() - 1)), "size"));
}

TEST_P(Corrupt, OffsetsBeyondTheirBits)
{
  // Quantized offsets: the packed stream with bits after the last offset, or of a wrong size.
  for (int bits : { 3, 8, 13 })
  {
    Spec spec;
    spec.Bits = bits;
    spec.Nonuniform = true; // keeps every sample
    spec.Samples = 101;     // an odd count leaves padding bits for odd bits per axis
    spec.Attributes = false;
    vtkSmartPointer<vtkOBuffer> ob = MakeOBuffer(spec);
    ASSERT_TRUE(ob);
    const std::uint64_t n = static_cast<std::uint64_t>(ob->GetNumberOfSamples());
    Image image(WriteToString(ob, this->Level));
    const Buffer packed = image.Payload("OFFS");
    ASSERT_EQ(packed.size(), fmt::PackedSize(3 * n, bits));
    // Unpacking what the file holds gives the O-buffer's offsets.
    const std::vector<std::uint32_t> values = Unpack(packed, 3 * n, bits);
    vtkDataArray* offsets = ob->GetOffsetsArray();
    for (std::uint64_t v = 0; v < 3 * n; ++v)
    {
      ASSERT_EQ(values[v], static_cast<std::uint32_t>(offsets->GetComponent(
                             static_cast<vtkIdType>(v / 3), static_cast<int>(v % 3))));
    }
    if ((3 * n * static_cast<std::uint64_t>(bits)) % 8 != 0)
    {
      Buffer stray = packed;
      stray.back() = static_cast<unsigned char>(stray.back() | 0x80);
      EXPECT_TRUE(Refused(Image(image).SetPayload("OFFS", stray).Bytes, "OFFS")) << bits;
    }
    Buffer longer = packed;
    longer.push_back(0);
    EXPECT_TRUE(Refused(Image(image).SetPayload("OFFS", longer).Bytes, "size")) << bits;
  }
  // Float offsets outside [-1/2, 1/2] or not finite.
  Spec spec;
  spec.Bits = 0;
  spec.Samples = 60;
  spec.Attributes = false;
  vtkSmartPointer<vtkOBuffer> ob = MakeOBuffer(spec);
  ASSERT_TRUE(ob);
  Image image(WriteToString(ob, this->Level));
  const Buffer floats = image.Payload("OFFS");
  ASSERT_EQ(floats.size(), 3 * 4 * static_cast<size_t>(ob->GetNumberOfSamples()));
  for (float o : { 0.5001f, -0.50001f, 1.0f, std::numeric_limits<float>::quiet_NaN(),
         std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity() })
  {
    for (size_t at : { size_t(0), floats.size() / 2 - 4, floats.size() - 4 })
    {
      Buffer bad = floats;
      std::memcpy(bad.data() + at, &o, 4);
      EXPECT_TRUE(Refused(Image(image).SetPayload("OFFS", bad).Bytes, "offset"))
        << o << " at " << at;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Files, Corrupt, ::testing::Values(0, 6),
  [](const ::testing::TestParamInfo<int>& info) {
    return "level" + std::to_string(info.param);
  });

TEST(OBufferFiles, FailedReadAfterAGoodOneLeavesNoStaleOutput)
{
  Spec spec;
  const std::string good = WriteToString(MakeOBuffer(spec), 6);
  std::string bad = good;
  bad[fmt::HeaderSize + 40] = static_cast<char>(bad[fmt::HeaderSize + 40] ^ 1);
  vtkNew<vtkOBufferReader> reader;
  vtkNew<ErrorCatcher> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->ReadFromInputStringOn();
  reader->SetInputString(good);
  reader->Update();
  ASSERT_STREQ(reader->GetLastError(), "");
  ASSERT_GT(reader->GetOBufferOutput()->GetNumberOfSamples(), 0);
  reader->SetInputString(bad);
  reader->Update();
  EXPECT_STRNE(reader->GetLastError(), "");
  EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput()));
  // And a good read after the failure works again.
  reader->SetInputString(good);
  reader->Update();
  EXPECT_STREQ(reader->GetLastError(), "");
  EXPECT_GT(reader->GetOBufferOutput()->GetNumberOfSamples(), 0);
}

TEST(OBufferFiles, MissingFileOrName)
{
  vtkNew<vtkOBufferReader> reader;
  vtkNew<ErrorCatcher> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->Update();
  EXPECT_NE(std::string(reader->GetLastError()).find("FileName"), std::string::npos);
  EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput()));
  reader->SetFileName(OBUFFER_TEMP_DIR "/no-such-file.obuf");
  reader->Update();
  EXPECT_NE(std::string(reader->GetLastError()).find("cannot open"), std::string::npos);
  EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput()));
  // A directory opens as a stream whose tellg() is 2^63 - 1: refused, nothing allocated.
  const long before = PeakRssKiB();
  reader->SetFileName(OBUFFER_TEMP_DIR);
  reader->Update();
  EXPECT_NE(std::string(reader->GetLastError()).find("directory"), std::string::npos)
    << reader->GetLastError();
  EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput()));
  EXPECT_LT(PeakRssKiB() - before, 64 * 1024);
  EXPECT_EQ(vtkOBufferReader::CanReadFile(OBUFFER_TEMP_DIR), 0);
  // An empty file, and a negative length from a wrapped caller.
  const std::string empty = OBUFFER_TEMP_DIR "/TestOBufferFiles_empty.obuf";
  std::ofstream(empty, std::ios::binary | std::ios::trunc).close();
  reader->SetFileName(empty.c_str());
  reader->Update();
  EXPECT_NE(std::string(reader->GetLastError()).find("shorter"), std::string::npos);
  EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput()));
  std::remove(empty.c_str());
  const std::string good = WriteToString(MakeEmptyOBuffer(3, 8), 0);
  reader->ReadFromInputStringOn();
  reader->SetInputString(good.data(), -1);
  reader->Update();
  EXPECT_NE(std::string(reader->GetLastError()).find("shorter"), std::string::npos);
  reader->SetInputString(good.data(), static_cast<int>(good.size()));
  reader->Update();
  EXPECT_STREQ(reader->GetLastError(), "");
  EXPECT_EQ(vtkOBufferReader::CanReadFile(OBUFFER_TEMP_DIR "/no-such-file.obuf"), 0);
  EXPECT_EQ(vtkOBufferReader::CanReadFile(OBUFFER_DATA_DIR "/bunny_scans/bun000.ply"), 0);
  EXPECT_FALSE(errors->Messages.empty());
}

// A file that the version-1 writer made (Testing/Data/obuf/make_spiral_version1.py, at commit
// d56fb8e): 500 points on a spiral, nonuniform at resolution 32, 8 bits, with their numbers as
// the point array "Index". Read now, every sample is where its point was, within the
// quantization bound, and rewriting it as version 2 keeps everything.
TEST(OBufferFiles, CommittedVersionOneFileReads)
{
  const std::string path = OBUFFER_DATA_DIR "/obuf/spiral-version1.obuf";
  std::ifstream file(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 128u) << path;
  ASSERT_EQ(GetU32At(bytes, header::Version), 1u);
  const ReadResult read = ReadFromString(bytes);
  ASSERT_EQ(read.LastError, "");
  vtkOBuffer* ob = read.Output;
  constexpr int N = 500;
  ASSERT_EQ(ob->GetNumberOfSamples(), N);
  vtkDataArray* index = ob->GetPointData()->GetArray("Index");
  ASSERT_TRUE(index);
  obuffer::Grid grid;
  ob->GetGrid(grid);
  EXPECT_EQ(grid.BitsPerAxis, 8);
  const double bound = obuffer::QuantizationErrorPerAxis(8) * 1.000001;
  std::vector<int> seen(N, 0);
  for (vtkIdType i = 0; i < N; ++i)
  {
    const int k = static_cast<int>(index->GetComponent(i, 0));
    ASSERT_GE(k, 0);
    ASSERT_LT(k, N);
    ++seen[static_cast<size_t>(k)];
    const double t = 0.37 * k, r = 1.0 + 0.3 * k / N;
    const double expected[3] = { r * std::cos(t), r * std::sin(t), 2.0 * k / N - 1.0 };
    double x[3];
    ob->GetSamplePosition(i, x);
    for (int a = 0; a < 3; ++a)
    {
      EXPECT_LE(std::fabs(x[a] - expected[a]) / grid.Spacing[a], bound) << "point " << k;
    }
  }
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), N) << "every point once";
  const std::string rewritten = WriteToString(ob, 6);
  EXPECT_EQ(GetU32At(rewritten, header::Version), fmt::Version);
  const ReadResult again = ReadFromString(rewritten);
  ASSERT_EQ(again.LastError, "");
  EXPECT_TRUE(SameOBuffer(ob, again.Output));
}

// ---------------------------------------------------------------------------------------------
// What the fuzzer found, minimized and committed: each must be refused cleanly.

TEST(OBufferFiles, CommittedCorruptFilesAreRefused)
{
  std::vector<std::string> names;
  if (DIR* dir = opendir(OBUFFER_CORRUPT_DIR))
  {
    while (dirent* entry = readdir(dir))
    {
      const std::string name = entry->d_name;
      if (name.size() > 5 && name.compare(name.size() - 5, 5, ".obuf") == 0)
      {
        names.push_back(name);
      }
    }
    closedir(dir);
  }
  std::sort(names.begin(), names.end());
  ASSERT_FALSE(names.empty()) << "no .obuf files in " OBUFFER_CORRUPT_DIR;
  for (const std::string& name : names)
  {
    std::ifstream file(std::string(OBUFFER_CORRUPT_DIR) + "/" + name, std::ios::binary);
    const std::string bytes(
      (std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    ASSERT_LT(bytes.size(), std::size_t(64) << 10) << name << ": crashers are kept small";
    EXPECT_TRUE(Refused(bytes)) << name;
    // Through a file as well.
    vtkNew<vtkOBufferReader> reader;
    vtkNew<ErrorCatcher> errors;
    reader->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, errors);
    reader->SetFileName((std::string(OBUFFER_CORRUPT_DIR) + "/" + name).c_str());
    reader->Update();
    EXPECT_STRNE(reader->GetLastError(), "") << name;
    EXPECT_TRUE(IsEmptyOutput(reader->GetOBufferOutput())) << name;
  }
}

} // namespace
