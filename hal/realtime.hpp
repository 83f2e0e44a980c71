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
// pthread_setaffinity_np, mlockall, the PM QoS file /dev/cpu_dma_latency).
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

// Caps how long an idle CPU may take to wake up, for as long as this object holds the
// request (process-wide, every CPU). Why: a job released by a frame or a timer starts on a
// CPU that was idle; from a deep idle state (or, in a virtual machine, a halted vCPU the host
// descheduled) it starts late and on cold caches. With a cap of 0 µs the kernel's cpuidle
// governor uses only the polling state. The cost is power: idle CPUs spin. Linux: the PM QoS
// file /dev/cpu_dma_latency, which needs root (or write access to it); the kernel drops the
// request when the file is closed, so the destructor (or the process's end) releases it.
class CpuWakeupLatency {
 public:
  CpuWakeupLatency() = default;
  ~CpuWakeupLatency();
  CpuWakeupLatency(const CpuWakeupLatency&) = delete;
  CpuWakeupLatency& operator=(const CpuWakeupLatency&) = delete;

  // Requests max_us (>= 0). False, with the reason in text(), when the system refuses; a
  // second call replaces the first request.
  bool hold(int max_us);
  void release();
  [[nodiscard]] bool held() const { return fd_ >= 0; }
  [[nodiscard]] int max_us() const { return max_us_; }
  // Why the last hold() failed (empty after a success). Always NUL-terminated.
  [[nodiscard]] const char* text() const { return message_.data(); }

 private:
  int fd_ = -1;
  int max_us_ = -1;
  std::array<char, 192> message_{};
};

}  // namespace hal
