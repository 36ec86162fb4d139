#include "vild/rl/ppo.h"

#include <cmath>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "../testing/on_policy_runs.h"
#include "../testing/point_env.h"
#include "../testing/policy_eval.h"

namespace vild::rl {
namespace {

using testing_util::Collect;
using testing_util::PointEnv;

// Untrained the greedy return is about -40; a sign error or a broken gradient keeps it there or worse.
TEST(PpoTest, LearnsPointTaskFromMinus40ToBetterThanMinus8In40Iterations) {
  PointEnv env;
  Ppo ppo(env.spec(), PpoConfig{}, 7);
  OnPolicyCollector collector(env, 7);
  const double before = testing_util::GreedyReturnOnPointEnv(*ppo.policy(), 20, 1000);
  for (int it = 0; it < 40; ++it) ppo.Update(Collect(ppo, collector));
  const double after = testing_util::GreedyReturnOnPointEnv(*ppo.policy(), 20, 1000);
  std::printf("  PPO on the point task: greedy return %.2f -> %.2f\n", before, after);
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -8.0);
}

TEST(PpoTest, EarlyStopsOnceKlExceeds1p5TimesTarget) {
  PointEnv env;
  PpoConfig cfg;
  cfg.policy_lr = 1e-2;  // large steps: the KL limit binds
  Ppo ppo(env.spec(), cfg, 3);
  OnPolicyCollector collector(env, 3);
  const PpoMetrics m = ppo.Update(Collect(ppo, collector));
  EXPECT_LT(m.epochs, cfg.max_epochs);
  EXPECT_GT(m.approx_kl, 1.5 * cfg.target_kl);  // the step that crossed the limit is kept
}

// The reference code tests the pre-step KL after stepping, so its stop keeps exactly one step more.
TEST(PpoTest, KlStopAfterStepTakesExactlyOneMoreStep) {
  PointEnv env;
  PpoMetrics m[2];
  for (int i = 0; i < 2; ++i) {
    PpoConfig cfg;
    cfg.policy_lr = 1e-2;  // the KL limit binds
    cfg.kl_stop = i == 0 ? "before_step" : "after_step";
    Ppo ppo(env.spec(), cfg, 3);
    OnPolicyCollector collector(env, 3);
    m[i] = ppo.Update(Collect(ppo, collector));
  }
  ASSERT_LT(m[0].epochs, PpoConfig{}.max_epochs - 1);
  EXPECT_EQ(m[1].epochs, m[0].epochs + 1);
  EXPECT_NE(m[1].approx_kl, m[0].approx_kl);  // the extra step moved the policy kept
}

TEST(PpoTest, UnknownKlStopIsRejectedByName) {
  PpoConfig cfg;
  cfg.kl_stop = "sometimes";
  const std::string error = testing_util::ErrorOf([&] { cfg.Validate(); });
  EXPECT_NE(error.find("kl_stop"), std::string::npos) << error;
  EXPECT_NE(error.find("sometimes"), std::string::npos) << error;
}

// The metrics of `iterations` updates on the point task, seed 11, with `threads` update threads.
std::vector<double> RunIterations(int iterations, int threads) {
  return testing_util::RunPointIterations<Ppo, PpoConfig>(iterations, threads, [](const PpoMetrics& m) {
    return std::vector<double>{m.policy_loss, m.value_loss, m.approx_kl, static_cast<double>(m.epochs), m.entropy};
  });
}

TEST(PpoTest, SameSeedGivesIdenticalMetricsForThreeIterations) {
  EXPECT_EQ(RunIterations(3, 2), RunIterations(3, 2));
}

// update_threads = 2 runs the value step beside the policy step: five iterations bit for bit as one thread.
TEST(PpoTest, TwoUpdateThreadsGiveTheMetricsOfOneForFiveIterations) {
  EXPECT_EQ(RunIterations(5, 1), RunIterations(5, 2));
}

TEST(PpoTest, SaveLoadRoundTripGivesIdenticalActionsAndNextUpdate) {
  PointEnv env;
  Ppo a(env.spec(), PpoConfig{}, 5);
  OnPolicyCollector collector(env, 5);
  a.Update(Collect(a, collector));
  const OnPolicyBatch batch = Collect(a, collector);
  std::stringstream buffer;
  {
    torch::serialize::OutputArchive ar;
    a.Save(ar);
    ar.save_to(buffer);
  }
  Ppo b(env.spec(), PpoConfig{}, 99);
  {
    torch::serialize::InputArchive ar;
    ar.load_from(buffer);
    b.Load(ar);
  }
  const torch::Tensor obs = torch::randn({10, 2});
  EXPECT_TRUE(torch::equal(a.policy()->forward(obs).mean, b.policy()->forward(obs).mean));
  const PpoMetrics ma = a.Update(batch), mb = b.Update(batch);
  EXPECT_EQ(ma.policy_loss, mb.policy_loss);
  EXPECT_EQ(ma.value_loss, mb.value_loss);
  EXPECT_EQ(ma.epochs, mb.epochs);
}

// As TrpoTest.LogStdMinHoldsStdAtOrAbove0p7Over30Iterations (measured without a floor: 0.647).
TEST(PpoTest, LogStdMinHoldsStdAtOrAbove0p7Over30Iterations) {
  testing_util::ExpectLogStdMinHoldsStdAtOrAbove0p7<Ppo>([](double log_std_min) {
    PpoConfig cfg;
    cfg.log_std_min = log_std_min;
    return cfg;
  });
}

TEST(PpoConfigTest, ValidateNamesFieldAndValue) {
  PpoConfig cfg;
  cfg.clip = 0;
  try {
    cfg.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ppo.clip must be > 0, got 0"), std::string::npos) << e.what();
  }
  cfg = PpoConfig{};
  cfg.policy_mean = "squashed";
  const std::string error = testing_util::ErrorOf([&] { cfg.Validate(); });
  EXPECT_NE(error.find("ppo.policy_mean must be 'tanh' or 'linear', got squashed"), std::string::npos) << error;
}

}  // namespace
}  // namespace vild::rl
