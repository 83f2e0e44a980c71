// hal::apply_realtime on Linux: a request the system does not permit is reported in plain
// words and the thread keeps running with what it had. Each case runs in a forked child so
// that a granted SCHED_FIFO, a pinning or mlockall never touches the test runner; the child
// sends its result back through a pipe. The "not permitted" case removes the permissions
// itself (RLIMIT_RTPRIO 0, RLIMIT_MEMLOCK 0 and, when run as root, setuid to nobody) so it
// tests the same thing whether the suite runs as root or not.
#include "hal/realtime.hpp"

#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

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

}  // namespace
