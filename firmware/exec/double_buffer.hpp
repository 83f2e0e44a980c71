// Hands the newest value of a trivially copyable T from one writer thread to one reader
// thread (perception's (v, omega) decision to the control task) without locks and without
// waiting: both sides finish in a fixed number of steps whatever the other side does, and
// the reader never sees a half-written value.
//
// Named for its role (the classic control "double buffer"); internally it uses three slots
// (a triple buffer): the writer owns one, the reader owns one, and the third is swapped
// atomically with a "fresh" bit. Two slots cannot be wait-free for the writer when the
// reader is slow; three can. Exactly one writer thread and one reader thread.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace parallax::exec {

template <class T>
class DoubleBuffer {
  static_assert(std::is_trivially_copyable_v<T>, "DoubleBuffer needs a trivially copyable T");

 public:
  DoubleBuffer() = default;
  DoubleBuffer(const DoubleBuffer&) = delete;
  DoubleBuffer& operator=(const DoubleBuffer&) = delete;

  // Writer thread only. Publishes v; the previous unread value, if any, is overwritten.
  void write(const T& v) {
    slots_[back_] = v;
    const std::uint8_t old =
        middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = static_cast<std::uint8_t>(old & kIndexMask);
    writes_.fetch_add(1, std::memory_order_release);
  }

  // Reader thread only. Copies the newest published value into out; false (out untouched)
  // until the first write().
  bool read(T& out) const {
    take_fresh();
    if (!has_value_) return false;
    out = slots_[front_];
    return true;
  }

  // Reader thread only. Like read(), but true only when a value was written since the
  // previous read()/read_if_new() (out untouched otherwise).
  bool read_if_new(T& out) const {
    if (!take_fresh()) return false;
    out = slots_[front_];
    return true;
  }

  // Any thread. Number of write() calls so far.
  [[nodiscard]] std::uint64_t writes() const { return writes_.load(std::memory_order_acquire); }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;

  // Swaps the reader's slot with the middle one when the middle holds a newer value.
  bool take_fresh() const {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t old = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = static_cast<std::uint8_t>(old & kIndexMask);
    has_value_ = true;
    return true;
  }

  // mutable: read() is logically const (it does not change the published value) but the
  // reader swaps which slot it owns.
  std::array<T, 3> slots_{};
  mutable std::atomic<std::uint8_t> middle_{2};
  std::uint8_t back_ = 0;           // writer-owned
  mutable std::uint8_t front_ = 1;  // reader-owned
  mutable bool has_value_ = false;  // reader-owned
  std::atomic<std::uint64_t> writes_{0};
};

}  // namespace parallax::exec
