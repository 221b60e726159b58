#pragma once
// Arena: one caller-provided byte buffer handed out by aligned bump allocation. Everything
// the runtime needs after start-up (the loaded rig, the deformer's scratch, the solver
// binding's feature rows) lives in one of these, so the footprint is one number and the
// per-frame path never reaches the heap. There is no free: the arena is reset as a whole.
#include <cstddef>
#include <cstdint>

#include "myoface/core/status.h"

namespace myoface {

/// Aligned bump allocator over a caller-owned buffer of fixed capacity.
class Arena {
 public:
  /// An empty arena (capacity 0): every allocation fails.
  Arena() = default;
  /// Uses `capacity` bytes at `buffer`; the buffer must outlive the arena and everything
  /// placed in it. The arena never writes outside [buffer, buffer + capacity).
  Arena(void* buffer, std::size_t capacity);

  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  /// Places `bytes` bytes aligned to `align` (a power of two, <= 64). On success `*out`
  /// points at them (not zeroed). On failure `*out` is null and the status
  /// (kOutOfMemory) says how many bytes were asked, free and missing; the arena is unchanged.
  Status Allocate(std::size_t bytes, std::size_t align, void** out);

  /// Typed form of Allocate: `count` elements of T, aligned for T, zero-filled.
  template <typename T>
  Status AllocateArray(std::size_t count, T** out) {
    *out = nullptr;
    if (count != 0 && sizeof(T) > SIZE_MAX / count) {
      return Status::Error(StatusCode::kOutOfMemory, "arena: %zu elements of %zu bytes overflow",
                           count, sizeof(T));
    }
    void* p = nullptr;
    MYOFACE_RETURN_IF_ERROR(Allocate(count * sizeof(T), alignof(T), &p));
    ZeroFill(p, count * sizeof(T));
    *out = static_cast<T*>(p);
    return Status::Ok();
  }

  /// Bytes handed out so far, including alignment padding.
  std::size_t used() const { return used_; }
  /// Total bytes of the buffer.
  std::size_t capacity() const { return capacity_; }
  /// Bytes still free (ignoring the padding the next allocation may need).
  std::size_t free_bytes() const { return capacity_ - used_; }
  /// The highest `used()` seen since construction (survives Reset()).
  std::size_t peak() const { return peak_; }
  /// Forgets every allocation; pointers handed out before become invalid.
  void Reset() { used_ = 0; }
  /// Drops the allocations made after `used()` returned `mark` (a failed multi-step
  /// init uses this to leave the arena as it found it). A mark above used() is ignored.
  void RewindTo(std::size_t mark) {
    if (mark <= used_) used_ = mark;
  }

  /// Bytes needed for `bytes` aligned to `align` after `offset` bytes are in use: lets
  /// sizing functions compute an arena size with the same rounding the arena applies.
  static std::size_t AlignUp(std::size_t offset, std::size_t align) {
    return (offset + align - 1) & ~(align - 1);
  }

 private:
  static void ZeroFill(void* p, std::size_t bytes);

  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t peak_ = 0;
};

}  // namespace myoface
