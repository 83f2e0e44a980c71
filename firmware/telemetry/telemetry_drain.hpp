// The low-priority side of the telemetry path: a thread that empties the queue into a
// sink every drain period (real time, independent of the firmware clock), and once more
// when stopped. The control task only ever calls try_push() on the queue.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <thread>

#include "firmware/telemetry/telemetry_queue.hpp"
#include "firmware/telemetry/telemetry_record.hpp"
#include "firmware/telemetry/telemetry_sink.hpp"

namespace parallax::telemetry {

inline constexpr std::size_t kTelemetryQueueCapacity = 256;
using TelemetryQueue = SpscQueue<TelemetryRecord, kTelemetryQueueCapacity>;

class TelemetryDrain {
 public:
  TelemetryDrain(TelemetryQueue& queue, TelemetrySink& sink) : queue_(queue), sink_(sink) {}
  ~TelemetryDrain() { stop(); }
  TelemetryDrain(const TelemetryDrain&) = delete;
  TelemetryDrain& operator=(const TelemetryDrain&) = delete;

  // Init only (creates the thread).
  void start();
  // Joins the thread, drains what is left and flushes the sink, once: later calls (the
  // destructor's after the owner's) touch neither the queue nor the sink, which may hold
  // references to objects already gone (DdsSink polls the board's clock).
  void stop();
  // Pops everything queued into the sink (the thread's body; also usable without a thread).
  std::size_t drain_once();
  [[nodiscard]] std::uint64_t written() const { return written_.load(); }

 private:
  TelemetryQueue& queue_;
  TelemetrySink& sink_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  bool stopped_ = false;  // stop() has run (owner's thread only)
  std::atomic<std::uint64_t> written_{0};
};

}  // namespace parallax::telemetry
