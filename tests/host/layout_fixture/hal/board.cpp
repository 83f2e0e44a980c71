#include "hal/board.hpp"
#include "hal/linux/backend.hpp"
int open_board() {
  return backend();
}
