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
 * Everything allocated here is released by free(), so a block may be handed to a VTK array
 * (AllocateBulkTuples) with VTK_DATA_ARRAY_FREE.
 */
#ifndef OBufferBulkAllocator_h
#define OBufferBulkAllocator_h

#include "vtkSMPTools.h"

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace obuffer
{
/// Blocks from this size on are aligned to and advised for huge pages.
constexpr std::size_t BulkBytes = std::size_t(4) << 20;
constexpr std::size_t HugePageBytes = std::size_t(2) << 20;

/// `bytes` of uninitialized memory, released with free(); throws std::bad_alloc.
inline void* AllocateBulk(std::size_t bytes)
{
  void* p = nullptr;
  if (bytes >= BulkBytes)
  {
    const std::size_t rounded = (bytes + HugePageBytes - 1) / HugePageBytes * HugePageBytes;
    if (rounded < bytes || posix_memalign(&p, HugePageBytes, rounded) != 0)
    {
      throw std::bad_alloc();
    }
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE); // advice only: failure leaves 4 KiB pages
#endif
    return p;
  }
  p = std::malloc(bytes > 0 ? bytes : 1);
  if (!p)
  {
    throw std::bad_alloc();
  }
  return p;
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
  void deallocate(T* p, std::size_t) noexcept { std::free(p); }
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

struct FreeDeleter
{
  void operator()(void* p) const noexcept { std::free(p); }
};
/// An uninitialized array of a trivial type.
template <typename T>
using BulkArray = std::unique_ptr<T[], FreeDeleter>;
template <typename T>
BulkArray<T> MakeBulkArray(std::size_t n)
{
  return BulkArray<T>(BulkAllocator<T>().allocate(n));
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
  array->SetVoidArray(AllocateBulk(values * size),
    static_cast<decltype(array->GetNumberOfValues())>(values), 0, Array::VTK_DATA_ARRAY_FREE);
}
} // namespace obuffer

#endif
