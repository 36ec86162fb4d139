// The Env contract shared by every registered env: ids, bad inputs, time limit, state round trip.
#include "vild/env/env.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "../testing/errors.h"

#include "../testing/test_names.h"

#include "vild/env/registry.h"

namespace vild {
namespace {

using testing_util::ErrorOf;

TEST(RegistryTest, ListsTheSevenPaperEnvs) {
  const std::vector<std::string> expected = {"HalfCheetah-v2", "Ant-v2",      "Walker2d-v2",
                                             "Hopper-v2",      "Humanoid-v2", "Pendulum-v0",
                                             "LunarLanderContinuous-v2"};
  EXPECT_EQ(RegisteredEnvIds(), expected);
}

TEST(RegistryTest, UnknownIdListsKnownIds) {
  const std::string msg = ErrorOf([] { MakeEnv("HalfCheetah-v9"); });
  EXPECT_NE(msg.find("unknown env id 'HalfCheetah-v9'"), std::string::npos) << msg;
  for (const std::string& id : RegisteredEnvIds()) EXPECT_NE(msg.find(id), std::string::npos) << msg;
}

TEST(RegistryTest, UnknownInertiaModeIsNamed) {
  const std::string msg = ErrorOf([] { ParseInertiaMode("1.31"); });
  EXPECT_NE(msg.find("'1.31'"), std::string::npos) << msg;
}

class EveryEnvTest : public testing::TestWithParam<std::string> {};

TEST_P(EveryEnvTest, WrongActionLengthNamesEnvAndLengths) {
  auto env = MakeEnv(GetParam());
  std::vector<double> obs = env->Reset(std::optional<uint64_t>(0));
  std::vector<double> action(env->act_dim() + 1, 0.0);
  const std::string msg = ErrorOf([&] { env->Step(Span<const double>(action), Span<double>(obs)); });
  EXPECT_NE(msg.find(GetParam()), std::string::npos) << msg;
  EXPECT_NE(msg.find("length " + std::to_string(env->act_dim() + 1) + ", expected " +
                     std::to_string(env->act_dim())),
            std::string::npos)
      << msg;
}

TEST_P(EveryEnvTest, NanAndInfActionsNameTheIndex) {
  auto env = MakeEnv(GetParam());
  std::vector<double> obs = env->Reset(std::optional<uint64_t>(0));
  const int last = env->act_dim() - 1;
  for (double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()}) {
    std::vector<double> action(env->act_dim(), 0.0);
    action[last] = bad;
    const std::string msg = ErrorOf([&] { env->Step(Span<const double>(action), Span<double>(obs)); });
    EXPECT_NE(msg.find(GetParam() + ": action[" + std::to_string(last) + "]"), std::string::npos) << msg;
    EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
  }
  // The rejected step changed nothing: the env still steps normally.
  std::vector<double> zero(env->act_dim(), 0.0);
  EXPECT_NO_THROW(env->Step(Span<const double>(zero), Span<double>(obs)));
}

TEST_P(EveryEnvTest, StepBeforeResetIsAnError) {
  auto env = MakeEnv(GetParam());
  std::vector<double> obs(env->obs_dim()), action(env->act_dim(), 0.0);
  EXPECT_THROW(env->Step(Span<const double>(action), Span<double>(obs)), std::logic_error);
}

TEST_P(EveryEnvTest, SameSeedResetsIdenticallyAndObservationsAreFinite) {
  auto a = MakeEnv(GetParam()), b = MakeEnv(GetParam());
  std::vector<double> oa = a->Reset(std::optional<uint64_t>(123)), ob = b->Reset(std::optional<uint64_t>(123));
  EXPECT_EQ(oa, ob);
  for (double v : oa) EXPECT_TRUE(std::isfinite(v));
  std::vector<double> oc = a->Reset(std::optional<uint64_t>(124));
  EXPECT_NE(oa, oc);
}

TEST_P(EveryEnvTest, StateRoundTripContinuesBitIdentically) {
  auto env = MakeEnv(GetParam());
  std::vector<double> obs = env->Reset(std::optional<uint64_t>(5));
  Rng rng(11);
  const EnvSpec& spec = env->spec();
  auto random_action = [&] {
    std::vector<double> a(spec.act_dim());
    // Small actions, so that Hopper and Humanoid stay up for the 30 steps.
    for (int j = 0; j < spec.act_dim(); ++j) a[j] = 0.1 * rng.Uniform(spec.action_space.low[j], spec.action_space.high[j]);
    return a;
  };
  for (int t = 0; t < 20 && !env->needs_reset(); ++t) env->Step(Span<const double>(random_action()), Span<double>(obs));
  ASSERT_FALSE(env->needs_reset());
  const EnvState saved = env->GetState();
  std::vector<std::vector<double>> actions;
  for (int t = 0; t < 10; ++t) actions.push_back(random_action());
  std::vector<double> rewards_a, obs_a;
  for (const auto& a : actions) {
    if (env->needs_reset()) break;
    rewards_a.push_back(env->Step(Span<const double>(a), Span<double>(obs)).reward);
    obs_a.insert(obs_a.end(), obs.begin(), obs.end());
  }
  auto fresh = MakeEnv(GetParam());
  fresh->SetState(saved);
  std::vector<double> rewards_b, obs_b;
  for (size_t t = 0; t < rewards_a.size(); ++t) {
    rewards_b.push_back(fresh->Step(Span<const double>(actions[t]), Span<double>(obs)).reward);
    obs_b.insert(obs_b.end(), obs.begin(), obs.end());
  }
  EXPECT_EQ(rewards_a, rewards_b);
  EXPECT_EQ(obs_a, obs_b);
}

TEST_P(EveryEnvTest, WrongPhysicsStateLengthIsAnError) {
  auto env = MakeEnv(GetParam());
  env->Reset(std::optional<uint64_t>(0));
  EnvState s = env->GetState();
  s.physics.push_back(0.0);
  const std::string msg = ErrorOf([&] { env->SetState(s); });
  EXPECT_NE(msg.find(GetParam()), std::string::npos) << msg;
  EXPECT_NE(msg.find("expected"), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, EveryEnvTest, testing::ValuesIn(RegisteredEnvIds()), testing_util::EnvIdName);

}  // namespace
}  // namespace vild
