// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferFileEditing.h
 * @brief  Test-side editing of .obuf images: walk the sections as IO/OBufferFileFormat.h
 *         documents them, decode and replace payloads, and recompute the CRCs after an edit, so
 *         that a deliberately corrupted file reaches the reader's deeper checks.
 *
 * Used by TestOBufferFiles (to make corrupt files from valid ones) and by the fuzzer harness
 * (its "fixup" mode). Everything here must survive hostile input itself: every size is checked
 * against the image before it is used, and decoding is bounded. Not part of IO/: the reader
 * never repairs anything.
 */
#ifndef OBufferFileEditing_h
#define OBufferFileEditing_h

#include "OBufferFileFormat.h"
#include "vtk_zlib.h"

#include <cstdint>
#include <string>
#include <vector>

namespace obuffer_test
{
namespace fmt = obuffer::file;

/// Header flag bit that only the fuzzer harness knows: "recompute the CRCs, then clear me".
/// Real files have flags 0, so a file with this bit left set is refused by the reader.
constexpr std::uint32_t FuzzFixupFlag = 0x80000000u;

/// Header field offsets (OBufferFileFormat.h).
namespace header
{
constexpr size_t Version = 8;
constexpr size_t HeaderSize = 12;
constexpr size_t Dimension = 16;
constexpr size_t Bits = 20;
constexpr size_t Origin = 24;
constexpr size_t Spacing = 48;
constexpr size_t Dimensions = 72;
constexpr size_t Samples = 96;
constexpr size_t Bricks = 104;
constexpr size_t Arrays = 112;
constexpr size_t Flags = 116;
constexpr size_t Reserved = 120;
constexpr size_t Crc = 124;
}

inline std::uint16_t GetU16At(const std::string& f, size_t at)
{
  return fmt::GetU16(reinterpret_cast<const unsigned char*>(f.data()) + at);
}
inline std::uint32_t GetU32At(const std::string& f, size_t at)
{
  return fmt::GetU32(reinterpret_cast<const unsigned char*>(f.data()) + at);
}
inline std::uint64_t GetU64At(const std::string& f, size_t at)
{
  return fmt::GetU64(reinterpret_cast<const unsigned char*>(f.data()) + at);
}
inline void PutU16At(std::string& f, size_t at, std::uint16_t v)
{
  fmt::PutU16(reinterpret_cast<unsigned char*>(&f[at]), v);
}
inline void PutU32At(std::string& f, size_t at, std::uint32_t v)
{
  fmt::PutU32(reinterpret_cast<unsigned char*>(&f[at]), v);
}
inline void PutU64At(std::string& f, size_t at, std::uint64_t v)
{
  fmt::PutU64(reinterpret_cast<unsigned char*>(&f[at]), v);
}
inline void PutF64At(std::string& f, size_t at, double v)
{
  fmt::PutF64(reinterpret_cast<unsigned char*>(&f[at]), v);
}

inline std::uint32_t Crc32(const void* data, std::uint64_t size)
{
  return static_cast<std::uint32_t>(
    crc32_z(0L, static_cast<const Bytef*>(data), static_cast<z_size_t>(size)));
}

/// One section of an image, as its header describes it.
struct SectionInfo
{
  std::string Tag;
  size_t Offset = 0; ///< of the section header
  std::uint16_t Codec = 0;
  std::uint16_t Shuffle = 1;
  std::uint64_t Decoded = 0;
  std::uint64_t Stored = 0;
  size_t PayloadOffset() const { return this->Offset + fmt::SectionHeaderSize; }
  size_t End() const { return this->PayloadOffset() + static_cast<size_t>(this->Stored); }
};

/// The sections of an image in file order, up to the first one that does not fit in it.
inline std::vector<SectionInfo> Sections(const std::string& file)
{
  std::vector<SectionInfo> sections;
  size_t at = fmt::HeaderSize;
  while (file.size() >= fmt::SectionHeaderSize && at <= file.size() - fmt::SectionHeaderSize)
  {
    SectionInfo s;
    s.Tag.assign(file, at, 4);
    s.Offset = at;
    s.Codec = GetU16At(file, at + 4);
    s.Shuffle = GetU16At(file, at + 6);
    s.Decoded = GetU64At(file, at + 8);
    s.Stored = GetU64At(file, at + 16);
    if (s.Stored > file.size() - s.PayloadOffset())
    {
      break;
    }
    sections.push_back(s);
    at = s.End();
  }
  return sections;
}

/// The decoded payload of a section (inflated, unshuffled); false when it cannot be decoded
/// or would be larger than `limit` bytes.
inline bool DecodePayload(const std::string& file, const SectionInfo& s,
  std::vector<unsigned char>& out, std::uint64_t limit = std::uint64_t(1) << 26)
{
  out.clear();
  if (s.Decoded > limit || s.End() > file.size())
  {
    return false;
  }
  const auto* stored = reinterpret_cast<const unsigned char*>(file.data()) + s.PayloadOffset();
  std::vector<unsigned char> raw;
  if (s.Codec == fmt::Raw)
  {
    if (s.Stored != s.Decoded)
    {
      return false;
    }
    raw.assign(stored, stored + s.Stored);
  }
  else if (s.Codec == fmt::Zlib)
  {
    if (s.Stored == 0 || s.Decoded > s.Stored * fmt::MaximumZlibRatio + 64)
    {
      return false;
    }
    raw.resize(static_cast<size_t>(s.Decoded) + 1); // + 1: never a null destination
    uLongf size = static_cast<uLongf>(s.Decoded);
    if (uncompress(raw.data(), &size, stored, static_cast<uLong>(s.Stored)) != Z_OK ||
      size != s.Decoded)
    {
      return false;
    }
    raw.resize(static_cast<size_t>(s.Decoded));
  }
  else
  {
    return false;
  }
  if (s.Shuffle == 2 || s.Shuffle == 4 || s.Shuffle == 8)
  {
    if (!raw.empty())
    {
      fmt::Unshuffle(raw.data(), raw.size(), s.Shuffle, out);
    }
  }
  else
  {
    out.swap(raw);
  }
  return true;
}

inline void FixHeaderCrc(std::string& file)
{
  if (file.size() >= fmt::HeaderSize)
  {
    PutU32At(file, header::Crc, Crc32(file.data(), header::Crc));
  }
}

/// Recompute the payload CRC of a section (when its payload decodes) and its header CRC.
inline void FixSectionCrc(std::string& file, const SectionInfo& s)
{
  if (s.PayloadOffset() > file.size())
  {
    return;
  }
  std::vector<unsigned char> payload;
  if (DecodePayload(file, s, payload))
  {
    PutU32At(file, s.Offset + 24, Crc32(payload.data(), payload.size()));
  }
  PutU32At(file, s.Offset + 28, Crc32(file.data() + s.Offset, 28));
}

/// Recompute every CRC of an image: the header's, and each section's that fits in the image.
inline void FixAllCrcs(std::string& file)
{
  FixHeaderCrc(file);
  for (const SectionInfo& s : Sections(file))
  {
    FixSectionCrc(file, s);
  }
}

/// Replace a section's payload with `payload`, stored as is (codec 0, no shuffle), with its
/// sizes and CRCs updated. The header CRC is left alone (nothing in the header changed).
inline void ReplacePayload(std::string& file, const SectionInfo& s,
  const std::vector<unsigned char>& payload)
{
  std::string rebuilt = file.substr(0, s.Offset + 4);
  unsigned char h[fmt::SectionHeaderSize - 4];
  fmt::PutU16(h, fmt::Raw);
  fmt::PutU16(h + 2, 1);
  fmt::PutU64(h + 4, payload.size());
  fmt::PutU64(h + 12, payload.size());
  fmt::PutU32(h + 20, Crc32(payload.data(), payload.size()));
  fmt::PutU32(h + 24, 0);
  rebuilt.append(reinterpret_cast<const char*>(h), sizeof(h));
  PutU32At(rebuilt, s.Offset + 28, Crc32(rebuilt.data() + s.Offset, 28));
  rebuilt.append(reinterpret_cast<const char*>(payload.data()), payload.size());
  rebuilt.append(file, s.End(), std::string::npos);
  file.swap(rebuilt);
}

/// The fuzzer's fixup mode: when the header carries FuzzFixupFlag, clear it and recompute
/// every CRC. Returns whether it did.
inline bool ApplyFuzzFixup(std::string& file)
{
  if (file.size() < fmt::HeaderSize || !(GetU32At(file, header::Flags) & FuzzFixupFlag))
  {
    return false;
  }
  PutU32At(file, header::Flags, GetU32At(file, header::Flags) & ~FuzzFixupFlag);
  FixAllCrcs(file);
  return true;
}

} // namespace obuffer_test

#endif
