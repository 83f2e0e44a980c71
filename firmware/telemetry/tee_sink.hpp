// Several sinks behind one (the drain thread has one): JSON lines and DDS side by side.
// Fixed capacity in the type, sinks owned elsewhere; records go to each in add() order.
#pragma once

#include <array>
#include <cstddef>

#include "firmware/telemetry/telemetry_sink.hpp"

namespace parallax::telemetry {

template <std::size_t N>
class TeeSink final : public TelemetrySink {
 public:
  // Init only. False when full (the sink is not added).
  bool add(TelemetrySink& s) {
    if (count_ == N) return false;
    sinks_[count_++] = &s;
    return true;
  }
  [[nodiscard]] std::size_t size() const { return count_; }

  void write(const TelemetryRecord& r) override {
    for (std::size_t i = 0; i < count_; ++i)
      sinks_[i]->write(r);
  }
  void flush() override {
    for (std::size_t i = 0; i < count_; ++i)
      sinks_[i]->flush();
  }
  void poll() override {
    for (std::size_t i = 0; i < count_; ++i)
      sinks_[i]->poll();
  }

 private:
  std::array<TelemetrySink*, N> sinks_{};
  std::size_t count_ = 0;
};

}  // namespace parallax::telemetry
