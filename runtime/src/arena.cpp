#include "myoface/runtime/arena.h"

#include <cstring>

namespace myoface {

Arena::Arena(void* buffer, std::size_t capacity)
    : base_(static_cast<unsigned char*>(buffer)), capacity_(buffer ? capacity : 0) {}

void Arena::ZeroFill(void* p, std::size_t bytes) {
  if (bytes && p) std::memset(p, 0, bytes);  // p is null in a measuring arena
}

Status Arena::Allocate(std::size_t bytes, std::size_t align, void** out) {
  *out = nullptr;
  if (align == 0 || (align & (align - 1)) != 0 || align > 64) {
    return Status::Error(StatusCode::kInvalidArgument,
                         "arena: alignment %zu is not a power of two <= 64", align);
  }
  // Align the address, not just the offset: the caller's buffer may itself be unaligned.
  // A measuring arena aligns the address its imagined buffer would have.
  const std::uintptr_t base = measuring_ ? static_cast<std::uintptr_t>(address_offset_)
                                         : reinterpret_cast<std::uintptr_t>(base_);
  const std::uintptr_t at = (base + used_ + align - 1) & ~(static_cast<std::uintptr_t>(align) - 1);
  const std::size_t start = static_cast<std::size_t>(at - base);
  if ((base_ == nullptr && !measuring_) || start > capacity_ || bytes > capacity_ - start) {
    // Padding plus payload, measured from the current end, against what is left.
    const std::size_t need = (start - used_) + bytes;
    const std::size_t free_b = capacity_ - used_;
    return Status::Error(StatusCode::kOutOfMemory,
                         "arena: asked %zu bytes (align %zu), free %zu of %zu, missing %zu", bytes,
                         align, free_b, capacity_, need > free_b ? need - free_b : 0);
  }
  if (align > largest_align_) largest_align_ = align;
  *out = measuring_ ? nullptr : base_ + start;
  used_ = start + bytes;
  if (used_ > peak_) peak_ = used_;
  return Status::Ok();
}

}  // namespace myoface
