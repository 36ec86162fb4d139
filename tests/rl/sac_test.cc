#include "vild/rl/sac.h"

#include <chrono>
#include <cmath>
#include <functional>
#include <cstdio>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vild/env/registry.h"
#include "vild/rl/replay_buffer.h"
#include "vild/rl/trainer.h"

namespace vild::rl {
namespace {

// Warm-up and updates from step 100, small batches: fast enough for unit tests.
SacConfig FastConfig() {
  SacConfig cfg;
  cfg.random_steps = 100;
  cfg.update_after = 100;
  cfg.replay_capacity = 5000;
  cfg.batch_size = 64;
  return cfg;
}

using RewardHook = std::function<torch::Tensor(const torch::Tensor& obs, const torch::Tensor& act)>;

// Steps `sac` on `env` for `steps` steps (first reset seeded), returning the metrics of every update; `hook`, when
// given, replaces each replay batch's rewards before the update (as a reward learner does).
std::vector<SacMetrics> RunSteps(Sac& sac, Env& env, int64_t steps, uint64_t seed, const RewardHook& hook = nullptr) {
  std::vector<double> obs(env.obs_dim()), next_obs(env.obs_dim()), action(env.act_dim()),
      env_action(env.act_dim());
  std::vector<SacMetrics> out;
  env.Reset(obs, seed);
  for (int64_t t = 0; t < steps; ++t) {
    sac.Act(obs.data(), false, action.data());
    ScaleAction(env.spec(), action.data(), env_action.data());
    const StepResult r = env.Step(env_action, next_obs);
    sac.Observe(obs.data(), action.data(), r.reward, next_obs.data(), r.terminated, r.truncated);
    if (hook && sac.UpdateDue(sac.num_steps())) {
      ReplayBatch batch = sac.SampleBatch();
      batch.reward = hook(batch.obs, batch.action);
      out.push_back(sac.Update(batch));
    } else if (auto m = sac.MaybeUpdate(sac.num_steps())) {
      out.push_back(*m);
    }
    if (r.terminated || r.truncated) {
      env.Reset(obs);
    } else {
      obs = next_obs;
    }
  }
  return out;
}

void ExpectSameMetrics(const SacMetrics& a, const SacMetrics& b, const std::string& where) {
  EXPECT_EQ(a.critic_loss, b.critic_loss) << where;
  EXPECT_EQ(a.actor_loss, b.actor_loss) << where;
  EXPECT_EQ(a.ent_coef, b.ent_coef) << where;
  EXPECT_EQ(a.ent_coef_loss, b.ent_coef_loss) << where;
  EXPECT_EQ(a.q1_mean, b.q1_mean) << where;
  EXPECT_EQ(a.log_prob_mean, b.log_prob_mean) << where;
}

// The key test: the paper's SAC settings (10001 random steps, updates from step 1000) swing the pendulum up
// within 20000 env steps, driven by the same Trainer as `vild rl` (evaluations of 10 greedy episodes).
TEST(SacTest, LearnsPendulumToBetterThanMinus250In20000Steps) {
  const auto start = std::chrono::steady_clock::now();
  TrainerConfig tc;
  tc.total_steps = 20000;
  tc.eval_every = 2000;
  tc.eval_episodes = 10;
  tc.checkpoint_every = 0;  // no out_dir: nothing is written
  Trainer trainer(tc, MakeAgent("sac", MakeEnv("Pendulum-v0"), AgentConfigs{}, 7), MakeEnv("Pendulum-v0"), 7);
  trainer.Run();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto& evals = trainer.eval_history();
  ASSERT_EQ(evals.size(), 11u);  // step 0 and every 2000 steps
  for (const auto& [step, ret] : evals) {
    std::printf("[ SAC      ] step %6lld  eval return %8.1f\n", static_cast<long long>(step), ret);
  }
  std::printf("[ SAC      ] alpha %.4f, %.1f s\n", trainer.agent().entropy_coef(), seconds);
  EXPECT_EQ(evals.back().first, 20000);
  EXPECT_LE(evals.front().second, -900.0) << "the untrained policy should not already swing up";
  EXPECT_GE(evals.back().second, -250.0);
}

TEST(SacTest, SameSeedGivesIdenticalMetricsFor300Updates) {
  auto env_a = MakeEnv("Pendulum-v0");
  auto env_b = MakeEnv("Pendulum-v0");
  Sac a(env_a->spec(), FastConfig(), 3);
  Sac b(env_b->spec(), FastConfig(), 3);
  const std::vector<SacMetrics> ma = RunSteps(a, *env_a, 399, 11);
  const std::vector<SacMetrics> mb = RunSteps(b, *env_b, 399, 11);
  ASSERT_EQ(ma.size(), 300u);
  ASSERT_EQ(mb.size(), 300u);
  for (size_t i = 0; i < ma.size(); ++i) ExpectSameMetrics(ma[i], mb[i], "update " + std::to_string(i));
  // A different seed must give a different run (the seed reaches network init and sampling).
  auto env_c = MakeEnv("Pendulum-v0");
  Sac c(env_c->spec(), FastConfig(), 4);
  const std::vector<SacMetrics> mc = RunSteps(c, *env_c, 101, 11);
  ASSERT_EQ(mc.size(), 2u);
  EXPECT_NE(mc[0].critic_loss, ma[0].critic_loss);
}

TEST(SacTest, SaveLoadRoundTripGivesIdenticalActionsAndNextUpdate) {
  auto env = MakeEnv("Pendulum-v0");
  Sac sac(env->spec(), FastConfig(), 5);
  RunSteps(sac, *env, 300, 1);
  ASSERT_EQ(sac.num_updates(), 201);

  torch::serialize::OutputArchive out;
  sac.Save(out);
  std::stringstream stream;
  out.save_to(stream);
  Sac restored(env->spec(), FastConfig(), 99);  // another seed: everything must come from the archive
  torch::serialize::InputArchive in;
  in.load_from(stream);
  restored.Load(in);

  EXPECT_EQ(restored.num_steps(), sac.num_steps());
  EXPECT_EQ(restored.num_updates(), sac.num_updates());
  EXPECT_EQ(restored.alpha(), sac.alpha());
  EXPECT_EQ(restored.replay().size(), sac.replay().size());
  EXPECT_EQ(restored.replay().position(), sac.replay().position());
  Rng obs_rng(17);
  for (int i = 0; i < 10; ++i) {
    const std::vector<double> obs = {obs_rng.Uniform(-1, 1), obs_rng.Uniform(-1, 1), obs_rng.Uniform(-8, 8)};
    EXPECT_EQ(restored.Act(obs.data(), true), sac.Act(obs.data(), true)) << "observation " << i;
  }
  // Stochastic actions share the restored generator state.
  const std::vector<double> obs = {0.3, -0.9, 1.5};
  EXPECT_EQ(restored.Act(obs.data(), false), sac.Act(obs.data(), false));
  // The next update samples the restored replay with the restored generator and steps the restored Adams.
  const auto ma = sac.MaybeUpdate(sac.num_steps());
  const auto mb = restored.MaybeUpdate(restored.num_steps());
  ASSERT_TRUE(ma.has_value() && mb.has_value());
  ExpectSameMetrics(*ma, *mb, "first update after load");
  const auto ma2 = sac.MaybeUpdate(sac.num_steps());
  const auto mb2 = restored.MaybeUpdate(restored.num_steps());
  ExpectSameMetrics(*ma2, *mb2, "second update after load");
}

TEST(SacTest, WarmUpActionsAreUniformInUnitBoxAndUpdatesStartAtUpdateAfter) {
  auto env = MakeEnv("Pendulum-v0");
  SacConfig cfg = FastConfig();
  cfg.random_steps = 10;
  cfg.update_after = 20;
  Sac sac(env->spec(), cfg, 1);
  const std::vector<double> obs = {1.0, 0.0, 0.0};
  for (int t = 0; t < 25; ++t) {
    const std::vector<double> a = sac.Act(obs.data(), false);
    ASSERT_EQ(a.size(), 1u);
    EXPECT_GE(a[0], -1.0);
    EXPECT_LE(a[0], 1.0);
    const std::vector<double> g = sac.Act(obs.data(), true);
    EXPECT_LE(std::abs(g[0]), std::tanh(1.0) + 1e-6);  // greedy tanh(tanh(.)) bound, as the reference
    sac.Observe(obs.data(), a.data(), -1.0, obs.data(), false, false);
    EXPECT_EQ(sac.MaybeUpdate(sac.num_steps()).has_value(), sac.num_steps() >= 20) << "step " << t;
  }
}

TEST(SacTest, TruncationBootstrapsUnlessTimeoutAsTerminal) {
  auto env = MakeEnv("Pendulum-v0");
  const double obs[3] = {1, 0, 0}, action[1] = {0.5};
  for (bool timeout_as_terminal : {false, true}) {
    SacConfig cfg = FastConfig();
    cfg.timeout_as_terminal = timeout_as_terminal;
    Sac sac(env->spec(), cfg, 1);
    sac.Observe(obs, action, -1.0, obs, false, false);
    sac.Observe(obs, action, -1.0, obs, false, true);
    sac.Observe(obs, action, -1.0, obs, true, false);
    const ReplayBatch all = sac.replay().Gather(torch::arange(3, torch::kInt64));
    EXPECT_EQ(all.mask[0].item<float>(), 1.0f);
    EXPECT_EQ(all.mask[1].item<float>(), timeout_as_terminal ? 0.0f : 1.0f);
    EXPECT_EQ(all.mask[2].item<float>(), 0.0f);
  }
}

TEST(SacTest, SampledBatchesCarryTheStoredEnvRewards) {
  auto env = MakeEnv("Pendulum-v0");
  Sac sac(env->spec(), FastConfig(), 1);
  for (int i = 0; i < 5; ++i) {
    const double obs[3] = {static_cast<double>(i), 0, 0}, action[1] = {0.1 * i};
    sac.Observe(obs, action, -100.0, obs, false, false);
  }
  const ReplayBatch batch = sac.SampleBatch();
  EXPECT_EQ(batch.reward.eq(-100.0f).all().item<bool>(), true);
}

// update_threads = 2 runs the target's next-state pass beside the reward hook: the same 200 updates, bit for
// bit, as running them in turn (update_threads = 1), with a hook that does autograd work of its own.
TEST(SacTest, TwoUpdateThreadsGiveTheMetricsOfOneFor200UpdatesWithAHook) {
  torch::nn::Linear reward_net(4, 1);  // the hook takes one Adam-free gradient step, like a discriminator call
  auto hook = [&](const torch::Tensor& obs, const torch::Tensor& act) {
    {
      torch::AutoGradMode grad_on(true);
      const torch::Tensor loss = reward_net(torch::cat({obs, act}, 1)).pow(2).mean();
      reward_net->zero_grad();
      loss.backward();
      torch::NoGradGuard no_grad;
      for (auto& p : reward_net->parameters()) p.sub_(1e-3 * p.grad());
    }
    return reward_net(torch::cat({obs, act}, 1)).squeeze(1);  // (B)
  };
  std::vector<std::vector<SacMetrics>> runs;
  for (const int threads : {1, 2}) {
    {
      torch::NoGradGuard no_grad;
      auto gen = at::detail::createCPUGenerator(5);
      for (auto& p : reward_net->parameters()) p.uniform_(-0.5, 0.5, gen);
    }
    auto env = MakeEnv("Pendulum-v0");
    SacConfig cfg = FastConfig();
    cfg.update_threads = threads;
    Sac sac(env->spec(), cfg, 3);
    runs.push_back(RunSteps(sac, *env, 299, 11, hook));
  }
  ASSERT_EQ(runs[0].size(), 200u);
  ASSERT_EQ(runs[1].size(), 200u);
  for (size_t i = 0; i < runs[0].size(); ++i) ExpectSameMetrics(runs[0][i], runs[1][i], "update " + std::to_string(i));
}

TEST(SacConfigTest, ValidateNamesFieldAndValue) {
  auto expect_error = [](SacConfig cfg, const std::string& needle) {
    try {
      cfg.Validate();
      ADD_FAILURE() << "no error for " << needle;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  SacConfig c;
  c.tau = 1.5;
  expect_error(c, "sac.tau must be in (0, 1], got 1.5");
  c = SacConfig{};
  c.gamma = -0.1;
  expect_error(c, "sac.gamma");
  c = SacConfig{};
  c.batch_size = 0;
  expect_error(c, "sac.batch_size must be >= 1, got 0");
  c = SacConfig{};
  c.replay_capacity = -3;
  expect_error(c, "sac.replay_capacity");
  c = SacConfig{};
  c.critic_lr = 0;
  expect_error(c, "sac.critic_lr");
  c = SacConfig{};
  c.hidden = {100, 0};
  expect_error(c, "sac.hidden");
  c = SacConfig{};
  c.activation = "gelu";
  expect_error(c, "sac.activation must be 'relu' or 'tanh', got 'gelu'");
  c = SacConfig{};
  c.update_threads = 3;
  expect_error(c, "sac.update_threads must be 1 or 2, got 3");
  EXPECT_NO_THROW(SacConfig{}.Validate());
  // The constructor validates too.
  auto env = MakeEnv("Pendulum-v0");
  c = SacConfig{};
  c.update_after = -1;
  EXPECT_THROW(Sac(env->spec(), c, 1), std::invalid_argument);
}

TEST(ReplayBufferTest, SamplesOnlyFilledRowsAndRowsMatchStoredTransitions) {
  ReplayBuffer buffer(10, 2, 1);
  at::Generator gen = at::detail::createCPUGenerator(1);
  EXPECT_THROW(buffer.Sample(4, gen), std::logic_error);
  // Transition i: obs (i, -i), action 0.01 i, reward -i, next_obs (i + 0.5, 7), mask i % 2.
  auto add = [&](int i) {
    const double obs[2] = {double(i), -double(i)}, act[1] = {0.01 * i}, next[2] = {i + 0.5, 7.0};
    buffer.Add(obs, act, -i, next, i % 2);
  };
  for (int i = 0; i < 3; ++i) add(i);
  EXPECT_EQ(buffer.size(), 3);
  auto check = [](const ReplayBatch& b, std::set<int> allowed) {
    std::set<int> seen;
    for (int64_t r = 0; r < b.size(); ++r) {
      const int i = static_cast<int>(b.obs[r][0].item<float>());
      ASSERT_TRUE(allowed.count(i)) << "row " << r << " holds transition " << i;
      seen.insert(i);
      EXPECT_EQ(b.obs[r][1].item<float>(), -float(i));
      EXPECT_EQ(b.action[r][0].item<float>(), float(0.01 * i));
      EXPECT_EQ(b.reward[r].item<float>(), -float(i));
      EXPECT_EQ(b.next_obs[r][0].item<float>(), float(i + 0.5));
      EXPECT_EQ(b.next_obs[r][1].item<float>(), 7.0f);
      EXPECT_EQ(b.mask[r].item<float>(), float(i % 2));
    }
    EXPECT_EQ(seen, allowed);  // 500 draws with replacement reach every filled row
  };
  const ReplayBatch b = buffer.Sample(500, gen);
  EXPECT_EQ(b.obs.sizes(), (std::vector<int64_t>{500, 2}));
  EXPECT_EQ(b.action.sizes(), (std::vector<int64_t>{500, 1}));
  EXPECT_EQ(b.reward.sizes(), (std::vector<int64_t>{500}));
  EXPECT_EQ(b.mask.sizes(), (std::vector<int64_t>{500}));
  check(b, {0, 1, 2});

  // Past capacity the ring overwrites the oldest rows: transitions 5..14 remain.
  for (int i = 3; i < 15; ++i) add(i);
  EXPECT_EQ(buffer.size(), 10);
  EXPECT_EQ(buffer.position(), 5);
  std::set<int> last10;
  for (int i = 5; i < 15; ++i) last10.insert(i);
  check(buffer.Sample(500, gen), last10);
  // The rows copied on two threads are the same rows.
  check(buffer.Sample(500, gen, /*parallel=*/true), last10);

  // Save/Load restores the filled rows, size and position.
  torch::serialize::OutputArchive out;
  buffer.Save(out);
  std::stringstream stream;
  out.save_to(stream);
  torch::serialize::InputArchive in;
  in.load_from(stream);
  ReplayBuffer loaded(10, 2, 1);
  loaded.Load(in);
  EXPECT_EQ(loaded.size(), 10);
  EXPECT_EQ(loaded.position(), 5);
  const torch::Tensor all = torch::arange(10, torch::kInt64);
  EXPECT_TRUE(torch::equal(loaded.Gather(all).obs, buffer.Gather(all).obs));
  EXPECT_TRUE(torch::equal(loaded.Gather(all).mask, buffer.Gather(all).mask));
  ReplayBuffer wrong(11, 2, 1);
  std::stringstream stream2;
  out.save_to(stream2);
  torch::serialize::InputArchive in2;
  in2.load_from(stream2);
  EXPECT_THROW(wrong.Load(in2), std::invalid_argument);
}

}  // namespace
}  // namespace vild::rl
