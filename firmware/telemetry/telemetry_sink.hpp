// Where drained telemetry goes. Called from the drain thread only; may block and allocate
// (it is off the control path), but should not.
#pragma once

#include "firmware/telemetry/telemetry_record.hpp"

namespace parallax::telemetry {

class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  virtual void write(const TelemetryRecord& r) = 0;
  virtual void flush() = 0;
};

}  // namespace parallax::telemetry
