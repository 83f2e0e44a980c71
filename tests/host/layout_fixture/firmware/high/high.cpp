#include "firmware/high/high.hpp"
#include "firmware/low/used_by_high.hpp"
#include "firmware/peer/peer.hpp"
// inject here
int high() {
  return low() + peer() + hal_value();
}
