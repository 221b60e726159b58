#pragma once
// Heap allocation counter for tests: counts every operator new and (outside sanitizer
// builds) every malloc/calloc/realloc made by the process while counting is on.
// Link the `myoface_test_alloc` library into a test to replace the global allocators.
//
//   myoface::test::AllocCounter counter;   // starts counting
//   ... hot path ...
//   EXPECT_EQ(counter.count(), 0u);
#include <cstddef>
#include <cstdint>

namespace myoface::test {

/// Total allocations seen since process start (only while some counter is active).
uint64_t AllocationsSoFar();
/// Bytes requested by those allocations.
uint64_t AllocatedBytesSoFar();
/// True when malloc itself is counted (false under ASan, whose allocator we must not replace).
bool CountsMalloc();
/// Turns counting on for the calling thread only (so gtest's or other threads' work
/// does not count). Nested scopes are fine.
void SetCountingThisThread(bool on);

/// RAII: counts allocations made on this thread during its lifetime.
class AllocCounter {
 public:
  AllocCounter() : start_(AllocationsSoFar()), start_bytes_(AllocatedBytesSoFar()) {
    SetCountingThisThread(true);
  }
  ~AllocCounter() { SetCountingThisThread(false); }
  AllocCounter(const AllocCounter&) = delete;
  AllocCounter& operator=(const AllocCounter&) = delete;
  /// Allocations since construction.
  uint64_t count() const { return AllocationsSoFar() - start_; }
  uint64_t bytes() const { return AllocatedBytesSoFar() - start_bytes_; }

 private:
  uint64_t start_;
  uint64_t start_bytes_;
};

}  // namespace myoface::test
