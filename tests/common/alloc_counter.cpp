// Replaces the global allocation functions to count calls (see alloc_counter.h).
#include "alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

// ASan and TSan bring their own malloc; replacing it under them crashes at start-up.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define MYOFACE_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define MYOFACE_COUNT_MALLOC 0
#endif
#endif
#ifndef MYOFACE_COUNT_MALLOC
#define MYOFACE_COUNT_MALLOC 1
#endif

namespace {
std::atomic<uint64_t> g_count{0};
std::atomic<uint64_t> g_bytes{0};
thread_local int t_counting = 0;

inline void Note(std::size_t n) {
  if (t_counting > 0) {
    g_count.fetch_add(1, std::memory_order_relaxed);
    g_bytes.fetch_add(n, std::memory_order_relaxed);
  }
}
}  // namespace

namespace myoface::test {
uint64_t AllocationsSoFar() { return g_count.load(); }
uint64_t AllocatedBytesSoFar() { return g_bytes.load(); }
bool CountsMalloc() { return MYOFACE_COUNT_MALLOC != 0; }
void SetCountingThisThread(bool on) { t_counting += on ? 1 : -1; }
}  // namespace myoface::test

#if MYOFACE_COUNT_MALLOC
// glibc exports its real allocator under these names, so interposing malloc here still
// reaches it. (Only glibc: the project targets Debian and Raspberry Pi OS.)
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  Note(n);
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  Note(a * b);
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  Note(n);
  return __libc_realloc(p, n);
}
}
// operator new goes through malloc above and is counted there; counting it here as well
// would count twice.
#else
void* operator new(std::size_t n) {
  Note(n);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
