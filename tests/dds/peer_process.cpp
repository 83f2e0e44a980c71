#include "tests/dds/peer_process.hpp"

#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

extern char** environ;

namespace parallax::test {

namespace {
long long now_ms() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<long long>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}
}  // namespace

PeerProcess::PeerProcess(const std::vector<std::string>& argv) {
  signal(SIGPIPE, SIG_IGN);  // a child that already exited must not kill the test on write
  int in[2];
  int out[2];
  if (pipe(in) != 0) return;
  if (pipe(out) != 0) {
    close(in[0]);
    close(in[1]);
    return;
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, in[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&fa, in[1]);
  posix_spawn_file_actions_addclose(&fa, out[0]);
  // Nothing else of the test's: not its own DDS participant's sockets, not the pipes to the
  // other children (a child holding one open would keep its reader from seeing the end).
  posix_spawn_file_actions_addclosefrom_np(&fa, STDERR_FILENO + 1);
  std::vector<char*> args;
  args.reserve(argv.size() + 1);
  for (const auto& a : argv)
    args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&fa);
  close(in[0]);
  close(out[1]);
  to_child_ = in[1];
  from_child_ = out[0];
}

PeerProcess::~PeerProcess() {
  if (to_child_ >= 0) close(to_child_);
  if (pid_ > 0) wait(2000);
  if (from_child_ >= 0) close(from_child_);
}

std::optional<std::string> PeerProcess::read_line(int timeout_ms) {
  const long long end = now_ms() + timeout_ms;
  for (;;) {
    const auto nl = buffer_.find('\n');
    if (nl != std::string::npos) {
      std::string line = buffer_.substr(0, nl);
      buffer_.erase(0, nl + 1);
      return line;
    }
    const long long left = end - now_ms();
    if (left <= 0 || from_child_ < 0 || eof_) return std::nullopt;
    pollfd p{from_child_, POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left)) <= 0) continue;
    char chunk[512];
    const ssize_t n = read(from_child_, chunk, sizeof chunk);
    if (n <= 0) {  // EOF: the child closed its stdout
      eof_ = true;
      return std::nullopt;
    }
    buffer_.append(chunk, static_cast<std::size_t>(n));
  }
}

void PeerProcess::write_line(const std::string& line) {
  if (to_child_ < 0) return;
  const std::string l = line + "\n";
  ssize_t unused = ::write(to_child_, l.data(), l.size());
  (void)unused;
}

int PeerProcess::wait(int timeout_ms) {
  if (pid_ <= 0) return -1;
  const long long end = now_ms() + timeout_ms;
  int status = 0;
  for (;;) {
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      pid_ = -1;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    if (r < 0 && errno != EINTR) {
      pid_ = -1;
      return -1;
    }
    if (now_ms() > end) {
      kill(pid_, SIGKILL);  // our own child, by its pid
      waitpid(pid_, &status, 0);
      pid_ = -1;
      return -1;
    }
    usleep(10000);
  }
}

unsigned test_domain_id() {
  return 10U + static_cast<unsigned>(getpid()) % 200U;
}

}  // namespace parallax::test
