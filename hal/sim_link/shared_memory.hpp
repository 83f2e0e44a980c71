// A named POSIX shared-memory mapping (/dev/shm/NAME), created by the simulator and opened
// by the firmware. RAII; failures carry a message for the user.
//
// Trust: the segments live in a directory every local user can write to (/dev/shm is
// world-writable and sticky), so a segment is opened only when it is a regular file (no
// symlink is followed), owned by this process's effective user, with mode 0600 exactly. A
// segment planted by another user, or left readable or writable to others, is refused with
// a message saying which. The content is still only as trustworthy as the processes of this
// user: readers validate what they read from it (camera_channel.hpp, lockstep_block.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hal::sim_link {

enum class ShmAccess : std::uint8_t { kReadOnly, kReadWrite };

class SharedMemory {
 public:
  SharedMemory() = default;
  ~SharedMemory();
  SharedMemory(SharedMemory&& o) noexcept;
  SharedMemory& operator=(SharedMemory&& o) noexcept;
  SharedMemory(const SharedMemory&) = delete;
  SharedMemory& operator=(const SharedMemory&) = delete;

  // Creates /dev/shm/<name> of `bytes`, zero-filled, read-write, mode 0600 whatever the
  // umask, always as a new file: a segment left behind by a killed simulator is unlinked
  // first, so a firmware that still maps the old one never sees it truncated under it
  // (SIGBUS). A name held by another user's file (which this user cannot unlink) is an
  // error. The creator unlinks the name on destruction.
  static SharedMemory create(const std::string& name, std::size_t bytes, std::string& error);
  // Opens an existing mapping, read-only (PROT_READ: the process cannot write it) or
  // read-write; its size is taken from the file. Refused unless the segment passes the
  // checks in the file comment.
  static SharedMemory open(const std::string& name, ShmAccess access, std::string& error);
  // As open(), for a recovery path that polls: `path` is "/<name>", nothing is allocated and
  // no message is made (invalid() when the segment is missing, empty or fails the checks).
  // The mapping is unnamed: nothing is unlinked on destruction.
  static SharedMemory open_existing(const char* path, ShmAccess access);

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
