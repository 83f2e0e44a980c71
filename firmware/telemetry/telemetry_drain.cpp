#include "firmware/telemetry/telemetry_drain.hpp"

#include <chrono>

namespace parallax::telemetry {

namespace {
constexpr auto kDrainPeriod = std::chrono::milliseconds(20);
}

void TelemetryDrain::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  thread_ = std::thread([this] {
    while (!stop_.load(std::memory_order_relaxed)) {
      drain_once();
      std::this_thread::sleep_for(kDrainPeriod);
    }
  });
}

void TelemetryDrain::stop() {
  if (thread_.joinable()) {
    stop_.store(true);
    thread_.join();
  }
  drain_once();
  sink_.flush();
}

std::size_t TelemetryDrain::drain_once() {
  std::size_t n = 0;
  TelemetryRecord r;
  // Bounded by the capacity: the producer cannot outrun one pass indefinitely.
  while (n < kTelemetryQueueCapacity && queue_.try_pop(r)) {
    sink_.write(r);
    ++n;
  }
  written_.fetch_add(n, std::memory_order_relaxed);
  return n;
}

}  // namespace parallax::telemetry
