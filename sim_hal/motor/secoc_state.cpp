#include "sim_hal/motor/secoc_state.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace parallax::sim {

bool load_secoc_state(const std::string& path, SecOcState& out, std::string& error) {
  out = {0, 0};
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return true;
    error = path + ": " + std::strerror(errno);
    return false;
  }
  struct stat st {};
  char text[64] = {};
  const bool stat_ok = ::fstat(fd, &st) == 0;
  const ssize_t n = stat_ok ? ::read(fd, text, sizeof text - 1) : -1;
  ::close(fd);
  if (!stat_ok || !S_ISREG(st.st_mode) || (st.st_mode & 077) != 0 || st.st_uid != ::geteuid()) {
    error = path + ": not a regular file of this user with mode 0600";
    return false;
  }
  unsigned long long l = 0;
  unsigned long long r = 0;
  if (n <= 0 || std::sscanf(text, "%llu %llu", &l, &r) != 2) {
    error = path + ": not a SecOC state (two decimal numbers)";
    return false;
  }
  out = {l, r};
  return true;
}

bool store_secoc_state(const std::string& path, const SecOcState& state, std::string& error) {
  const std::string tmp = path + ".tmp";
  (void)::unlink(tmp.c_str());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    error = tmp + ": " + std::strerror(errno);
    return false;
  }
  char text[64];
  const int len =
      std::snprintf(text, sizeof text, "%llu %llu\n", static_cast<unsigned long long>(state[0]),
                    static_cast<unsigned long long>(state[1]));
  const bool ok = len > 0 && ::write(fd, text, static_cast<std::size_t>(len)) == len;
  ::close(fd);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = path + ": cannot store: " + std::strerror(errno);
    (void)::unlink(tmp.c_str());
    return false;
  }
  return true;
}

}  // namespace parallax::sim
