// A fixed-capacity lock-free single-producer single-consumer queue of fixed-size records:
// the control task (producer) hands telemetry to a low-priority drain thread (consumer)
// without ever blocking. A full queue drops the new record and counts it — telemetry is
// never worth a late wheel command. Capacity (a power of two) is in the type; no heap.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace parallax::telemetry {

template <class T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_trivially_copyable_v<T>, "records must be trivially copyable");

 public:
  // Producer thread only. False (and counted in dropped()) when the queue is full.
  bool try_push(const T& v) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) >= N) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (N - 1)] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer thread only. False when empty.
  bool try_pop(T& out) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (N - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  [[nodiscard]] std::uint64_t pushed() const { return head_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t popped() const { return tail_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  static constexpr std::size_t capacity() { return N; }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::uint64_t> head_{0};  // next slot to write (producer)
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // next slot to read (consumer)
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace parallax::telemetry
