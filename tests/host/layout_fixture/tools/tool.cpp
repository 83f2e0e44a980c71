#include "tools/tool.hpp"
#include "firmware/high/high.hpp"
#include "firmware/low/used_by_tool.hpp"
int tool() {
  return high();
}
