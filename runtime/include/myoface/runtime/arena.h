#pragma once
// Arena: one caller-provided byte buffer handed out by aligned bump allocation. Everything
// the runtime needs after start-up (the loaded rig, the deformer's scratch, the solver
// binding's feature rows) lives in one of these, so the footprint is one number and the
// per-frame path never reaches the heap. There is no free: the arena is reset as a whole.
//
// Sizes are measured, not computed by a formula kept in step with each Init (the idea of
// TensorFlow Lite Micro's RecordingMicroAllocator): a measuring arena has no buffer, lets
// every allocation succeed and only records where the bump pointer went. A component's
// Init stops after its allocations when given one (measuring()), so running the real Init
// against it gives the exact high-water mark, alignment padding included.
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

  /// The largest alignment Allocate accepts.
  static constexpr std::size_t kMaxAlign = 64;

  /// A measuring arena: no buffer and no capacity limit; every allocation succeeds and
  /// hands out null (nothing may be written through it), and used()/peak() advance exactly
  /// as in a real arena whose buffer starts `address_offset` bytes past a kMaxAlign
  /// boundary (taken modulo kMaxAlign).
  static Arena Measuring(std::size_t address_offset = 0) {
    return Arena(address_offset & (kMaxAlign - 1));
  }

  /// The bytes `init(Arena*)` takes from an arena at worst, over every address the free
  /// space may start at: runs it against a measuring arena at each offset below the
  /// largest alignment it asks for (the layout repeats past that) and returns the highest
  /// peak. `init` runs a component's real Init, so the figure cannot drift from it. Such
  /// figures add up: components placed one after the other in one arena each take at most
  /// their own worst case from wherever the previous one ended.
  template <typename InitFn>
  static std::size_t MeasureWorstCase(InitFn&& init) {
    std::size_t worst = 0, align = 1;
    for (std::size_t offset = 0; offset < align; ++offset) {
      Arena a = Measuring(offset);
      // A failing Init (e.g. a capacity check) still reports what it asked until then;
      // the real Init fails the same way with its own message.
      (void)init(&a);
      if (a.peak() > worst) worst = a.peak();
      if (a.largest_align() > align) align = a.largest_align();
    }
    return worst;
  }

  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  /// Places `bytes` bytes aligned to `align` (a power of two, <= kMaxAlign). On success
  /// `*out` points at them (not zeroed; null in a measuring arena). On failure `*out` is
  /// null and the status (kOutOfMemory) says how many bytes were asked, free and missing;
  /// the arena is unchanged.
  Status Allocate(std::size_t bytes, std::size_t align, void** out);

  /// Typed form of Allocate: `count` elements of T, aligned for T, zero-filled (null and
  /// untouched in a measuring arena).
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
  /// The largest alignment asked for since construction (1 before any allocation).
  std::size_t largest_align() const { return largest_align_; }
  /// True for an arena made by Measuring(): an Init given one returns right after its
  /// allocations, before it fills anything.
  bool measuring() const { return measuring_; }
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
  // The measuring arena (returned as a prvalue, so Arena needs no copy or move).
  explicit Arena(std::size_t address_offset)
      : capacity_(SIZE_MAX), address_offset_(address_offset), measuring_(true) {}
  static void ZeroFill(void* p, std::size_t bytes);

  unsigned char* base_ = nullptr;
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  std::size_t peak_ = 0;
  std::size_t largest_align_ = 1;
  std::size_t address_offset_ = 0;  // measuring: where the imagined buffer starts
  bool measuring_ = false;
};

}  // namespace myoface
