// Hands the WHEEL_CMD key (firmware/can/SECOC.md) to every simulated CAN node. A node
// whose cipher refuses the key would refuse every command; the mission must not start
// that way, so the first refusal stops here with an error naming the node.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "firmware/can/secoc.hpp"

namespace parallax::sim {

// Node: anything with `bool set_key(const can::SecOcKey&)` (MotorController; fakes in tests).
template <class Node>
bool key_nodes(std::span<Node* const> nodes, const can::SecOcKey& key, std::string& error) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!nodes[i]->set_key(key)) {
      error = "motor controller " + std::to_string(i) +
              " refused the CAN key (mbed TLS could not set up AES-128-CMAC): not starting";
      return false;
    }
  }
  return true;
}

}  // namespace parallax::sim
