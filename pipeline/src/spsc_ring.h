#pragma once
// SpscRing: a fixed-capacity single-producer / single-consumer queue of preallocated
// slots, connecting two stages of the pipelined frame loop. Slots are filled in place
// (BeginPush -> fill -> CommitPush) and read in place (Front -> use -> Pop), so nothing is
// copied twice and nothing is allocated after construction. One atomic index per side:
// the producer only writes tail_, the consumer only writes head_ (acquire/release pairs
// publish the slot contents).
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>

namespace myoface::pipeline {

/// Fixed-size SPSC ring of N slots of type T (T default-constructible).
template <typename T, std::size_t N>
class SpscRing {
  static_assert(N >= 2, "a ring needs at least two slots");

 public:
  /// Capacity in slots.
  static constexpr std::size_t kCapacity = N;

  /// Producer: the next free slot, or nullptr when the ring is full.
  T* BeginPush() {
    std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= N) return nullptr;
    return &slots_[tail % N];
  }
  /// Producer: publishes the slot returned by the last BeginPush().
  void CommitPush() {
    tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  /// Consumer: the oldest published slot, or nullptr when empty.
  T* Front() {
    std::size_t head = head_.load(std::memory_order_relaxed);
    if (tail_.load(std::memory_order_acquire) == head) return nullptr;
    return &slots_[head % N];
  }
  /// Consumer: the i-th oldest published slot (0 = Front()), or nullptr if fewer.
  T* Peek(std::size_t i) {
    std::size_t head = head_.load(std::memory_order_relaxed);
    if (tail_.load(std::memory_order_acquire) - head <= i) return nullptr;
    return &slots_[(head + i) % N];
  }
  /// Consumer: releases the slot returned by Front().
  void Pop() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  /// Slots currently published (either side; a snapshot).
  std::size_t size() const {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }

  /// Direct access to slot i (0..N-1), for sizing buffers before the stages start.
  T& slot(std::size_t i) { return slots_[i]; }

 private:
  std::array<T, N> slots_{};
  // On separate cache lines so the two sides do not false-share.
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

/// Wakes a stage that waits for the other side of a ring (a frame to arrive, a slot to
/// free): the side that makes progress rings it after CommitPush()/Pop(), the waiting
/// side sleeps on it. Polling instead (yield, then 50 us naps) cost ~1 ms of CPU per frame
/// on this VM while the emit stage waited ~3 ms for each frame's landmarks, and slowed the
/// capture thread on the other core: --threads 2 fell below --threads 1. Neither side
/// allocates; a wait also ends after `max_wait` as a safety net.
class Doorbell {
 public:
  /// Rings so far; read before checking the ring, pass to Wait().
  uint64_t Count() const { return count_.load(std::memory_order_acquire); }
  /// Progress was made on the ring: wake whoever waits.
  void Ring() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      count_.fetch_add(1, std::memory_order_release);
    }
    cv_.notify_all();
  }
  /// Sleeps until a Ring() after `seen` = Count() (returns at once if one happened).
  void Wait(uint64_t seen, std::chrono::microseconds max_wait = std::chrono::milliseconds(20)) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait_for(lock, max_wait, [&] { return count_.load(std::memory_order_acquire) != seen; });
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  std::atomic<uint64_t> count_{0};
};

}  // namespace myoface::pipeline
