// sim_hal/runner/key_nodes.hpp: the simulator's start hands the CAN key to each motor
// controller and stops at the first that refuses it, naming it, instead of running a
// mission whose wheels refuse every command.
#include "sim_hal/runner/key_nodes.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string>

namespace parallax::sim {
namespace {

struct FakeNode {
  bool accepts = true;
  int calls = 0;
  can::SecOcKey got{};
  bool set_key(const can::SecOcKey& key) {
    ++calls;
    got = key;
    return accepts;
  }
};

can::SecOcKey test_key() {
  can::SecOcKey k{};
  for (std::size_t i = 0; i < k.size(); ++i)
    k[i] = static_cast<std::uint8_t>(i + 1);
  return k;
}

TEST(KeyNodes, ARefusedKeyStopsTheStartWithAnErrorNamingTheNode) {
  FakeNode left;
  FakeNode right{.accepts = false};
  std::array<FakeNode*, 2> nodes{&left, &right};
  std::string error;
  EXPECT_FALSE(key_nodes(std::span<FakeNode* const>(nodes), test_key(), error));
  EXPECT_NE(error.find("motor controller 1 refused the CAN key"), std::string::npos) << error;
  EXPECT_NE(error.find("not starting"), std::string::npos) << error;
}

TEST(KeyNodes, TheFirstRefusalStopsBeforeTheOtherNodesAreKeyed) {
  FakeNode left{.accepts = false};
  FakeNode right;
  std::array<FakeNode*, 2> nodes{&left, &right};
  std::string error;
  EXPECT_FALSE(key_nodes(std::span<FakeNode* const>(nodes), test_key(), error));
  EXPECT_NE(error.find("motor controller 0"), std::string::npos) << error;
  EXPECT_EQ(right.calls, 0);
}

TEST(KeyNodes, EveryNodeGetsTheKeyWhenAllAccept) {
  FakeNode left;
  FakeNode right;
  std::array<FakeNode*, 2> nodes{&left, &right};
  std::string error;
  EXPECT_TRUE(key_nodes(std::span<FakeNode* const>(nodes), test_key(), error)) << error;
  EXPECT_TRUE(error.empty());
  EXPECT_EQ(left.got, test_key());
  EXPECT_EQ(right.got, test_key());
}

}  // namespace
}  // namespace parallax::sim
