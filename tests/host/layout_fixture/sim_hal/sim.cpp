#include "sim_hal/sim.hpp"
#include "firmware/high/high.hpp"
int sim() {
  return backend() + high();
}
