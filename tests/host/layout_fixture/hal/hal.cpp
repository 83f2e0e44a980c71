#include "hal/hal.hpp"
int hal_value() {
  return 3;
}
