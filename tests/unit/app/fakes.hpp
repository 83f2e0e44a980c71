// Fake HAL objects for the application tests: a clock the test moves, a CAN bus with a
// fixed receive ring and a record of what was sent, and a camera that returns the frame
// the test staged. None allocates after construction.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <span>

#include "firmware/app/mission_host.hpp"
#include "firmware/can/protocol.hpp"
#include "hal/can_bus.hpp"
#include "hal/clock.hpp"
#include "hal/stereo_camera.hpp"

namespace parallax::app::testing {

class FakeClock final : public hal::Clock {
 public:
  [[nodiscard]] hal::TimeNs now_ns() const override { return now_; }
  bool sleep_until_ns(hal::TimeNs deadline_ns) override {
    if (deadline_ns > now_) now_ = deadline_ns;
    return true;
  }
  void set(hal::TimeNs t) { now_ = t; }
  void advance(hal::TimeNs dt) { now_ += dt; }

 private:
  hal::TimeNs now_ = 0;
};

class FakeCanBus final : public hal::CanBus {
 public:
  static constexpr std::size_t kRing = 64;

  hal::CanStatus send(const hal::CanFrame& frame) override {
    if (frame.id() == parallax::can::ids::kSecOcSync) {
      last_sync_ = frame;
      ++syncs_;
    } else {
      last_sent_ = frame;
    }
    ++sent_;
    ++counters_.tx_frames;
    return hal::CanStatus::kOk;
  }
  hal::CanStatus receive(hal::CanFrame& out, hal::TimeNs /*timeout_ns*/) override {
    if (head_ == tail_) return hal::CanStatus::kTimeout;
    out = ring_[tail_++ % kRing];
    ++counters_.rx_frames;
    return hal::CanStatus::kOk;
  }
  bool set_filters(std::span<const hal::CanFilter> /*filters*/) override { return true; }
  [[nodiscard]] hal::CanBusState state() const override { return hal::CanBusState::kErrorActive; }
  [[nodiscard]] const hal::CanCounters& counters() const override { return counters_; }
  bool recover() override { return true; }
  [[nodiscard]] const char* name() const override { return "fake"; }

  // Queues a frame for the firmware to receive (dropped when the ring is full).
  void inject(const hal::CanFrame& f) {
    if (head_ - tail_ < kRing) ring_[head_++ % kRing] = f;
  }
  [[nodiscard]] const hal::CanFrame& last_sent() const { return last_sent_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }  // every frame, syncs too
  // SECOC_SYNC frames are kept apart, so last_sent() stays the last other frame.
  [[nodiscard]] const hal::CanFrame& last_sync() const { return last_sync_; }
  [[nodiscard]] std::uint64_t syncs() const { return syncs_; }

 private:
  std::array<hal::CanFrame, kRing> ring_{};
  std::uint64_t head_ = 0;
  std::uint64_t tail_ = 0;
  hal::CanFrame last_sent_{};
  hal::CanFrame last_sync_{};
  std::uint64_t sent_ = 0;
  std::uint64_t syncs_ = 0;
  hal::CanCounters counters_{};
};

// Returns the staged pair once per stage() call; kNoFrame otherwise.
class FakeCamera final : public hal::StereoCamera {
 public:
  static constexpr std::uint16_t kW = 64;
  static constexpr std::uint16_t kH = 48;

  [[nodiscard]] hal::ImageGeometry geometry() const override { return {kW, kH}; }
  hal::CameraStatus capture(hal::StereoFrameBuffers buffers, hal::StereoFrameInfo& info,
                            hal::TimeNs /*timeout_ns*/) override {
    if (!staged_) return hal::CameraStatus::kNoFrame;
    staged_ = false;
    std::memcpy(buffers.left.data(), left_.data(), left_.size());
    std::memcpy(buffers.right.data(), right_.data(), right_.size());
    info.frame_counter = counter_;
    info.capture_time_ns = capture_ns_;
    info.geometry = geometry();
    return hal::CameraStatus::kOk;
  }

  // Stages frame `counter` captured at capture_ns; the images are left as they are unless
  // changed through left()/right().
  void stage(std::uint64_t counter, hal::TimeNs capture_ns) {
    counter_ = counter;
    capture_ns_ = capture_ns;
    staged_ = true;
  }
  std::array<std::uint8_t, std::size_t{kW} * kH>& left() { return left_; }
  std::array<std::uint8_t, std::size_t{kW} * kH>& right() { return right_; }

 private:
  std::array<std::uint8_t, std::size_t{kW} * kH> left_{};
  std::array<std::uint8_t, std::size_t{kW} * kH> right_{};
  std::uint64_t counter_ = 0;
  hal::TimeNs capture_ns_ = 0;
  bool staged_ = false;
};

class FakeHost final : public MissionHost {
 public:
  [[nodiscard]] std::uint32_t control_consecutive_misses() const override { return misses; }
  void request_stop() override { ++stop_requests; }
  std::uint32_t misses = 0;
  int stop_requests = 0;
};

}  // namespace parallax::app::testing
