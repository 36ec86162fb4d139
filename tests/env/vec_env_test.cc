#include "vild/env/vec_env.h"

#include "vild/envs/classic/pendulum.h"

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "../testing/test_names.h"

namespace vild {
namespace {

// Runs `steps` random-action steps and returns every observation, reward and flag, concatenated.
struct Trace {
  std::vector<double> obs, reward, final_obs;
  std::vector<uint8_t> terminated, truncated;
};
Trace RunRandom(VecEnv& venv, int steps, uint64_t action_seed) {
  Trace tr;
  const std::vector<double>& obs0 = venv.Reset();
  tr.obs.insert(tr.obs.end(), obs0.begin(), obs0.end());
  const EnvSpec& spec = venv.spec();
  Rng rng(action_seed);
  std::vector<double> actions(venv.num_envs() * spec.act_dim());
  for (int t = 0; t < steps; ++t) {
    for (size_t j = 0; j < actions.size(); ++j) {
      const int d = static_cast<int>(j % spec.act_dim());
      actions[j] = rng.Uniform(spec.action_space.low[d], spec.action_space.high[d]);
    }
    const VecStep& s = venv.Step(Span<const double>(actions));
    tr.obs.insert(tr.obs.end(), s.obs.begin(), s.obs.end());
    tr.reward.insert(tr.reward.end(), s.reward.begin(), s.reward.end());
    tr.terminated.insert(tr.terminated.end(), s.terminated.begin(), s.terminated.end());
    tr.truncated.insert(tr.truncated.end(), s.truncated.begin(), s.truncated.end());
    for (int i = 0; i < venv.num_envs(); ++i) {
      if (s.done(i)) {
        tr.final_obs.insert(tr.final_obs.end(), s.final_obs.begin() + i * spec.obs_dim(),
                            s.final_obs.begin() + (i + 1) * spec.obs_dim());
      }
    }
  }
  return tr;
}

void ExpectIdentical(const Trace& a, const Trace& b) {
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.reward, b.reward);
  EXPECT_EQ(a.terminated, b.terminated);
  EXPECT_EQ(a.truncated, b.truncated);
  EXPECT_EQ(a.final_obs, b.final_obs);
}

class VecEnvTest : public testing::TestWithParam<std::string> {};

TEST_P(VecEnvTest, SameSeedIsBitIdentical) {
  SyncVecEnv a(GetParam(), 3, 17), b(GetParam(), 3, 17);
  ExpectIdentical(RunRandom(a, 60, 1), RunRandom(b, 60, 1));
}

TEST_P(VecEnvTest, DifferentSeedsDiffer) {
  SyncVecEnv a(GetParam(), 2, 17), b(GetParam(), 2, 18);
  EXPECT_NE(RunRandom(a, 5, 1).obs, RunRandom(b, 5, 1).obs);
}

TEST_P(VecEnvTest, EnvsWithinOneVecEnvDiffer) {
  SyncVecEnv a(GetParam(), 2, 17);
  const std::vector<double>& obs = a.Reset();
  const int d = a.spec().obs_dim();
  EXPECT_NE(std::vector<double>(obs.begin(), obs.begin() + d), std::vector<double>(obs.begin() + d, obs.end()));
}

TEST_P(VecEnvTest, ThreadPoolEqualsSynchronous) {
  SyncVecEnv sync(GetParam(), 5, 99);
  ThreadPoolVecEnv threaded(GetParam(), 5, 99, 2);
  ExpectIdentical(RunRandom(sync, 60, 2), RunRandom(threaded, 60, 2));
}

INSTANTIATE_TEST_SUITE_P(SomeEnvs, VecEnvTest,
                         testing::Values("Pendulum-v0", "HalfCheetah-v2", "Hopper-v2", "LunarLanderContinuous-v2"), testing_util::EnvIdName);

TEST(VecEnvAutoResetTest, TimeLimitTruncatesAtStep200AndKeepsFinalObservation) {
  SyncVecEnv venv("Pendulum-v0", 2, 3);
  venv.Reset();
  std::vector<double> zeros(2, 0.0);
  std::vector<double> last_obs;
  for (int t = 1; t <= 200; ++t) {
    const VecStep& s = venv.Step(Span<const double>(zeros));
    for (int i = 0; i < 2; ++i) {
      ASSERT_FALSE(s.terminated[i]);
      ASSERT_EQ(static_cast<bool>(s.truncated[i]), t == 200) << "step " << t;
    }
    if (t == 199) last_obs = s.obs;
    if (t == 200) {
      // final_obs is the 200th observation: one more zero-torque step from the 199th.
      Pendulum check;
      check.Reset(std::optional<uint64_t>(0));
      EnvState st = check.GetState();
      const double th = std::atan2(last_obs[1], last_obs[0]);
      st.physics = {th, last_obs[2]};
      check.SetState(st);
      std::vector<double> expect(3);
      const double u[1] = {0.0};
      check.Step(Span<const double>(u, 1), Span<double>(expect));
      EXPECT_NEAR(s.final_obs[0], expect[0], 1e-12);
      EXPECT_NEAR(s.final_obs[2], expect[2], 1e-12);
      EXPECT_EQ(s.episode_length[0], 200);
      // The returned observation is the next episode's first one, not the final one.
      EXPECT_NE(s.obs[2], s.final_obs[2]);
      EXPECT_EQ(venv.env(0).elapsed_steps(), 0);
    }
  }
}

TEST(VecEnvAutoResetTest, EpisodeReturnIsTheSumOfRewards) {
  SyncVecEnv venv("Pendulum-v0", 1, 4);
  venv.Reset();
  std::vector<double> a(1, 1.0);
  double sum = 0.0;
  for (int t = 1; t <= 200; ++t) {
    const VecStep& s = venv.Step(Span<const double>(a));
    sum += s.reward[0];
    if (t == 200) {
      EXPECT_DOUBLE_EQ(s.episode_return[0], sum);
    }
  }
}

TEST(VecEnvErrorsTest, NanActionNamesEnvAndIndexAndStepsNothing) {
  SyncVecEnv venv("HalfCheetah-v2", 3, 0);
  const std::vector<double> before = venv.Reset();
  std::vector<double> actions(3 * 6, 0.0);
  actions[2 * 6 + 4] = std::numeric_limits<double>::quiet_NaN();
  try {
    venv.Step(Span<const double>(actions));
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("env 2, index 4"), std::string::npos) << msg;
  }
  EXPECT_EQ(venv.env(0).elapsed_steps(), 0);
  EXPECT_EQ(venv.observations(), before);
}

TEST(VecEnvErrorsTest, WrongActionCountIsNamed) {
  SyncVecEnv venv("Pendulum-v0", 4, 0);
  venv.Reset();
  std::vector<double> actions(3, 0.0);
  EXPECT_THROW(venv.Step(Span<const double>(actions)), std::invalid_argument);
}

TEST(VecEnvErrorsTest, ZeroEnvsIsAnError) { EXPECT_THROW(SyncVecEnv("Pendulum-v0", 0, 0), std::invalid_argument); }

TEST(ThreadPoolTest, RunsEveryIndexOnceAndRethrows) {
  ThreadPool pool(2);
  for (int rep = 0; rep < 200; ++rep) {
    std::vector<int> hits(37, 0);
    pool.ParallelFor(37, [&](int i) { hits[i]++; });
    for (int h : hits) ASSERT_EQ(h, 1);
  }
  EXPECT_THROW(pool.ParallelFor(8, [](int i) { if (i == 5) throw std::runtime_error("boom"); }),
               std::runtime_error);
  std::vector<int> hits(4, 0);
  pool.ParallelFor(4, [&](int i) { hits[i]++; });  // still usable after an error
  EXPECT_EQ(hits, std::vector<int>(4, 1));
}

}  // namespace
}  // namespace vild
