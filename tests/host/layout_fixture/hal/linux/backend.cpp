#include "hal/linux/backend.hpp"
int backend() {
  return hal_value();
}
