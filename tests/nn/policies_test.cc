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

// The saturation diagnostic counts mean entries whose pre-tanh value exceeds 3 in magnitude: none for a fresh
// policy (output layer x 0.1), exactly 2 of 6 dims when the output bias is (5, 0, -5, 0, 0, 2.9) and weights are 0.
TEST(GaussianPolicyTest, MeanSaturationIsZeroFreshAndTwoSixthsWithBiasesPlusMinus5) {
  GaussianPolicy policy = MakePolicy();
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({64, 17});  // (64, 17)
  EXPECT_EQ(MeanSaturation(policy->forward(x).mean), 0.0);
  {
    torch::NoGradGuard no_grad;
    auto params = policy->named_parameters();
    params["mean.output.weight"].zero_();
    params["mean.output.bias"].copy_(torch::tensor({5.0f, 0.0f, -5.0f, 0.0f, 0.0f, 2.9f}));
  }
  EXPECT_NEAR(MeanSaturation(policy->forward(x).mean), 2.0 / 6.0, 1e-7);
}

// policy_mean "linear": the mean is the net's output itself (output bias (5, 0, -5, 0, 0, 2.9), weights 0 give
// exactly 5 and -5 where the tanh mean gives tanh 5), on the batched and the one-row path; 3 of 6 entries lie beyond
// the bound; unknown names throw.
TEST(GaussianPolicyTest, LinearMeanIsTheNetOutputFiveWhereTanhMeanIsTanhFive) {
  PolicyOptions o;
  o.obs_dim = 17;
  o.act_dim = 6;
  o.tanh_mean = ParsePolicyMean("linear");
  GaussianPolicy linear(o);
  GaussianPolicy bounded = MakePolicy();
  for (GaussianPolicy* p : {&linear, &bounded}) {
    torch::NoGradGuard no_grad;
    auto params = (*p)->named_parameters();
    params["mean.output.weight"].zero_();
    params["mean.output.bias"].copy_(torch::tensor({5.0f, 0.0f, -5.0f, 0.0f, 0.0f, 2.9f}));
  }
  torch::manual_seed(3);
  const torch::Tensor x = torch::randn({4, 17});  // (4, 17)
  torch::NoGradGuard no_grad;
  const torch::Tensor batch = linear->forward(x).mean;                 // (4, 6)
  const torch::Tensor row = linear->forward(x.slice(0, 0, 1)).mean;    // (1, 6)
  EXPECT_FLOAT_EQ(batch[2][0].item<float>(), 5.0f);
  EXPECT_FLOAT_EQ(batch[2][2].item<float>(), -5.0f);
  EXPECT_FLOAT_EQ(row[0][0].item<float>(), 5.0f);
  EXPECT_FLOAT_EQ(row[0][5].item<float>(), 2.9f);
  EXPECT_FLOAT_EQ(bounded->forward(x).mean[2][0].item<float>(), std::tanh(5.0f));
  EXPECT_NEAR(MeanSaturation(batch), 3.0 / 6.0, 1e-7);  // 5, -5 and 2.9: the entries the env clips
  EXPECT_TRUE(ParsePolicyMean("tanh"));
  EXPECT_THROW(ParsePolicyMean("relu"), std::invalid_argument);
}

// SAC's antithetic pairs: R noise rows per state give the same samples and log-probs as the states repeated
// R times (to 1e-6), and the twin Q on (B states, R B actions) equals it on the repeated states.
TEST(SquashedGaussianPolicyTest, RepeatedNoiseRowsEqualRepeatedStatesTo1e6) {
  PolicyOptions o;
  o.obs_dim = 11;
  o.act_dim = 3;
  o.activation = Activation::kRelu;
  SquashedGaussianPolicy policy(o);
  TwinQ critic(11, 3, std::vector<int64_t>{100, 100}, Activation::kRelu);
  torch::manual_seed(4);
  const torch::Tensor obs = torch::randn({5, 11});                   // (5, 11)
  const torch::Tensor eps = torch::randn({5, 3});                    // (5, 3)
  const torch::Tensor eps2 = torch::cat({eps, -eps});                // (10, 3)
  const SquashedSample paired = policy->SampleWithNoise(obs, eps2);  // (10, 3)
  const SquashedSample repeated = policy->SampleWithNoise(obs.repeat({2, 1}), eps2);
  EXPECT_LT((paired.action - repeated.action).abs().max().item<double>(), 1e-6);
  EXPECT_LT((paired.log_prob - repeated.log_prob).abs().max().item<double>(), 1e-5);
  const TwinQValues q = critic->forward(obs, paired.action);
  const TwinQValues q_ref = critic->forward(obs.repeat({2, 1}), paired.action);
  EXPECT_LT((q.q1 - q_ref.q1).abs().max().item<double>(), 1e-6);
  EXPECT_LT((q.q2 - q_ref.q2).abs().max().item<double>(), 1e-6);
  EXPECT_THROW(policy->SampleWithNoise(obs, torch::randn({7, 3})), std::invalid_argument);
}

// Polyak averaging with tau 0.25 takes target 1 toward source 3 to 1.5; on two threads the same bits.
TEST(SoftUpdateTest, TauQuarterMovesOneTowardThreeToOneAndAHalfAndParallelEqualsSerial) {
  TwinQ source(6, 2, std::vector<int64_t>{16, 16}, Activation::kRelu);
  TwinQ serial(6, 2, std::vector<int64_t>{16, 16}, Activation::kRelu);
  TwinQ parallel(6, 2, std::vector<int64_t>{16, 16}, Activation::kRelu);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : source->parameters()) p.fill_(3.0);
    for (auto& p : serial->parameters()) p.fill_(1.0);
  }
  SoftUpdate(*serial, *source, 0.25);
  for (const auto& p : serial->parameters()) EXPECT_TRUE(p.eq(1.5f).all().item<bool>());
  torch::manual_seed(5);
  TwinQ random_source(6, 2, std::vector<int64_t>{16, 16}, Activation::kRelu);
  HardUpdate(*parallel, *serial);
  SoftUpdate(*serial, *random_source, 0.005);
  SoftUpdate(*parallel, *random_source, 0.005, /*parallel=*/true);
  const auto a = serial->parameters(), b = parallel->parameters();
  for (size_t i = 0; i < a.size(); ++i) EXPECT_TRUE(a[i].equal(b[i])) << "parameter " << i;
}

}  // namespace
}  // namespace vild::nn
