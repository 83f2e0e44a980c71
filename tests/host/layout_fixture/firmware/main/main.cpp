#include "firmware/high/high.hpp"
#include "hal/board.hpp"
int main() {
  return high() + open_board() == 0 ? 0 : 1;
}
