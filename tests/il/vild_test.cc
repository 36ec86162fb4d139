#include "vild/il/vild.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/csv.h"
#include "../testing/errors.h"
#include "../testing/point_env.h"
#include "../testing/point_expert.h"
#include "vild/config/rl_config.h"
#include "vild/data/generator.h"
#include "vild/env/wrappers.h"
#include "vild/il/vild_run.h"
#include "vild/rl/agent.h"
#include "vild/rl/trainer.h"

namespace vild::il {
namespace {

namespace fs = std::filesystem;
using testing_util::PointEnv;

// A hand-made dataset: 1-D state and action, demonstrator k with rows_per_k[k] rows (episodes of 2 rows).
data::Dataset TinyDemos(const std::vector<int64_t>& rows_per_k, int64_t act_dim = 1) {
  const auto k_count = static_cast<int64_t>(rows_per_k.size());
  data::Dataset d;
  d.meta.env_id = "Tiny";
  d.meta.obs_dim = 1;
  d.meta.act_dim = act_dim;
  d.meta.source = "tiny";
  int32_t episode = 0;
  for (int64_t k = 0; k < k_count; ++k) {
    d.demonstrators.push_back({"k" + std::to_string(k), "", std::nullopt, std::nullopt});
    for (int64_t i = 0; i < rows_per_k[static_cast<size_t>(k)]; ++i) {
      d.observations.push_back(0.1f * static_cast<float>(i % 7) - 0.3f);
      for (int64_t j = 0; j < act_dim; ++j) {
        d.actions.push_back(0.2f * static_cast<float>(i % 5) - 0.4f + 0.1f * static_cast<float>(k + j));
      }
      d.demonstrator.push_back(static_cast<int32_t>(k));
      d.episode.push_back(episode);
      d.step.push_back(static_cast<int32_t>(i % 2));
      d.terminated.push_back(i % 2 == 1 ? 1 : 0);
      d.truncated.push_back(0);
      if (i % 2 == 1) ++episode;
    }
  }
  return d;
}

// K demonstrators with `rows` rows each.
data::Dataset TinyDemos(int64_t k_count, int64_t rows, int64_t act_dim = 1) {
  return TinyDemos(std::vector<int64_t>(static_cast<size_t>(k_count), rows), act_dim);
}

// q_psi with mean tanh(b_k) and log-std l_k (all weights zero), a zero reward net (logit 0), log c given.
void SetKnownParameters(Vild& v, const std::vector<float>& mean_b, const std::vector<float>& log_std,
                        const std::vector<float>& log_c) {
  torch::NoGradGuard no_grad;
  for (auto& p : v.reward_net()->parameters()) p.zero_();
  for (auto& p : v.q_psi()->named_parameters()) {
    if (p.key() == "mean_w" || p.key() == "std_w") p.value().zero_();
  }
  for (auto& p : v.q_psi()->named_parameters(/*recurse=*/false)) {
    if (p.key() == "mean_b") p.value().copy_(torch::tensor(mean_b).view({-1, 1}));
    if (p.key() == "std_b") p.value().copy_(torch::tensor(log_std).view({-1, 1}));
  }
  v.noise_model()->log_c.copy_(torch::tensor(log_c).view({-1, 1}));
}

// The q_psi loss of §2.5 step 1 by hand, in double, for one action dim with a constant reward r.
double HandPosteriorLoss(const std::vector<double>& u, const std::vector<int>& k, const std::vector<double>& eps,
                         const std::vector<double>& mean_b, const std::vector<double>& log_std,
                         const std::vector<double>& log_c, double r, double alpha, bool laplace) {
  const size_t b = u.size();
  double sum_log_q = 0, sum_err = 0, min_c = 1e300, l2_mu = 0, l2_ls = 0;
  for (size_t i = 0; i < b; ++i) {
    const double mu = std::tanh(mean_b[size_t(k[i])]), ls = log_std[size_t(k[i])], sd = std::exp(ls);
    const double c = std::exp(log_c[size_t(k[i])]) + 1e-8;
    min_c = std::min(min_c, c);
    l2_mu += mu * mu;
    l2_ls += ls * ls;
    for (double sign : {1.0, -1.0}) {
      const double raw = mu + sign * sd * eps[i], a = std::tanh(raw);
      sum_log_q += -0.5 * eps[i] * eps[i] - 0.5 * std::log(2 * M_PI) - ls - std::log(1 - a * a + 1e-8);
      sum_err += laplace ? std::abs(u[i] - a) / c : 0.5 * (u[i] - a) * (u[i] - a) / c;
    }
  }
  const double n2 = 2.0 * static_cast<double>(b);
  const double objective = (r - alpha * sum_log_q / n2) / 1.0 / 1.0;  // / d_a / psi_coef
  return (-objective + sum_err / n2) * min_c + 1e-3 * (l2_mu / double(b) + l2_ls / double(b));
}

class PosteriorLossTest : public testing::TestWithParam<std::string> {};

TEST_P(PosteriorLossTest, EqualsHandComputedValueOnTwoRowsTo1e5) {
  VildConfig cfg;
  cfg.noise_model = GetParam();
  Vild v(TinyDemos(2, 4), cfg, "trpo", 1000, 3);
  SetKnownParameters(v, {0.2f, -0.3f}, {std::log(0.5f), std::log(0.2f)}, {std::log(0.1f), std::log(0.4f)});
  const torch::Tensor obs = torch::tensor({0.1f, -0.2f}).view({2, 1});
  const torch::Tensor u = torch::tensor({0.3f, -0.9f}).view({2, 1});
  const torch::Tensor k = torch::tensor({0, 1}, torch::kLong);
  const torch::Tensor eps = torch::tensor({0.5f, -1.0f}).view({2, 1});
  const double got = v.PosteriorLoss(obs, u, k, eps, 1e-4).item<double>();
  const double want = HandPosteriorLoss({0.3, -0.9}, {0, 1}, {0.5, -1.0}, {0.2, -0.3}, {std::log(0.5), std::log(0.2)},
                                        {std::log(0.1), std::log(0.4)}, 2.5, 1e-4, GetParam() == "laplace");
  EXPECT_NEAR(got, want, 1e-5 * std::abs(want)) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(NoiseModels, PosteriorLossTest, testing::Values("gaussian", "laplace"));

TEST(PosteriorLossTest, ReportsTheBatchMeanSigmaOfPoint35ForSigmas05And02) {
  Vild v(TinyDemos(2, 4), VildConfig{}, "trpo", 1000, 3);
  SetKnownParameters(v, {0.2f, -0.3f}, {std::log(0.5f), std::log(0.2f)}, {std::log(0.1f), std::log(0.4f)});
  const torch::Tensor obs = torch::tensor({0.1f, -0.2f}).view({2, 1});
  const torch::Tensor u = torch::tensor({0.3f, -0.9f}).view({2, 1});
  const torch::Tensor k = torch::tensor({0, 1}, torch::kLong);
  double mean_std = 0;
  v.PosteriorLoss(obs, u, k, torch::zeros({2, 1}), 1e-4, &mean_std);
  EXPECT_NEAR(mean_std, 0.35, 1e-6);
}

TEST(NoiseLossTest, GaussianAndLaplaceEqualHandComputedValuesTo1e6) {
  for (const std::string model : {"gaussian", "laplace"}) {
    VildConfig cfg;
    cfg.noise_model = model;
    Vild v(TinyDemos(2, 4), cfg, "trpo", 1000, 3);
    SetKnownParameters(v, {0, 0}, {0, 0}, {std::log(0.1f), std::log(0.4f)});
    const torch::Tensor u = torch::tensor({0.3f, -0.9f}).view({2, 1}), a = torch::tensor({0.1f, -0.2f}).view({2, 1});
    const double got = v.NoiseLoss(u, a, torch::tensor({0, 1}, torch::kLong)).item<double>();
    const double c0 = 0.1 + 1e-8, c1 = 0.4 + 1e-8, r0 = 0.2, r1 = -0.7, s = 1e-8;
    const double want =
        model == "gaussian"
            ? 0.5 * (0.5 * r0 * r0 / c0 + 0.5 * r1 * r1 / c1) - 0.5 * s * s * 0.5 * (1 / c0 + 1 / c1) +
                  0.5 * 0.5 * (std::log(c0) + std::log(c1))
            : 0.5 * (std::abs(r0) / c0 + std::abs(r1) / c1) - std::sqrt(2 / M_PI) * s * 0.5 * (1 / c0 + 1 / c1) +
                  0.5 * (std::log(c0) + std::log(c1));
    EXPECT_NEAR(got, want, 1e-6) << model;
  }
}

TEST(RewardLossTest, LinearAndLogSigmoidEqualHandValuesWithZeroNet) {
  // A zero reward net: logit 0, so r = 2.5 (linear) and each BCE term is log 2; the penalty is lambda (|grad| = 0).
  for (const std::string loss : {"linear", "log-sigmoid"}) {
    VildConfig cfg;
    cfg.disc.loss = loss;
    Vild v(TinyDemos(2, 4), cfg, "trpo", 1000, 3);
    SetKnownParameters(v, {0, 0}, {0, 0}, {0, 0});
    const torch::Tensor s = torch::zeros({2, 1}), a = torch::zeros({2, 1}), w = torch::tensor({1.0f, 0.5f});
    VildMetrics m;
    v.UpdateReward(s, a, w, torch::zeros({3, 1}), torch::zeros({3, 1}), &m);
    const double want = loss == "linear" ? -(0.75 * 2.5 - 2.5) : 0.75 * std::log(2.0) + std::log(2.0);
    EXPECT_NEAR(m.reward_loss, want, 1e-6) << loss;
    EXPECT_NEAR(m.gradient_penalty, 10.0, 1e-6) << loss;
  }
}

// With SAC the q_psi and reward steps form their gradient from two half-batches (nn/sharded.h). Against the
// one-piece steps of an on-policy Vild with the same parameters and generator state: the same parameters after
// a step and the same metrics, to 1e-5 (odd batch sizes, IS weights, both losses).
void CopyState(Vild& from, Vild& to) {
  torch::NoGradGuard no_grad;
  auto copy = [](torch::nn::Module& a, torch::nn::Module& b) {
    const auto pa = a.parameters(), pb = b.parameters();
    ASSERT_EQ(pa.size(), pb.size());
    for (size_t i = 0; i < pa.size(); ++i) pb[i].copy_(pa[i]);
  };
  copy(*from.reward_net(), *to.reward_net());
  copy(*from.q_psi(), *to.q_psi());
  copy(*from.noise_model(), *to.noise_model());
  to.generator().set_state(from.generator().get_state());
}

double MaxRelativeDiff(torch::nn::Module& a, torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  double worst = 0.0;
  for (size_t i = 0; i < pa.size(); ++i) {
    const double scale = std::max(1e-3, pa[i].abs().max().item<double>());
    worst = std::max(worst, (pa[i] - pb[i]).abs().max().item<double>() / scale);
  }
  return worst;
}

TEST(VildShardedTest, HalfBatchStepsEqualOnePieceStepsTo1e5) {
  for (const std::string loss : {"linear", "log-sigmoid"}) {
    VildConfig cfg;
    cfg.disc.loss = loss;
    cfg.disc.activation = "relu";
    cfg.posterior_std = "parameter";  // the same q_psi in both modes
    cfg.disc.batch_size = 7;
    Vild whole(TinyDemos(3, 6, 2), cfg, "trpo", 1000, 3);
    Vild halves(TinyDemos(3, 6, 2), cfg, "sac", 1000, 3);
    {
      torch::NoGradGuard no_grad;
      auto gen = at::detail::createCPUGenerator(9);
      for (auto& p : whole.reward_net()->parameters()) p.uniform_(-1, 1, gen);  // not the x0.1 output scale
    }
    CopyState(whole, halves);
    const torch::Tensor index = torch::tensor({0, 4, 7, 9, 12, 15, 17}, torch::kLong);
    const PosteriorStep qa = whole.UpdatePosterior(index, 1e-4), qb = halves.UpdatePosterior(index, 1e-4);
    EXPECT_NEAR(qa.loss, qb.loss, 1e-5 * std::max(1.0, std::abs(qa.loss))) << loss;
    EXPECT_NEAR(qa.mean_std, qb.mean_std, 1e-6) << loss;
    EXPECT_LT(MaxRelativeDiff(*whole.q_psi(), *halves.q_psi()), 1e-5) << loss;

    torch::manual_seed(2);
    const torch::Tensor ds = torch::randn({7, 1}), da = torch::randn({7, 2}), w = torch::rand({7});
    const torch::Tensor as = torch::randn({5, 1}), aa = torch::randn({5, 2});
    CopyState(whole, halves);
    VildMetrics ma, mb;
    whole.UpdateReward(ds, da, w, as, aa, &ma);
    halves.UpdateReward(ds, da, w, as, aa, &mb);
    EXPECT_LT(MaxRelativeDiff(*whole.reward_net(), *halves.reward_net()), 1e-5) << loss;
    EXPECT_NEAR(ma.reward_loss, mb.reward_loss, 1e-5) << loss;
    EXPECT_NEAR(ma.gradient_penalty, mb.gradient_penalty, 1e-5 * std::max(1.0, ma.gradient_penalty)) << loss;
    EXPECT_NEAR(ma.demo_reward, mb.demo_reward, 1e-5) << loss;
    EXPECT_NEAR(ma.agent_reward, mb.agent_reward, 1e-5) << loss;
  }
}

// update_threads only decides whether the halves run side by side: 1 and 2 give the same numbers, bit for bit.
TEST(VildShardedTest, OneAndTwoUpdateThreadsGiveIdenticalCallsFor20Calls) {
  std::vector<std::vector<double>> runs;
  for (const int threads : {1, 2}) {
    VildConfig cfg;
    cfg.disc.update_threads = threads;
    cfg.disc.batch_size = 16;
    Vild v(TinyDemos(3, 40, 2), cfg, "sac", 1000, 5);
    torch::manual_seed(1);
    const torch::Tensor obs = torch::randn({32, 1}), act = torch::randn({32, 2});
    std::vector<double> out;
    for (int i = 0; i < 20; ++i) {
      const VildMetrics m = v.DiscriminatorCall(obs, act, i, 0.2);
      out.insert(out.end(), {m.posterior_loss, m.noise_loss, m.reward_loss, m.gradient_penalty, m.demo_reward});
    }
    for (const auto& q : v.Quality()) out.insert(out.end(), q.c.begin(), q.c.end());
    runs.push_back(out);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST(NoiseModelTest, OmegaAloneConvergesToEachDemonstratorsResidualVarianceWithin2Percent) {
  VildConfig cfg;
  const int64_t k_count = 3, n = 512, da = 2;
  Vild v(TinyDemos(k_count, 4, da), cfg, "trpo", 1000, 5);  // log c = -1 for every (k, d)
  const std::vector<double> sigma = {0.1, 0.5, 1.0};
  at::Generator gen = at::detail::createCPUGenerator(9);
  std::vector<torch::Tensor> residual_parts, k_parts;
  for (int64_t k = 0; k < k_count; ++k) {
    residual_parts.push_back(at::randn({n, da}, gen, torch::kFloat32) * sigma[size_t(k)]);
    k_parts.push_back(torch::full({n}, k, torch::kLong));
  }
  const torch::Tensor residual = torch::cat(residual_parts), k = torch::cat(k_parts);  // (3n, da), (3n)
  const torch::Tensor a = torch::zeros_like(residual);
  torch::optim::Adam opt(v.noise_model()->parameters(), torch::optim::AdamOptions(0.05));
  for (int i = 0; i < 1000; ++i) {
    opt.zero_grad();
    v.NoiseLoss(residual, a, k).backward();
    opt.step();
  }
  const auto q = v.Quality();
  for (int64_t kk = 0; kk < k_count; ++kk) {
    for (int64_t d = 0; d < da; ++d) {
      const double want = residual_parts[size_t(kk)].select(1, d).pow(2).mean().item<double>();  // ML variance
      EXPECT_NEAR(q[size_t(kk)].c[size_t(d)], want, 0.02 * want) << "k " << kk << " dim " << d;
    }
  }
}

// IS fixture: K = 4 demonstrators of 300 rows, known log c (so known p~).
class ImportanceSamplingTest : public testing::Test {
 protected:
  static data::Dataset Demos() { return TinyDemos(4, 300); }
  static void SetC(Vild& v) {
    torch::NoGradGuard no_grad;
    v.noise_model()->log_c.copy_(torch::tensor({std::log(0.01f), std::log(0.05f), std::log(0.2f), std::log(1.0f)})
                                     .view({4, 1}));
  }
};

TEST_F(ImportanceSamplingTest, ProposalIsInverseGeometricMeanOfC) {
  Vild v(Demos(), VildConfig{}, "trpo", 1000, 1);
  SetC(v);
  const std::vector<double> p = v.Proposal();
  const double z = 1 / 0.01 + 1 / 0.05 + 1 / 0.2 + 1.0;
  EXPECT_NEAR(p[0], (1 / 0.01) / z, 1e-6);
  EXPECT_NEAR(p[3], 1.0 / z, 1e-6);
}

TEST_F(ImportanceSamplingTest, DrawFrequenciesPassChiSquareAtP001AndWeightsAreTruncated) {
  Vild v(Demos(), VildConfig{}, "trpo", 1000, 1);
  SetC(v);
  const std::vector<double> p = v.Proposal();
  const auto& ranges = v.demos().ranges;
  std::vector<double> counts(4, 0.0);
  int64_t total = 0;
  for (int batch = 0; batch < 400; ++batch) {
    const IsBatch is = v.ImportanceSample();
    for (int64_t i = 0; i < is.index.size(0); ++i) {
      const int64_t row = is.index[i].item<int64_t>();
      const auto k = static_cast<size_t>(v.demos().k[row].item<int64_t>());
      ASSERT_GE(row, ranges[k].begin);
      ASSERT_LT(row, ranges[k].end);
      ASSERT_NEAR(is.weight[i].item<double>(), std::min(1.0, 1.0 / (4 * p[k])), 1e-6) << "k " << k;
      counts[k] += 1;
      ++total;
    }
  }
  double chi2 = 0;
  for (size_t k = 0; k < 4; ++k) {
    const double expected = p[k] * static_cast<double>(total);
    chi2 += (counts[k] - expected) * (counts[k] - expected) / expected;
  }
  EXPECT_LT(chi2, 16.27) << "chi-square with 3 degrees of freedom, critical value at p = 0.001";
}

TEST_F(ImportanceSamplingTest, ReferenceArithmeticRepeatsRowsWithoutReplacementOptionNever) {
  for (const std::string draw : {"reference", "without-replacement"}) {
    VildConfig cfg;
    cfg.is_draw = draw;
    Vild v(Demos(), cfg, "trpo", 1000, 2);
    SetC(v);
    int64_t duplicates = 0;
    for (int batch = 0; batch < 50; ++batch) {
      const IsBatch is = v.ImportanceSample();
      std::set<int64_t> seen;
      for (int64_t i = 0; i < is.index.size(0); ++i) duplicates += seen.insert(is.index[i].item<int64_t>()).second ? 0 : 1;
    }
    if (draw == "reference") {
      EXPECT_GT(duplicates, 0) << "the reference index arithmetic draws in effect with replacement (§4.7)";
    } else {
      EXPECT_EQ(duplicates, 0);
    }
  }
}

TEST_F(ImportanceSamplingTest, UntruncatedAndUnitModesGiveTheirWeights) {
  for (const std::string mode : {"untruncated", "unit"}) {
    VildConfig cfg;
    cfg.importance_sampling = mode;
    Vild v(Demos(), cfg, "trpo", 1000, 2);
    SetC(v);
    const std::vector<double> p = v.Proposal();
    const IsBatch is = v.ImportanceSample();
    for (int64_t i = 0; i < is.index.size(0); ++i) {
      const auto k = static_cast<size_t>(v.demos().k[is.index[i].item<int64_t>()].item<int64_t>());
      const double want = mode == "unit" ? 1.0 : 1.0 / (4 * p[k]);
      ASSERT_NEAR(is.weight[i].item<double>(), want, 1e-5 * want) << mode;
    }
  }
}

TEST_F(ImportanceSamplingTest, RewardSharesAre55_35_9_2PercentTruncatedAndQuartersUntruncated) {
  // p~ = (100, 20, 5, 1) / 126; truncated: min(p~, 1/4) normalised = (0.25, 20/126, 5/126, 1/126) / sum.
  const double z = 126.0, sum = 0.25 + 26.0 / z;
  const std::vector<double> truncated = {0.25 / sum, (20 / z) / sum, (5 / z) / sum, (1 / z) / sum};
  EXPECT_NEAR(truncated[0], 0.5478, 1e-4);  // the hand value the test name rounds
  for (const std::string mode : {"truncated", "untruncated", "unit", "none"}) {
    VildConfig cfg;
    cfg.importance_sampling = mode;
    Vild v(Demos(), cfg, "trpo", 1000, 1);
    SetC(v);
    const auto q = v.Quality();
    for (size_t k = 0; k < 4; ++k) {
      const double want = mode == "truncated" ? truncated[k] : mode == "unit" ? v.Proposal()[k] : 0.25;
      EXPECT_NEAR(q[k].reward_share, want, 1e-6) << mode << " k " << k;  // log c is float32
    }
  }
}

// Without IS the demonstration term's batch is uniform over pairs, so k's share is its block's size: 1/2, 1/4, 1/8, 1/8.
TEST(ImportanceSamplingShareTest, NoneSharesFollowUnequalBlocks50_25_12p5_12p5PercentAndTheUniformBatch) {
  VildConfig cfg;
  cfg.importance_sampling = "none";
  Vild v(TinyDemos({400, 200, 100, 100}), cfg, "trpo", 1000, 5);
  const std::vector<double> want = {0.5, 0.25, 0.125, 0.125};
  std::vector<double> drawn(4, 0.0);
  double total = 0.0;
  for (int batch = 0; batch < 200; ++batch) {
    const torch::Tensor index = v.UniformIndex();  // (B) the batch the "none" mode's reward step uses
    for (int64_t i = 0; i < index.size(0); ++i) {
      drawn[static_cast<size_t>(v.demos().k[index[i].item<int64_t>()].item<int64_t>())] += 1.0;
    }
    total += static_cast<double>(index.size(0));
  }
  const auto q = v.Quality();
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(q[k].reward_share, want[k], 1e-12) << "k " << k;
    EXPECT_NEAR(drawn[k] / total, want[k], 0.01) << "k " << k;  // 51,200 draws: 3 standard errors < 0.7 %
  }
}

TEST(VildScheduleTest, QStepsDropFromTenToOneAfterAQuarterOfTraining) {
  Vild v(TinyDemos(2, 8), VildConfig{}, "trpo", 4000, 1);
  const torch::Tensor s = torch::zeros({8, 1}), a = torch::zeros({8, 1});
  EXPECT_EQ(v.DiscriminatorCall(s, a, 1000, 1e-4).q_steps, 10);
  EXPECT_EQ(v.DiscriminatorCall(s, a, 1001, 1e-4).q_steps, 1);
  Vild sac(TinyDemos(2, 8), VildConfig{}, "sac", 4000, 1);
  EXPECT_EQ(sac.DiscriminatorCall(s, a, 10, 1e-4).q_steps, 1);
}

TEST(VildConfigTest, ValidateNamesFieldAndValue) {
  VildConfig c;
  c.importance_sampling = "sometimes";
  EXPECT_THAT(testing_util::ErrorOf([&] { c.Validate(); }), testing::HasSubstr("vild.importance_sampling"));
  c = VildConfig{};
  c.disc.negative_reward = true;  // only meaningful for the log-sigmoid loss
  EXPECT_THAT(testing_util::ErrorOf([&] { c.Validate(); }), testing::HasSubstr("negative_reward"));
  c = VildConfig{};
  c.demo_pairing = "previous-state";
  EXPECT_THAT(testing_util::ErrorOf([&] { c.Validate(); }),
              testing::HasSubstr("vild.demo_pairing must be aligned or next-state, got previous-state"));
}

// --- End to end on the point task: a proportional expert, 4 demonstrators of clearly different noise ---

using testing_util::PointExpert;

data::Dataset PointDemos(const std::vector<double>& levels) {
  PointExpert expert;
  PointEnv env;
  data::GeneratorConfig g;
  g.levels = levels;
  g.min_pairs = 300;
  g.seed = 4;
  return data::GenerateDemonstrations(g, expert, env);
}

rl::AgentConfigs SmallAgents() {
  rl::AgentConfigs a;
  a.sac.random_steps = 200;
  a.sac.update_after = 100;
  a.sac.batch_size = 64;
  return a;
}

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vild_il_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

double GreedyReturn(rl::Agent& agent, int episodes) {
  PointEnv env;
  env.Seed(123);
  return rl::EvaluateGreedy([&](const double* o, double* a) { agent.ActGreedy(o, a); }, env, episodes).mean_return;
}

struct PointRun {
  Vild* vild = nullptr;  // owned by the learner
  std::unique_ptr<VildLearner> learner;
  std::unique_ptr<rl::Trainer> trainer;
};

// `vild_total`: the run length VILD schedules for (its q_step switch), 0 = `steps`; a run stopped early for a
// resume keeps the full run's schedule.
PointRun MakePointRun(const data::Dataset& demos, const VildConfig& cfg, const std::string& algo, int64_t steps,
                      const std::string& dir, uint64_t seed, int64_t vild_total = 0) {
  PointRun r;
  // The run set-up's wrapping: the agent acts in [-1, 1] and its executed actions get VILD's noise.
  auto env = std::make_unique<ActionNoise>(std::make_unique<RescaleAction>(std::make_unique<PointEnv>()),
                                           cfg.execution_noise);
  auto agent = rl::MakeAgent(algo, std::move(env), SmallAgents(), seed);
  r.learner = std::make_unique<VildLearner>(
      std::make_unique<Vild>(demos, cfg, algo, vild_total > 0 ? vild_total : steps, seed), demos, dir);
  r.vild = &r.learner->vild();
  rl::TrainerConfig t;
  t.total_steps = steps;
  t.eval_every = 400;
  t.eval_episodes = 3;
  t.checkpoint_every = 400;
  t.out_dir = dir;
  r.trainer = std::make_unique<rl::Trainer>(t, std::move(agent), std::make_unique<PointEnv>(), seed);
  r.trainer->set_reward_learner(r.learner.get());
  return r;
}

// A CI-sized run: q_psi's sigma and the c_k must settle in a few hundred steps (the paper's 3e-4 takes ~1M env
// steps; with it q_psi's samples stay spread toward +-1 and the reward favours saturated actions).
VildConfig FastConfig() {
  VildConfig cfg;
  cfg.noise_lr = 0.01;
  cfg.posterior_lr = 0.01;
  return cfg;
}

TEST(VildEndToEndTest, TrpoRanksFourDemonstratorsByNoiseWithSpearman1) {
  const data::Dataset demos = PointDemos({0.05, 0.3, 0.6, 1.0});
  PointRun run = MakePointRun(demos, FastConfig(), "trpo", 20000, "", 11);
  run.vild->PretrainPosterior();
  run.trainer->Run();
  const QualityReport report = MakeQualityReport(*run.vild, demos, run.trainer->steps());
  EXPECT_DOUBLE_EQ(report.spearman_noise, 1.0) << FormatQualityTable(report, demos);
}

TEST(VildEndToEndTest, SacRanksDemonstratorsAndLearnsThePointTaskFromMinus30ToBetterThanMinus8In5000Steps) {
  const data::Dataset demos = PointDemos({0.05, 0.3, 0.6, 1.0});
  VildConfig cfg = FastConfig();
  cfg.disc.batch_size = 64;  // the SAC batch of SmallAgents(): a CI-sized run
  PointRun run = MakePointRun(demos, cfg, "sac", 5000, "", 11);
  run.vild->PretrainPosterior();
  const double before = GreedyReturn(run.trainer->agent(), 10);
  run.trainer->Run();
  const QualityReport report = MakeQualityReport(*run.vild, demos, run.trainer->steps());
  EXPECT_DOUBLE_EQ(report.spearman_noise, 1.0) << FormatQualityTable(report, demos);
  const double after = GreedyReturn(run.trainer->agent(), 10);
  // Untrained about -30, the expert about -4: a reward with the wrong sign or a broken q_psi stays far below -8.
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -8.0) << "before " << before;
}

TEST(VildEndToEndTest, SameSeedGivesIdenticalCAndPolicy) {
  const data::Dataset demos = PointDemos({0.05, 0.5});
  auto run = [&] {
    PointRun r = MakePointRun(demos, VildConfig{}, "trpo", 3000, "", 5);
    r.vild->PretrainPosterior();
    r.trainer->Run();
    std::vector<double> out;
    for (const auto& q : r.vild->Quality()) out.insert(out.end(), q.c.begin(), q.c.end());
    double a[2];
    const double obs[2] = {0.3, -0.6};
    r.trainer->agent().ActGreedy(obs, a);
    out.insert(out.end(), {a[0], a[1]});
    return out;
  };
  EXPECT_EQ(run(), run());
}

// The reference code logs the range of the reward it hands to RL ("[D] min / max"); so do we, per logged row.
TEST(VildLearnerTest, LogsTheRlRewardRangeInsideTheLinearBoundsZeroToFive) {
  const data::Dataset demos = PointDemos({0.05, 0.5});
  const std::string dir = TempDir("reward_range");
  PointRun run = MakePointRun(demos, VildConfig{}, "trpo", 1200, dir, 3);
  run.vild->PretrainPosterior();
  run.trainer->Run();
  std::ifstream in(dir + "/progress.csv");
  std::string line;
  std::getline(in, line);
  const auto header = testing_util::SplitCsvLine(line);
  const auto col = [&](const std::string& key) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), key) - header.begin());
  };
  const size_t lo = col("vild/rl_reward_min"), hi = col("vild/rl_reward_max"), mean = col("vild/agent_reward");
  ASSERT_LT(hi, header.size()) << line;
  int rows = 0;
  while (std::getline(in, line)) {
    const auto f = testing_util::SplitCsvLine(line);
    if (f.size() <= hi || f[lo].empty()) continue;
    const double r_min = std::stod(f[lo]), r_max = std::stod(f[hi]), r_mean = std::stod(f[mean]);
    EXPECT_GT(r_min, 0.0) << line;
    EXPECT_LT(r_min, r_max) << line;
    EXPECT_LT(r_max, 5.0) << line;
    // The batch mean before the last reward step lies in (about) the range after it.
    EXPECT_LT(r_mean, r_max + 0.5) << line;
    ++rows;
  }
  EXPECT_GE(rows, 2);
  fs::remove_all(dir);
}

class VildResumeTest : public testing::TestWithParam<std::string> {};

TEST_P(VildResumeTest, SixHundredPlusResumeEqualsTwelveHundredStraight) {
  const std::string algo = GetParam();
  const data::Dataset demos = PointDemos({0.05, 0.5});
  const std::string straight_dir = TempDir(algo + "_straight"), split_dir = TempDir(algo + "_split");
  auto finish = [](PointRun& r) {
    std::vector<double> out;
    for (const auto& q : r.vild->Quality()) out.insert(out.end(), q.c.begin(), q.c.end());
    const torch::Tensor rw = r.vild->Reward(torch::tensor({0.3f, -0.1f}).view({1, 2}), torch::tensor({0.5f, 0.2f}).view({1, 2}));
    out.push_back(rw.item<double>());
    return out;
  };
  VildConfig cfg;
  cfg.disc.batch_size = 64;
  PointRun straight = MakePointRun(demos, cfg, algo, 1200, straight_dir, 8);
  straight.vild->PretrainPosterior();
  straight.trainer->Run();
  {
    PointRun first = MakePointRun(demos, cfg, algo, 600, split_dir, 8, /*vild_total=*/1200);
    first.vild->PretrainPosterior();
    first.trainer->Run();
  }
  PointRun resumed = MakePointRun(demos, cfg, algo, 1200, split_dir, 8);
  resumed.trainer->Run(/*resume=*/true);
  EXPECT_EQ(finish(resumed), finish(straight));
  EXPECT_EQ(resumed.trainer->eval_history(), straight.trainer->eval_history());
  EXPECT_TRUE(fs::exists(split_dir + "/demonstrator_quality.json"));
  auto lines = [](const std::string& path) {
    std::ifstream in(path);
    std::vector<std::string> out;
    for (std::string l; std::getline(in, l);) out.push_back(l);
    return out;
  };
  // The ranking log: rows after the checkpoint are dropped on resume, so both runs log the same rows.
  EXPECT_EQ(lines(split_dir + "/demonstrator_quality.csv"), lines(straight_dir + "/demonstrator_quality.csv"));
  fs::remove_all(straight_dir);
  fs::remove_all(split_dir);
}

INSTANTIATE_TEST_SUITE_P(Algos, VildResumeTest, testing::Values("trpo", "sac"));

TEST(VildResumeTest, ResumeUnderTheFiveColumnRankingLogAddsRewardShareAndKeepsEachValueInItsColumn) {
  const data::Dataset demos = PointDemos({0.05, 0.5});
  const std::string dir = TempDir("old_ranking_header");
  VildConfig cfg;
  cfg.disc.batch_size = 64;
  {
    PointRun first = MakePointRun(demos, cfg, "trpo", 600, dir, 8, /*vild_total=*/1200);
    first.vild->PretrainPosterior();
    first.trainer->Run();
  }
  // The file as a binary without the reward_share column wrote it: drop the last column.
  const std::string csv = dir + "/demonstrator_quality.csv";
  std::vector<std::string> old_rows;
  {
    std::ifstream in(csv);
    for (std::string l; std::getline(in, l);) old_rows.push_back(l.substr(0, l.rfind(',')));
  }
  ASSERT_EQ(old_rows.front(), "total_timesteps,k,name,c_mean,rank");
  const int64_t old_last = std::stoll(old_rows.back().substr(0, old_rows.back().find(',')));
  {
    std::ofstream out(csv, std::ios::trunc);
    for (const auto& l : old_rows) out << l << "\n";
  }
  PointRun resumed = MakePointRun(demos, cfg, "trpo", 1200, dir, 8);
  resumed.trainer->Run(/*resume=*/true);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "total_timesteps,k,name,c_mean,rank,reward_share");
  int old_seen = 0, new_seen = 0;
  for (std::string l; std::getline(in, l);) {
    const auto f = testing_util::SplitCsvLine(l);
    ASSERT_EQ(f.size(), 6u) << l;
    const int64_t steps = std::stoll(f[0]);
    EXPECT_GE(std::stoi(f[4]), 1) << l;  // the rank stays under "rank"
    if (f[5].empty()) {
      ++old_seen;
      EXPECT_LE(steps, old_last) << l;
    } else {
      ++new_seen;
      EXPECT_GT(steps, old_last) << l;
      EXPECT_GT(std::stod(f[5]), 0.0) << l;
      EXPECT_LE(std::stod(f[5]), 1.0) << l;
    }
  }
  EXPECT_EQ(old_seen, static_cast<int>(old_rows.size()) - 1);
  EXPECT_GT(new_seen, 0);
  fs::remove_all(dir);
}

TEST(VildRunConfigTest, LunarLanderResolvesToPpoLogSigmoidNegativeRewardsWithoutPenalty) {
  const std::string dir = VILD_TEST_CONFIG_DIR;
  const config::RlRunConfig c = config::LoadVildConfig(dir + "/vild.yaml", dir, "LunarLanderContinuous-v2", "");
  EXPECT_EQ(c.algo, "ppo");
  EXPECT_EQ(c.disc.loss, "log-sigmoid");
  EXPECT_TRUE(c.disc.negative_reward);
  EXPECT_EQ(c.disc.gp_lambda, 0.0);
  EXPECT_EQ(c.agent.ppo.kl_stop, "after_step");  // configs/ppo.yaml: the reference code's early stop
  EXPECT_EQ(c.vild.demo_pairing, "next-state");  // the reference's (s_{t+1}, u_t) LunarLander pairs
  const config::RlRunConfig h = config::LoadVildConfig(dir + "/vild.yaml", dir, "HalfCheetah-v2", "");
  EXPECT_EQ(h.algo, "trpo");
  EXPECT_EQ(h.disc.gp_lambda, 10.0);
  EXPECT_EQ(h.vild.importance_sampling, "truncated");
  EXPECT_EQ(h.agent.trpo.fisher, "reference");  // configs/trpo.yaml: the reference code's Fisher-vector product
  EXPECT_EQ(h.vild.demo_pairing, "aligned");
  config::RlRunConfig o = h;
  EXPECT_THAT(testing_util::ErrorOf([&] { config::ApplyOverride(o, "vild.q_stepz=3"); }),
              testing::HasSubstr("unknown key 'vild.q_stepz'"));
  EXPECT_THAT(testing_util::ErrorOf([&] { config::ApplyOverride(o, "vild.noise_model=cauchy"); }),
              testing::HasSubstr("vild.noise_model"));
  config::ApplyOverride(o, "vild.importance_sampling=none");
  const config::RlRunConfig back = config::FromYaml(config::ToYaml(o), "roundtrip");
  EXPECT_EQ(back.vild.importance_sampling, "none");
  EXPECT_EQ(back.il, "vild");
}

}  // namespace
}  // namespace vild::il
