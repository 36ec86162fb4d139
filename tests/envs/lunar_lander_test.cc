#include "vild/envs/box2d/lunar_lander.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace vild {
namespace {

using Action = std::array<double, 2>;
using Controller = std::function<Action(const double* obs)>;

Action Heuristic(const double* obs) { return LunarLanderHeuristic(obs); }

// Heuristic told it is 5 m lower than it is: it holds altitude about 5 m above the pad and never lands.
Action Hover(const double* obs) {
  double fake[8];
  std::memcpy(fake, obs, sizeof(fake));
  fake[1] -= 0.5;
  return LunarLanderHeuristic(fake);
}

// Heuristic told it is 3 half-widths to the right: it tilts left, climbs and flies out at x < 0.
Action FlyOff(const double* obs) {
  double fake[8];
  std::memcpy(fake, obs, sizeof(fake));
  fake[0] += 3.0;
  return LunarLanderHeuristic(fake);
}

// gym's shaping term (environments.md §4.3), recomputed from the observation.
double Shaping(const std::vector<double>& s) {
  return -100.0 * std::sqrt(s[0] * s[0] + s[1] * s[1]) - 100.0 * std::sqrt(s[2] * s[2] + s[3] * s[3]) -
         100.0 * std::abs(s[4]) + 10.0 * s[6] + 10.0 * s[7];
}

StepResult Step(LunarLander& env, const Action& a, std::vector<double>& obs) {
  return env.Step(Span<const double>(a.data(), a.size()), Span<double>(obs));
}

struct Episode {
  double ret = 0.0;
  int length = 0;
  StepResult last;
  LunarLander::Ending ending = LunarLander::Ending::kNone;
};

Episode RunEpisode(LunarLander& env, uint64_t seed, const Controller& controller) {
  std::vector<double> obs(8);
  env.Reset(Span<double>(obs), seed);
  Episode ep;
  do {
    ep.last = Step(env, controller(obs.data()), obs);
    ep.ret += ep.last.reward;
    ++ep.length;
  } while (!ep.last.terminated && !ep.last.truncated);
  ep.ending = env.ending();
  return ep;
}

bool BitEqual(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

TEST(LunarLanderTest, SpecObs8Act2Bounds1Steps1000Dt002) {
  const EnvSpec spec = LunarLander::MakeSpec();
  EXPECT_EQ(spec.id, "LunarLanderContinuous-v2");
  EXPECT_EQ(spec.obs_dim(), 8);
  EXPECT_EQ(spec.act_dim(), 2);
  for (int i = 0; i < 8; ++i) {
    EXPECT_TRUE(std::isinf(spec.observation_space.low[i]) && spec.observation_space.low[i] < 0) << i;
    EXPECT_TRUE(std::isinf(spec.observation_space.high[i]) && spec.observation_space.high[i] > 0) << i;
  }
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(spec.action_space.low[i], -1.0) << i;
    EXPECT_EQ(spec.action_space.high[i], 1.0) << i;
  }
  EXPECT_EQ(spec.max_episode_steps, 1000);
  EXPECT_DOUBLE_EQ(spec.dt, 0.02);
  EXPECT_EQ(spec.reward_threshold, 200.0);
  LunarLander env;
  EXPECT_EQ(env.obs_dim(), 8);
  EXPECT_EQ(env.act_dim(), 2);
}

TEST(LunarLanderTest, HeuristicMeanReturnOver100SeedsAtLeast200) {
  LunarLander env;
  double sum = 0.0;
  double min_ret = 1e300;
  double sum_len = 0.0;
  int counts[4] = {0, 0, 0, 0};  // none (truncated), crash, out of screen, landed
  for (uint64_t seed = 0; seed < 100; ++seed) {
    const Episode ep = RunEpisode(env, seed, Heuristic);
    sum += ep.ret;
    min_ret = std::min(min_ret, ep.ret);
    sum_len += ep.length;
    ++counts[static_cast<int>(ep.ending)];
  }
  const double mean = sum / 100.0;
  std::cout << "[ heuristic ] mean return " << mean << ", min " << min_ret << ", mean length "
            << sum_len / 100.0 << ", endings: landed " << counts[3] << ", crash " << counts[1]
            << ", out of screen " << counts[2] << ", time limit " << counts[0] << "\n";
  testing::Test::RecordProperty("heuristic_mean_return", std::to_string(mean));
  testing::Test::RecordProperty("heuristic_min_return", std::to_string(min_ret));
  testing::Test::RecordProperty("heuristic_mean_length", std::to_string(sum_len / 100.0));
  testing::Test::RecordProperty("heuristic_landed", counts[3]);
  testing::Test::RecordProperty("heuristic_crash", counts[1]);
  testing::Test::RecordProperty("heuristic_out_of_screen", counts[2]);
  testing::Test::RecordProperty("heuristic_time_limit", counts[0]);
  EXPECT_GE(mean, 200.0) << "gym reports ~221; environments.md §4.5 measured ~231";
}

TEST(LunarLanderTest, HeuristicLandsWithPlus100AndEndingLanded) {
  LunarLander env;
  const Episode ep = RunEpisode(env, 0, Heuristic);
  EXPECT_TRUE(ep.last.terminated);
  EXPECT_FALSE(ep.last.truncated);
  EXPECT_EQ(ep.last.reward, 100.0);
  EXPECT_EQ(ep.ending, LunarLander::Ending::kLanded);
  EXPECT_LT(ep.length, 1000);
}

TEST(LunarLanderTest, ZeroActionCrashesWithMinus100OnSeeds0To9) {
  LunarLander env;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Episode ep = RunEpisode(env, seed, [](const double*) { return Action{0.0, 0.0}; });
    EXPECT_TRUE(ep.last.terminated) << "seed " << seed;
    EXPECT_EQ(ep.last.reward, -100.0) << "seed " << seed;
    EXPECT_EQ(ep.ending, LunarLander::Ending::kCrash) << "seed " << seed;
  }
}

TEST(LunarLanderTest, FlyingSidewaysLeavesScreenWithMinus100OnSeeds0To9) {
  LunarLander env;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Episode ep = RunEpisode(env, seed, FlyOff);
    EXPECT_TRUE(ep.last.terminated) << "seed " << seed;
    EXPECT_EQ(ep.last.reward, -100.0) << "seed " << seed;
    EXPECT_EQ(ep.ending, LunarLander::Ending::kOutOfScreen) << "seed " << seed;
  }
}

TEST(LunarLanderTest, FullThrottleAndRightSideEngineLeaveScreenOnSeed1WithMinus100) {
  LunarLander env;
  const Episode ep = RunEpisode(env, 1, [](const double*) { return Action{1.0, 1.0}; });
  EXPECT_TRUE(ep.last.terminated);
  EXPECT_EQ(ep.last.reward, -100.0);
  EXPECT_EQ(ep.ending, LunarLander::Ending::kOutOfScreen);
}

TEST(LunarLanderTest, HoveringIsTruncatedAtStep1000NotTerminated) {
  LunarLander env;
  for (uint64_t seed = 0; seed < 3; ++seed) {
    const Episode ep = RunEpisode(env, seed, Hover);
    EXPECT_EQ(ep.length, 1000) << "seed " << seed;
    EXPECT_TRUE(ep.last.truncated) << "seed " << seed;
    EXPECT_FALSE(ep.last.terminated) << "seed " << seed;
    EXPECT_EQ(ep.ending, LunarLander::Ending::kNone) << "seed " << seed;
    EXPECT_TRUE(env.needs_reset()) << "seed " << seed;
  }
}

TEST(LunarLanderTest, RewardIsShapingDeltaMinusFuelForMain05Side08To1e9) {
  LunarLander env;
  std::vector<double> obs(8);
  env.Reset(Span<double>(obs), 3);
  for (int t = 0; t < 40; ++t) ASSERT_FALSE(Step(env, Heuristic(obs.data()), obs).terminated);
  const std::vector<double> before = obs;
  const StepResult r = Step(env, Action{0.5, 0.8}, obs);
  ASSERT_FALSE(r.terminated);
  const double m_power = (0.5 + 1.0) / 2.0;
  const double s_power = 0.8;
  EXPECT_NEAR(r.reward, Shaping(obs) - Shaping(before) - 0.30 * m_power - 0.03 * s_power, 1e-9);
}

TEST(LunarLanderTest, ZeroActionCostsNoFuel) {
  LunarLander env;
  std::vector<double> obs(8);
  env.Reset(Span<double>(obs), 4);
  for (int t = 0; t < 10; ++t) {
    const std::vector<double> before = obs;
    const StepResult r = Step(env, Action{0.0, 0.5}, obs);  // |0.5| is not > 0.5: side engine off too
    ASSERT_FALSE(r.terminated);
    EXPECT_NEAR(r.reward, Shaping(obs) - Shaping(before), 1e-9) << "step " << t;
  }
}

TEST(LunarLanderTest, ResetObservationS1Between08And11LegsUpS6S7Zero) {
  LunarLander env;
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const std::vector<double> obs = env.Reset(seed);
    ASSERT_EQ(obs.size(), 8u);
    EXPECT_GT(obs[1], 0.8) << "seed " << seed;
    EXPECT_LT(obs[1], 1.1) << "seed " << seed;
    EXPECT_LT(std::abs(obs[0]), 0.05) << "seed " << seed;  // one step from x = W/2
    EXPECT_EQ(obs[6], 0.0) << "seed " << seed;
    EXPECT_EQ(obs[7], 0.0) << "seed " << seed;
  }
}

TEST(LunarLanderTest, ResetDraws16ValuesAndEachStepDraws2) {
  // environments.md §4.2: 12 terrain heights + force x, y + 2 dispersion draws of the internal step.
  LunarLander env;
  std::vector<double> obs = env.Reset(42);
  Rng expected(42);
  for (int k = 0; k < 16; ++k) expected.NextU64();
  EXPECT_EQ(env.GetState().rng, expected.state());
  Step(env, Action{0.0, 0.0}, obs);  // no engine fires, yet d0 and d1 are drawn
  Step(env, Action{1.0, -1.0}, obs);
  for (int k = 0; k < 4; ++k) expected.NextU64();
  EXPECT_EQ(env.GetState().rng, expected.state());
}

TEST(LunarLanderTest, SameSeedGivesBitIdentical300Steps) {
  // env a has run other episodes first: the reused b2World must not carry history into the next one.
  LunarLander a;
  LunarLander b;
  RunEpisode(a, 11, Heuristic);
  RunEpisode(a, 12, [](const double*) { return Action{0.0, 0.0}; });
  std::vector<double> oa = a.Reset(5);
  std::vector<double> ob = b.Reset(5);
  ASSERT_TRUE(BitEqual(oa, ob));
  for (int t = 0; t < 300; ++t) {
    const Action act = Hover(oa.data());
    const StepResult ra = Step(a, act, oa);
    const StepResult rb = Step(b, act, ob);
    ASSERT_TRUE(BitEqual(oa, ob)) << "step " << t;
    ASSERT_EQ(std::memcmp(&ra.reward, &rb.reward, sizeof(double)), 0) << "step " << t;
    ASSERT_FALSE(ra.terminated || ra.truncated) << "step " << t;
  }
}

TEST(LunarLanderTest, DifferentSeedsGiveDifferentObservations) {
  LunarLander env;
  const std::vector<double> o1 = env.Reset(1);
  const std::vector<double> o2 = env.Reset(2);
  EXPECT_FALSE(BitEqual(o1, o2));
}

// Runs `steps` controller steps, collecting observations and rewards; fails if the episode ends.
void Collect(LunarLander& env, std::vector<double>& obs, int steps, std::vector<double>* obs_log,
             std::vector<double>* rewards) {
  for (int t = 0; t < steps; ++t) {
    const StepResult r = Step(env, Heuristic(obs.data()), obs);
    ASSERT_FALSE(r.terminated || r.truncated) << "step " << t;
    obs_log->insert(obs_log->end(), obs.begin(), obs.end());
    rewards->push_back(r.reward);
  }
}

TEST(LunarLanderTest, SetStateOnFreshEnvReproduces30StepsBitIdentically) {
  LunarLander src;
  RunEpisode(src, 21, Heuristic);  // some history in src's world
  std::vector<double> obs = src.Reset(8);
  std::vector<double> ignored_obs;
  std::vector<double> ignored_rewards;
  Collect(src, obs, 50, &ignored_obs, &ignored_rewards);
  const EnvState state = src.GetState();
  EXPECT_EQ(state.physics.size(), 9u + 2u * 50u);
  const std::vector<double> saved_obs = obs;  // the controller's input at the saved state
  std::vector<double> obs_a;
  std::vector<double> rew_a;
  Collect(src, obs, 30, &obs_a, &rew_a);

  LunarLander dst;
  dst.SetState(state);
  EXPECT_EQ(dst.elapsed_steps(), 50);
  std::vector<double> dst_obs = saved_obs;
  std::vector<double> obs_b;
  std::vector<double> rew_b;
  Collect(dst, dst_obs, 30, &obs_b, &rew_b);
  EXPECT_TRUE(BitEqual(obs_a, obs_b));
  EXPECT_TRUE(BitEqual(rew_a, rew_b));
}

TEST(LunarLanderTest, SetStateAfterTouchdownReproducesLegContactsBitIdentically) {
  LunarLander src;
  std::vector<double> obs = src.Reset(9);
  int t = 0;
  while (obs[6] == 0.0 && obs[7] == 0.0) {
    ASSERT_FALSE(Step(src, Heuristic(obs.data()), obs).terminated) << "step " << t;
    ASSERT_LT(++t, 900);
  }
  const EnvState state = src.GetState();
  const std::vector<double> saved_obs = obs;
  std::vector<double> obs_a;
  std::vector<double> rew_a;
  Collect(src, obs, 10, &obs_a, &rew_a);

  LunarLander dst;
  dst.SetState(state);
  std::vector<double> dst_obs = saved_obs;
  std::vector<double> obs_b;
  std::vector<double> rew_b;
  Collect(dst, dst_obs, 10, &obs_b, &rew_b);
  EXPECT_TRUE(BitEqual(obs_a, obs_b));
  EXPECT_TRUE(BitEqual(rew_a, rew_b));
}

TEST(LunarLanderTest, WrongLengthPhysicsStateThrowsInvalidArgument) {
  LunarLander env;
  std::vector<double> obs = env.Reset(1);
  for (int t = 0; t < 5; ++t) Step(env, Heuristic(obs.data()), obs);
  EnvState state = env.GetState();
  ASSERT_EQ(state.physics.size(), 19u);
  state.physics.pop_back();
  try {
    env.SetState(state);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("LunarLanderContinuous-v2"), std::string::npos) << msg;
    EXPECT_NE(msg.find("18"), std::string::npos) << msg;
    EXPECT_NE(msg.find("19"), std::string::npos) << msg;
  }
  state.physics.assign(3, 0.0);
  EXPECT_THROW(env.SetState(state), std::invalid_argument);
}

TEST(LunarLanderTest, OutOfRangeAction5Minus7IsClippedTo1Minus1) {
  LunarLander a;
  LunarLander b;
  std::vector<double> oa = a.Reset(6);
  std::vector<double> ob = b.Reset(6);
  for (int t = 0; t < 20; ++t) {
    Step(a, Heuristic(oa.data()), oa);
    Step(b, Heuristic(ob.data()), ob);
  }
  const StepResult ra = Step(a, Action{5.0, -7.0}, oa);
  const StepResult rb = Step(b, Action{1.0, -1.0}, ob);
  EXPECT_TRUE(BitEqual(oa, ob));
  EXPECT_EQ(ra.reward, rb.reward);
  EXPECT_TRUE(BitEqual(a.GetState().physics, b.GetState().physics));  // the log holds the clipped action
}

}  // namespace
}  // namespace vild
