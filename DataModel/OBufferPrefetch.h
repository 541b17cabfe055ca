// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file   OBufferPrefetch.h
 * @brief  A cache prefetch that the compiler keeps.
 *
 * The gathers of the builder, the mesh sampler and the splat renderer read records at
 * scattered places; asking for them some iterations ahead lets the misses overlap. GCC 12
 * drops __builtin_prefetch from some of those loops (none was left in the mesh sampler's
 * triangle gather), so on x86 the instruction is written out. A prefetch never faults, and
 * the compiler emits no load for the operand.
 */
#ifndef OBufferPrefetch_h
#define OBufferPrefetch_h

namespace obuffer
{
/// Ask for the cache line of p, for reading.
inline void Prefetch(const void* p)
{
#if (defined(__GNUC__) || defined(__clang__)) && (defined(__x86_64__) || defined(__i386__))
  asm volatile("prefetcht0 %0" : : "m"(*static_cast<const char*>(p)));
#elif defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}
} // namespace obuffer

#endif
