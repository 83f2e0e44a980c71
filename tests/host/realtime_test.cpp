// hal::apply_realtime on Linux: a request the system does not permit is reported in plain
// words and the thread keeps running with what it had. Each case runs in a forked child so
// that a granted SCHED_FIFO, a pinning or mlockall never touches the test runner; the child
// sends its result back through a pipe. The "not permitted" case removes the permissions
// itself (RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 0 and, when run as root, setuid to nobody) so it
// tests the same thing whether the suite runs as root or not.
#include "hal/realtime.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace {

struct ChildReport {
  hal::RealtimeResult result;
  int policy_after = -1;  // sched_getscheduler(0) after the call
  bool still_running = false;
};

enum class Restrict : std::uint8_t { kNone, kNoPrivileges };

// Runs apply_realtime(request) in a child process and returns what the child saw.
ChildReport run_in_child(const hal::RealtimeRequest& request, Restrict restrict) {
  int fds[2];
  EXPECT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    if (restrict == Restrict::kNoPrivileges) {
      const rlimit zero{0, 0};
      (void)setrlimit(RLIMIT_RTPRIO, &zero);
      (void)setrlimit(RLIMIT_MEMLOCK, &zero);
      if (geteuid() == 0 && setuid(65534) != 0) _exit(3);  // drops every capability
    }
    ChildReport rep;
    rep.result = hal::apply_realtime(request);
    rep.policy_after = sched_getscheduler(0);
    rep.still_running = true;
    const auto n = write(fds[1], &rep, sizeof rep);
    _exit(n == static_cast<ssize_t>(sizeof rep) ? 0 : 4);
  }
  close(fds[1]);
  ChildReport rep;
  const auto n = read(fds[0], &rep, sizeof rep);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  EXPECT_EQ(n, static_cast<ssize_t>(sizeof rep));
  return rep;
}

bool contains(const hal::RealtimeResult& r, const char* s) {
  return std::strstr(r.text(), s) != nullptr;
}

TEST(Realtime, NothingRequestedIsAllGranted) {
  const ChildReport rep = run_in_child({}, Restrict::kNone);
  EXPECT_TRUE(rep.result.all_granted()) << rep.result.text();
  EXPECT_FALSE(rep.result.fifo_granted);
  EXPECT_FALSE(rep.result.memory_locked);
}

TEST(Realtime, WithoutPermissionItReportsAndKeepsRunning) {
  const ChildReport rep = run_in_child({50, 0, true}, Restrict::kNoPrivileges);
  ASSERT_TRUE(rep.still_running);
  EXPECT_FALSE(rep.result.all_granted());
  EXPECT_FALSE(rep.result.fifo_granted);
  EXPECT_EQ(rep.result.priority, 0);
  EXPECT_EQ(rep.policy_after, SCHED_OTHER);
  EXPECT_TRUE(contains(rep.result, "SCHED_FIFO not permitted (EPERM): running with SCHED_OTHER"))
      << rep.result.text();
#if !defined(PARALLAX_SANITIZED)  // ASan and TSan replace mlockall() by a no-op that succeeds
  EXPECT_FALSE(rep.result.memory_locked);
  EXPECT_TRUE(contains(rep.result, "mlockall not permitted")) << rep.result.text();
#endif
  // Pinning to CPU 0 needs no privilege: granted even here.
  EXPECT_TRUE(rep.result.cpu_granted) << rep.result.text();
  EXPECT_EQ(rep.result.cpu, 0);
  std::printf("reported: %s\n", rep.result.text());
}

TEST(Realtime, UnavailableCpuAndBadPriorityAreReported) {
  const ChildReport rep = run_in_child({150, 1000, false}, Restrict::kNone);
  EXPECT_FALSE(rep.result.cpu_granted);
  EXPECT_EQ(rep.result.cpu, -1);
  EXPECT_TRUE(contains(rep.result, "CPU 1000 not available")) << rep.result.text();
  EXPECT_FALSE(rep.result.fifo_granted);
  EXPECT_TRUE(contains(rep.result, "priority 150 out of range 1..99")) << rep.result.text();
  EXPECT_TRUE(contains(rep.result, "; ")) << "two clauses: " << rep.result.text();
}

// What this machine grants the test user; reported, not asserted beyond consistency.
TEST(Realtime, WhatThisHostGrantsIsConsistent) {
  const ChildReport rep = run_in_child({10, 0, true}, Restrict::kNone);
  EXPECT_EQ(rep.result.fifo_granted, rep.policy_after == SCHED_FIFO);
  EXPECT_EQ(rep.result.fifo_granted, !contains(rep.result, "SCHED_FIFO"));
  EXPECT_EQ(rep.result.memory_locked, !contains(rep.result, "mlockall"));
  std::printf("this host: fifo %s, cpu %s, mlock %s%s%s\n", rep.result.fifo_granted ? "yes" : "no",
              rep.result.cpu_granted ? "yes" : "no", rep.result.memory_locked ? "yes" : "no",
              rep.result.all_granted() ? "" : ": ", rep.result.text());
}

// The PM QoS aggregate the kernel applies now (reading /dev/cpu_dma_latency gives it), or -1
// when the file cannot be read.
std::int64_t current_cpu_latency_us() {
  const int fd = open("/dev/cpu_dma_latency", O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  std::int32_t v = -1;
  const auto n = read(fd, &v, sizeof v);
  close(fd);
  return n == static_cast<ssize_t>(sizeof v) ? v : -1;
}

TEST(CpuWakeupLatency, HeldWhileTheObjectLivesAndReleasedAfter) {
  if (access("/dev/cpu_dma_latency", W_OK) != 0)
    GTEST_SKIP() << "no write access to /dev/cpu_dma_latency (needs root)";
  const std::int64_t before = current_cpu_latency_us();
  ASSERT_GT(before, 7) << "another process already holds a cap of 7 us or less";
  {
    hal::CpuWakeupLatency cap;
    ASSERT_TRUE(cap.hold(7)) << cap.text();
    EXPECT_TRUE(cap.held());
    EXPECT_EQ(cap.max_us(), 7);
    EXPECT_STREQ(cap.text(), "");
    EXPECT_EQ(current_cpu_latency_us(), 7);
    ASSERT_TRUE(cap.hold(5)) << "a second hold replaces the first";
    EXPECT_EQ(current_cpu_latency_us(), 5);
  }
  EXPECT_EQ(current_cpu_latency_us(), before) << "the destructor releases the request";
}

TEST(CpuWakeupLatency, NegativeOrNotPermittedIsReportedAndNothingIsHeld) {
  hal::CpuWakeupLatency cap;
  EXPECT_FALSE(cap.hold(-1));
  EXPECT_FALSE(cap.held());
  EXPECT_NE(std::strstr(cap.text(), "negative"), nullptr) << cap.text();
  // Without the right to open the file (as nobody, in a child): a plain message.
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    if (geteuid() == 0 && setuid(65534) != 0) _exit(3);
    hal::CpuWakeupLatency c;
    const bool ok = c.hold(0);
    char msg[192] = {};
    std::snprintf(msg, sizeof msg, "%d %s", ok ? 1 : 0, c.text());
    const auto n = write(fds[1], msg, sizeof msg);
    _exit(n == static_cast<ssize_t>(sizeof msg) ? 0 : 4);
  }
  close(fds[1]);
  char msg[192] = {};
  const auto n = read(fds[0], msg, sizeof msg);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
  ASSERT_EQ(n, static_cast<ssize_t>(sizeof msg));
  EXPECT_EQ(msg[0], '0') << msg;
  EXPECT_NE(std::strstr(msg, "/dev/cpu_dma_latency"), nullptr) << msg;
}

}  // namespace
