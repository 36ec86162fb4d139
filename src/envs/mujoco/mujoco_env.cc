#include "vild/envs/mujoco/mujoco_env.h"

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "vild/envs/mujoco/assets.h"
#include "vild/envs/mujoco/legacy_inertia.h"

namespace vild {

namespace {

std::string PhysicsDescription(const MujocoOptions& options) {
  std::ostringstream s;
  s << "mujoco " << mj_versionString() << ", "
    << (options.inertia == InertiaMode::kLegacy ? "legacy (1.50) capsule inertia" : "2.2.2 inertia");
  if (!options.physics.IsModelDefault()) s << ", physics " << options.physics.ToString();
  return s.str();
}

EnvSpec MakeMujocoSpec(const MujocoTask& task, const MujocoOptions& options, const mjModel* m) {
  EnvSpec spec;
  spec.id = task.id;
  spec.observation_space = Box::Uniform(task.obs_dim, -INFINITY, INFINITY);
  spec.action_space.low.resize(m->nu);
  spec.action_space.high.resize(m->nu);
  for (int i = 0; i < m->nu; ++i) {
    spec.action_space.low[i] = m->actuator_ctrlrange[2 * i];
    spec.action_space.high[i] = m->actuator_ctrlrange[2 * i + 1];
  }
  spec.max_episode_steps = 1000;
  spec.dt = m->opt.timestep * task.frame_skip;
  spec.reward_threshold = task.reward_threshold;
  spec.physics = PhysicsDescription(options);
  return spec;
}

}  // namespace

std::shared_ptr<const MujocoModel> MujocoModel::FromXml(const std::string& name, const std::string& xml,
                                                        const MujocoOptions& options, double total_mass) {
  // mjVFS holds 2000 fixed-size names: far too big for the stack.
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("MuJoCo: could not create virtual file " + name);
  }
  const int index = mj_findFileVFS(vfs.get(), name.c_str());
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error));
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw std::runtime_error("MuJoCo could not load " + name + ": " + error);
  auto model = std::make_shared<MujocoModel>(m);
  if (options.inertia == InertiaMode::kLegacy) ApplyLegacyInertia(m, total_mass);
  options.physics.ApplyTo(m);
  return model;
}

std::shared_ptr<const MujocoModel> MujocoModel::Get(const MujocoTask& task, const MujocoOptions& options) {
  static std::mutex mutex;
  static std::map<std::tuple<std::string, int, std::string>, std::shared_ptr<const MujocoModel>> cache;
  const std::lock_guard<std::mutex> lock(mutex);
  auto key = std::make_tuple(task.asset, static_cast<int>(options.inertia), options.physics.ToString());
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const EmbeddedFile& file = FindEmbeddedAsset(task.asset);
  auto model = FromXml(task.asset, std::string(file.text, file.size), options, task.total_mass);
  cache.emplace(key, model);
  return model;
}

MujocoEnv::MujocoEnv(const MujocoTask& task, const MujocoOptions& options)
    : MujocoEnv(task, MujocoModel::Get(task, options), options) {}

MujocoEnv::MujocoEnv(const MujocoTask& task, std::shared_ptr<const MujocoModel> compiled,
                     const MujocoOptions& options)
    : Env(MakeMujocoSpec(task, options, compiled->get())), task_(task), model_(std::move(compiled)) {
  d_ = mj_makeData(model());
  if (d_ == nullptr) throw std::runtime_error(task.id + ": mj_makeData failed");
  cfrc_ext_.assign(6 * model()->nbody, 0.0);
}

MujocoEnv::~MujocoEnv() { mj_deleteData(d_); }

void MujocoEnv::ResetImpl(Rng& rng, double* obs) {
  const mjModel* m = model();
  mj_resetData(m, d_);  // qpos = qpos0, qvel = 0, warm start 0
  AddResetNoise(rng, d_->qpos, d_->qvel);
  mj_forward(m, d_);  // also normalises the free-joint quaternion in place, as 1.50 did
  if (task_.contact_forces) {
    mj_rnePostConstraint(m, d_);
    std::copy(d_->cfrc_ext, d_->cfrc_ext + 6 * m->nbody, cfrc_ext_.begin());
  }
  x_lagged_ = ForwardPosition();
  Observe(obs);
}

// mj_step's own sequence (checks, forward, integrator), with cfrc_ext taken from its forward pass as
// MuJoCo 1.50 did; one forward pass per substep, no extra mj_forward.
void MujocoEnv::LastSubstepWithContactForces() {
  const mjModel* m = model();
  mj_checkPos(m, d_);
  mj_checkVel(m, d_);
  mj_forward(m, d_);
  mj_checkAcc(m, d_);
  mj_rnePostConstraint(m, d_);
  std::copy(d_->cfrc_ext, d_->cfrc_ext + 6 * m->nbody, cfrc_ext_.begin());
  if (m->opt.integrator == mjINT_RK4) {
    mj_RungeKutta(m, d_, 4);
  } else {
    mj_Euler(m, d_);
  }
}

StepResult MujocoEnv::StepImpl(const double* action, double* obs) {
  const mjModel* m = model();
  const double x_before = x_lagged_;
  std::copy(action, action + m->nu, d_->ctrl);  // raw: MuJoCo clamps internally (ctrllimited)
  const int plain_substeps = task_.contact_forces ? task_.frame_skip - 1 : task_.frame_skip;
  for (int i = 0; i < plain_substeps; ++i) mj_step(m, d_);
  if (task_.contact_forces) LastSubstepWithContactForces();
  const double x_after = ForwardPosition();  // lagged: no mj_forward, as gym
  x_lagged_ = x_after;
  Observe(obs);
  return StepResult{Reward(x_before, x_after, action), Terminated(), false};
}

size_t MujocoEnv::PhysicsStateSize() const {
  const mjModel* m = model();
  return 1 + m->nq + m->nv + m->na + m->nv + m->nu + 1;
}

std::vector<double> MujocoEnv::GetPhysicsState() const {
  const mjModel* m = model();
  std::vector<double> s;
  s.reserve(PhysicsStateSize());
  s.push_back(d_->time);
  s.insert(s.end(), d_->qpos, d_->qpos + m->nq);
  s.insert(s.end(), d_->qvel, d_->qvel + m->nv);
  s.insert(s.end(), d_->act, d_->act + m->na);
  s.insert(s.end(), d_->qacc_warmstart, d_->qacc_warmstart + m->nv);
  s.insert(s.end(), d_->ctrl, d_->ctrl + m->nu);
  s.push_back(x_lagged_);
  return s;
}

void MujocoEnv::SetPhysicsState(const std::vector<double>& s) {
  const mjModel* m = model();
  if (s.size() != PhysicsStateSize()) {
    std::ostringstream msg;
    msg << task_.id << ": physics state has length " << s.size() << ", expected " << PhysicsStateSize()
        << " (time, qpos " << m->nq << ", qvel " << m->nv << ", act " << m->na << ", qacc_warmstart " << m->nv
        << ", ctrl " << m->nu << ", x_lagged)";
    throw std::invalid_argument(msg.str());
  }
  const double* p = s.data();
  d_->time = *p++;
  std::copy(p, p + m->nq, d_->qpos), p += m->nq;
  std::copy(p, p + m->nv, d_->qvel), p += m->nv;
  std::copy(p, p + m->na, d_->act), p += m->na;
  std::copy(p, p + m->nv, d_->qacc_warmstart), p += m->nv;
  std::copy(p, p + m->nu, d_->ctrl), p += m->nu;
  x_lagged_ = *p;
}

}  // namespace vild
