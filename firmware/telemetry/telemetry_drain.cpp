#include "firmware/telemetry/telemetry_drain.hpp"

#include <sys/resource.h>

#include <chrono>

namespace parallax::telemetry {

namespace {
constexpr auto kDrainPeriod = std::chrono::milliseconds(20);
constexpr int kDrainNice = 10;
}  // namespace

void TelemetryDrain::start() {
  if (thread_.joinable()) return;
  stop_.store(false);
  stopped_ = false;
  thread_ = std::thread([this] {
    // Below the tasks even without SCHED_FIFO (Linux: the nice value is per thread). Best
    // effort: a refusal leaves it at the default priority.
    (void)setpriority(PRIO_PROCESS, 0, kDrainNice);
    while (!stop_.load(std::memory_order_relaxed)) {
      drain_once();
      std::this_thread::sleep_for(kDrainPeriod);
    }
  });
}

void TelemetryDrain::stop() {
  if (stopped_) return;
  stopped_ = true;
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
  sink_.poll();
  written_.fetch_add(n, std::memory_order_relaxed);
  return n;
}

}  // namespace parallax::telemetry
