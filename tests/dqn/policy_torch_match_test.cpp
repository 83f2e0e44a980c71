// The firmware's fixed-size Eigen inference matches libtorch to 1e-5 on 1000 random states,
// for the plain network, a dueling one folded into the 7-32-32-5 file form and the motion
// state's 12-input network; and the exported file round-trips through the firmware loader.
#include <gtest/gtest.h>

#include <filesystem>

#include "tools/dqn/trainer.hpp"

namespace parallax::dqn {
namespace {

double worst_diff(bool dueling, bool via_file, bool motion = false) {
  torch::manual_seed(dueling ? 5 : 4);
  at::set_num_threads(1);
  const int n = static_cast<int>(motion ? control::kMotionStateSize : control::kStateSize);
  QNet net(32, dueling, n);
  const control::PolicyMeta meta = control::make_policy_meta(
      {}, {}, motion ? control::policy_flags(false, true, true, true, true, true) : 0U);
  control::Policy p;
  if (via_file) {
    const std::string path = ::testing::TempDir() + "torch_match.pxpl";
    EXPECT_EQ(write_policy_file(path, to_policy_weights(net), meta), "");
    static std::array<std::uint8_t, control::kPolicyMaxFileBytes + 1> buf{};
    EXPECT_EQ(p.load_file(path.c_str(), buf), control::PolicyStatus::kOk);
    std::filesystem::remove(path);
  } else {
    p.set(to_policy_weights(net), meta);
  }
  torch::Tensor s = torch::rand({1000, n});
  s.select(1, 6).mul_(2).sub_(1);
  const torch::Tensor q = net->forward(s).detach().contiguous();
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    control::PolicyState st{};
    for (int k = 0; k < n; ++k)
      st[static_cast<std::size_t>(k)] = s[i][k].item<float>();
    const control::QValues fq = p.q_values(st);
    for (int a = 0; a < 5; ++a)
      worst = std::max(worst,
                       std::fabs(double{fq[static_cast<std::size_t>(a)]} - q[i][a].item<double>()));
    EXPECT_EQ(static_cast<int64_t>(p.greedy_action(st)), q[i].argmax().item<int64_t>());
  }
  return worst;
}

TEST(PolicyTorchMatch, PlainNetworkWithin1e5) {
  EXPECT_LT(worst_diff(false, true), 1e-5);
}
TEST(PolicyTorchMatch, DuelingFoldedWithin1e5) {
  EXPECT_LT(worst_diff(true, false), 1e-5);
}
TEST(PolicyTorchMatch, MotionNetworkThroughItsFileWithin1e5) {
  EXPECT_LT(worst_diff(false, true, true), 1e-5);
}

}  // namespace
}  // namespace parallax::dqn
