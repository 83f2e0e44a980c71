#include "hal/key_file.hpp"

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

namespace hal {

const char* to_string(KeyFileStatus s) {
  switch (s) {
    case KeyFileStatus::kOk:
      return "ok";
    case KeyFileStatus::kMissing:
      return "missing";
    case KeyFileStatus::kNotRegular:
      return "not_regular";
    case KeyFileStatus::kTooOpen:
      return "too_open";
    case KeyFileStatus::kWrongSize:
      return "wrong_size";
    case KeyFileStatus::kIoError:
      return "io_error";
  }
  return "?";
}

namespace {

KeyFileStatus fail(KeyFileStatus s, std::span<std::uint8_t> key, std::string& error,
                   std::string message) {
  std::fill(key.begin(), key.end(), std::uint8_t{0});
  error = std::move(message);
  return s;
}

}  // namespace

KeyFileStatus load_key_file(const std::string& path, std::span<std::uint8_t> key,
                            std::string& error) {
  if (path.empty()) return fail(KeyFileStatus::kMissing, key, error, "no key file given");
  // O_NOFOLLOW: the checks below are about this file, not whatever a link points to.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    const int e = errno;
    if (e == ENOENT)
      return fail(KeyFileStatus::kMissing, key, error, "key file " + path + " does not exist");
    if (e == ELOOP)
      return fail(KeyFileStatus::kNotRegular, key, error, "key file " + path + " is a symlink");
    return fail(KeyFileStatus::kIoError, key, error, "key file " + path + ": " + std::strerror(e));
  }
  struct stat st {};
  KeyFileStatus s = KeyFileStatus::kOk;
  std::string why;
  if (::fstat(fd, &st) != 0) {
    s = KeyFileStatus::kIoError;
    why = std::strerror(errno);
  } else if (!S_ISREG(st.st_mode)) {
    s = KeyFileStatus::kNotRegular;
    why = "is not a regular file";
  } else if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    s = KeyFileStatus::kTooOpen;
    why = std::string("has mode ") + mode + ": group or others may access it (chmod 600)";
  } else if (st.st_size != static_cast<off_t>(key.size())) {
    s = KeyFileStatus::kWrongSize;
    why = "has " + std::to_string(st.st_size) + " bytes, a key has exactly " +
          std::to_string(key.size());
  } else {
    std::size_t got = 0;
    while (got < key.size()) {
      const ssize_t n = ::read(fd, key.data() + got, key.size() - got);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      got += static_cast<std::size_t>(n);
    }
    if (got != key.size()) {
      s = KeyFileStatus::kIoError;
      why = "could not be read in full";
    }
  }
  ::close(fd);
  if (s != KeyFileStatus::kOk) return fail(s, key, error, "key file " + path + " " + why);
  error.clear();
  return KeyFileStatus::kOk;
}

KeyFileStatus write_key_file(const std::string& path, std::span<const std::uint8_t> key,
                             std::string& error) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (fd < 0) {
    error = "cannot create key file " + path + ": " + std::strerror(errno);
    return KeyFileStatus::kIoError;
  }
  // An existing file keeps its mode under O_CREAT: set it explicitly.
  bool ok = ::fchmod(fd, 0600) == 0;
  std::size_t done = 0;
  while (ok && done < key.size()) {
    const ssize_t n = ::write(fd, key.data() + done, key.size() - done);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) done += static_cast<std::size_t>(n);
  }
  ok = (::close(fd) == 0) && ok;
  if (!ok) {
    error = "cannot write key file " + path + ": " + std::strerror(errno);
    return KeyFileStatus::kIoError;
  }
  error.clear();
  return KeyFileStatus::kOk;
}

bool random_key(std::span<std::uint8_t> key) {
  std::size_t done = 0;
  while (done < key.size()) {
    const ssize_t n = ::getrandom(key.data() + done, key.size() - done, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace hal
