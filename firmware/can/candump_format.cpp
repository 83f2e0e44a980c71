#include "firmware/can/candump_format.hpp"

#include <cstdint>
#include <cstdio>

namespace parallax::can {

namespace {

constexpr char kHex[] = "0123456789ABCDEF";

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

std::size_t format_candump_line(char* buf, std::size_t size, hal::TimeNs time_ns,
                                std::string_view iface, const hal::CanFrame& f) {
  if (iface.size() > 15) iface = iface.substr(0, 15);
  const long long sec = time_ns / hal::kNsPerS;
  const long long usec = (time_ns % hal::kNsPerS) / hal::kNsPerUs;
  const bool long_id = f.is_extended() || f.is_error();
  const std::uint32_t id =
      f.is_error() ? (f.can_id & (hal::kCanErrFlag | hal::kCanEffMask)) : f.id();
  const int head =
      std::snprintf(buf, size, long_id ? "(%lld.%06lld) %.*s %08X#" : "(%lld.%06lld) %.*s %03X#",
                    sec, usec, static_cast<int>(iface.size()), iface.data(), id);
  if (head < 0 || static_cast<std::size_t>(head) >= size) return 0;
  std::size_t n = static_cast<std::size_t>(head);
  const std::size_t need = f.is_remote() ? 2 : static_cast<std::size_t>(f.len) * 2 + 1;
  if (n + need + 1 > size) return 0;
  if (f.is_remote()) {
    buf[n++] = 'R';
  } else {
    for (std::size_t i = 0; i < f.len && i < hal::kCanMaxDlen; ++i) {
      buf[n++] = kHex[f.data[i] >> 4U];
      buf[n++] = kHex[f.data[i] & 0x0FU];
    }
  }
  buf[n++] = '\n';
  buf[n] = '\0';
  return n;
}

bool parse_candump_line(std::string_view line, CandumpRecord& out) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r'))
    line.remove_suffix(1);
  CandumpRecord r;
  if (line.size() < 4 || line[0] != '(') return false;
  std::size_t i = 1;
  long long sec = 0;
  long long usec = 0;
  // At most 10 digits, and no more seconds than int64 nanoseconds hold (year 2262).
  int sec_digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9' && sec_digits < 10) {
    sec = sec * 10 + (line[i++] - '0');
    ++sec_digits;
  }
  if (sec_digits == 0 || sec >= INT64_MAX / hal::kNsPerS) return false;
  if (i >= line.size() || line[i++] != '.') return false;
  int usec_digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9' && usec_digits < 7) {
    usec = usec * 10 + (line[i++] - '0');
    ++usec_digits;
  }
  if (usec_digits != 6 || i + 1 >= line.size() || line[i] != ')' || line[i + 1] != ' ') {
    return false;
  }
  i += 2;
  r.time_ns = sec * hal::kNsPerS + usec * hal::kNsPerUs;
  std::size_t k = 0;
  while (i < line.size() && line[i] != ' ') {
    if (k >= sizeof(r.iface) - 1) return false;
    if (line[i] < '!' || line[i] > '~') return false;  // a NUL would cut the name short
    r.iface[k++] = line[i++];
  }
  if (k == 0 || i >= line.size()) return false;
  ++i;  // space
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < line.size() && line[i] != '#') {
    const int v = hex_value(line[i++]);
    if (v < 0) return false;
    id = (id << 4U) | static_cast<std::uint32_t>(v);
  }
  const std::size_t id_len = i - id_start;
  if (i >= line.size() || (id_len != 3 && id_len != 8)) return false;
  ++i;  // '#'
  if (id_len == 8) {
    r.frame.can_id = (id & hal::kCanErrFlag) != 0 ? id : (id & hal::kCanEffMask) | hal::kCanEffFlag;
  } else {
    if (id > hal::kCanSffMask) return false;
    r.frame.can_id = id;
  }
  if (i < line.size() && line[i] == 'R') {
    r.frame.can_id |= hal::kCanRtrFlag;
    ++i;
    if (i != line.size()) return false;
    out = r;
    return true;
  }
  const std::size_t hex_len = line.size() - i;
  if (hex_len % 2 != 0 || hex_len > 16) return false;
  for (std::size_t b = 0; b < hex_len / 2; ++b) {
    const int hi = hex_value(line[i + 2 * b]);
    const int lo = hex_value(line[i + 2 * b + 1]);
    if (hi < 0 || lo < 0) return false;
    r.frame.data[b] = static_cast<std::uint8_t>((hi << 4) | lo);
  }
  r.frame.len = static_cast<std::uint8_t>(hex_len / 2);
  out = r;
  return true;
}

}  // namespace parallax::can
