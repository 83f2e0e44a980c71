#include "firmware/perception/status.hpp"

#include <cstdarg>
#include <cstdio>

namespace parallax::perception {

Status make_status(StatusCode code, const char* format, ...) {
  Status s;
  s.code = code;
  va_list args;
  va_start(args, format);
  (void)std::vsnprintf(s.message.data(), s.message.size(), format, args);  // truncation is fine
  va_end(args);
  return s;
}

const char* to_string(StatusCode code) {
  switch (code) {
    case StatusCode::kOk:
      return "ok";
    case StatusCode::kTruncated:
      return "truncated";
    case StatusCode::kBadMagic:
      return "bad magic";
    case StatusCode::kUnsupportedVersion:
      return "unsupported version";
    case StatusCode::kBadHeader:
      return "bad header";
    case StatusCode::kBadCrc:
      return "bad crc";
    case StatusCode::kCapacityExceeded:
      return "capacity exceeded";
    case StatusCode::kBadTensor:
      return "bad tensor";
    case StatusCode::kBadLayer:
      return "bad layer";
    case StatusCode::kBadBlobReference:
      return "bad blob reference";
    case StatusCode::kBadQuantisation:
      return "bad quantisation";
    case StatusCode::kBadOutputs:
      return "bad outputs";
    case StatusCode::kArenaTooSmall:
      return "arena too small";
    case StatusCode::kBadInput:
      return "bad input";
    case StatusCode::kNotReady:
      return "not ready";
  }
  return "unknown";
}

}  // namespace parallax::perception
