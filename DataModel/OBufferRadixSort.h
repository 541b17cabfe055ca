// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferRadixSort.h
 * @brief  Stable parallel LSD radix sort of records by an unsigned integer key.
 *
 * The O-buffer's sort keys (brick, point in brick) have a known number of significant bits
 * (about 27 for a 512^3 grid), so a radix sort touches each record a few times where a
 * comparison sort does log2(n). Each pass scatters the parts of the array in order, so the
 * result is stable and identical on any number of threads. Written by hand: VTK's
 * vtkSMPTools::Sort is a comparison sort. Used by vtkOBufferBuilder::Finalize and the mesh
 * sampler.
 */
#ifndef OBufferRadixSort_h
#define OBufferRadixSort_h

#include "vtkSMPTools.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace obuffer
{
/**
 * Sort data[0, n) by key(record) (an unsigned integer below 2^keyBits), stably, with `spare`
 * (room for n records) as the second buffer. Digits of at most 11 bits, balanced over the
 * passes; a digit that every record shares is skipped. Returns the buffer that holds the
 * result (data or spare); the other is free.
 */
template <class Record, class KeyOf>
Record* RadixSort(Record* data, Record* spare, std::int64_t n, int keyBits, KeyOf key)
{
  if (n < 2 || keyBits <= 0)
  {
    return data;
  }
  const int passes = (keyBits + 10) / 11;
  const int digitBits = (keyBits + passes - 1) / passes;
  const std::int64_t radix = std::int64_t(1) << digitBits;
  const std::uint64_t mask = static_cast<std::uint64_t>(radix - 1);
  // Parts of the array: a few per thread, none tiny. The result does not depend on them (a
  // stable sort has one result).
  const std::int64_t threads = std::max(1, vtkSMPTools::GetEstimatedNumberOfThreads());
  const std::int64_t parts =
    std::max<std::int64_t>(1, std::min<std::int64_t>(4 * threads, n / 32768));
  auto partBegin = [&](std::int64_t p) {
    return static_cast<std::int64_t>(static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(p) /
      static_cast<std::uint64_t>(parts));
  };
  std::vector<std::int64_t> histogram(static_cast<size_t>(parts * radix));
  Record* src = data;
  Record* dst = spare;
  for (int pass = 0; pass < passes; ++pass)
  {
    const int shift = pass * digitBits;
    std::fill(histogram.begin(), histogram.end(), 0);
    vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
      for (std::int64_t p = p0; p < p1; ++p)
      {
        std::int64_t* h = histogram.data() + p * radix;
        for (std::int64_t i = partBegin(p), e = partBegin(p + 1); i < e; ++i)
        {
          ++h[(static_cast<std::uint64_t>(key(src[i])) >> shift) & mask];
        }
      }
    });
    // A digit that every record shares would move nothing.
    const std::int64_t first =
      static_cast<std::int64_t>((static_cast<std::uint64_t>(key(src[0])) >> shift) & mask);
    std::int64_t sharing = 0;
    for (std::int64_t p = 0; p < parts; ++p)
    {
      sharing += histogram[static_cast<size_t>(p * radix + first)];
    }
    if (sharing == n)
    {
      continue;
    }
    // Destinations: digit-major, part-minor, so that equal digits keep their order.
    std::int64_t total = 0;
    for (std::int64_t d = 0; d < radix; ++d)
    {
      for (std::int64_t p = 0; p < parts; ++p)
      {
        std::int64_t& h = histogram[static_cast<size_t>(p * radix + d)];
        const std::int64_t count = h;
        h = total;
        total += count;
      }
    }
    vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
      for (std::int64_t p = p0; p < p1; ++p)
      {
        std::int64_t* h = histogram.data() + p * radix;
        for (std::int64_t i = partBegin(p), e = partBegin(p + 1); i < e; ++i)
        {
          dst[h[(static_cast<std::uint64_t>(key(src[i])) >> shift) & mask]++] = src[i];
        }
      }
    });
    std::swap(src, dst);
  }
  return src;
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
