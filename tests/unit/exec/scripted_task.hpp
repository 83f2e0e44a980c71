// A Runnable for executive tests: logs every job (task id, release, start) into a shared
// fixed log, "executes" by advancing a ManualClock by a scripted time, and can ask the
// executive to stop after a number of jobs. Allocation-free, so the heap test can use it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "firmware/exec/executive.hpp"
#include "tests/unit/exec/manual_clock.hpp"

namespace parallax::exec::testing {

using TestExecutive = Executive<4>;

struct JobRecord {
  int task = -1;
  hal::TimeNs release_ns = 0;
  hal::TimeNs start_ns = 0;
};

struct JobLog {
  static constexpr std::size_t kCapacity = 512;
  std::array<JobRecord, kCapacity> jobs{};
  std::size_t size = 0;
  void add(const JobRecord& r) {
    if (size < kCapacity) jobs[size++] = r;
  }
};

class ScriptedTask final : public Runnable {
 public:
  ScriptedTask(int id, ManualClock& clock, JobLog& log, hal::TimeNs exec_ns = 0)
      : id_(id), clock_(clock), log_(log), exec_ns_(exec_ns) {}

  // Job k (0-based) takes exec_ns instead of the default.
  void set_job_exec(std::size_t k, hal::TimeNs exec_ns) {
    if (k < overrides_.size()) overrides_[k] = exec_ns;
  }
  void stop_after(TestExecutive& exec, std::uint64_t jobs) {
    stopper_ = &exec;
    stop_after_ = jobs;
  }

  void run(hal::TimeNs release_ns) override {
    log_.add({id_, release_ns, clock_.now_ns()});
    const hal::TimeNs dt =
        jobs_ < overrides_.size() && overrides_[jobs_] >= 0 ? overrides_[jobs_] : exec_ns_;
    clock_.advance(dt);
    ++jobs_;
    if (stopper_ != nullptr && jobs_ >= stop_after_) stopper_->request_stop();
  }

  [[nodiscard]] std::uint64_t jobs() const { return jobs_; }

 private:
  int id_;
  ManualClock& clock_;
  JobLog& log_;
  hal::TimeNs exec_ns_;
  std::array<hal::TimeNs, 32> overrides_ = make_unset();
  std::uint64_t jobs_ = 0;
  TestExecutive* stopper_ = nullptr;
  std::uint64_t stop_after_ = 0;

  static std::array<hal::TimeNs, 32> make_unset() {
    std::array<hal::TimeNs, 32> a{};
    a.fill(-1);
    return a;
  }
};

}  // namespace parallax::exec::testing
