// A named POSIX shared-memory mapping (/dev/shm/NAME), created by the simulator and opened
// by the firmware. RAII; failures carry a message for the user.
#pragma once

#include <cstddef>
#include <string>

namespace hal::sim_backend {

class SharedMemory {
 public:
  SharedMemory() = default;
  ~SharedMemory();
  SharedMemory(SharedMemory&& o) noexcept;
  SharedMemory& operator=(SharedMemory&& o) noexcept;
  SharedMemory(const SharedMemory&) = delete;
  SharedMemory& operator=(const SharedMemory&) = delete;

  // Creates (or truncates) /dev/shm/<name> of `bytes`, zero-filled, read-write. The creator
  // unlinks the name on destruction.
  static SharedMemory create(const std::string& name, std::size_t bytes, std::string& error);
  // Opens an existing mapping read-write; its size is taken from the file.
  static SharedMemory open(const std::string& name, std::string& error);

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

}  // namespace hal::sim_backend
