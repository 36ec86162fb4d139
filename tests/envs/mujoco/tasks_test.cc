// Per task: spaces, dt, time limit, termination rules and reset-noise ranges of gym v2 (environments.md §1-§2).
#include "vild/envs/mujoco/tasks.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "vild/env/registry.h"

namespace vild {
namespace {

struct TaskFacts {
  std::string id;
  int obs, act;
  double act_bound, dt;
  int nq, nv, nbody;
  double qpos_noise, qvel_noise;  // uniform half-width; qvel_noise < 0: 0.1·N(0, 1)
};

const TaskFacts kFacts[] = {
    {"HalfCheetah-v2", 17, 6, 1.0, 0.05, 9, 9, 8, 0.1, -1},
    {"Ant-v2", 111, 8, 1.0, 0.05, 15, 14, 14, 0.1, -1},
    {"Walker2d-v2", 17, 6, 1.0, 0.008, 9, 9, 8, 0.005, 0.005},
    {"Hopper-v2", 11, 3, 1.0, 0.008, 6, 6, 5, 0.005, 0.005},
    {"Humanoid-v2", 376, 17, 0.4, 0.015, 24, 23, 14, 0.01, 0.01},
};

class TaskFactsTest : public testing::TestWithParam<TaskFacts> {
 protected:
  std::unique_ptr<MujocoEnv> Make() const {
    auto env = MakeEnv(GetParam().id);
    return std::unique_ptr<MujocoEnv>(static_cast<MujocoEnv*>(env.release()));
  }
};

TEST_P(TaskFactsTest, SpacesDtAndTimeLimitMatchGym) {
  const TaskFacts& f = GetParam();
  auto env = Make();
  const EnvSpec& s = env->spec();
  EXPECT_EQ(s.obs_dim(), f.obs);
  EXPECT_EQ(s.act_dim(), f.act);
  EXPECT_NEAR(s.dt, f.dt, 1e-15);
  EXPECT_EQ(s.max_episode_steps, 1000);
  for (int i = 0; i < f.act; ++i) {
    EXPECT_EQ(s.action_space.low[i], -f.act_bound);
    EXPECT_EQ(s.action_space.high[i], f.act_bound);
  }
  for (int i = 0; i < f.obs; ++i) EXPECT_TRUE(std::isinf(s.observation_space.high[i]));
  EXPECT_EQ(env->model()->nq, f.nq);
  EXPECT_EQ(env->model()->nv, f.nv);
  EXPECT_EQ(env->model()->nbody, f.nbody);
}

TEST_P(TaskFactsTest, ResetNoiseStaysInRangeAndFillsIt) {
  const TaskFacts& f = GetParam();
  auto env = Make();
  const mjModel* m = env->model();
  double max_q = 0.0, sum_v2 = 0.0, max_v = 0.0;
  const int n = 300;
  const int free_joint = m->jnt_type[0] == mjJNT_FREE ? 7 : 0;  // quaternion renormalised: skip qpos[3:7]
  for (int r = 0; r < n; ++r) {
    env->Reset(static_cast<uint64_t>(r));
    for (int i = 0; i < m->nq; ++i) {
      if (free_joint && i >= 3 && i < 7) continue;
      const double dq = env->data()->qpos[i] - m->qpos0[i];
      ASSERT_LE(std::abs(dq), f.qpos_noise) << "qpos[" << i << "]";
      max_q = std::max(max_q, std::abs(dq));
    }
    for (int i = 0; i < m->nv; ++i) {
      const double v = env->data()->qvel[i];
      if (f.qvel_noise > 0) {
        ASSERT_LE(std::abs(v), f.qvel_noise) << "qvel[" << i << "]";
      }
      max_v = std::max(max_v, std::abs(v));
      sum_v2 += v * v;
    }
  }
  EXPECT_GT(max_q, 0.98 * f.qpos_noise);
  if (f.qvel_noise > 0) {
    EXPECT_GT(max_v, 0.98 * f.qvel_noise);
  } else {
    EXPECT_NEAR(std::sqrt(sum_v2 / (n * m->nv)), 0.1, 0.01);  // 0.1 · N(0, 1)
  }
}

// Noise is added to all four quaternion entries; mj_forward renormalises them in place (§1.2).
TEST(ResetTest, AntAndHumanoidFreeJointQuaternionIsUnitAfterNoise) {
  for (const char* id : {"Ant-v2", "Humanoid-v2"}) {
    auto env = MakeEnv(id);
    env->Reset(std::optional<uint64_t>(3));
    const double* q = static_cast<MujocoEnv*>(env.get())->data()->qpos + 3;
    EXPECT_NEAR(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3], 1.0, 1e-12) << id;
    EXPECT_NE(q[1], 0.0) << id;  // the noise did reach the quaternion
  }
}

INSTANTIATE_TEST_SUITE_P(Tasks, TaskFactsTest, testing::ValuesIn(kFacts),
                         [](const testing::TestParamInfo<TaskFacts>& p) {
                           return p.param.id.substr(0, p.param.id.find('-'));
                         });

// Termination: start from a state with the given qpos entries and zero velocity, take one zero-action step.
bool TerminatesFrom(const std::string& id, std::vector<std::pair<int, double>> qpos) {
  auto env = MakeEnv(id);
  env->Reset(std::optional<uint64_t>(0));
  auto* mj = static_cast<MujocoEnv*>(env.get());
  const mjModel* m = mj->model();
  EnvState s = env->GetState();
  // Layout [time, qpos, qvel, act, warmstart, ctrl, x]: qpos0 with the overrides, everything else 0.
  std::fill(s.physics.begin(), s.physics.end(), 0.0);
  for (int i = 0; i < m->nq; ++i) s.physics[1 + i] = m->qpos0[i];
  for (const auto& [i, v] : qpos) s.physics[1 + i] = v;
  env->SetState(s);
  std::vector<double> a(env->act_dim(), 0.0), obs(env->obs_dim());
  return env->Step(Span<const double>(a), Span<double>(obs)).terminated;
}

TEST(TerminationTest, HalfCheetahNeverTerminates) {
  EXPECT_FALSE(TerminatesFrom("HalfCheetah-v2", {{1, -5.0}, {2, 3.0}}));
}

// The lower bound 0.2 is physically out of reach (the torso sphere has radius 0.25); the upper one is not.
TEST(TerminationTest, AntHealthyZAtMost1p0) {
  EXPECT_FALSE(TerminatesFrom("Ant-v2", {{2, 0.75}}));
  EXPECT_FALSE(TerminatesFrom("Ant-v2", {{2, 0.95}}));  // the ankle limits lift it to ~0.97 in one step
  EXPECT_TRUE(TerminatesFrom("Ant-v2", {{2, 1.05}}));
  EXPECT_TRUE(TerminatesFrom("Ant-v2", {{2, 1.5}}));
}

TEST(TerminationTest, Walker2dHeight0p8To2AngleBelow1) {
  EXPECT_FALSE(TerminatesFrom("Walker2d-v2", {{1, 1.25}, {2, 0.0}}));
  EXPECT_TRUE(TerminatesFrom("Walker2d-v2", {{1, 0.7}}));
  EXPECT_TRUE(TerminatesFrom("Walker2d-v2", {{1, 2.5}}));
  EXPECT_TRUE(TerminatesFrom("Walker2d-v2", {{2, 1.1}}));
  EXPECT_TRUE(TerminatesFrom("Walker2d-v2", {{2, -1.1}}));
}

TEST(TerminationTest, HopperHeightAbove0p7AngleBelow0p2) {
  EXPECT_FALSE(TerminatesFrom("Hopper-v2", {{1, 1.25}}));
  EXPECT_TRUE(TerminatesFrom("Hopper-v2", {{1, 0.6}}));
  EXPECT_TRUE(TerminatesFrom("Hopper-v2", {{2, 0.25}}));
  EXPECT_TRUE(TerminatesFrom("Hopper-v2", {{2, -0.25}}));
  EXPECT_TRUE(TerminatesFrom("Hopper-v2", {{3, 150.0}}));  // |s[2:]| < 100
}

TEST(TerminationTest, HumanoidHeight1To2) {
  EXPECT_FALSE(TerminatesFrom("Humanoid-v2", {{2, 1.4}}));
  EXPECT_TRUE(TerminatesFrom("Humanoid-v2", {{2, 0.9}}));
  EXPECT_TRUE(TerminatesFrom("Humanoid-v2", {{2, 2.1}}));
}

TEST(TimeLimitTest, HalfCheetahTruncatesAtStep1000) {
  auto env = MakeEnv("HalfCheetah-v2");
  std::vector<double> obs = env->Reset(std::optional<uint64_t>(0)), a(6, 0.0);
  StepResult r;
  for (int t = 1; t <= 1000; ++t) {
    r = env->Step(Span<const double>(a), Span<double>(obs));
    ASSERT_EQ(r.truncated, t == 1000) << "step " << t;
  }
  EXPECT_FALSE(r.terminated);
  EXPECT_TRUE(env->needs_reset());
}

TEST(RewardTest, HalfCheetahControlCostUsesTheUnclippedAction) {
  auto a = MakeEnv("HalfCheetah-v2"), b = MakeEnv("HalfCheetah-v2");
  std::vector<double> oa = a->Reset(std::optional<uint64_t>(1)), ob = b->Reset(std::optional<uint64_t>(1));
  std::vector<double> inside(6, 1.0), outside(6, 2.0);
  const double ra = a->Step(Span<const double>(inside), Span<double>(oa)).reward;
  const double rb = b->Step(Span<const double>(outside), Span<double>(ob)).reward;
  EXPECT_EQ(oa, ob);  // MuJoCo clamps ctrl to [-1, 1]: same motion
  EXPECT_NEAR(ra - rb, 0.1 * 6 * (4.0 - 1.0), 1e-12);  // but the cost sees 2.0
}

}  // namespace
}  // namespace vild
