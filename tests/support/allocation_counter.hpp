// Counts heap allocations while a test has counting switched on, to prove "no allocation on this
// path". Two kinds are counted:
//   - allocations through the global operator new (std containers, strings, ...), by replacement
//     allocation functions that the test executable installs by expanding
//     CODEX_DEFINE_COUNTING_OPERATOR_NEW() once at namespace scope;
//   - Eigen's own heap allocations (Eigen calls std::malloc directly, not operator new), through
//     Eigen's EIGEN_RUNTIME_NO_MALLOC hook, which this header turns into a check that works in
//     Release builds too (Eigen's default check is an assert, compiled out under NDEBUG). Eigen's
//     first allocation ends the measured call, so the count is then "at least one".
// Include this header before anything that includes Eigen.
//
//   const long allocations = codex::testing::count_allocations([&] { solver.solve(W); });
//   EXPECT_EQ(allocations, 0);
#pragma once

#ifdef EIGEN_WORLD_VERSION
#error "include allocation_counter.hpp before any Eigen header"
#endif

#include <atomic>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <new>

namespace codex::testing {

inline std::atomic<bool>& allocation_counting_enabled() {
  static std::atomic<bool> enabled{false};
  return enabled;
}
inline std::atomic<long>& allocation_count() {
  static std::atomic<long> count{0};
  return count;
}

inline void* counted_allocate(std::size_t size) {
  if (allocation_counting_enabled().load(std::memory_order_relaxed))
    allocation_count().fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}

// Thrown out of Eigen's allocation check when Eigen is about to allocate while counting.
struct EigenHeapAllocation {};

// The replacement operator delete frees through this out-of-line call: inlined, GCC would see
// std::free applied to what operator new returned and warn (-Wmismatched-new-delete), although the
// replacement operator new allocates with std::malloc.
[[gnu::noinline]] inline void counted_free(void* p) noexcept { std::free(p); }

// Eigen reports an allocation while malloc is "not allowed" through eigen_assert: that one is
// counted and ends the measured call (count_allocations catches it); any other failed Eigen
// assertion aborts, as it would in a Debug build.
[[noreturn]] inline void eigen_assertion_failed(const char* condition) {
  if (std::strstr(condition, "heap allocation is forbidden") != nullptr) {
    allocation_count().fetch_add(1, std::memory_order_relaxed);
    throw EigenHeapAllocation{};
  }
  std::fprintf(stderr, "Eigen assertion failed: %s\n", condition);
  std::abort();
}

}  // namespace codex::testing

#define EIGEN_RUNTIME_NO_MALLOC
#define eigen_assert(x) ((x) ? (void)0 : codex::testing::eigen_assertion_failed(#x))
#include <Eigen/Core>

namespace codex::testing {

// Heap allocations made by f() on this thread (operator new on any thread).
template <typename F>
long count_allocations(F&& f) {
  allocation_count().store(0);
  allocation_counting_enabled().store(true);
  Eigen::internal::set_is_malloc_allowed(false);
  try {
    f();
  } catch (const EigenHeapAllocation&) {
    // counted; the rest of f() is not run
  }
  Eigen::internal::set_is_malloc_allowed(true);
  allocation_counting_enabled().store(false);
  return allocation_count().load();
}

}  // namespace codex::testing

// Replacement allocation functions ([replacement.functions]); expand in exactly one translation unit.
#define CODEX_DEFINE_COUNTING_OPERATOR_NEW()                                                      \
  void* operator new(std::size_t size) { return codex::testing::counted_allocate(size); }      \
  void* operator new[](std::size_t size) { return codex::testing::counted_allocate(size); }    \
  void operator delete(void* p) noexcept { codex::testing::counted_free(p); }                  \
  void operator delete[](void* p) noexcept { codex::testing::counted_free(p); }                \
  void operator delete(void* p, std::size_t) noexcept { codex::testing::counted_free(p); }     \
  void operator delete[](void* p, std::size_t) noexcept { codex::testing::counted_free(p); }
