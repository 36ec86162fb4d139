// The adversarial baselines on the shared seam: the discriminator losses against hand-computed values, VAIL's dual
// step, learning on the point task, bit-identical resume, and the seam's contract (pre-noise actions stored).
#include "vild/il/adversarial.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "../testing/point_env.h"
#include "../testing/point_expert.h"
#include "vild/data/generator.h"
#include "vild/env/wrappers.h"
#include "vild/il/method.h"
#include "vild/rl/agent.h"
#include "vild/rl/on_policy.h"
#include "vild/rl/trainer.h"

namespace vild::il {
namespace {

namespace fs = std::filesystem;
using testing_util::PointEnv;

// --- losses on a tiny batch with a zero network (every logit 0) ---

DiscriminatorStep ZeroNetStep(DiscriminatorRule rule, const DiscriminatorBatch& batch) {
  auto net = std::make_shared<RewardNetImpl>(1, 1, std::vector<int64_t>{4}, nn::Activation::kTanh);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : net->parameters()) p.zero_();
  }
  DiscriminatorConfig c;
  c.gp_lambda = 0.0;
  DiscriminatorTrainer t(*net, rule, c, nn::Sharding{}, at::detail::createCPUGenerator(1));
  return t.Step(batch);
}

DiscriminatorBatch TwoByThree() {
  DiscriminatorBatch b;
  b.real_obs = torch::zeros({2, 1});
  b.real_actions = torch::zeros({2, 1});
  b.real_weight = torch::ones({2});
  b.fake_obs = torch::zeros({3, 1});
  b.fake_actions = torch::zeros({3, 1});
  return b;
}

TEST(DiscriminatorLossTest, GailLogisticLossOfZeroLogitsIsTwoLn2AndRewardLn2) {
  DiscriminatorConfig c;
  c.loss = "log-sigmoid";
  const DiscriminatorStep s = ZeroNetStep(DiscriminatorRule::FromConfig(c), TwoByThree());
  EXPECT_NEAR(s.loss, 2 * std::log(2.0), 1e-6);       // -log sigmoid(0) - log(1 - sigmoid(0))
  EXPECT_NEAR(s.real_reward, std::log(2.0), 1e-6);    // softplus(0)
}

TEST(DiscriminatorLossTest, MeIrlLinearLossOfZeroLogitsIsZeroWithRewardTwoPointFive) {
  const DiscriminatorStep s = ZeroNetStep(DiscriminatorRule::FromConfig(DiscriminatorConfig{}), TwoByThree());
  EXPECT_NEAR(s.loss, 0.0, 1e-7);  // -(mean 5 sigmoid(0) - mean 5 sigmoid(0))
  EXPECT_NEAR(s.real_reward, 2.5, 1e-6);
}

// AIRL: D = e^r / (e^r + pi^alpha), i.e. the logistic loss on r - alpha log pi with r = 5 sigmoid(0) = 2.5.
TEST(DiscriminatorLossTest, AirlLossIsCrossEntropyOfRMinusAlphaLogPiTo1e6) {
  DiscriminatorRule rule;
  rule.loss = DiscLoss::kLogistic;
  rule.bounded = true;
  DiscriminatorBatch b = TwoByThree();
  b.real_offset = torch::tensor({1.0f, -0.5f});
  b.fake_offset = torch::tensor({0.2f, 3.0f, -1.0f});
  auto softplus = [](double x) { return std::log1p(std::exp(x)); };
  const double real = (softplus(-(2.5 - 1.0)) + softplus(-(2.5 + 0.5))) / 2;
  const double fake = (softplus(2.5 - 0.2) + softplus(2.5 - 3.0) + softplus(2.5 + 1.0)) / 3;
  const DiscriminatorStep s = ZeroNetStep(rule, b);
  EXPECT_NEAR(s.loss, real + fake, 1e-6);
  EXPECT_NEAR(s.real_reward, 2.5, 1e-6);  // the RL reward is r alone
}

// --- the methods through the registry, on the point task ---

using testing_util::PointExpert;

data::Dataset ExpertDemos() {
  PointExpert expert;
  PointEnv env;
  data::GeneratorConfig g;
  g.levels = {0.01};
  g.min_pairs = 500;
  g.seed = 4;
  return data::GenerateDemonstrations(g, expert, env);
}

config::RlRunConfig PointConfig(const std::string& method, uint64_t seed) {
  config::RlRunConfig c;
  c.il = method;
  c.algo = "sac";
  c.env = "Point-test";
  c.seed = seed;
  const Method& m = FindMethod(method);
  if (m.options) c.options = m.options();
  if (m.defaults) m.defaults(c);
  c.disc.activation = "relu";
  c.disc.batch_size = 64;
  c.agent.sac.random_steps = 200;
  c.agent.sac.update_after = 100;
  c.agent.sac.batch_size = 64;
  return c;
}

struct PointRun {
  std::unique_ptr<rl::RewardLearner> learner;
  std::unique_ptr<rl::Trainer> trainer;
};

PointRun MakeRun(const config::RlRunConfig& c, const data::Dataset& demos, int64_t steps, const std::string& dir) {
  PointRun r;
  const MethodSetup setup{c, demos, PointEnv::MakeSpec(), dir};
  const Method& m = FindMethod(c.il);
  r.learner = m.learner(setup);
  const int contexts = m.contexts ? m.contexts(c) : 0;  // InfoGAIL: the run set-up's context wrapper
  auto env = [contexts]() -> std::unique_ptr<Env> {
    if (contexts == 0) return std::make_unique<PointEnv>();
    return std::make_unique<EpisodeContext>(std::make_unique<PointEnv>(), contexts);
  };
  auto agent = rl::MakeAgent(c.algo, env(), c.agent, c.seed);
  rl::TrainerConfig t;
  t.total_steps = steps;
  t.eval_every = 500;
  t.eval_episodes = 5;
  t.checkpoint_every = 500;
  t.out_dir = dir;
  r.trainer = std::make_unique<rl::Trainer>(t, std::move(agent), env(), c.seed);
  r.trainer->set_reward_learner(r.learner.get());
  return r;
}

double GreedyReturn(rl::Agent& agent) {
  PointEnv env;
  env.Seed(123);
  return rl::EvaluateGreedy([&](const double* o, double* a) { agent.ActGreedy(o, a); }, env, 10).mean_return;
}

class AdversarialLearningTest : public testing::TestWithParam<std::string> {};

// Untrained about -30, the expert about -4: a reward with the wrong sign or a broken update stays far below -8.
TEST_P(AdversarialLearningTest, SacLearnsThePointTaskFromExpertDataToBetterThanMinus8In5000Steps) {
  const data::Dataset demos = ExpertDemos();
  PointRun run = MakeRun(PointConfig(GetParam(), 11), demos, 5000, "");
  const double before = GreedyReturn(run.trainer->agent());
  run.trainer->Run();
  const double after = GreedyReturn(run.trainer->agent());
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -8.0) << GetParam() << ": before " << before;
}

INSTANTIATE_TEST_SUITE_P(Methods, AdversarialLearningTest, testing::Values("gail", "airl", "meirl", "vail"));

class AdversarialResumeTest : public testing::TestWithParam<std::string> {};

TEST_P(AdversarialResumeTest, SixHundredPlusResumeEqualsTwelveHundredStraight) {
  const data::Dataset demos = ExpertDemos();
  const std::string base = (fs::temp_directory_path() / ("vild_adv_" + GetParam() + std::to_string(::getpid()))).string();
  const config::RlRunConfig c = PointConfig(GetParam(), 8);
  PointRun straight = MakeRun(c, demos, 1200, base + "_straight");
  straight.trainer->Run();
  { MakeRun(c, demos, 600, base + "_split").trainer->Run(); }
  PointRun resumed = MakeRun(c, demos, 1200, base + "_split");
  resumed.trainer->Run(/*resume=*/true);
  EXPECT_EQ(resumed.trainer->eval_history(), straight.trainer->eval_history());
  const Method& m = FindMethod(GetParam());
  const int64_t contexts = m.contexts ? m.contexts(c) : 0;
  torch::Tensor obs = torch::zeros({1, 2 + contexts});  // (1, 2 + K): context 0 when the method has contexts
  obs[0][0] = 0.3f;
  obs[0][1] = -0.1f;
  if (contexts > 0) obs[0][2] = 1.0f;
  const torch::Tensor act = torch::tensor({0.5f, 0.2f}).view({1, 2});
  const rl::Experience probe{obs, act, obs, torch::zeros({1}), false};
  EXPECT_EQ(resumed.learner->Reward(probe).item<double>(), straight.learner->Reward(probe).item<double>());
  EXPECT_EQ(resumed.learner->LastMetrics(), straight.learner->LastMetrics());
  fs::remove_all(base + "_straight");
  fs::remove_all(base + "_split");
}

INSTANTIATE_TEST_SUITE_P(Methods, AdversarialResumeTest, testing::Values("gail", "airl", "vail", "infogail"));

// VAIL's dual step: beta rises while the bottleneck's KL exceeds I_c and falls (to no lower than 0) below it.
TEST(VailTest, DualStepRaisesBetaAboveIcAndLowersItBelow) {
  const data::Dataset demos = ExpertDemos();
  auto beta_after = [&](const std::string& ic, const std::string& beta0) {
    config::RlRunConfig c = PointConfig("vail", 3);
    c.algo = "trpo";
    for (auto& f : c.options->Fields()) {
      if (f.name == "info_constraint") f.set(ic);
      if (f.name == "beta_init") f.set(beta0);
      if (f.name == "dual_step") f.set("0.01");
    }
    const MethodSetup setup{c, demos, PointEnv::MakeSpec(), ""};
    auto learner = FindMethod("vail").learner(setup);
    const torch::Tensor obs = torch::randn({100, 2}), act = torch::randn({100, 2});
    learner->Update(rl::Experience{obs, act, obs, torch::zeros({100}), false}, rl::LearnerContext{0, 1e-4, nullptr});
    const rl::Metrics metrics = learner->LastMetrics();
    const std::map<std::string, double> m(metrics.begin(), metrics.end());
    return std::make_pair(m.at("vail/beta"), m.at("vail/kl"));
  };
  const auto [up, kl_up] = beta_after("0", "0");  // KL > 0 = I_c: beta grows from 0
  EXPECT_GT(kl_up, 0.0);
  EXPECT_GT(up, 0.0);
  const auto [down, kl_down] = beta_after("1000", "1");  // KL < 1000: beta falls from 1
  EXPECT_LT(down, 1.0);
  EXPECT_GE(down, 0.0);
}

// InfoGAIL's posterior Q(c | s, a) learns which context an agent's action came from: three contexts whose actions
// differ; after 200 batches (1000 posterior steps) it names the context of more than 95 % of the rows.
TEST(InfoGailTest, PosteriorIdentifiesThreeContextsFromTheirActionsAbove95Percent) {
  const data::Dataset demos = ExpertDemos();
  config::RlRunConfig c = PointConfig("infogail", 3);
  c.algo = "trpo";
  for (auto& f : c.options->Fields()) {
    if (f.name == "contexts") f.set("3");
    if (f.name == "posterior_lr") f.set("0.01");
  }
  auto learner = FindMethod("infogail").learner(MethodSetup{c, demos, PointEnv::MakeSpec(), ""});
  auto gen = at::detail::createCPUGenerator(4);
  const torch::Tensor centre = torch::tensor({0.8f, 0.0f, -0.8f, 0.0f, 0.0f, 0.8f}).view({3, 2});  // (K, da)
  double accuracy = 0.0;
  for (int it = 0; it < 200; ++it) {
    const torch::Tensor ctx = torch::randint(0, 3, {64}, gen, torch::kLong);                        // (B)
    const torch::Tensor x = at::rand({64, 2}, gen) * 2 - 1;                                          // (B, 2)
    const torch::Tensor obs = torch::cat({x, torch::one_hot(ctx, 3).to(torch::kFloat32)}, 1);       // (B, 2 + K)
    const torch::Tensor act = centre.index_select(0, ctx) + 0.1 * at::randn({64, 2}, gen);          // (B, 2)
    learner->Update(rl::Experience{obs, act, obs, torch::zeros({64}), false}, rl::LearnerContext{0, 1e-4, nullptr});
    for (const auto& [k, v] : learner->LastMetrics()) {
      if (k == "infogail/posterior_accuracy") accuracy = v;
    }
  }
  EXPECT_GT(accuracy, 0.95);
}

TEST(MethodRegistryTest, UnknownMethodListsTheRegisteredOnes) {
  try {
    FindMethod("gial");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    for (const char* m : {"'gial'", "airl", "bc", "bcd", "coteaching", "gail", "infogail", "meirl", "vail", "vild"}) {
      EXPECT_NE(msg.find(m), std::string::npos) << msg;
    }
  }
}

// --- the seam's contract: the agent stores its pre-noise action, the env executes a + sigma N(0, 1) ---

TEST(ActionNoiseTest, OnPolicyBatchStoresPreNoiseActionsWhileTheEnvMovesByTheNoisyOnesSigma0p05) {
  const double sigma = 0.05;
  ActionNoise env(std::make_unique<RescaleAction>(std::make_unique<PointEnv>()), sigma);
  rl::OnPolicyCollector collector(env, 5);
  nn::PolicyOptions o{2, 2, {8}, nn::Activation::kTanh, std::log(0.1)};  // small actions: no clamping at +-1
  nn::GaussianPolicy policy(o);
  auto gen = at::detail::createCPUGenerator(2);
  const rl::OnPolicyBatch batch = collector.Collect(*policy, 200, gen);
  // Point dynamics: x' = x + 0.1 clamp(u): the executed u is recoverable from the observations.
  const torch::Tensor executed = (batch.next_obs - batch.obs) / 0.1;               // (T, 2)
  const torch::Tensor noise = (executed - batch.actions).to(torch::kFloat64);      // (T, 2)
  const double std = noise.std().item<double>(), mean = noise.mean().item<double>();
  EXPECT_NEAR(std, sigma, 0.2 * sigma);  // ~400 draws
  EXPECT_NEAR(mean, 0.0, 0.01);
  // The noise is VILD's stream SeedFor(seed, 0xE7): the same seed replays it exactly.
  Rng replay(SeedFor(5, 0xE7));
  EXPECT_NEAR(noise[0][0].item<double>(), sigma * replay.Normal(), 1e-5);
}

}  // namespace
}  // namespace vild::il
