#include "vild/rl/trpo.h"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "../testing/on_policy_runs.h"
#include "../testing/point_env.h"
#include "../testing/policy_eval.h"

namespace vild::rl {
namespace {

using testing_util::Collect;
using testing_util::PointEnv;

TEST(ConjugateGradientTest, Solves3x3SpdSystemTo1e6) {
  const torch::Tensor a = torch::tensor({4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0}, torch::kFloat64).view({3, 3});
  const torch::Tensor b = torch::tensor({1.0, 2.0, 3.0}, torch::kFloat64);
  const torch::Tensor x = ConjugateGradient([&](const torch::Tensor& v) { return a.matmul(v); }, b, 10, 1e-20);
  EXPECT_LT((a.matmul(x) - b).abs().max().item<double>(), 1e-6);
  // Exact in n = 3 iterations (up to rounding).
  const torch::Tensor x3 = ConjugateGradient([&](const torch::Tensor& v) { return a.matmul(v); }, b, 3, 0.0);
  EXPECT_LT((x3 - x).abs().max().item<double>(), 1e-9);
}

// The Fisher of a Gaussian policy, built explicitly: mean parameters get (1/N) sum_i J_i^T diag(1/sigma^2) J_i
// (J_i the Jacobian of the mean at sample i), each log-std entry gets 2, cross terms vanish.
// Parameters: the Fisher method, the policy mean (tanh or linear).
class FisherTest : public testing::TestWithParam<std::tuple<std::string, std::string>> {};

TEST_P(FisherTest, FisherVectorProductMatchesExplicitFisherOnTinyNetTo1e5) {
  const EnvSpec spec = PointEnv::MakeSpec();
  TrpoConfig cfg;
  cfg.hidden = {3};
  cfg.damping = 0.1;
  cfg.fisher = std::get<0>(GetParam());
  cfg.policy_mean = std::get<1>(GetParam());
  Trpo trpo(spec, cfg, 1);
  {
    torch::NoGradGuard g;
    trpo.policy()->log_std.fill_(-0.3);
  }
  const torch::Tensor obs = torch::randn({5, 2}, trpo.generator());
  const std::vector<torch::Tensor> params = trpo.policy()->parameters();
  int64_t p_count = 0;
  for (const auto& p : params) p_count += p.numel();
  torch::Tensor fisher = torch::zeros({p_count, p_count});
  const double inv_var = std::exp(0.6);  // 1 / sigma^2
  for (int64_t i = 0; i < obs.size(0); ++i) {
    const torch::Tensor mean = trpo.policy()->forward(obs.slice(0, i, i + 1)).mean;  // (1, 2)
    for (int64_t d = 0; d < mean.size(1); ++d) {
      const auto grads = torch::autograd::grad({mean[0][d]}, params, {}, true, false, /*allow_unused=*/true);
      std::vector<torch::Tensor> parts;
      for (size_t k = 0; k < grads.size(); ++k) {
        parts.push_back(grads[k].defined() ? grads[k].reshape(-1) : torch::zeros({params[k].numel()}));
      }
      const torch::Tensor j = torch::cat(parts);  // (P)
      fisher += torch::outer(j, j) * inv_var / static_cast<double>(obs.size(0));
    }
  }
  // log_std is the policy's first parameter.
  for (int64_t d = 0; d < 2; ++d) fisher[d][d] += 2.0;
  // "reference": 2 more on the next N x act_dim - act_dim = 8 entries (W0's 6, b0's first 2) of the P = 19.
  if (cfg.fisher == "reference") {
    for (int64_t e = 2; e < 10; ++e) fisher[e][e] += 2.0;
  }
  const torch::Tensor v = torch::randn({p_count}, trpo.generator());
  const torch::Tensor expected = fisher.matmul(v) + cfg.damping * v;
  const torch::Tensor got = trpo.FisherVectorProduct(obs, v);
  EXPECT_LT((got - expected).abs().max().item<double>(), 1e-5 * std::max(1.0, expected.abs().max().item<double>()));
}

INSTANTIATE_TEST_SUITE_P(Methods, FisherTest,
                         testing::Combine(testing::Values("analytic", "reference", "double-backprop"),
                                          testing::Values("tanh", "linear")));

// On the paper's 2 x 100 tanh policy the forward-mode analytic product equals the Hessian of the mean KL.
TEST(TrpoTest, AnalyticFisherEqualsDoubleBackpropOnPaperNetTo1e5) {
  const EnvSpec spec = PointEnv::MakeSpec();
  TrpoConfig analytic, backprop;
  backprop.fisher = "double-backprop";
  Trpo a(spec, analytic, 3), b(spec, backprop, 3);
  const torch::Tensor obs = torch::randn({64, 2}, a.generator());  // (64, obs_dim)
  int64_t p_count = 0;
  for (const auto& p : a.policy()->parameters()) p_count += p.numel();
  const torch::Tensor v = torch::randn({p_count}, a.generator());  // (P)
  const auto fa = a.FisherOperator(obs), fb = b.FisherOperator(obs);
  const torch::Tensor ga = fa(v), gb = fb(v);
  EXPECT_LT((ga - gb).abs().max().item<double>(), 1e-5 * (1 + gb.abs().max().item<double>()));
  EXPECT_TRUE(fa(v).equal(ga)) << "the operator is reusable: same v, same product";
  TrpoConfig bad;
  bad.fisher = "exact";
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(TrpoTest, AcceptedStepHasKlAtMost1p5TimesMaxKl) {
  PointEnv env;
  TrpoConfig cfg;
  Trpo trpo(env.spec(), cfg, 3);
  OnPolicyCollector collector(env, 3);
  int accepted = 0;
  for (int it = 0; it < 5; ++it) {
    const TrpoMetrics m = trpo.Update(Collect(trpo, collector));
    if (m.step_fraction > 0) {
      ++accepted;
      EXPECT_LE(m.kl, 1.5 * cfg.max_kl) << "iteration " << it;
      EXPECT_GT(m.kl, 0.0);
      EXPECT_GT(m.surrogate_after, m.surrogate_before);
    }
  }
  // A line search that never accepts a step would pass the checks above vacuously (issue 32).
  EXPECT_GE(accepted, 4) << "of 5 iterations on the point task, at least 4 take a step";
}

// Untrained, the greedy policy barely moves (return ~-40); a sign error or a broken gradient keeps it there or
// worse. TRPO reaches better than -6 within 30 iterations (measured: -1.9).
TEST(TrpoTest, LearnsPointTaskFromMinus40ToBetterThanMinus6In30Iterations) {
  PointEnv env;
  TrpoConfig cfg;
  cfg.gamma = 0.99;
  Trpo trpo(env.spec(), cfg, 7);
  OnPolicyCollector collector(env, 7);
  const double before = testing_util::GreedyReturnOnPointEnv(*trpo.policy(), 20, 1000);
  for (int it = 0; it < 30; ++it) trpo.Update(Collect(trpo, collector));
  const double after = testing_util::GreedyReturnOnPointEnv(*trpo.policy(), 20, 1000);
  std::printf("  TRPO on the point task: greedy return %.2f -> %.2f\n", before, after);
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -6.0);
}

// testing_util::ExpectLogStdMinHoldsStdAtOrAbove0p7 on TRPO (measured without a floor: 0.60 after 30 iterations).
TEST(TrpoTest, LogStdMinHoldsStdAtOrAbove0p7Over30Iterations) {
  testing_util::ExpectLogStdMinHoldsStdAtOrAbove0p7<Trpo>([](double log_std_min) {
    TrpoConfig cfg;
    cfg.gamma = 0.99;
    cfg.log_std_min = log_std_min;
    return cfg;
  });
}

// The metrics of `iterations` updates on the point task, seed 11, with `threads` update threads.
std::vector<double> RunIterations(int iterations, int threads) {
  return testing_util::RunPointIterations<Trpo, TrpoConfig>(iterations, threads, [](const TrpoMetrics& m) {
    return std::vector<double>{m.surrogate_before, m.surrogate_after, m.kl, m.value_loss, m.explained_variance};
  });
}

TEST(TrpoTest, SameSeedGivesIdenticalMetricsForThreeIterations) {
  EXPECT_EQ(RunIterations(3, 2), RunIterations(3, 2));
}

// update_threads = 2 runs the value step beside the policy step: five iterations bit for bit as one thread.
TEST(TrpoTest, TwoUpdateThreadsGiveTheMetricsOfOneForFiveIterations) {
  EXPECT_EQ(RunIterations(5, 1), RunIterations(5, 2));
}

TEST(TrpoTest, SaveLoadRoundTripGivesIdenticalActionsAndNextUpdate) {
  PointEnv env;
  Trpo a(env.spec(), TrpoConfig{}, 5);
  OnPolicyCollector collector(env, 5);
  a.Update(Collect(a, collector));
  const OnPolicyBatch batch = Collect(a, collector);  // before saving: it advances a's generator
  std::stringstream buffer;
  {
    torch::serialize::OutputArchive ar;
    a.Save(ar);
    ar.save_to(buffer);
  }
  Trpo b(env.spec(), TrpoConfig{}, 99);
  {
    torch::serialize::InputArchive ar;
    ar.load_from(buffer);
    b.Load(ar);
  }
  const torch::Tensor obs = torch::randn({10, 2});
  EXPECT_TRUE(torch::equal(a.policy()->forward(obs).mean, b.policy()->forward(obs).mean));
  const TrpoMetrics ma = a.Update(batch), mb = b.Update(batch);
  EXPECT_EQ(ma.surrogate_after, mb.surrogate_after);
  EXPECT_EQ(ma.value_loss, mb.value_loss);
}

TEST(TrpoConfigTest, ValidateNamesFieldAndValue) {
  TrpoConfig cfg;
  cfg.max_kl = -1;
  try {
    cfg.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trpo.max_kl must be > 0, got -1"), std::string::npos) << e.what();
  }
  cfg = TrpoConfig{};
  cfg.activation = "sigmoid";
  EXPECT_THROW(cfg.Validate(), std::invalid_argument);
  cfg = TrpoConfig{};
  cfg.log_std_min = 2.0;
  try {
    cfg.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trpo.log_std_min must be in [-20, 2), got 2"), std::string::npos) << e.what();
  }
  cfg = TrpoConfig{};
  cfg.policy_mean = "relu";
  const std::string error = testing_util::ErrorOf([&] { cfg.Validate(); });
  EXPECT_NE(error.find("trpo.policy_mean must be 'tanh' or 'linear', got relu"), std::string::npos) << error;
}

}  // namespace
}  // namespace vild::rl
