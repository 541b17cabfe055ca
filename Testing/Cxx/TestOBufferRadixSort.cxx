// SPDX-License-Identifier: BSD-3-Clause
// OBufferRadixSort.h against std::stable_sort: every key width, crowded and spread keys,
// buckets large and small, and the same result on 1 and 2 threads.
#include "OBufferRadixSort.h"

#include "vtkSMPTools.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

namespace
{
struct Record
{
  std::uint64_t Key;
  std::uint32_t Order; // the input position: a stable sort keeps it increasing per key
};

std::vector<Record> Sorted(std::vector<Record> records, int keyBits)
{
  std::vector<Record> spare(records.size());
  const Record* result = obuffer::RadixSort(records.data(), spare.data(),
    static_cast<std::int64_t>(records.size()), keyBits, [](const Record& r) { return r.Key; });
  EXPECT_TRUE(result == records.data() || result == spare.data());
  return std::vector<Record>(result, result + records.size());
}

void ExpectStableSort(const std::vector<Record>& input, int keyBits)
{
  std::vector<Record> expected = input;
  std::stable_sort(expected.begin(), expected.end(),
    [](const Record& a, const Record& b) { return a.Key < b.Key; });
  const std::vector<Record> actual = Sorted(input, keyBits);
  ASSERT_EQ(actual.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i)
  {
    ASSERT_EQ(actual[i].Key, expected[i].Key) << "at " << i << ", key bits " << keyBits;
    ASSERT_EQ(actual[i].Order, expected[i].Order) << "at " << i << ", key bits " << keyBits;
  }
}

/// n records with keys below 2^keyBits; `crowd` > 0 keeps only that many distinct top parts
/// (keys crowded into a few buckets of the first pass), `duplicates` draws keys from a small
/// set so that stability is tested.
std::vector<Record> MakeRecords(
  std::int64_t n, int keyBits, std::uint64_t seed, int crowd = 0, bool duplicates = false)
{
  std::mt19937_64 random(seed);
  const std::uint64_t mask = keyBits >= 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << keyBits) - 1;
  std::vector<std::uint64_t> pool(64);
  for (std::uint64_t& k : pool)
  {
    k = random() & mask;
  }
  std::vector<Record> records(static_cast<size_t>(n));
  for (std::int64_t i = 0; i < n; ++i)
  {
    std::uint64_t key = duplicates ? pool[random() % pool.size()] : random() & mask;
    if (crowd > 0 && keyBits > 12)
    {
      const int low = keyBits - 12;
      const std::uint64_t lowMask = (std::uint64_t(1) << low) - 1;
      key = (static_cast<std::uint64_t>(random() % crowd) << low) | (key & lowMask);
    }
    records[static_cast<size_t>(i)] = Record{ key, static_cast<std::uint32_t>(i) };
  }
  return records;
}
} // namespace

TEST(OBufferRadixSort, MatchesStableSortForEveryKeyWidth)
{
  for (int keyBits : { 1, 2, 7, 8, 11, 12, 13, 19, 20, 21, 27, 28, 36, 45, 52, 63, 64 })
  {
    for (std::int64_t n : { 0, 1, 2, 3, 1000, 40000, 300000 })
    {
      ExpectStableSort(MakeRecords(n, keyBits, 17 * keyBits + n), keyBits);
    }
  }
}

TEST(OBufferRadixSort, KeepsTheOrderOfEqualKeys)
{
  for (int keyBits : { 5, 12, 27, 64 })
  {
    ExpectStableSort(MakeRecords(250000, keyBits, 3, 0, true), keyBits);
  }
}

TEST(OBufferRadixSort, KeysCrowdedIntoFewBucketsOfTheFirstPass)
{
  // One or three top digits: buckets far larger than the cache, sorted by their own
  // parallel passes (and copied back when those end in the other buffer).
  for (int keyBits : { 13, 20, 27, 29, 40 })
  {
    for (int crowd : { 1, 3 })
    {
      ExpectStableSort(MakeRecords(400000, keyBits, 5 + crowd, crowd), keyBits);
    }
  }
}

TEST(OBufferRadixSort, SameResultOnOneAndTwoThreads)
{
  const std::vector<Record> input = MakeRecords(500000, 27, 11, 0, false);
  vtkSMPTools::Initialize(1);
  const std::vector<Record> one = Sorted(input, 27);
  vtkSMPTools::Initialize(2);
  const std::vector<Record> two = Sorted(input, 27);
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i)
  {
    ASSERT_EQ(one[i].Order, two[i].Order) << "at " << i;
  }
}
