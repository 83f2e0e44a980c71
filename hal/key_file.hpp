// Secret keys from files (the CAN authentication key of firmware/can/SECOC.md). The
// interface only: hal/linux/key_file.cpp implements it with POSIX calls, so firmware/ can
// load its key through hal/ like any other hardware resource.
//
// A key file holds exactly the key's raw bytes (e.g. `head -c 16 /dev/urandom > k`) and
// must be a regular file readable by its owner only: any group or other permission bit,
// a wrong size, a missing file or a symlink is refused with a message naming the file.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace hal {

enum class KeyFileStatus : std::uint8_t {
  kOk,
  kMissing,     // no such file (or no path given)
  kNotRegular,  // a directory, device, FIFO or symlink
  kTooOpen,     // group or other may access it (mode & 077 != 0)
  kWrongSize,   // not exactly the key's length
  kIoError,     // open/read/write failed otherwise
};
const char* to_string(KeyFileStatus s);

// Fills `key` (all of it) from the file at `path`. On failure `key` is zeroed and
// `error` says what is wrong and how to fix it.
KeyFileStatus load_key_file(const std::string& path, std::span<std::uint8_t> key,
                            std::string& error);

// Writes `key` to `path` created (or truncated) with mode 0600, for tools and tests that
// make a per-run key.
KeyFileStatus write_key_file(const std::string& path, std::span<const std::uint8_t> key,
                             std::string& error);

// Fills `key` from the kernel's random source (getrandom). False if that failed.
bool random_key(std::span<std::uint8_t> key);

}  // namespace hal
