// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferFileFormat.h
 * @brief  The `.obuf` file format, version 2, and the byte-level helpers both ends share.
 *
 * All numbers are little-endian. A file is a 128-byte header, then sections, then nothing.
 *
 * Header (offset, type, field):
 *   0  char[8]    magic "OBUF\r\n\x1a\n" (a text-mode transfer or a truncated first line shows)
 *   8  uint32     format version, 2 (the reader reads version 1 too: it differs in LOCI only)
 *   12 uint32     header size, 128
 *   16 uint32     dimension, 2 or 3
 *   20 uint32     bits per axis, 0 (float offsets) or 1..16
 *   24 double[3]  grid origin
 *   48 double[3]  grid spacing
 *   72 int64[3]   grid dimensions (points per axis)
 *   96 int64      number of samples
 *   104 int64     number of non-empty bricks
 *   112 uint32    number of attribute arrays
 *   116 uint32    flags: bit 1 (value 2) = adaptive, the LEVL section is present; every other
 *                 bit is 0
 *   120 uint32    reserved, 0
 *   124 uint32    CRC-32 of bytes 0..123
 *
 * Sections follow in this order: BKEY, BCNT, LOCI, LEVL (adaptive files only), OFFS, then one
 * ATTR per attribute array, then END. Each is a 32-byte section header and its payload:
 *   0  char[4]    tag
 *   4  uint16     codec: 0 stored as is, 1 zlib
 *   6  uint16     shuffle element size: 1 none, else the bytes were shuffled (all first bytes
 *                 of the elements, then all second bytes, ...) before compression
 *   8  uint64     decoded payload size
 *   16 uint64     stored payload size
 *   24 uint32     CRC-32 of the decoded payload
 *   28 uint32     CRC-32 of bytes 0..27 of this section header
 * Payloads (decoded):
 *   BKEY  int64 per brick: brick key (x fastest over bricks of 16^3, or 64^2 in 2D), increasing
 *   BCNT  uint32 per brick: number of samples in the brick (each > 0, summing to the samples)
 *   LOCI  the 12-bit index of each sample's grid point inside its brick, as differences inside
 *         each brick: a brick's first sample its index, every other sample its index minus the
 *         previous sample's (samples are sorted by it inside a brick: >= 0, and 0 for a cell's
 *         further samples). Each difference is an unsigned LEB128 number: one byte below 128,
 *         else two, (d & 127) | 128 and then d >> 7 (1..31); no other form, so that a file has
 *         one encoding of its values. Sorted indices make small differences, which zlib packs
 *         to a fraction of the 12 bits (0.1 to 1 byte a sample, against 1 to 1.5 for version 1).
 *         Version 1: the indices bit-packed, 12 bits each, LSB first.
 *   LEVL  uint8 per sample: its refinement level, 0..8
 *   OFFS  bits > 0: dimension x bits bits per sample, bit-packed LSB first, axis fastest; in an
 *         adaptive file a sample of level L has bits + L bits per axis (at most 16);
 *         bits = 0: float32 per axis
 *   ATTR  uint16 name length, name (UTF-8), uint32 VTK type id, uint32 components,
 *         int64 tuples (= samples), int32 attribute role (-1 none, else vtkDataSetAttributes
 *         type), then the values, tuples x components of the type
 *   END   empty
 *
 * A reader trusts nothing it has not checked: sizes are checked against the counts and the
 * bytes left in the file before anything is allocated (zlib expands at most 1032:1), every
 * CRC is checked, and the structure itself (sorted bricks, points inside the grid, offsets
 * inside their range) is checked by vtkOBuffer before the data is passed on.
 */
#ifndef OBufferFileFormat_h
#define OBufferFileFormat_h

#include "vtkType.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace obuffer
{
namespace file
{
constexpr char Magic[8] = { 'O', 'B', 'U', 'F', '\r', '\n', '\x1a', '\n' };
constexpr std::uint32_t Version = 2;
/// The oldest version the reader reads.
constexpr std::uint32_t OldestVersion = 1;
constexpr std::uint32_t HeaderSize = 128;
constexpr std::uint32_t SectionHeaderSize = 32;
constexpr std::uint32_t MaximumAttributeArrays = 4096;
constexpr std::uint32_t MaximumNameLength = 4096;
constexpr std::uint32_t MaximumComponents = 4096;
/// Header flag: the file holds an adaptive O-buffer (a LEVL section).
constexpr std::uint32_t FlagAdaptive = 2;
/// zlib's worst-case expansion ratio is 1032:1; anything claiming more is corrupt.
constexpr std::uint64_t MaximumZlibRatio = 1032;

/// The VTK value types an attribute array of a file may have: the numeric ones, each stored as
/// its own bytes (so writer and reader agree on which arrays a file can hold).
inline bool IsAttributeType(int type)
{
  switch (type)
  {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
    case VTK_FLOAT:
    case VTK_DOUBLE:
      return true;
    default:
      return false;
  }
}

enum Codec : std::uint16_t
{
  Raw = 0,
  Zlib = 1
};

// The project assumes a little-endian host (x86-64, ARM64), as VTK's own binary readers do for
// little-endian files; a big-endian port would byte-swap here.
inline void PutU16(unsigned char* p, std::uint16_t v) { std::memcpy(p, &v, 2); }
inline void PutU32(unsigned char* p, std::uint32_t v) { std::memcpy(p, &v, 4); }
inline void PutU64(unsigned char* p, std::uint64_t v) { std::memcpy(p, &v, 8); }
inline void PutF64(unsigned char* p, double v) { std::memcpy(p, &v, 8); }
inline std::uint16_t GetU16(const unsigned char* p)
{
  std::uint16_t v;
  std::memcpy(&v, p, 2);
  return v;
}
inline std::uint32_t GetU32(const unsigned char* p)
{
  std::uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline std::uint64_t GetU64(const unsigned char* p)
{
  std::uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline double GetF64(const unsigned char* p)
{
  double v;
  std::memcpy(&v, p, 8);
  return v;
}

/// Bytes needed for n values of `bits` bits, bit-packed.
inline std::uint64_t PackedSize(std::uint64_t n, int bits)
{
  return (n * static_cast<std::uint64_t>(bits) + 7) / 8;
}

/// Append value (its low `bits` bits) to a bit stream, LSB first.
class BitWriter
{
public:
  explicit BitWriter(std::vector<unsigned char>& out)
    : Out(out)
  {
  }
  void Put(std::uint32_t value, int bits)
  {
    this->Accumulator |= static_cast<std::uint64_t>(value) << this->Count;
    this->Count += bits;
    while (this->Count >= 8)
    {
      this->Out.push_back(static_cast<unsigned char>(this->Accumulator & 0xff));
      this->Accumulator >>= 8;
      this->Count -= 8;
    }
  }
  void Flush()
  {
    if (this->Count > 0)
    {
      this->Out.push_back(static_cast<unsigned char>(this->Accumulator & 0xff));
    }
    this->Accumulator = 0;
    this->Count = 0;
  }

private:
  std::vector<unsigned char>& Out;
  std::uint64_t Accumulator = 0;
  int Count = 0;
};

/// Read values of `bits` bits from a bit stream written by BitWriter. The caller checks sizes.
class BitReader
{
public:
  BitReader(const unsigned char* data, std::uint64_t size)
    : Data(data)
    , Size(size)
  {
  }
  std::uint32_t Get(int bits)
  {
    while (this->Count < bits)
    {
      const std::uint64_t byte = this->Position < this->Size ? this->Data[this->Position] : 0;
      ++this->Position;
      this->Accumulator |= byte << this->Count;
      this->Count += 8;
    }
    const std::uint32_t value =
      static_cast<std::uint32_t>(this->Accumulator & ((std::uint64_t(1) << bits) - 1));
    this->Accumulator >>= bits;
    this->Count -= bits;
    return value;
  }

private:
  const unsigned char* Data;
  std::uint64_t Size;
  std::uint64_t Position = 0;
  std::uint64_t Accumulator = 0;
  int Count = 0;
};

/// Byte shuffle (as Blosc does): all first bytes of the elements, then all second bytes, ...
/// so that zlib sees the slowly varying high bytes together.
inline void Shuffle(const unsigned char* in, std::uint64_t size, unsigned elementSize,
  std::vector<unsigned char>& out)
{
  out.resize(size);
  const std::uint64_t n = size / elementSize;
  for (unsigned b = 0; b < elementSize; ++b)
  {
    for (std::uint64_t i = 0; i < n; ++i)
    {
      out[b * n + i] = in[i * elementSize + b];
    }
  }
  if (size > n * elementSize) // never memcpy from a null pointer (size 0: empty vectors)
  {
    std::memcpy(out.data() + n * elementSize, in + n * elementSize, size - n * elementSize);
  }
}

inline void Unshuffle(const unsigned char* in, std::uint64_t size, unsigned elementSize,
  std::vector<unsigned char>& out)
{
  out.resize(size);
  const std::uint64_t n = size / elementSize;
  for (unsigned b = 0; b < elementSize; ++b)
  {
    for (std::uint64_t i = 0; i < n; ++i)
    {
      out[i * elementSize + b] = in[b * n + i];
    }
  }
  if (size > n * elementSize) // never memcpy from a null pointer (size 0: empty vectors)
  {
    std::memcpy(out.data() + n * elementSize, in + n * elementSize, size - n * elementSize);
  }
}

/// Append a local-index difference (< 4096) as LEB128 (LOCI, version 2).
inline void PutIndexDifference(std::vector<unsigned char>& out, unsigned d)
{
  if (d < 128)
  {
    out.push_back(static_cast<unsigned char>(d));
  }
  else
  {
    out.push_back(static_cast<unsigned char>((d & 127) | 128));
    out.push_back(static_cast<unsigned char>(d >> 7));
  }
}

/// Read a local-index difference written by PutIndexDifference from [p, end); false for a
/// stream that ends inside it or a form PutIndexDifference does not write.
inline bool GetIndexDifference(const unsigned char*& p, const unsigned char* end, unsigned& d)
{
  if (p == end)
  {
    return false;
  }
  d = *p++;
  if (d < 128)
  {
    return true;
  }
  if (p == end || *p == 0 || *p >= 32)
  {
    return false;
  }
  d = (d & 127) | static_cast<unsigned>(*p++) << 7;
  return true;
}

/// a * b, or false when it overflows 2^63.
inline bool MultiplyChecked(std::uint64_t a, std::uint64_t b, std::uint64_t& result)
{
  if (a != 0 && b > (std::uint64_t(1) << 63) / a)
  {
    return false;
  }
  result = a * b;
  return true;
}

} // namespace file
} // namespace obuffer

#endif
