#include "firmware/low/low.hpp"
// inject here
int low() {
  return 1;
}
