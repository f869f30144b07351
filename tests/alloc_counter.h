#pragma once

/// @file
/// Heap-allocation counting for the tests that check a real-time path allocates nothing: every
/// operator new (Reflex, std::vector, std::string) and every allocation through Bullet's
/// btAlignedAlloc (its pair cache, pools and arrays) while counting is on. A test binary puts
/// REFLEX_COUNTING_OPERATOR_NEW() at global scope once (replacement operators cannot be inline)
/// and calls InstallBulletCounter() before building any Bullet object.

#include <atomic>
#include <cstdlib>
#include <new>

#include <LinearMath/btAlignedAllocator.h>

namespace reflex::test {

inline std::atomic<bool> g_counting{false};
inline std::atomic<int> g_new_calls{0};
inline std::atomic<int> g_bullet_calls{0};

inline void* CountingBulletAlloc(std::size_t size) {
  if (g_counting.load()) g_bullet_calls.fetch_add(1);
  return std::malloc(size);
}
inline void CountingBulletFree(void* p) { std::free(p); }

inline void InstallBulletCounter() {
  btAlignedAllocSetCustom(CountingBulletAlloc, CountingBulletFree);
}

/// Zeroes both counters and starts counting.
inline void StartCounting() {
  g_new_calls = 0;
  g_bullet_calls = 0;
  g_counting = true;
}
inline void StopCounting() { g_counting = false; }

/// One operator new and one btAlignedAlloc under counting must count one each (otherwise the
/// zeros a test expects would prove nothing). Leaves the counters at zero.
inline bool CountersAreLive() {
  StartCounting();
  int* volatile probe = new int(1);  // volatile: the allocation cannot be elided
  delete probe;
  btAlignedFree(btAlignedAlloc(64, 16));
  StopCounting();
  const bool live = g_new_calls.load() == 1 && g_bullet_calls.load() == 1;
  g_new_calls = 0;
  g_bullet_calls = 0;
  return live;
}

}  // namespace reflex::test

#define REFLEX_COUNTING_OPERATOR_NEW()                                           \
  void* operator new(std::size_t size) {                                         \
    if (reflex::test::g_counting.load()) reflex::test::g_new_calls.fetch_add(1); \
    if (void* p = std::malloc(size == 0 ? 1 : size)) return p;                   \
    throw std::bad_alloc();                                                      \
  }                                                                              \
  void operator delete(void* p) noexcept { std::free(p); }                       \
  void operator delete(void* p, std::size_t) noexcept { std::free(p); }
