// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferRadixSort.h
 * @brief  Stable parallel radix sort of records by an unsigned integer key.
 *
 * The O-buffer's sort keys (brick, point in brick) have a known number of significant bits
 * (about 27 for a 512^3 grid), so a radix sort touches each record a few times where a
 * comparison sort does log2(n). Every pass is a stable counting pass (the first scatters the
 * parts of the array in order), so the result is identical on any number of threads.
 * Written by hand: VTK's vtkSMPTools::Sort is a comparison sort. Used by
 * vtkOBufferBuilder::Finalize, vtkCoarsenOBuffer and the mesh sampler.
 */
#ifndef OBufferRadixSort_h
#define OBufferRadixSort_h

#include "vtkSMPTools.h"

#include <algorithm>
#include <cstdint>
#include <vector>

namespace obuffer
{
namespace detail
{
/// One stable counting pass of records [begin, end) of src into dst by the digit at `shift`
/// of `digitBits` bits, in one thread (the buckets of RadixSort's second phase).
template <class Record, class KeyOf>
void CountingPass(const Record* src, Record* dst, std::int64_t begin, std::int64_t end, int shift,
  int digitBits, KeyOf& key)
{
  std::int64_t histogram[256] = {};
  const std::uint64_t mask = (std::uint64_t(1) << digitBits) - 1;
  for (std::int64_t i = begin; i < end; ++i)
  {
    ++histogram[(static_cast<std::uint64_t>(key(src[i])) >> shift) & mask];
  }
  std::int64_t total = begin;
  for (std::int64_t d = 0; d <= static_cast<std::int64_t>(mask); ++d)
  {
    const std::int64_t count = histogram[d];
    histogram[d] = total;
    total += count;
  }
  for (std::int64_t i = begin; i < end; ++i)
  {
    dst[histogram[(static_cast<std::uint64_t>(key(src[i])) >> shift) & mask]++] = src[i];
  }
}
} // namespace detail

/**
 * Sort data[0, n) by key(record) (an unsigned integer below 2^keyBits), stably, with `spare`
 * (room for n records) as the second buffer. Returns the buffer that holds the result (data
 * or spare); the other is free.
 *
 * First a parallel pass by the top digit (up to 12 bits) over the whole array, then each of
 * the buckets it makes is sorted by the remaining bits on its own, by one thread, in passes
 * of up to 8 bits (least significant first). A bucket is small (the mesh sampler's 4.9 M
 * incidences of M1 at 512^3 fall into about 430), so its passes run in the cache, where the
 * three passes of a plain least-significant-digit sort over the whole array went to memory
 * each time: 2.2-2.6x faster on 4.9 M such records; M1 at 512^3 converts 6 % faster
 * (timed in turns with the plain sort, median of 9 pairs), 5 M points 0-5 %.
 */
template <class Record, class KeyOf>
Record* RadixSort(Record* data, Record* spare, std::int64_t n, int keyBits, KeyOf key)
{
  if (n < 2 || keyBits <= 0)
  {
    return data;
  }
  const int topBits = std::min(keyBits, 12);
  const int lowBits = keyBits - topBits;
  const std::int64_t radix = std::int64_t(1) << topBits;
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
  auto digit = [&](const Record& r) {
    return (static_cast<std::uint64_t>(key(r)) >> lowBits) & mask;
  };
  std::vector<std::int64_t> histogram(static_cast<size_t>(parts * radix), 0);
  vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      std::int64_t* h = histogram.data() + p * radix;
      for (std::int64_t i = partBegin(p), e = partBegin(p + 1); i < e; ++i)
      {
        ++h[digit(data[i])];
      }
    }
  });
  // Destinations: digit-major, part-minor, so that equal digits keep their order; and where
  // each bucket starts.
  std::vector<std::int64_t> bucketStart(static_cast<size_t>(radix) + 1, 0);
  std::int64_t total = 0;
  for (std::int64_t d = 0; d < radix; ++d)
  {
    bucketStart[static_cast<size_t>(d)] = total;
    for (std::int64_t p = 0; p < parts; ++p)
    {
      std::int64_t& h = histogram[static_cast<size_t>(p * radix + d)];
      const std::int64_t count = h;
      h = total;
      total += count;
    }
  }
  bucketStart[static_cast<size_t>(radix)] = n;
  vtkSMPTools::For(0, parts, 1, [&](std::int64_t p0, std::int64_t p1) {
    for (std::int64_t p = p0; p < p1; ++p)
    {
      std::int64_t* h = histogram.data() + p * radix;
      for (std::int64_t i = partBegin(p), e = partBegin(p + 1); i < e; ++i)
      {
        spare[h[digit(data[i])]++] = data[i];
      }
    }
  });
  if (lowBits == 0)
  {
    return spare;
  }
  // Every small bucket takes the same number of passes, and so ends in the same buffer. A
  // large one (keys crowded into a few top digits) is sorted by its low bits in parallel,
  // and copied there if it ends in the other.
  const int passes = (lowBits + 7) / 8;
  const int digitBits = (lowBits + passes - 1) / passes;
  Record* const result = passes % 2 == 0 ? spare : data;
  constexpr std::int64_t LargeBucket = std::int64_t(1) << 16;
  for (std::int64_t d = 0; d < radix; ++d)
  {
    const std::int64_t begin = bucketStart[static_cast<size_t>(d)];
    const std::int64_t size = bucketStart[static_cast<size_t>(d) + 1] - begin;
    if (size > LargeBucket)
    {
      const Record* sorted = RadixSort(spare + begin, data + begin, size, lowBits, key);
      if (sorted != result + begin)
      {
        std::copy(sorted, sorted + size, result + begin);
      }
    }
  }
  vtkSMPTools::For(0, radix, 16, [&](std::int64_t d0, std::int64_t d1) {
    for (std::int64_t d = d0; d < d1; ++d)
    {
      const std::int64_t begin = bucketStart[static_cast<size_t>(d)];
      const std::int64_t end = bucketStart[static_cast<size_t>(d) + 1];
      if (end - begin > LargeBucket)
      {
        continue;
      }
      Record* src = spare;
      Record* dst = data;
      for (int pass = 0; pass < passes; ++pass)
      {
        const int shift = pass * digitBits;
        const int bits = std::min(digitBits, lowBits - shift);
        detail::CountingPass(src, dst, begin, end, shift, bits, key);
        std::swap(src, dst);
      }
    }
  });
  return result;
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
