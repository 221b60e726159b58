#pragma once
// Span<T>: a pointer and a count, for the fixed arrays the runtime passes around (a
// pipeline's sinks, a frame's landmarks) without <vector> and without C++20's std::span.
// Non-owning, trivially copyable; indexing is unchecked on the frame path, at() checks.
#include <cstddef>

namespace myoface {

template <typename T>
class Span {
 public:
  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size)
      : data_(size ? data : nullptr), size_(data ? size : 0) {}
  template <std::size_t N>
  constexpr Span(T (&array)[N]) : data_(array), size_(N) {}  // NOLINT: implicit, as std::span
  /// A Span<const T> from a Span<T>.
  template <typename U>
  constexpr Span(const Span<U>& other) : data_(other.data()), size_(other.size()) {}

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  /// Element i, or null when i is out of range.
  constexpr T* at(std::size_t i) const { return i < size_ ? data_ + i : nullptr; }
  /// Elements [offset, offset + count), clamped to the span.
  constexpr Span subspan(std::size_t offset, std::size_t count) const {
    if (offset > size_) offset = size_;
    if (count > size_ - offset) count = size_ - offset;
    return Span(data_ + offset, count);
  }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace myoface
