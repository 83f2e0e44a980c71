// Realtime settings of the calling thread: fixed-priority scheduling, CPU pinning and
// locked memory. The executive's ThreadHook calls apply_realtime() at the start of each
// task thread (init, before the periodic loop).
//
// Nothing here fails the program: a request the system does not permit (no CAP_SYS_NICE,
// RLIMIT_RTPRIO 0, a CPU that is not online, RLIMIT_MEMLOCK too low) is reported in the
// result, with a plain message saying what the thread runs with instead, and the caller
// decides whether that is acceptable (a bench run on a laptop: yes; the robot: log it).
//
// The definition is a backend's: hal/linux/realtime.cpp (pthread_setschedparam SCHED_FIFO,
// pthread_setaffinity_np, mlockall).
#pragma once

#include <array>
#include <cstddef>

namespace hal {

struct RealtimeRequest {
  int priority = 0;          // SCHED_FIFO priority (1..99 on Linux); 0: leave the policy alone
  int cpu = -1;              // pin the thread to this CPU; < 0: no pinning
  bool lock_memory = false;  // lock all current and future pages (process-wide)
};

struct RealtimeResult {
  bool fifo_granted = false;   // the thread runs SCHED_FIFO at `priority`
  int priority = 0;            // granted SCHED_FIFO priority, 0 when not granted
  bool cpu_granted = false;    // the thread is pinned to `cpu`
  int cpu = -1;                // granted CPU, -1 when not pinned
  bool memory_locked = false;  // mlockall succeeded
  // What was requested and not granted, one clause per item separated by "; ", e.g.
  // "SCHED_FIFO not permitted (EPERM): running with SCHED_OTHER". Empty when everything
  // requested was granted. Always NUL-terminated (long messages are cut).
  std::array<char, 384> message{};

  [[nodiscard]] bool all_granted() const { return message[0] == '\0'; }
  [[nodiscard]] const char* text() const { return message.data(); }
};

// Applies `request` to the calling thread (memory locking is process-wide). Never aborts;
// does not allocate.
RealtimeResult apply_realtime(const RealtimeRequest& request);

}  // namespace hal
