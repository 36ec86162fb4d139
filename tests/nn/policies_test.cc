#include "vild/nn/policies.h"

#include <gtest/gtest.h>

namespace vild::nn {
namespace {

GaussianPolicy MakePolicy() {
  PolicyOptions o;
  o.obs_dim = 17;
  o.act_dim = 6;
  GaussianPolicy p(o);
  torch::NoGradGuard no_grad;
  p->log_std.copy_(torch::tensor({{-0.5f, 0.0f, 0.3f, -25.0f, 3.0f, 1.0f}}));  // two entries outside [-20, 2]
  return p;
}

// A rollout step (one row, no autograd) takes loops instead of LibTorch ops: same mean, clamped log-std and
// sample as the batched path, to 1e-6.
TEST(GaussianPolicyRowTest, OneRowMeanLogStdAndSampleEqualTheBatchedPathTo1e6) {
  GaussianPolicy policy = MakePolicy();
  torch::manual_seed(5);
  const torch::Tensor x = torch::randn({1, 17});  // (1, 17)
  torch::NoGradGuard no_grad;
  const DiagGaussian row = policy->forward(x);
  const DiagGaussian two = policy->forward(x.repeat({2, 1}));  // (2, 6): LibTorch's path
  EXPECT_LT((row.mean - two.mean.slice(0, 0, 1)).abs().max().item<double>(), 1e-6);
  EXPECT_LT((row.log_std - two.log_std.slice(0, 0, 1)).abs().max().item<double>(), 1e-7);
  EXPECT_FLOAT_EQ(row.log_std[0][3].item<float>(), -20.0f);
  EXPECT_FLOAT_EQ(row.log_std[0][4].item<float>(), 2.0f);
  auto g1 = at::detail::createCPUGenerator(9), g2 = at::detail::createCPUGenerator(9);
  const torch::Tensor a = policy->Act(x, /*deterministic=*/false, g1);  // (1, 6)
  const torch::Tensor b = row.Sample(g2);                               // (1, 6)
  EXPECT_LT((a - b).abs().max().item<double>(), 1e-6);
  EXPECT_TRUE(policy->Act(x, /*deterministic=*/true, g1).equal(row.mean));
}

}  // namespace
}  // namespace vild::nn
