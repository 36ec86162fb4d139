// One env step of the project's env against gym 0.10.5's step on the original gym model, from 1000 states
// sampled along a random-action run of the gym model: same observation and reward (relative error <= 1e-8).
// The reference below is written from environments.md §1.7 and §2 and shares no code with the library's
// step (only the §1.5 legacy-inertia rule, which the model parity test checks against §7's tables).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "parity_util.h"
#include "vild/envs/mujoco/tasks.h"

namespace vild {
namespace {

using testing_util::LoadGymModel;
using testing_util::ModelPtr;

struct RefStep {
  std::vector<double> obs;
  double reward;
  bool done;
};

// gym 0.10.5's MujocoEnv + task, on the gym model.
class GymReference {
 public:
  GymReference(const MujocoTask& task, InertiaMode inertia)
      : task_(task), m_(LoadGymModel(task, inertia)), d_(mj_makeData(m_.get())), cfrc_(6 * m_->nbody, 0.0) {}
  ~GymReference() { mj_deleteData(d_); }

  const mjModel* m() const { return m_.get(); }
  void set_restore_warmstart(bool on) { restore_warmstart_ = on; }
  mjData* d() { return d_; }

  void Reset(Rng& rng) {
    mj_resetData(m_.get(), d_);
    const bool normal_qvel = task_.asset == "half_cheetah.xml" || task_.asset == "ant.xml";
    const double q = task_.asset == "half_cheetah.xml" || task_.asset == "ant.xml" ? 0.1
                     : task_.asset == "humanoid.xml"                               ? 0.01
                                                                                   : 0.005;
    for (int i = 0; i < m_->nq; ++i) d_->qpos[i] += rng.Uniform(-q, q);
    for (int i = 0; i < m_->nv; ++i) d_->qvel[i] += normal_qvel ? 0.1 * rng.Normal() : rng.Uniform(-q, q);
    mj_forward(m_.get(), d_);
    if (task_.contact_forces) {
      mj_rnePostConstraint(m_.get(), d_);
      std::copy(d_->cfrc_ext, d_->cfrc_ext + cfrc_.size(), cfrc_.begin());
    }
  }

  // The x the forward reward differences, read from mjData as it is (lagged).
  double X() const {
    if (task_.asset == "ant.xml") return d_->xpos[3 * 1];
    if (task_.asset == "humanoid.xml") {
      double s = 0, mass = 0;
      for (int b = 0; b < m_->nbody; ++b) {
        s += m_->body_mass[b] * d_->xipos[3 * b];
        mass += m_->body_mass[b];
      }
      return s / mass;
    }
    return d_->qpos[0];
  }

  RefStep Step(const std::vector<double>& a) {
    const double x_before = X();
    for (int i = 0; i < m_->nu; ++i) d_->ctrl[i] = a[i];
    for (int k = 0; k < task_.frame_skip - 1; ++k) mj_step(m_.get(), d_);
    if (task_.contact_forces) {  // §1.4: cfrc_ext of the forward pass before the last substep
      // mj_forward overwrites the solver warm start; restoring it keeps mj_step's own forward pass what
      // 1.50's was (one solve per substep). Without it Humanoid's PGS differs by ~1e-7 (see below).
      std::vector<double> warmstart(d_->qacc_warmstart, d_->qacc_warmstart + m_->nv);
      mj_forward(m_.get(), d_);
      mj_rnePostConstraint(m_.get(), d_);
      std::copy(d_->cfrc_ext, d_->cfrc_ext + cfrc_.size(), cfrc_.begin());
      if (restore_warmstart_) std::copy(warmstart.begin(), warmstart.end(), d_->qacc_warmstart);
    }
    mj_step(m_.get(), d_);
    const double x_after = X();
    RefStep r;
    const double* qp = d_->qpos;
    const double* qv = d_->qvel;
    auto add = [&](const double* x, int n, double clip) {
      for (int i = 0; i < n; ++i) r.obs.push_back(clip > 0 ? std::clamp(x[i], -clip, clip) : x[i]);
    };
    double ctrl_cost = 0;
    for (double v : a) ctrl_cost += v * v;
    const double dt = m_->opt.timestep * task_.frame_skip;
    const std::string& name = task_.asset;
    if (name == "half_cheetah.xml") {
      add(qp + 1, 8, 0);
      add(qv, 9, 0);
      r.reward = (x_after - x_before) / dt - 0.1 * ctrl_cost;
      r.done = false;
    } else if (name == "ant.xml") {
      add(qp + 2, 13, 0);
      add(qv, 14, 0);
      add(cfrc_.data(), 84, 1.0);
      double contact = 0;
      for (double f : cfrc_) contact += std::pow(std::clamp(f, -1.0, 1.0), 2);
      r.reward = (x_after - x_before) / dt - 0.5 * ctrl_cost - 0.5 * 1e-3 * contact + 1.0;
      bool finite = true;
      for (int i = 0; i < m_->nq; ++i) finite = finite && std::isfinite(qp[i]);
      for (int i = 0; i < m_->nv; ++i) finite = finite && std::isfinite(qv[i]);
      r.done = !(finite && qp[2] >= 0.2 && qp[2] <= 1.0);
    } else if (name == "walker2d.xml") {
      add(qp + 1, 8, 0);
      add(qv, 9, 10.0);
      r.reward = (x_after - x_before) / dt + 1.0 - 1e-3 * ctrl_cost;
      r.done = !(qp[1] > 0.8 && qp[1] < 2.0 && qp[2] > -1.0 && qp[2] < 1.0);
    } else if (name == "hopper.xml") {
      add(qp + 1, 5, 0);
      add(qv, 6, 10.0);
      r.reward = (x_after - x_before) / dt + 1.0 - 1e-3 * ctrl_cost;
      std::vector<double> s(qp, qp + 6);
      s.insert(s.end(), qv, qv + 6);
      bool ok = true;
      for (double v : s) ok = ok && std::isfinite(v);
      for (size_t i = 2; i < s.size(); ++i) ok = ok && std::abs(s[i]) < 100;
      r.done = !(ok && qp[1] > 0.7 && std::abs(qp[2]) < 0.2);
    } else {  // humanoid
      add(qp + 2, 22, 0);
      add(qv, 23, 0);
      add(d_->cinert, 140, 0);
      add(d_->cvel, 84, 0);
      add(d_->qfrc_actuator, 23, 0);
      add(cfrc_.data(), 84, 0);
      double ctrl2 = 0, impact = 0;
      for (int i = 0; i < m_->nu; ++i) ctrl2 += d_->ctrl[i] * d_->ctrl[i];
      for (double f : cfrc_) impact += f * f;
      r.reward = 0.25 * (x_after - x_before) / m_->opt.timestep - 0.1 * ctrl2 - std::min(0.5e-6 * impact, 10.0) + 5.0;
      r.done = qp[2] < 1.0 || qp[2] > 2.0;
    }
    return r;
  }

 private:
  const MujocoTask& task_;
  ModelPtr m_;
  mjData* d_;
  std::vector<double> cfrc_;
  bool restore_warmstart_ = true;
};

std::unique_ptr<MujocoEnv> MakeTask(const MujocoTask& task, InertiaMode inertia) {
  const MujocoOptions o{inertia};
  if (task.asset == "half_cheetah.xml") return MakeHalfCheetah(o);
  if (task.asset == "ant.xml") return MakeAnt(o);
  if (task.asset == "walker2d.xml") return MakeWalker2d(o);
  if (task.asset == "hopper.xml") return MakeHopper(o);
  return MakeHumanoid(o);
}

// Sets our env to the reference's current state (including warm start and the lagged x).
void CopyState(GymReference& ref, Env& env) {
  const mjModel* m = ref.m();
  mjData* d = ref.d();
  EnvState state = env.GetState();
  state.physics.clear();
  state.physics.push_back(d->time);
  state.physics.insert(state.physics.end(), d->qpos, d->qpos + m->nq);
  state.physics.insert(state.physics.end(), d->qvel, d->qvel + m->nv);
  state.physics.insert(state.physics.end(), d->act, d->act + m->na);
  state.physics.insert(state.physics.end(), d->qacc_warmstart, d->qacc_warmstart + m->nv);
  state.physics.insert(state.physics.end(), d->ctrl, d->ctrl + m->nu);
  state.physics.push_back(ref.X());
  state.elapsed_steps = 0;
  state.needs_reset = false;
  env.SetState(state);
}

struct ParityCase {
  const MujocoTask* (*task)();
  InertiaMode inertia;
};

class DynamicsParityTest : public testing::TestWithParam<ParityCase> {};

TEST_P(DynamicsParityTest, OneStepFrom1000SampledStatesMatchesTo1e8) {
  const MujocoTask& task = *GetParam().task();
  GymReference ref(task, GetParam().inertia);
  auto env = MakeTask(task, GetParam().inertia);
  env->Reset(std::optional<uint64_t>(0));
  Rng rng(2024);
  ref.Reset(rng);
  const mjModel* m = ref.m();
  std::vector<double> action(m->nu), obs(env->obs_dim());
  double worst_obs = 0.0, worst_reward = 0.0;
  int done_mismatch = 0, episodes = 1;
  for (int sample = 0; sample < 1000; ++sample) {
    // Random actions up to 1.2x the control range, so that MuJoCo's clamping is exercised too.
    for (int i = 0; i < m->nu; ++i) action[i] = 1.2 * rng.Uniform(m->actuator_ctrlrange[2 * i], m->actuator_ctrlrange[2 * i + 1]);
    CopyState(ref, *env);

    const StepResult ours = env->Step(Span<const double>(action), Span<double>(obs));
    const RefStep gym = ref.Step(action);
    ASSERT_EQ(gym.obs.size(), obs.size());
    for (size_t i = 0; i < obs.size(); ++i) {
      const double err = std::abs(obs[i] - gym.obs[i]) / std::max(1.0, std::abs(gym.obs[i]));
      worst_obs = std::max(worst_obs, err);
      ASSERT_LE(err, 1e-8) << task.id << " sample " << sample << " obs[" << i << "] ours " << obs[i] << " gym "
                           << gym.obs[i];
    }
    worst_reward = std::max(worst_reward, std::abs(ours.reward - gym.reward) / std::max(1.0, std::abs(gym.reward)));
    ASSERT_LE(worst_reward, 1e-8) << task.id << " sample " << sample;
    done_mismatch += ours.terminated != gym.done;
    if (gym.done) {
      ref.Reset(rng);
      ++episodes;
    }
  }
  EXPECT_EQ(done_mismatch, 0);
  RecordProperty("worst_obs_rel_error", std::to_string(worst_obs));
  RecordProperty("worst_reward_rel_error", std::to_string(worst_reward));
  std::printf("  %s: 1000 states, %d episodes, worst relative error obs %.2e reward %.2e\n", task.id.c_str(),
              episodes, worst_obs, worst_reward);
}

// Why the extra forward pass must not touch the warm start: Humanoid's PGS (50 iterations) does not converge,
// so a second solve from the first one's result moves qvel by more than 1e-8 within 100 steps.
TEST(ContactForceTimingTest, NaiveExtraForwardPassChangesHumanoidByMoreThan1e8) {
  GymReference ref(HumanoidTask(), InertiaMode::kLegacy);
  ref.set_restore_warmstart(false);
  auto env = MakeHumanoid();
  env->Reset(std::optional<uint64_t>(0));
  Rng rng(7);
  ref.Reset(rng);
  std::vector<double> action(ref.m()->nu), obs(env->obs_dim());
  double worst = 0.0;
  for (int t = 0; t < 100; ++t) {
    for (double& a : action) a = rng.Uniform(-0.4, 0.4);
    CopyState(ref, *env);
    env->Step(Span<const double>(action), Span<double>(obs));
    const RefStep gym = ref.Step(action);
    for (int i = 22; i < 45; ++i) worst = std::max(worst, std::abs(obs[i] - gym.obs[i]) / std::max(1.0, std::abs(gym.obs[i])));
    if (gym.done) ref.Reset(rng);
  }
  EXPECT_GT(worst, 1e-8);
}

// The parity check separates the inertia variants: legacy env against the 2.2.2-inertia gym model differs.
TEST(InertiaModeTest, LegacyEnvDiffersFromModernGymModelByMoreThan1e6) {
  GymReference ref(HalfCheetahTask(), InertiaMode::kModern);
  auto env = MakeHalfCheetah(MujocoOptions{InertiaMode::kLegacy});
  env->Reset(std::optional<uint64_t>(0));
  Rng rng(3);
  ref.Reset(rng);
  std::vector<double> action(ref.m()->nu), obs(env->obs_dim());
  double worst = 0.0;
  for (int t = 0; t < 50; ++t) {
    for (double& a : action) a = rng.Uniform(-1, 1);
    CopyState(ref, *env);
    env->Step(Span<const double>(action), Span<double>(obs));
    const RefStep gym = ref.Step(action);
    for (size_t i = 0; i < obs.size(); ++i) worst = std::max(worst, std::abs(obs[i] - gym.obs[i]));
  }
  EXPECT_GT(worst, 1e-6);
}

const MujocoTask* HalfCheetahP() { return &HalfCheetahTask(); }
const MujocoTask* AntP() { return &AntTask(); }
const MujocoTask* Walker2dP() { return &Walker2dTask(); }
const MujocoTask* HopperP() { return &HopperTask(); }
const MujocoTask* HumanoidP() { return &HumanoidTask(); }

INSTANTIATE_TEST_SUITE_P(
    Tasks, DynamicsParityTest,
    testing::Values(ParityCase{&HalfCheetahP, InertiaMode::kLegacy}, ParityCase{&AntP, InertiaMode::kLegacy},
                    ParityCase{&Walker2dP, InertiaMode::kLegacy}, ParityCase{&HopperP, InertiaMode::kLegacy},
                    ParityCase{&HumanoidP, InertiaMode::kLegacy}, ParityCase{&HalfCheetahP, InertiaMode::kModern},
                    ParityCase{&AntP, InertiaMode::kModern}, ParityCase{&HumanoidP, InertiaMode::kModern}),
    [](const testing::TestParamInfo<ParityCase>& p) {
      std::string name = p.param.task()->asset;
      name = name.substr(0, name.find('.'));
      return name + (p.param.inertia == InertiaMode::kLegacy ? "_legacy" : "_modern");
    });

}  // namespace
}  // namespace vild
