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
  // Once per drain pass, after the queued records, whether or not there were any: a sink
  // that also receives (DDS commands) takes its input here. Default: nothing.
  virtual void poll() {}
};

}  // namespace parallax::telemetry
