// A named POSIX shared-memory mapping (/dev/shm/NAME), created by the simulator and opened
// by the firmware. RAII; failures carry a message for the user.
#pragma once

#include <cstddef>
#include <string>

namespace hal::sim_link {

class SharedMemory {
 public:
  SharedMemory() = default;
  ~SharedMemory();
  SharedMemory(SharedMemory&& o) noexcept;
  SharedMemory& operator=(SharedMemory&& o) noexcept;
  SharedMemory(const SharedMemory&) = delete;
  SharedMemory& operator=(const SharedMemory&) = delete;

  // Creates /dev/shm/<name> of `bytes`, zero-filled, read-write, always as a new file: a
  // segment left behind by a killed simulator is unlinked first, so a firmware that still
  // maps the old one never sees it truncated under it (SIGBUS). The creator unlinks the name
  // on destruction.
  static SharedMemory create(const std::string& name, std::size_t bytes, std::string& error);
  // Opens an existing mapping read-write; its size is taken from the file.
  static SharedMemory open(const std::string& name, std::string& error);
  // As open(), for a recovery path that polls: `path` is "/<name>", nothing is allocated and
  // no message is made (invalid() when the segment is missing or empty). The mapping is
  // unnamed: nothing is unlinked on destruction.
  static SharedMemory open_existing(const char* path);

  [[nodiscard]] void* data() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool valid() const { return data_ != nullptr; }

 private:
  void release();
  std::string name_;
  void* data_ = nullptr;
  std::size_t size_ = 0;
  bool owner_ = false;
};

}  // namespace hal::sim_link
