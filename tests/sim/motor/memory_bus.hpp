// An in-memory CAN bus for tests: endpoints of one hub hear every frame the others send,
// in order, synchronously. Deterministic by construction, so a test can prove that the
// motor controllers are (the UDP bus adds the kernel's delivery to the picture).
#pragma once

#include <deque>
#include <memory>
#include <span>
#include <vector>

#include "hal/can_bus.hpp"

namespace parallax::sim::testing {

class MemoryHub;

class MemoryBus final : public hal::CanBus {
 public:
  explicit MemoryBus(MemoryHub& hub) : hub_(hub) {}
  hal::CanStatus send(const hal::CanFrame& frame) override;
  hal::CanStatus receive(hal::CanFrame& out, hal::TimeNs /*timeout_ns*/) override {
    if (queue_.empty()) return hal::CanStatus::kTimeout;
    out = queue_.front();
    queue_.pop_front();
    ++counters_.rx_frames;
    return hal::CanStatus::kOk;
  }
  bool set_filters(std::span<const hal::CanFilter> /*filters*/) override { return true; }
  [[nodiscard]] hal::CanBusState state() const override { return hal::CanBusState::kErrorActive; }
  [[nodiscard]] const hal::CanCounters& counters() const override { return counters_; }
  bool recover() override { return true; }
  [[nodiscard]] const char* name() const override { return "mem"; }
  void deliver(const hal::CanFrame& f) { queue_.push_back(f); }

 private:
  MemoryHub& hub_;
  std::deque<hal::CanFrame> queue_;
  hal::CanCounters counters_{};
};

class MemoryHub {
 public:
  MemoryBus& add() {
    nodes_.push_back(std::make_unique<MemoryBus>(*this));
    return *nodes_.back();
  }
  void broadcast(const MemoryBus* from, const hal::CanFrame& f) {
    for (auto& n : nodes_) {
      if (n.get() != from) n->deliver(f);
    }
  }

 private:
  std::vector<std::unique_ptr<MemoryBus>> nodes_;
};

inline hal::CanStatus MemoryBus::send(const hal::CanFrame& frame) {
  hub_.broadcast(this, frame);
  ++counters_.tx_frames;
  return hal::CanStatus::kOk;
}

}  // namespace parallax::sim::testing
