// Deadline accounting shared by both executive modes: which release a job serves, whether
// it met its deadline, and which releases are dropped because the task was busy. Kept out
// of the Executive template so it is compiled and tested once.
//
// The rule (docs/design-defaults.md: "a frame that arrives while perception is busy is dropped and
// counted, never queued"): a task has at most one pending job. Releases that fall strictly
// inside the task's own job, or that are a whole period old by the time the task can
// start (it waited behind higher-priority tasks), are skipped and counted, and the job
// serves the newest release instead.
#pragma once

#include <cstdint>

#include "firmware/exec/task.hpp"
#include "hal/clock.hpp"

namespace parallax::exec {

// The release a job starting at now_ns serves: the latest release <= now_ns on the grid
// next_release_ns + k * period_ns. Adds the releases passed over to skipped.
// Requires period_ns > 0 and next_release_ns <= now_ns (otherwise returns next_release_ns).
hal::TimeNs catch_up_release(hal::TimeNs next_release_ns, hal::TimeNs now_ns, hal::TimeNs period_ns,
                             std::uint64_t& skipped);

// The next release after a job released at release_ns that ended at end_ns: release_ns +
// period_ns, moved forward by whole periods past any release that fell strictly before
// end_ns (those are added to skipped). A job ending exactly on the next release does not
// skip it.
hal::TimeNs next_release_after(hal::TimeNs release_ns, hal::TimeNs end_ns, hal::TimeNs period_ns,
                               std::uint64_t& skipped);

// Records one finished job in stats. Returns true when it missed its deadline, i.e. when
// end_ns > release_ns + spec.deadline_ns.
bool account_job(const TaskSpec& spec, TaskStats& stats, hal::TimeNs release_ns,
                 hal::TimeNs start_ns, hal::TimeNs end_ns);

// Checks a TaskSpec against the rules in task.hpp; nullptr when valid, otherwise a
// description of the first violated rule (a string literal).
const char* validate(const TaskSpec& spec);

}  // namespace parallax::exec
