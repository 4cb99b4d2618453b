// A heap-allocation counter for the tests that prove a hot path allocates nothing: every operator new of
// the test binary is counted while counting is on. It replaces the global operator new, so include it
// in exactly one source file of a test binary.
#pragma once

#include <atomic>
#include <cstdlib>
#include <new>

namespace gait_test {

inline std::atomic<bool> g_count_allocations{false};
inline std::atomic<long> g_allocations{0};

/// Counts the allocations of f(); first proves the counter sees a deliberate one, or a zero would
/// prove nothing. Returns -1 if it did not.
template <typename F> long allocations_during(F&& f) {
  g_allocations = 0;
  g_count_allocations = true;
  ::operator delete(::operator new(sizeof(double)));  // a direct call, which the compiler may not elide
  g_count_allocations = false;
  if (g_allocations.load() != 1) return -1;
  g_allocations = 0;
  g_count_allocations = true;
  f();
  g_count_allocations = false;
  return g_allocations.load();
}

}  // namespace gait_test

// noinline: inlined into call sites, GCC would flag free() of a new'd pointer (-Wmismatched-new-delete).
__attribute__((noinline)) void* operator new(std::size_t size) {
  if (gait_test::g_count_allocations.load(std::memory_order_relaxed))
    gait_test::g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }
