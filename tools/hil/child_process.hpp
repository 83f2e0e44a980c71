// A child program of parallax-hil: started with fork + exec in its own process group (so
// a ctrl-C at the terminal reaches only parallax-hil, which then stops the children in
// order), stdout and stderr to a log file, and SIGTERM sent to it if parallax-hil dies.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace parallax::hil {

class ChildProcess {
 public:
  ChildProcess() = default;
  ~ChildProcess();  // kills a child that is still running (SIGKILL) and reaps it
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // argv[0] is the program path. False (with error()) when it cannot be started.
  bool start(const std::vector<std::string>& argv, const std::string& log_path);

  // Non-blocking: true once the child has exited (then exit_code() is valid).
  bool poll();
  // Waits up to timeout_s of real time for the child to exit.
  bool wait_for(double timeout_s);
  // SIGTERM, then SIGKILL if it has not exited after grace_s. Returns the signal that
  // ended it (0 if it had already exited).
  int stop(double grace_s);
  void send(int sig) const;

  [[nodiscard]] bool running() const { return pid_ > 0 && !exited_; }
  [[nodiscard]] bool started() const { return pid_ > 0; }
  // Exit status; 128 + signal when it was killed by a signal; -1 while running.
  [[nodiscard]] int exit_code() const { return exit_code_; }
  [[nodiscard]] pid_t pid() const { return pid_; }
  [[nodiscard]] const std::string& error() const { return error_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int exit_code_ = -1;
  std::string error_;
};

}  // namespace parallax::hil
