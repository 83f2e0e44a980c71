// The control loop's timing does not depend on the telemetry side: with the drain thread
// stuck inside its sink for the whole run (a DDS write that never returns, say), every
// control job still runs to completion in its usual time, every wheel command is sent, the
// full queue drops telemetry and counts it, and nothing is allocated. A loop that waited for
// telemetry would hang here (the sink never returns until the end), not merely slow down.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/telemetry/telemetry_drain.hpp"
#include "tests/unit/app/control_rig.hpp"

namespace parallax::test {
namespace {

// Blocks in the first write() until released.
class StuckSink final : public telemetry::TelemetrySink {
 public:
  void write(const telemetry::TelemetryRecord& /*r*/) override {
    ++writes;
    while (!release.load())
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  void flush() override {}
  std::atomic<bool> release{false};
  std::atomic<int> writes{0};
};

struct JobTimes {
  std::vector<double> us;
  [[nodiscard]] double percentile(double q) const {
    std::vector<double> s = us;
    std::sort(s.begin(), s.end());
    return s.empty() ? 0.0 : s[static_cast<std::size_t>(q * static_cast<double>(s.size() - 1))];
  }
};

constexpr int kCycles = 3000;

// kCycles control jobs; the wall time of each into t (reserved by the caller: no heap).
void run_jobs(ControlRig& rig, JobTimes& t) {
  for (int i = 0; i < kCycles; ++i) {
    const auto a = std::chrono::steady_clock::now();
    rig.cycle();
    t.us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - a).count());
  }
}

TEST(TelemetryIsolation, ADrainStuckInItsSinkDropsTelemetryNeverControl) {
  // Without telemetry, for comparison.
  ControlRig plain(ControlRig::config());
  JobTimes base;
  JobTimes stuck;
  base.us.reserve(kCycles);
  stuck.us.reserve(kCycles);
  run_jobs(plain, base);

  auto queue = std::make_unique<telemetry::TelemetryQueue>();
  ControlRig rig(ControlRig::config(), queue.get());
  StuckSink sink;
  telemetry::TelemetryDrain drain(*queue, sink);
  drain.start();
  rig.cycle();  // the first job: init over
  while (sink.writes.load() == 0)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // One WHEEL_CMD per job, whatever the telemetry does; SECOC_SYNC frames come on top.
  const std::uint64_t sent_before = rig.bus_.sent() - rig.bus_.syncs();
  const core::HeapRegion heap;
  run_jobs(rig, stuck);
  const std::uint64_t allocations = heap.allocations();
  sink.release = true;
  drain.stop();

  EXPECT_EQ(rig.bus_.sent() - rig.bus_.syncs() - sent_before, static_cast<std::uint64_t>(kCycles));
  EXPECT_EQ(rig.task_.counters().cycles, static_cast<std::uint64_t>(kCycles + 1));
  EXPECT_NE(rig.sup_.state(), exec::SafetyState::kSafeStop);
  EXPECT_GT(queue->dropped(), 0U);
  EXPECT_EQ(queue->dropped(), rig.task_.counters().telemetry_dropped);
  EXPECT_EQ(allocations, 0U);
  const double p99_base = base.percentile(0.99);
  const double p99_stuck = stuck.percentile(0.99);
  GTEST_LOG_(INFO) << "control job p99: " << p99_base << " us without telemetry, " << p99_stuck
                   << " us with the drain stuck (" << queue->dropped() << " records dropped)";
  // Far below the 10 ms period either way; a loop that waited would never have finished.
  EXPECT_LT(p99_stuck, 1000.0);
}

}  // namespace
}  // namespace parallax::test
