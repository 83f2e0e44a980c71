// Appends frames to a candump-format log (see candump_format.hpp). Fixed line buffer,
// stdio underneath; the file is flushed on flush() and on destruction, so a crash loses at
// most the stdio buffer, never what was flushed before.
#pragma once

#include <cstdio>
#include <string_view>

#include "firmware/can/candump_format.hpp"

namespace parallax::can {

class CandumpWriter {
 public:
  CandumpWriter() = default;
  explicit CandumpWriter(std::FILE* f, std::string_view iface) : file_(f), iface_(iface) {}
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;
  ~CandumpWriter() { flush(); }

  [[nodiscard]] bool is_open() const { return file_ != nullptr; }
  void write(hal::TimeNs time_ns, const hal::CanFrame& f) {
    if (file_ == nullptr) return;
    char line[kCandumpLineMax];
    const std::size_t n = format_candump_line(line, sizeof(line), time_ns, iface_, f);
    if (n > 0 && std::fwrite(line, 1, n, file_) == n) ++lines_;
  }
  void flush() {
    if (file_ != nullptr) (void)std::fflush(file_);
  }
  [[nodiscard]] std::size_t lines() const { return lines_; }

 private:
  std::FILE* file_ = nullptr;
  std::string_view iface_;
  std::size_t lines_ = 0;
};

}  // namespace parallax::can
