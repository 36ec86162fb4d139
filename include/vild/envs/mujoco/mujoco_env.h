#pragma once
// Gym v2 MuJoCo tasks on MuJoCo 2.2.2, reproducing what the paper ran on (gym 0.10.5 + MuJoCo 1.50):
// legacy capsule inertia, cfrc_ext from the forward pass that starts the last substep, and body positions
// read straight after mj_step (the xpos/xipos "lag"). See environments.md §1.

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "vild/env/env.h"
#include "vild/envs/mujoco/physics_options.h"

namespace vild {

enum class InertiaMode {
  kLegacy,  // MuJoCo 1.50's capsule rule (the -v2 default: what the paper's numbers were produced on)
  kModern,  // MuJoCo 2.2.2's exact capsule inertia, as modern gym/Gymnasium benchmarks use
};

struct MujocoOptions {
  MujocoOptions() = default;
  explicit MujocoOptions(InertiaMode i, PhysicsOptions p = {}) : inertia(i), physics(p) {}
  InertiaMode inertia = InertiaMode::kLegacy;
  PhysicsOptions physics;  // mjOption variants (issue 36); the default keeps the model's own settings
};

// Constant description of one gym v2 MuJoCo task.
struct MujocoTask {
  std::string id;                // "HalfCheetah-v2"
  std::string asset;             // embedded MJCF file name
  int frame_skip = 1;
  int obs_dim = 0;
  double total_mass = 0.0;       // the model's settotalmass (0: none), re-applied to legacy masses
  bool contact_forces = false;   // the observation or reward uses cfrc_ext (Ant, Humanoid)
  double reward_threshold = 0.0;  // NaN when gym registers none
};

// A compiled model shared by every env of the same task and options (const after construction).
class MujocoModel {
 public:
  // Compiles an MJCF string; throws std::runtime_error with MuJoCo's message on failure.
  static std::shared_ptr<const MujocoModel> FromXml(const std::string& name, const std::string& xml,
                                                    const MujocoOptions& options, double total_mass);
  // The cached model of an embedded asset.
  static std::shared_ptr<const MujocoModel> Get(const MujocoTask& task, const MujocoOptions& options);
  explicit MujocoModel(mjModel* m) : m_(m, mj_deleteModel) {}
  const mjModel* get() const { return m_.get(); }

 private:
  std::unique_ptr<mjModel, decltype(&mj_deleteModel)> m_;
};

class MujocoEnv : public Env {
 public:
  ~MujocoEnv() override;
  const mjModel* model() const { return model_->get(); }
  const mjData* data() const { return d_; }
  const MujocoTask& task() const { return task_; }
  // Contact forces kept from the last substep's forward pass, (nbody, 6); zeros for tasks without them.
  const std::vector<double>& cfrc_ext() const { return cfrc_ext_; }

 protected:
  MujocoEnv(const MujocoTask& task, const MujocoOptions& options);

  // The task's parts of gym's step/reset (the sequence itself is MujocoEnv's, environments.md §1.7).
  virtual void AddResetNoise(Rng& rng, double* qpos, double* qvel) const = 0;
  virtual double ForwardPosition() const = 0;  // x used by the forward reward, read without mj_forward
  virtual double Reward(double x_before, double x_after, const double* action) const = 0;
  virtual bool Terminated() const = 0;
  virtual void Observe(double* obs) const = 0;

  void ResetImpl(Rng& rng, double* obs) final;
  StepResult StepImpl(const double* action, double* obs) final;
  // Layout: [time, qpos (nq), qvel (nv), act (na), qacc_warmstart (nv), ctrl (nu), x_lagged]. The solver
  // warm start (Humanoid's PGS stops short of convergence) and the lagged x make a resumed step exact.
  std::vector<double> GetPhysicsState() const final;
  void SetPhysicsState(const std::vector<double>& physics) final;

  mjData* d_ = nullptr;
  std::vector<double> cfrc_ext_;

 private:
  MujocoEnv(const MujocoTask& task, std::shared_ptr<const MujocoModel> compiled, const MujocoOptions& options);
  void LastSubstepWithContactForces();
  size_t PhysicsStateSize() const;

  MujocoTask task_;
  std::shared_ptr<const MujocoModel> model_;
  double x_lagged_ = 0.0;  // ForwardPosition() as left by the previous step (or reset)
};

}  // namespace vild
