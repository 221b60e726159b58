#pragma once
// DatagramBatch: the fixed storage an encoder writes one frame's datagrams into.
// Preallocated by the owner (it is about 16 KiB, so keep it in the sink object, not on
// a small stack); encoding only fills it, never allocates.
#include <cstddef>
#include <cstdint>

namespace myoface::sinks {

/// Largest datagram the OSC encoders produce: under the 1 500-byte Ethernet MTU minus
/// IPv6 (40) and UDP (8) headers with margin, so no IP fragmentation on a normal LAN.
constexpr std::size_t kSafeDatagramBytes = 1400;
/// Capacity of one slot. The OpenSeeFace packet is 1 785 bytes by definition of that
/// protocol and is sent whole (fragmented by IP when the link MTU is smaller).
constexpr std::size_t kDatagramSlotBytes = 2048;
/// Datagrams one frame may produce (main bundle + landmark chunks + name chunks).
constexpr int kMaxDatagramsPerFrame = 8;

/// One frame's worth of encoded datagrams.
struct DatagramBatch {
  int count = 0;                                 ///< Datagrams in use.
  std::size_t size[kMaxDatagramsPerFrame] = {};  ///< Bytes of each.
  alignas(8) uint8_t data[kMaxDatagramsPerFrame][kDatagramSlotBytes];
  /// Non-finite values found in the input and replaced (by 0) on this frame.
  int nonfinite_replaced = 0;

  /// Empties the batch (keeps the storage).
  void Clear() {
    count = 0;
    nonfinite_replaced = 0;
  }
};

}  // namespace myoface::sinks
