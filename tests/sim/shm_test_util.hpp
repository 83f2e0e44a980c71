// Shared-memory names for the sim_link tests: the process id in the name keeps test
// programs that run side by side (ctest -j) off each other's segments.
#pragma once

#include <unistd.h>

#include <string>

namespace parallax::sim::test {

// prefix, this process's id, then tag ("trust-" + "4711" + "m").
inline std::string unique_shm_name(const char* prefix, const char* tag) {
  std::string n = prefix;  // (appended piecewise: GCC 12 warns falsely on a + b + c here)
  n += std::to_string(getpid());
  n += tag;
  return n;
}

}  // namespace parallax::sim::test
