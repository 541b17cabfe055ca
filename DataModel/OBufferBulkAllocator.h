// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferBulkAllocator.h
 * @brief  Memory for the large per-sample arrays: blocks of 4 MiB and more are asked for
 *         transparent huge pages, and containers leave trivial elements uninitialized on
 *         resize so that the threads fill them (AssignInParallel) instead of one thread.
 *
 * Why: the first touch of fresh memory is what large conversions spend most on here. On the
 * VMs this project runs on a 4 KiB page fault costs about 15 us (a first touch of 150-450
 * MB/s), and glibc gives blocks above its mmap threshold fresh pages on every allocation, so a
 * filter run again in ParaView pays it again. With 2 MiB pages (Linux's `madvise` mode of
 * transparent huge pages, the default of Debian's kernels) the same 64 MiB is touched in a
 * tenth of the time. Elsewhere, or where the kernel says no, the advice is a no-op.
 *
 * Warm memory is cheaper still: the blocks of 64 KiB and more this library's containers free
 * are kept (BulkBlockCache, bounded) and handed to the next conversion, whose first touch then
 * costs nothing. glibc does not do that for us: blocks above its mmap threshold are unmapped on
 * free, and a thread's arena is unmapped when it empties.
 *
 * Everything allocated here may be released by free() too. A block handed to a VTK array
 * (AllocateBulkTuples) goes back to the cache when the array frees it (ReleaseLentBulk, its
 * free function): the output arrays of one run are the blocks of the next, instead of taking
 * kept blocks out of circulation and leaving later requests fresh pages.
 */
#ifndef OBufferBulkAllocator_h
#define OBufferBulkAllocator_h

#include "vtkSMPTools.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <unordered_map>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#include <unistd.h>
#endif

namespace obuffer
{
/// Blocks from this size on are aligned to and advised for huge pages.
constexpr std::size_t BulkBytes = std::size_t(4) << 20;
constexpr std::size_t HugePageBytes = std::size_t(2) << 20;

/// Blocks from this size on are kept for reuse when freed (BulkBlockCache).
constexpr std::size_t CachedBytes = std::size_t(64) << 10;

/// The size a kept block really has: whole huge pages from BulkBytes on, whole 4 KiB pages
/// below.
inline std::size_t BulkBlockBytes(std::size_t bytes)
{
  const std::size_t unit = bytes >= BulkBytes ? HugePageBytes : std::size_t(4096);
  return (bytes + unit - 1) / unit * unit;
}

/**
 * Blocks of CachedBytes and more freed by ReleaseBulk, kept for reuse, process-wide and
 * thread-safe. A request takes the smallest kept block of its class (huge-page or not) that
 * holds it and is at most twice its size; at most Capacity() bytes are kept (1/16 of the
 * physical memory, at most 2 GiB), beyond which blocks are freed. Never destroyed, so that
 * containers released at exit still find it.
 *
 * A block handed out for a smaller request is remembered with its own size and kept under it
 * again (Keep): its owner frees it by the size it asked for, and a block kept under that
 * smaller size would be out of reach of the requests of its real size, which then took fresh
 * memory on every run (a 14 MiB block per M1 conversion, and 117 MiB in the second run).
 */
class BulkBlockCache
{
public:
  static BulkBlockCache& Instance()
  {
    static BulkBlockCache* cache = new BulkBlockCache;
    return *cache;
  }

  /// A kept block of at least `bytes` (a BulkBlockBytes size), or nullptr; `huge`: the
  /// request is one for huge pages (BulkBytes or more before rounding). Each class takes its
  /// own blocks only: a huge-page request needs the alignment, and a smaller request given a
  /// huge-page block (an output array in one of the mesh cutter's 4 MiB buffers, each touched
  /// only in part) wrote past what its last owners had touched and faulted in fresh pages.
  void* Take(std::size_t bytes, bool huge)
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    for (auto it = this->Blocks.lower_bound(bytes);
         it != this->Blocks.end() && it->first / 2 <= bytes; ++it)
    {
      if (it->second.Huge == huge)
      {
        void* p = it->second.Address;
        if (it->first != bytes)
        {
          this->Larger[p] = it->first; // first: if this throws, the block is still kept
        }
        else
        {
          this->Larger.erase(p);
        }
        this->Kept -= it->first;
        this->Blocks.erase(it);
        return p;
      }
    }
    return nullptr;
  }

  /// Keep block p, which its owner frees as `bytes` (a BulkBlockBytes size), if there is
  /// room; false if not (the caller frees it). It is kept under its own size, larger than
  /// `bytes` when Take handed it out for a smaller request. `huge`: it came from a huge-page
  /// request.
  bool Keep(void* p, std::size_t bytes, bool huge)
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    const auto larger = this->Larger.find(p);
    if (larger != this->Larger.end())
    {
      bytes = larger->second;
      this->Larger.erase(larger);
    }
    if (this->Kept + bytes > this->Capacity())
    {
      return false;
    }
    this->Blocks.emplace(bytes, Block{ p, huge });
    this->Kept += bytes;
    return true;
  }

  /// A block fresh from the system at p: no size remembered for an earlier block there (one
  /// released by free() instead of ReleaseBulk) applies to it.
  void Fresh(void* p)
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    this->Larger.erase(p);
  }

  /// Remember the size of a block lent to an owner that frees it by its address alone.
  void Lend(void* p, std::size_t bytes)
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    this->Lent[p] = bytes;
  }

  /// The size a lent block was allocated with (and forget it), or 0 if it was not lent.
  std::size_t Returned(void* p)
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    const auto it = this->Lent.find(p);
    if (it == this->Lent.end())
    {
      return 0;
    }
    const std::size_t bytes = it->second;
    this->Lent.erase(it);
    return bytes;
  }

  std::size_t KeptBytes()
  {
    const std::lock_guard<std::mutex> lock(this->Mutex);
    return this->Kept;
  }

  std::size_t Capacity() const { return this->Limit; }

private:
  BulkBlockCache()
  {
    std::size_t physical = std::size_t(1) << 34; // 16 GiB where the system does not say
#if defined(__linux__)
    const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    if (pages > 0 && page > 0)
    {
      physical = static_cast<std::size_t>(pages) * static_cast<std::size_t>(page);
    }
#endif
    this->Limit = std::min(physical / 16, std::size_t(2) << 30);
  }

  std::mutex Mutex;
  struct Block
  {
    void* Address;
    bool Huge; ///< from a huge-page request (aligned to and advised for huge pages)
  };
  std::multimap<std::size_t, Block> Blocks; // by size
  std::unordered_map<void*, std::size_t> Lent;
  std::unordered_map<void*, std::size_t> Larger; // handed out for a smaller request
  std::size_t Kept = 0;
  std::size_t Limit = 0;
};

/// `bytes` of uninitialized memory, released with ReleaseBulk (or free()); throws
/// std::bad_alloc.
inline void* AllocateBulk(std::size_t bytes)
{
  void* p = nullptr;
  const std::size_t rounded = BulkBlockBytes(bytes);
  if (rounded < bytes)
  {
    throw std::bad_alloc();
  }
  if (bytes >= CachedBytes &&
    (p = BulkBlockCache::Instance().Take(rounded, bytes >= BulkBytes)) != nullptr)
  {
    return p;
  }
  if (bytes >= BulkBytes)
  {
    if (posix_memalign(&p, HugePageBytes, rounded) != 0)
    {
      throw std::bad_alloc();
    }
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE); // advice only: failure leaves 4 KiB pages
#endif
    BulkBlockCache::Instance().Fresh(p);
    return p;
  }
  p = std::malloc(bytes >= CachedBytes ? rounded : (bytes > 0 ? bytes : 1));
  if (!p)
  {
    throw std::bad_alloc();
  }
  if (bytes >= CachedBytes)
  {
    BulkBlockCache::Instance().Fresh(p);
  }
  return p;
}

/**
 * Back every page of a huge-page block about to be kept, so that whoever takes it next
 * touches no fresh page. Its last owner may have touched only a part (a reserve()d buffer: the
 * mesh sampler's incidence chunks fill about 1.7 MB of their 6), and a later request of
 * another size that takes it then faulted in the rest: a few huge pages a conversion, each
 * zeroed by the kernel, and slow to get after other code gave a lot of memory back (M1 at
 * 512^3 took 0.49-0.50 s between the peers of its benchmark and 0.57-0.59 s right after
 * vtkQuadricClustering freed its 12 GB, against 0.46 s alone; with every kept block backed,
 * 0.48 and 0.51 s).
 * Pages already there cost a walk of the block's page tables; the pages of a block that was
 * used whole are all there. A no-op where the kernel (before Linux 5.14) does not know the
 * advice.
 */
inline void PopulateBulkBlock(void* p, std::size_t bytes) noexcept
{
#if defined(__linux__) && defined(MADV_POPULATE_WRITE)
  madvise(p, bytes, MADV_POPULATE_WRITE);
#else
  (void)p;
  (void)bytes;
#endif
}

/// Release a block of `bytes` from AllocateBulk: from CachedBytes on, it is kept for reuse if
/// there is room (a huge-page block with all its pages, PopulateBulkBlock).
inline void ReleaseBulk(void* p, std::size_t bytes) noexcept
{
  if (p && bytes >= CachedBytes)
  {
    const bool huge = bytes >= BulkBytes;
    if (BulkBlockCache::Instance().Keep(p, BulkBlockBytes(bytes), huge))
    {
      if (huge)
      {
        PopulateBulkBlock(p, BulkBlockBytes(bytes));
      }
      return;
    }
  }
  std::free(p);
}

/// The free function of VTK arrays given bulk memory: a lent block goes back to the cache.
inline void ReleaseLentBulk(void* p)
{
  const std::size_t bytes = p ? BulkBlockCache::Instance().Returned(p) : 0;
  if (bytes > 0)
  {
    ReleaseBulk(p, bytes);
    return;
  }
  std::free(p);
}

/// A std::allocator over AllocateBulk whose value-less construction default-initializes
/// (nothing, for trivial types).
template <typename T>
struct BulkAllocator : std::allocator<T>
{
  template <typename U>
  struct rebind
  {
    using other = BulkAllocator<U>;
  };
  BulkAllocator() = default;
  template <typename U>
  BulkAllocator(const BulkAllocator<U>&) noexcept
  {
  }
  T* allocate(std::size_t n)
  {
    if (n > static_cast<std::size_t>(-1) / sizeof(T))
    {
      throw std::bad_alloc();
    }
    return static_cast<T*>(AllocateBulk(n * sizeof(T)));
  }
  void deallocate(T* p, std::size_t n) noexcept { ReleaseBulk(p, n * sizeof(T)); }
  template <typename U>
  void construct(U* p) noexcept(noexcept(::new (static_cast<void*>(p)) U))
  {
    ::new (static_cast<void*>(p)) U;
  }
  template <typename U, typename... Args>
  void construct(U* p, Args&&... args)
  {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};
template <typename T, typename U>
bool operator==(const BulkAllocator<T>&, const BulkAllocator<U>&) noexcept
{
  return true;
}
template <typename T, typename U>
bool operator!=(const BulkAllocator<T>&, const BulkAllocator<U>&) noexcept
{
  return false;
}

/// A std::vector whose resize leaves trivial elements uninitialized.
template <typename T>
using BulkVector = std::vector<T, BulkAllocator<T>>;

/// v = n copies of value, written by the threads (std::vector::assign writes them on one).
template <typename T>
void AssignInParallel(BulkVector<T>& v, std::size_t n, const T& value)
{
  v.clear();
  v.resize(n);
  vtkSMPTools::Fill(v.begin(), v.end(), value);
}

/// Releases a block of `Bytes` (ReleaseBulk).
struct BulkDeleter
{
  std::size_t Bytes = 0;
  void operator()(void* p) const noexcept { ReleaseBulk(p, this->Bytes); }
};
/// An uninitialized array of a trivial type.
template <typename T>
using BulkArray = std::unique_ptr<T[], BulkDeleter>;
template <typename T>
BulkArray<T> MakeBulkArray(std::size_t n)
{
  return BulkArray<T>(BulkAllocator<T>().allocate(n), BulkDeleter{ n * sizeof(T) });
}

/// Give a VTK array (its components set) `tuples` uninitialized tuples of bulk memory, which
/// it then owns; arrays of another layout than array-of-structs (vtkAOSDataArrayTemplate:
/// every typed array) get SetNumberOfTuples.
template <typename Array>
void AllocateBulkTuples(Array* array, long long tuples)
{
  if (array->GetArrayType() != Array::AoSDataArrayTemplate || array->GetDataTypeSize() <= 0)
  {
    array->SetNumberOfTuples(tuples);
    return;
  }
  const std::size_t values =
    static_cast<std::size_t>(tuples) * static_cast<std::size_t>(array->GetNumberOfComponents());
  const std::size_t size = static_cast<std::size_t>(array->GetDataTypeSize());
  if (values > static_cast<std::size_t>(-1) / size)
  {
    throw std::bad_alloc();
  }
  const std::size_t bytes = values * size;
  void* p = AllocateBulk(bytes);
  if (bytes >= CachedBytes)
  {
    BulkBlockCache::Instance().Lend(p, bytes);
  }
  array->SetVoidArray(p, static_cast<decltype(array->GetNumberOfValues())>(values), 0,
    Array::VTK_DATA_ARRAY_USER_DEFINED);
  array->SetArrayFreeFunction(&ReleaseLentBulk);
}
} // namespace obuffer

#endif
