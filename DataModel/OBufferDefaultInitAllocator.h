// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferDefaultInitAllocator.h
 * @brief  A std::allocator whose containers leave trivial elements uninitialized on resize,
 *         so that large per-sample arrays can be filled by the threads (vtkSMPTools::Fill)
 *         instead of being zeroed by one thread first.
 *
 * Why: on the VMs this project runs on a first touch of fresh memory costs 150-450 MB/s; a
 * serial std::vector::assign of the builder's 14 bytes per sample was a third of converting
 * 10 M points. Filling in parallel spreads those page faults over the threads.
 */
#ifndef OBufferDefaultInitAllocator_h
#define OBufferDefaultInitAllocator_h

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace obuffer
{
template <typename T>
struct DefaultInitAllocator : std::allocator<T>
{
  template <typename U>
  struct rebind
  {
    using other = DefaultInitAllocator<U>;
  };
  DefaultInitAllocator() = default;
  template <typename U>
  DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept
  {
  }
  /// Value-less construction default-initializes: nothing for trivial types.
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

/// A std::vector whose resize leaves trivial elements uninitialized.
template <typename T>
using DefaultInitVector = std::vector<T, DefaultInitAllocator<T>>;
} // namespace obuffer

#endif
