#include "firmware/peer/peer.hpp"
// inject here
int peer() {
  return 2;
}
