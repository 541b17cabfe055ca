// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferRadixSort.h
 * @brief  Stable parallel LSD radix sort of records by an unsigned integer key.
 *
 * The O-buffer's sort keys (brick, point in brick) have a known number of significant bits
 * (about 27 for a 512^3 grid), so a radix sort touches each record a few times where a
 * comparison sort does log2(n). The array is split into a fixed number of parts (not one per
 * thread), and each pass scatters the parts in order, so the result is stable and identical
 * on any number of threads. Written by hand: VTK's vtkSMPTools::Sort is a comparison sort.
 */
#ifndef OBufferRadixSort_h
#define OBufferRadixSort_h

#include "vtkSMPTools.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

namespace obuffer
{
/**
 * Sort data[0, n) by key(record) (an unsigned integer below 2^keyBits), stably, using
 * `buffer` (room for n records) as scratch. On return the sorted records are in `data`.
 */
template <class Record, class KeyOf>
void RadixSort(Record* data, Record* buffer, std::int64_t n, int keyBits, KeyOf key)
{
  constexpr int DigitBits = 11;
  constexpr std::int64_t Buckets = std::int64_t(1) << DigitBits;
  constexpr std::int64_t Parts = 32;
  if (n < 2 || keyBits <= 0)
  {
    return;
  }
  const std::int64_t partSize = (n + Parts - 1) / Parts;
  std::vector<std::int64_t> counts(static_cast<size_t>(Parts * Buckets));
  Record* from = data;
  Record* to = buffer;
  for (int shift = 0; shift < keyBits; shift += DigitBits)
  {
    std::fill(counts.begin(), counts.end(), 0);
    vtkSMPTools::For(0, Parts, 1, [&](std::int64_t p0, std::int64_t p1) {
      for (std::int64_t p = p0; p < p1; ++p)
      {
        std::int64_t* c = counts.data() + p * Buckets;
        const std::int64_t end = std::min(n, (p + 1) * partSize);
        for (std::int64_t i = p * partSize; i < end; ++i)
        {
          ++c[(key(from[i]) >> shift) & (Buckets - 1)];
        }
      }
    });
    // Exclusive prefix, digit-major then part: part p's records of digit d follow those of
    // parts before p, which keeps the sort stable.
    std::int64_t running = 0;
    for (std::int64_t d = 0; d < Buckets; ++d)
    {
      for (std::int64_t p = 0; p < Parts; ++p)
      {
        std::int64_t& c = counts[static_cast<size_t>(p * Buckets + d)];
        const std::int64_t count = c;
        c = running;
        running += count;
      }
    }
    vtkSMPTools::For(0, Parts, 1, [&](std::int64_t p0, std::int64_t p1) {
      for (std::int64_t p = p0; p < p1; ++p)
      {
        std::int64_t* c = counts.data() + p * Buckets;
        const std::int64_t end = std::min(n, (p + 1) * partSize);
        for (std::int64_t i = p * partSize; i < end; ++i)
        {
          to[c[(key(from[i]) >> shift) & (Buckets - 1)]++] = from[i];
        }
      }
    });
    std::swap(from, to);
  }
  if (from != data)
  {
    vtkSMPTools::For(0, n, [&](std::int64_t b, std::int64_t e) {
      std::copy(from + b, from + e, data + b);
    });
  }
}

/// Bits needed to represent every value up to `maximum`.
inline int BitWidth(std::uint64_t maximum)
{
  int bits = 0;
  while (bits < 64 && (maximum >> bits) != 0)
  {
    ++bits;
  }
  return bits;
}

} // namespace obuffer

#endif
