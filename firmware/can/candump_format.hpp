// can-utils' candump log format, one frame a line:
//   (1436509052.249713) vcan0 100#0102030405060708
// Standard ids as 3 hex digits, extended and error frames as 8 (with the flag bits, as
// candump -L prints them), remote frames as "R". canplayer, log2asc and cansniffer read
// these files. Formatting writes into a caller buffer, so it can run on the hot path.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "hal/can_frame.hpp"
#include "hal/clock.hpp"

namespace parallax::can {

// Longest line: "(" 20 "." 6 ") " iface(15) " " 8 "#" 16 "\n" + NUL
inline constexpr std::size_t kCandumpLineMax = 96;

// Writes one line (with '\n') into buf; returns its length, 0 when buf is too small.
std::size_t format_candump_line(char* buf, std::size_t size, hal::TimeNs time_ns,
                                std::string_view iface, const hal::CanFrame& f);

struct CandumpRecord {
  hal::TimeNs time_ns = 0;
  char iface[16] = {};
  hal::CanFrame frame{};
};

// Parses one line (trailing newline optional). False on any deviation from the format.
bool parse_candump_line(std::string_view line, CandumpRecord& out);

}  // namespace parallax::can
