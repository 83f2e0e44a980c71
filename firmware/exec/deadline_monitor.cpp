#include "firmware/exec/deadline_monitor.hpp"

namespace parallax::exec {

hal::TimeNs catch_up_release(hal::TimeNs next_release_ns, hal::TimeNs now_ns, hal::TimeNs period_ns,
                             std::uint64_t& skipped) {
  if (period_ns <= 0 || now_ns < next_release_ns + period_ns) return next_release_ns;
  const hal::TimeNs k = (now_ns - next_release_ns) / period_ns;  // >= 1
  skipped += static_cast<std::uint64_t>(k);
  return next_release_ns + k * period_ns;
}

hal::TimeNs next_release_after(hal::TimeNs release_ns, hal::TimeNs end_ns, hal::TimeNs period_ns,
                               std::uint64_t& skipped) {
  const hal::TimeNs next = release_ns + period_ns;
  if (period_ns <= 0 || end_ns <= next) return next;
  // Releases next, next + p, ... strictly before end_ns fell inside the job.
  const hal::TimeNs k = (end_ns - next + period_ns - 1) / period_ns;  // >= 1
  skipped += static_cast<std::uint64_t>(k);
  return next + k * period_ns;
}

bool account_job(const TaskSpec& spec, TaskStats& stats, hal::TimeNs release_ns,
                 hal::TimeNs start_ns, hal::TimeNs end_ns) {
  stats.exec.record(end_ns - start_ns);
  stats.response.record(end_ns - release_ns);
  stats.release_jitter.record(start_ns - release_ns);
  ++stats.releases;
  const bool missed = end_ns > release_ns + spec.deadline_ns;
  if (missed) {
    ++stats.deadline_misses;
    ++stats.consecutive_misses;
    if (stats.consecutive_misses > stats.max_consecutive_misses) {
      stats.max_consecutive_misses = stats.consecutive_misses;
    }
  } else {
    stats.consecutive_misses = 0;
  }
  return missed;
}

const char* validate(const TaskSpec& spec) {
  if (spec.name == nullptr) return "task has no name";
  if (spec.period_ns <= 0) return "task period must be > 0";
  if (spec.deadline_ns <= 0 || spec.deadline_ns > spec.period_ns) {
    return "task deadline must be in (0, period]";
  }
  if (spec.offset_ns < 0 || spec.offset_ns >= spec.period_ns) {
    return "task offset must be in [0, period)";
  }
  return nullptr;
}

}  // namespace parallax::exec
