// Linux backend of hal/realtime.hpp.
#include "hal/realtime.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace hal {

namespace {

const char* errno_name(int e) {
  switch (e) {
    case EPERM:
      return "EPERM";
    case EINVAL:
      return "EINVAL";
    case ENOMEM:
      return "ENOMEM";
    case EAGAIN:
      return "EAGAIN";
    case ESRCH:
      return "ESRCH";
    default:
      return "error";
  }
}

// Appends one "; "-separated clause to the result's message (cut at its capacity). The
// callers pass literal formats only.
template <class... Args>
void note(RealtimeResult& r, const char* fmt, Args... args) {
  std::array<char, 256> clause{};
  // NOLINTNEXTLINE(clang-diagnostic-format-security): fmt is one of this file's literals
  (void)std::snprintf(clause.data(), clause.size(), fmt, args...);
  const std::size_t used = std::strlen(r.message.data());
  (void)std::snprintf(r.message.data() + used, r.message.size() - used, "%s%s",
                      used > 0 ? "; " : "", clause.data());
}

void apply_fifo(int priority, RealtimeResult& r) {
  const int lo = sched_get_priority_min(SCHED_FIFO);
  const int hi = sched_get_priority_max(SCHED_FIFO);
  if (priority < lo || priority > hi) {
    note(r, "SCHED_FIFO priority %d out of range %d..%d: running with SCHED_OTHER", priority, lo,
         hi);
    return;
  }
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) {
    r.fifo_granted = true;
    r.priority = priority;
    return;
  }
  if (rc == EPERM) {
    rlimit rl{};
    const bool have_rl = getrlimit(RLIMIT_RTPRIO, &rl) == 0;
    note(r,
         "SCHED_FIFO not permitted (EPERM): running with SCHED_OTHER (needs CAP_SYS_NICE or "
         "RLIMIT_RTPRIO >= %d, which is %lld here)",
         priority, have_rl ? static_cast<long long>(rl.rlim_cur) : -1LL);
  } else {
    note(r, "SCHED_FIFO %d refused (%s: %s): running with SCHED_OTHER", priority, errno_name(rc),
         std::strerror(rc));
  }
}

void apply_affinity(int cpu, RealtimeResult& r) {
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  if (cpu >= CPU_SETSIZE) {
    note(r, "CPU %d does not exist (%ld online): not pinned", cpu, online);
    return;
  }
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<std::size_t>(cpu), &set);
  const int rc = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
  if (rc == 0) {
    r.cpu_granted = true;
    r.cpu = cpu;
    return;
  }
  if (rc == EINVAL) {
    note(r, "CPU %d not available to this process (%ld online; EINVAL): not pinned", cpu, online);
  } else {
    note(r, "pinning to CPU %d refused (%s: %s): not pinned", cpu, errno_name(rc),
         std::strerror(rc));
  }
}

void apply_mlock(RealtimeResult& r) {
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
    r.memory_locked = true;
    return;
  }
  const int e = errno;
  rlimit rl{};
  const long long limit_kib =
      getrlimit(RLIMIT_MEMLOCK, &rl) == 0
          ? (rl.rlim_cur == RLIM_INFINITY ? -1LL : static_cast<long long>(rl.rlim_cur / 1024))
          : -2LL;
  if (e == EPERM || e == ENOMEM) {
    note(r,
         "mlockall not permitted (%s; needs CAP_IPC_LOCK or a larger RLIMIT_MEMLOCK, %lld KiB "
         "here): memory not locked, page faults possible",
         errno_name(e), limit_kib);
  } else {
    note(r, "mlockall failed (%s: %s): memory not locked", errno_name(e), std::strerror(e));
  }
}

}  // namespace

RealtimeResult apply_realtime(const RealtimeRequest& request) {
  RealtimeResult r;
  if (request.lock_memory) apply_mlock(r);  // first: the other steps may fault pages in
  if (request.cpu >= 0) apply_affinity(request.cpu, r);
  if (request.priority != 0) apply_fifo(request.priority, r);
  return r;
}

CpuWakeupLatency::~CpuWakeupLatency() {
  release();
}

void CpuWakeupLatency::release() {
  if (fd_ >= 0) (void)close(fd_);
  fd_ = -1;
  max_us_ = -1;
}

bool CpuWakeupLatency::hold(int max_us) {
  release();
  message_[0] = '\0';
  if (max_us < 0) {
    (void)std::snprintf(message_.data(), message_.size(), "wake-up latency %d us is negative",
                        max_us);
    return false;
  }
  const int fd = open("/dev/cpu_dma_latency", O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    (void)std::snprintf(message_.data(), message_.size(),
                        "/dev/cpu_dma_latency: %s (%s): idle CPUs keep their deep states",
                        std::strerror(e), errno_name(e));
    return false;
  }
  // The kernel reads a binary int32 (a decimal string is accepted too).
  const std::int32_t value = max_us;
  if (write(fd, &value, sizeof value) != static_cast<ssize_t>(sizeof value)) {
    const int e = errno;
    (void)close(fd);
    (void)std::snprintf(message_.data(), message_.size(),
                        "/dev/cpu_dma_latency: write refused (%s): idle CPUs keep their deep "
                        "states",
                        std::strerror(e));
    return false;
  }
  fd_ = fd;
  max_us_ = max_us;
  return true;
}

}  // namespace hal
