// The no-heap-after-init guarantee of firmware/exec, measured: a cyclic executive running a
// control task (safety supervisor step, double-buffer read) and a perception task
// (double-buffer write) for thousands of jobs, and the statistics read-out afterwards,
// allocate nothing once constructed.
#include <gtest/gtest.h>

#include <memory>

#include "firmware/core/heap_monitor.hpp"
#include "firmware/exec/double_buffer.hpp"
#include "firmware/exec/executive.hpp"
#include "firmware/exec/safety_supervisor.hpp"
#include "tests/unit/exec/manual_clock.hpp"

namespace parallax::exec {
namespace {

using testing::ManualClock;

constexpr hal::TimeNs kMs = hal::kNsPerMs;

struct Decision {
  double v_m_s = 0.0;
  double omega_rad_s = 0.0;
};

class Perception final : public Runnable {
 public:
  Perception(ManualClock& clock, DoubleBuffer<Decision>& out) : clock_(clock), out_(out) {}
  void run(hal::TimeNs release_ns) override {
    clock_.advance(30 * kMs);
    out_.write({0.5, static_cast<double>(release_ns % 3) - 1.0});
    last_frame_ns = release_ns;
  }
  hal::TimeNs last_frame_ns = kNeverNs;

 private:
  ManualClock& clock_;
  DoubleBuffer<Decision>& out_;
};

class Control final : public Runnable {
 public:
  Control(ManualClock& clock, const DoubleBuffer<Decision>& in, SafetySupervisor& sup,
          const Perception& perception)
      : clock_(clock), in_(in), sup_(sup), perception_(perception) {}
  void run(hal::TimeNs release_ns) override {
    clock_.advance(1 * kMs);
    Decision d;
    if (in_.read(d)) command_sum += d.omega_rad_s * sup_.speed_scale();
    SafetyInputs s;
    s.now_ns = clock_.now_ns();
    s.models_ok = true;
    s.start_requested = jobs > 5;
    s.last_frame_time_ns = perception_.last_frame_ns;
    s.last_feedback_ns = {release_ns, release_ns};
    s.e2e_errors = static_cast<std::uint32_t>(jobs / 500);
    sup_.step(s);
    ++jobs;
  }
  double command_sum = 0.0;
  std::uint64_t jobs = 0;

 private:
  ManualClock& clock_;
  const DoubleBuffer<Decision>& in_;
  SafetySupervisor& sup_;
  const Perception& perception_;
};

TEST(ExecHeap, NoAllocationAfterInit) {
  ASSERT_TRUE(core::heap_monitor_active());
  ManualClock clock(0);
  DoubleBuffer<Decision> buffer;
  SafetySupervisor sup;
  Perception perception(clock, buffer);
  Control control(clock, buffer, sup, perception);
  auto exec = std::make_unique<Executive<2>>();  // init may allocate; the run may not
  ASSERT_TRUE(exec->add(TaskSpec{"control", 10 * kMs, 10 * kMs, 0}, control));
  ASSERT_TRUE(exec->add(TaskSpec{"perception", 100 * kMs, 100 * kMs, 5 * kMs}, perception));
  clock.shut_down_after(5000);

  core::HeapRegion region;
  const RunResult r = exec->run_cyclic(clock, 0);
  const hal::TimeNs p99 = exec->stats(0).response.percentile_ns(0.99);
  const double u = exec->utilisation();
  const std::uint64_t allocations = region.allocations();

  EXPECT_EQ(allocations, 0U);
  EXPECT_EQ(r.reason, StopReason::kClockStopped);
  EXPECT_GE(control.jobs, 1000U);
  EXPECT_GE(exec->stats(1).releases, 100U);
  EXPECT_EQ(sup.state(), SafetyState::kRun);  // the inputs were healthy throughout
  EXPECT_GT(p99, 0);
  EXPECT_GT(u, 0.0);
}

}  // namespace
}  // namespace parallax::exec
