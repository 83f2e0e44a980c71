// A child process with its stdin and stdout on pipes (the ROS 2-style peer of the loopback
// tests). Every wait is bounded; the destructor kills the child if it is still running.
#pragma once

#include <sys/types.h>

#include <optional>
#include <string>
#include <vector>

namespace parallax::test {

class PeerProcess {
 public:
  explicit PeerProcess(const std::vector<std::string>& argv);
  ~PeerProcess();
  PeerProcess(const PeerProcess&) = delete;
  PeerProcess& operator=(const PeerProcess&) = delete;

  [[nodiscard]] bool started() const { return pid_ > 0; }
  // The next line of the child's stdout, or nothing after timeout_ms (or at EOF).
  std::optional<std::string> read_line(int timeout_ms);
  // True once the child closed its stdout (it exited, or is exiting).
  [[nodiscard]] bool eof() const { return eof_; }
  void write_line(const std::string& line);
  // Exit code, or -1 if the child did not exit within timeout_ms (it is then killed).
  int wait(int timeout_ms);

 private:
  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  std::string buffer_;
  bool eof_ = false;
};

// A DDS domain id for this test process (10..209), so concurrent test runs -- other
// agents', other ctest jobs -- do not see each other's topics.
unsigned test_domain_id();

}  // namespace parallax::test
