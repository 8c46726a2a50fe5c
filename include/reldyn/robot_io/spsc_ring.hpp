/// @file
/// A lock-free ring buffer for one producer thread and one consumer thread, of fixed capacity
/// (a power of two), for trivially copyable records. The real-time loop pushes; a writer thread
/// pops. Pushing never blocks and never allocates: when the ring is full the record is dropped
/// and counted, so a slow disk costs log rows, never a control cycle.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "reldyn/core/error.hpp"

namespace reldyn::robot {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing records are copied as plain bytes");

 public:
  explicit SpscRing(std::size_t capacity) : slots_(capacity), mask_(capacity - 1) {
    if (capacity < 2 || (capacity & mask_) != 0)
      throw Error("ring buffer capacity must be a power of two of at least 2 (got " + std::to_string(capacity) + ")");
  }

  /// Producer only. False (and counted) when full.
  bool try_push(const T& record) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == slots_.size()) {
      overflows_.store(overflows_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & mask_] = record;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer only. False when empty.
  bool try_pop(T& record) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    record = slots_[tail & mask_];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  std::size_t capacity() const { return slots_.size(); }
  /// Records dropped because the ring was full (any thread may read it).
  std::uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }

 private:
  std::vector<T> slots_;
  std::size_t mask_;
  /// Indices only grow (wrapping at 2^64 is harmless with a power-of-two capacity); each on its
  /// own cache line, so producer and consumer do not invalidate each other's line on every record.
  alignas(64) std::atomic<std::size_t> head_{0};  ///< next slot to write (producer)
  alignas(64) std::atomic<std::size_t> tail_{0};  ///< next slot to read (consumer)
  alignas(64) std::atomic<std::uint64_t> overflows_{0};
};

}  // namespace reldyn::robot
