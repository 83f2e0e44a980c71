// A lockstep simulator in a child process, for the tests of what the firmware's clock does
// when its simulator dies or is replaced.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <string>

#include "sim_hal/lockstep/lockstep_channel.hpp"

namespace parallax::sim::test {

// A simulator in a child process that publishes `t_ns` and hangs until it is killed.
// Returns its pid once the block is published; -1 when the child could not be started.
inline pid_t start_simulator(const std::string& n, hal::TimeNs t_ns) {
  int ready[2];
  if (pipe(ready) != 0) return -1;
  const pid_t sim = fork();
  if (sim == 0) {
    close(ready[0]);
    LockstepServer server(n);
    server.publish_time(t_ns);
    (void)!write(ready[1], "x", 1);
    pause();
    _exit(0);
  }
  close(ready[1]);
  char c = 0;
  if (read(ready[0], &c, 1) != 1) return -1;
  close(ready[0]);
  return sim;
}

// SIGKILL, as a crashed simulator ends: its block stays behind.
inline void kill_and_reap(pid_t pid) {
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
}

}  // namespace parallax::sim::test
