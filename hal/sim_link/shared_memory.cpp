#include "hal/sim_link/shared_memory.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <utility>

namespace hal::sim_link {

namespace {
std::string shm_path(const std::string& name) {
  return "/" + name;
}

// O_NOFOLLOW: a symlink planted under the name is not followed (glibc adds it as well).
int open_flags(ShmAccess access) {
  return (access == ShmAccess::kReadOnly ? O_RDONLY : O_RDWR) | O_NOFOLLOW | O_CLOEXEC;
}

int protection(ShmAccess access) {
  return access == ShmAccess::kReadOnly ? PROT_READ : PROT_READ | PROT_WRITE;
}

// Why the segment behind `st` must not be trusted, or nullptr (see the header).
const char* untrusted_reason(const struct stat& st) {
  if (!S_ISREG(st.st_mode)) return "is not a regular file";
  if (st.st_uid != geteuid()) return "is owned by another user";
  if ((st.st_mode & 07777) != 0600) return "is accessible to other users (mode is not 0600)";
  return nullptr;
}

std::string octal(unsigned mode) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "%04o", mode & 07777U);
  return buf;
}

// Maps `bytes` of fd and closes fd; nullptr with `error` set on failure.
void* map_and_close(int fd, std::size_t bytes, ShmAccess access, const std::string& name,
                    std::string& error) {
  void* p = mmap(nullptr, bytes, protection(access), MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) {
    error = "mmap(" + name + "): " + std::strerror(errno);
    return nullptr;
  }
  return p;
}
}  // namespace

SharedMemory::~SharedMemory() {
  release();
}

SharedMemory::SharedMemory(SharedMemory&& o) noexcept
    : name_(std::move(o.name_)), data_(o.data_), size_(o.size_), owner_(o.owner_) {
  o.data_ = nullptr;
  o.owner_ = false;
}

SharedMemory& SharedMemory::operator=(SharedMemory&& o) noexcept {
  if (this != &o) {
    release();
    name_ = std::move(o.name_);
    data_ = o.data_;
    size_ = o.size_;
    owner_ = o.owner_;
    o.data_ = nullptr;
    o.owner_ = false;
  }
  return *this;
}

void SharedMemory::release() {
  if (data_ != nullptr) munmap(data_, size_);
  if (owner_) shm_unlink(shm_path(name_).c_str());
  data_ = nullptr;
  owner_ = false;
}

SharedMemory SharedMemory::create(const std::string& name, std::size_t bytes, std::string& error) {
  SharedMemory m;
  const std::string path = shm_path(name);
  shm_unlink(path.c_str());  // a new inode: see the header
  const int fd = shm_open(path.c_str(), O_CREAT | O_EXCL | open_flags(ShmAccess::kReadWrite), 0600);
  if (fd < 0) {
    error = "shm_open(" + name + "): " + std::strerror(errno);
    if (errno == EEXIST)
      error += " (a file this user cannot remove holds the name: another user's?)";
    return m;
  }
  // The umask may have taken bits away; the readers insist on exactly 0600.
  if (fchmod(fd, 0600) != 0 || ftruncate(fd, 0) != 0 ||
      ftruncate(fd, static_cast<off_t>(bytes)) != 0) {
    error = "fchmod/ftruncate(" + name + "): " + std::strerror(errno);
    close(fd);
    return m;
  }
  void* p = map_and_close(fd, bytes, ShmAccess::kReadWrite, name, error);
  if (p == nullptr) return m;
  m.name_ = name;
  m.data_ = p;
  m.size_ = bytes;
  m.owner_ = true;
  return m;
}

SharedMemory SharedMemory::open(const std::string& name, ShmAccess access, std::string& error) {
  SharedMemory m;
  const int fd = shm_open(shm_path(name).c_str(), open_flags(access), 0);
  if (fd < 0) {
    if (errno == ELOOP) {
      error = "shared memory '" + name + "' is a symbolic link: refused";
    } else {
      error = "shared memory '" + name + "' not found (" + std::strerror(errno) +
              "): is parallax-sim running?";
    }
    return m;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0) {
    error = "fstat(" + name + "): " + std::strerror(errno);
    close(fd);
    return m;
  }
  if (const char* why = untrusted_reason(st)) {
    error = "shared memory '" + name + "' " + why + " (owner uid " + std::to_string(st.st_uid) +
            ", mode " + octal(st.st_mode) + "; this process runs as uid " +
            std::to_string(geteuid()) + " and needs its own segment with mode 0600): refused";
    close(fd);
    return m;
  }
  if (st.st_size <= 0) {
    error = "shared memory '" + name + "' is empty";
    close(fd);
    return m;
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  void* p = map_and_close(fd, bytes, access, name, error);
  if (p == nullptr) return m;
  m.name_ = name;
  m.data_ = p;
  m.size_ = bytes;
  return m;
}

SharedMemory SharedMemory::open_existing(const char* path, ShmAccess access) {
  SharedMemory m;
  const int fd = shm_open(path, open_flags(access), 0);
  if (fd < 0) return m;
  struct stat st {};
  if (fstat(fd, &st) != 0 || untrusted_reason(st) != nullptr || st.st_size <= 0) {
    close(fd);
    return m;
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  void* p = mmap(nullptr, bytes, protection(access), MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return m;
  m.data_ = p;
  m.size_ = bytes;
  return m;
}

}  // namespace hal::sim_link
