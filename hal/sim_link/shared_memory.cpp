#include "hal/sim_link/shared_memory.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

namespace hal::sim_link {

namespace {
std::string shm_path(const std::string& name) {
  return "/" + name;
}

// Maps `bytes` of fd read-write and closes fd; nullptr with `error` set on failure.
void* map_and_close(int fd, std::size_t bytes, const std::string& name, std::string& error) {
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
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
  const int fd = shm_open(path.c_str(), O_CREAT | O_EXCL | O_RDWR, 0600);
  if (fd < 0) {
    error = "shm_open(" + name + "): " + std::strerror(errno);
    return m;
  }
  if (ftruncate(fd, 0) != 0 || ftruncate(fd, static_cast<off_t>(bytes)) != 0) {
    error = "ftruncate(" + name + "): " + std::strerror(errno);
    close(fd);
    return m;
  }
  void* p = map_and_close(fd, bytes, name, error);
  if (p == nullptr) return m;
  m.name_ = name;
  m.data_ = p;
  m.size_ = bytes;
  m.owner_ = true;
  return m;
}

SharedMemory SharedMemory::open(const std::string& name, std::string& error) {
  SharedMemory m;
  const int fd = shm_open(shm_path(name).c_str(), O_RDWR, 0);
  if (fd < 0) {
    error = "shared memory '" + name + "' not found (" + std::strerror(errno) +
            "): is parallax-sim running?";
    return m;
  }
  struct stat st {};
  if (fstat(fd, &st) != 0 || st.st_size <= 0) {
    error = "shared memory '" + name + "' is empty";
    close(fd);
    return m;
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  void* p = map_and_close(fd, bytes, name, error);
  if (p == nullptr) return m;
  m.name_ = name;
  m.data_ = p;
  m.size_ = bytes;
  return m;
}

SharedMemory SharedMemory::open_existing(const char* path) {
  SharedMemory m;
  const int fd = shm_open(path, O_RDWR, 0);
  if (fd < 0) return m;
  struct stat st {};
  if (fstat(fd, &st) != 0 || st.st_size <= 0) {
    close(fd);
    return m;
  }
  const auto bytes = static_cast<std::size_t>(st.st_size);
  void* p = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
  close(fd);
  if (p == MAP_FAILED) return m;
  m.data_ = p;
  m.size_ = bytes;
  return m;
}

}  // namespace hal::sim_link
