// The global operator new of the `myoface` executable, counting its calls (new_counter.h):
// one relaxed atomic increment per allocation. Its own file so no caller is inlined into it
// (GCC would then see malloc/free pairs across the replaced operators).
#include "new_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<uint64_t> g_new_calls{0};
}  // namespace

void* operator new(std::size_t n) {
  g_new_calls.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace myoface::cli {
uint64_t NewCallsSoFar() { return g_new_calls.load(std::memory_order_relaxed); }
}  // namespace myoface::cli
