// Writes a hand-made .pxpl for plumbing tests of parallax-fw (never a shipped model): it
// turns toward the goal (heading error, state[6]) and away from a near obstacle straight
// ahead (state[2]). Not trained, not good — only a valid policy file with sensible signs.
//
//   parallax_make_test_policy OUT.pxpl [--grid]
// --grid: the same weights, flagged to read the occupancy grid and plan subgoals
// (kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal) instead of the sector memory.
#include <cstdio>
#include <cstring>
#include <vector>

#include "firmware/control/policy.hpp"

int main(int argc, char** argv) {
  using namespace parallax::control;
  const bool grid = argc == 3 && std::strcmp(argv[2], "--grid") == 0;
  if (argc != 2 && !grid) {
    std::fprintf(stderr, "usage: parallax_make_test_policy OUT.pxpl [--grid]\n");
    return 2;
  }
  PolicyWeights w;
  // Hidden units (inputs are the raw state: offset 0, scale 1):
  //   h0 = relu(s6 - 0.03)  goal a little left     h1 = relu(-s6 - 0.03)  a little right
  //   h2 = relu(s6 - 0.15)  goal far left          h3 = relu(-s6 - 0.15)  far right
  //   h4 = relu(0.3 - s2)   obstacle ahead within 1.5 m
  //   h5 = 1                bias carrier
  w.w1(0, 6) = 1;
  w.b1(0) = -0.03F;
  w.w1(1, 6) = -1;
  w.b1(1) = -0.03F;
  w.w1(2, 6) = 1;
  w.b1(2) = -0.15F;
  w.w1(3, 6) = -1;
  w.b1(3) = -0.15F;
  w.w1(4, 2) = -1;
  w.b1(4) = 0.3F;
  w.b1(5) = 1;
  for (int i = 0; i < 6; ++i)
    w.w2(i, i) = 1;  // second layer: identity on the six units
  // Actions: 0 hard left, 1 left, 2 straight, 3 right, 4 hard right.
  w.w3(2, 5) = 0.5F;
  w.w3(1, 0) = 10;
  w.w3(0, 2) = 20;
  w.w3(3, 1) = 10;
  w.w3(4, 3) = 20;
  w.w3(0, 4) = 12;  // obstacle ahead: hard left
  const PolicyMeta meta = make_policy_meta(
      StateConfig{}, ActionConfig{},
      grid ? kPolicyFlagOccupancyGrid | kPolicyFlagSubgoal : kPolicyFlagSectorMemory);
  std::vector<std::uint8_t> out(kPolicyFileBytes);
  if (serialize_policy(w, meta, out) != kPolicyFileBytes) return 1;
  std::FILE* f = std::fopen(argv[1], "wb");
  if (f == nullptr || std::fwrite(out.data(), 1, out.size(), f) != out.size()) return 1;
  std::fclose(f);
  return 0;
}
