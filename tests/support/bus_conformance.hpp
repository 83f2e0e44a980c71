// One behavioural suite for every CAN transport: the user-space bus on the host and
// SocketCAN vcan0 inside the VM run the same tests, so "the firmware cannot tell them
// apart" is checked, not assumed. A binary instantiates it with a bus spec maker:
//   INSTANTIATE_TEST_SUITE_P(Udp, BusConformance, ::testing::Values(BusParam{...}));
#pragma once

#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "hal/can_bus.hpp"

namespace parallax::testing {

struct BusParam {
  std::string label;
  std::string (*spec)();  // the configuration string, e.g. "udp:conf-1234", "socketcan:vcan0"
  bool error_frames_loop_back = true;  // a node can inject error frames others see
};

class BusConformance : public ::testing::TestWithParam<BusParam> {
 protected:
  std::unique_ptr<hal::CanBus> open_node();
};

inline std::string param_name(const ::testing::TestParamInfo<BusParam>& info) {
  return info.param.label;
}

}  // namespace parallax::testing
