#include <cstdio>

#include "tools/dqn/trainer.hpp"

namespace parallax::dqn {
namespace {
template <typename M>
void copy_to(const torch::Tensor& t, M& m) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  const float* p = c.data_ptr<float>();
  for (Eigen::Index r = 0; r < m.rows(); ++r)
    for (Eigen::Index k = 0; k < m.cols(); ++k)
      m(r, k) = p[r * m.cols() + k];
}
// l1's weight [32, n] → w1 (the first seven columns) and w1_motion (the rest, n = 12).
void copy_l1_to(const torch::Tensor& t, control::PolicyWeights& w) {
  const torch::Tensor c = t.detach().to(torch::kFloat32).contiguous();
  const float* p = c.data_ptr<float>();
  const auto n = static_cast<Eigen::Index>(c.size(1));
  for (Eigen::Index r = 0; r < w.w1.rows(); ++r) {
    for (Eigen::Index k = 0; k < w.w1.cols(); ++k)
      w.w1(r, k) = p[r * n + k];
    for (Eigen::Index k = w.w1.cols(); k < n; ++k)
      w.w1_motion(r, k - w.w1.cols()) = p[r * n + k];
  }
}
}  // namespace

void load_policy_weights(QNet& net, const control::PolicyWeights& w) {
  torch::NoGradGuard ng;
  auto put = [](torch::Tensor& t, const auto& m) {
    const torch::Tensor c = t.contiguous();
    float* p = c.data_ptr<float>();
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      for (Eigen::Index k = 0; k < m.cols(); ++k)
        p[r * m.cols() + k] = m(r, k);
    t.copy_(c);
  };
  {
    const torch::Tensor c = net->l1->weight.contiguous();
    float* p = c.data_ptr<float>();
    const auto n = static_cast<Eigen::Index>(c.size(1));
    for (Eigen::Index r = 0; r < w.w1.rows(); ++r) {
      for (Eigen::Index k = 0; k < w.w1.cols(); ++k)
        p[r * n + k] = w.w1(r, k);
      for (Eigen::Index k = w.w1.cols(); k < n; ++k)
        p[r * n + k] = w.w1_motion(r, k - w.w1.cols());
    }
    net->l1->weight.copy_(c);
  }
  put(net->l1->bias, w.b1);
  put(net->l2->weight, w.w2);
  put(net->l2->bias, w.b2);
  put(net->l3->weight, w.w3);
  put(net->l3->bias, w.b3);
}

control::PolicyWeights to_policy_weights(QNet& net) {
  torch::NoGradGuard ng;
  control::PolicyWeights w;
  copy_l1_to(net->l1->weight, w);
  copy_to(net->l1->bias, w.b1);
  copy_to(net->l2->weight, w.w2);
  copy_to(net->l2->bias, w.b2);
  if (!net->dueling) {
    copy_to(net->l3->weight, w.w3);
    copy_to(net->l3->bias, w.b3);
    return w;
  }
  // Q = V + A − mean(A) is linear in the last hidden layer: fold into one layer (in double).
  const torch::Tensor wa = net->l3->weight.to(torch::kFloat64);
  const torch::Tensor ba = net->l3->bias.to(torch::kFloat64);
  const torch::Tensor wv = net->value->weight.to(torch::kFloat64);
  const torch::Tensor bv = net->value->bias.to(torch::kFloat64);
  const torch::Tensor wq = wa - wa.mean(0, true) + wv;
  const torch::Tensor bq = ba - ba.mean() + bv;
  copy_to(wq.to(torch::kFloat32), w.w3);
  copy_to(bq.to(torch::kFloat32), w.b3);
  return w;
}

std::string write_policy_file(const std::string& path, const control::PolicyWeights& w,
                              const control::PolicyMeta& m) {
  std::array<std::uint8_t, control::kPolicyMaxFileBytes> buf{};
  const std::size_t n = control::serialize_policy(w, m, buf);
  if (n == 0) return "serialize_policy failed";
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return "cannot open " + path;
  const bool ok = std::fwrite(buf.data(), 1, n, f) == n;
  if (std::fclose(f) != 0 || !ok) return "cannot write " + path;
  return {};
}

}  // namespace parallax::dqn
