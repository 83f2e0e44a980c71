#include "tools/hil/child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <thread>

namespace parallax::hil {

ChildProcess::~ChildProcess() {
  if (running()) {
    send(SIGKILL);
    wait_for(5.0);
  }
}

bool ChildProcess::start(const std::vector<std::string>& argv, const std::string& log_path) {
  if (argv.empty()) {
    error_ = "no program given";
    return false;
  }
  if (access(argv[0].c_str(), X_OK) != 0) {
    error_ = "cannot execute '" + argv[0] + "': " + std::strerror(errno);
    return false;
  }
  const int log_fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (log_fd < 0) {
    error_ = "cannot write '" + log_path + "': " + std::strerror(errno);
    return false;
  }
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    error_ = std::string("fork failed: ") + std::strerror(errno);
    close(log_fd);
    return false;
  }
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(127);  // the parent died before prctl took effect
    const int null_fd = open("/dev/null", O_RDONLY);
    if (null_fd >= 0) dup2(null_fd, STDIN_FILENO);
    dup2(log_fd, STDOUT_FILENO);
    dup2(log_fd, STDERR_FILENO);
    execv(args[0], args.data());
    _exit(127);
  }
  close(log_fd);
  pid_ = pid;
  exited_ = false;
  exit_code_ = -1;
  return true;
}

bool ChildProcess::poll() {
  if (pid_ <= 0) return true;
  if (exited_) return true;
  int status = 0;
  const pid_t r = waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exited_ = true;
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  } else if (r < 0 && errno == ECHILD) {
    exited_ = true;
  }
  return exited_;
}

bool ChildProcess::wait_for(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!poll()) {
    if (std::chrono::steady_clock::now() >= end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void ChildProcess::send(int sig) const {
  if (running()) kill(pid_, sig);
}

int ChildProcess::stop(double grace_s) {
  if (!running() || poll()) return 0;
  send(SIGTERM);
  if (wait_for(grace_s)) return SIGTERM;
  send(SIGKILL);
  wait_for(5.0);
  return SIGKILL;
}

}  // namespace parallax::hil
