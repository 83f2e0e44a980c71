// A telemetry sink that writes one JSON object per line (JSON Lines) to a file, for the
// HIL tools and for plotting. Buffered through a fixed buffer given to stdio at open, and
// formatted without printf (std::to_chars into a line buffer), so writing does not allocate
// after open(): a printf hook anywhere in the process (libquadmath's, in parallax-fw) sends
// every printf through glibc's positional path, which mallocs for a long format.
//
//   {"kind":"decision","t":12.300,"state":"RUN","pose":[x,y,yaw],"v":..,"w":..,
//    "seq":..,"frame":..,"t_capture":..,"state7":[..7..],"q":[..5..],"action":a,
//    "allowed":mask,"shield_fallback":b,"cmd":[v,w],"detections":[{"class":c,"score":s,"box":[x0,y0,x1,y1],"distance_m":d}]}
//   {"kind":"transition","t":..,"from":"RUN","to":"SAFE_STOP","cause":"estop"}
//   {"kind":"diagnostics","t":..,"state":..,"cycles":..,...}
// Times in seconds on the firmware clock; "v"/"w" are the commanded body velocity of the
// wheel command, "cmd" the decision's own (v, w) before the supervisor's scale and ramps.
#pragma once

#include <array>
#include <cstdio>

#include "firmware/telemetry/telemetry_sink.hpp"

namespace parallax::telemetry {

class JsonlSink final : public TelemetrySink {
 public:
  JsonlSink() = default;
  ~JsonlSink() override;
  JsonlSink(const JsonlSink&) = delete;
  JsonlSink& operator=(const JsonlSink&) = delete;

  // Init only. False when the file cannot be created.
  bool open(const char* path);
  [[nodiscard]] bool is_open() const { return file_ != nullptr; }

  void write(const TelemetryRecord& r) override;
  void flush() override;
  [[nodiscard]] std::uint64_t lines() const { return lines_; }

 private:
  std::FILE* file_ = nullptr;
  std::uint64_t lines_ = 0;
  std::array<char, 64 * 1024> buffer_{};
};

}  // namespace parallax::telemetry
