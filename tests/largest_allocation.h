// The largest single allocation since it was last set to 0, bytes, for the
// tests that check a reader of crafted bytes allocates nothing the bytes do
// not hold. Replaces the global operator new: include it in one file of a
// test binary only.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdlib>
#include <new>

namespace hairsim::test {
inline std::atomic<size_t> largest_allocation{0};
}  // namespace hairsim::test

// GCC's -Wmismatched-new-delete takes the free() of this operator delete,
// inlined into a caller, for a mismatch with the operator new it replaces.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif
void* operator new(size_t n) {
  std::atomic<size_t>& largest = hairsim::test::largest_allocation;
  size_t seen = largest.load(std::memory_order_relaxed);
  while (n > seen && !largest.compare_exchange_weak(seen, n)) {
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, size_t) noexcept {
  std::free(p);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
