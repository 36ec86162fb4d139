#include "vild/envs/mujoco/tasks.h"

#include <algorithm>
#include <cmath>

namespace vild {

namespace {

double SumSquares(const double* x, int n) {
  double s = 0.0;
  for (int i = 0; i < n; ++i) s += x[i] * x[i];
  return s;
}

bool AllFinite(const double* x, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) return false;
  }
  return true;
}

void UniformNoise(Rng& rng, double* x, int n, double scale) {
  for (int i = 0; i < n; ++i) x[i] += rng.Uniform(-scale, scale);
}

// Writes clip(x, -limit, limit) (limit <= 0: no clipping) and returns the end of the output.
double* Append(double* out, const double* x, int n, double limit = 0.0) {
  for (int i = 0; i < n; ++i) out[i] = limit > 0.0 ? std::clamp(x[i], -limit, limit) : x[i];
  return out + n;
}

// --- HalfCheetah-v2 (§2.1) ---
class HalfCheetah final : public MujocoEnv {
 public:
  explicit HalfCheetah(const MujocoOptions& o) : MujocoEnv(HalfCheetahTask(), o) {}

 protected:
  void AddResetNoise(Rng& rng, double* qpos, double* qvel) const override {
    UniformNoise(rng, qpos, model()->nq, 0.1);
    for (int i = 0; i < model()->nv; ++i) qvel[i] += 0.1 * rng.Normal();
  }
  double ForwardPosition() const override { return d_->qpos[0]; }
  double Reward(double x_before, double x_after, const double* a) const override {
    return (x_after - x_before) / spec().dt - 0.1 * SumSquares(a, model()->nu);
  }
  bool Terminated() const override { return false; }
  void Observe(double* obs) const override {
    obs = Append(obs, d_->qpos + 1, model()->nq - 1);  // root x left out
    Append(obs, d_->qvel, model()->nv);
  }
};

// --- Ant-v2 (§2.2) ---
class Ant final : public MujocoEnv {
 public:
  explicit Ant(const MujocoOptions& o) : MujocoEnv(AntTask(), o) {}

 protected:
  void AddResetNoise(Rng& rng, double* qpos, double* qvel) const override {
    UniformNoise(rng, qpos, model()->nq, 0.1);
    for (int i = 0; i < model()->nv; ++i) qvel[i] += 0.1 * rng.Normal();
  }
  double ForwardPosition() const override { return d_->xpos[3 * kTorso]; }  // body origin, lagged
  double Reward(double x_before, double x_after, const double* a) const override {
    double contact_cost = 0.0;
    for (double f : cfrc_ext_) {
      const double c = std::clamp(f, -1.0, 1.0);
      contact_cost += c * c;
    }
    return (x_after - x_before) / spec().dt - 0.5 * SumSquares(a, model()->nu) - 0.5e-3 * contact_cost + 1.0;
  }
  bool Terminated() const override {
    const mjModel* m = model();
    const bool healthy = AllFinite(d_->qpos, m->nq) && AllFinite(d_->qvel, m->nv) && d_->qpos[2] >= 0.2 &&
                         d_->qpos[2] <= 1.0;
    return !healthy;
  }
  void Observe(double* obs) const override {
    obs = Append(obs, d_->qpos + 2, model()->nq - 2);  // torso x, y left out
    obs = Append(obs, d_->qvel, model()->nv);
    Append(obs, cfrc_ext_.data(), static_cast<int>(cfrc_ext_.size()), 1.0);
  }

 private:
  static constexpr int kTorso = 1;
};

// --- Walker2d-v2 (§2.3) and Hopper-v2 (§2.4): planar walkers sharing reward and observation ---
class PlanarWalker : public MujocoEnv {
 public:
  using MujocoEnv::MujocoEnv;

 protected:
  void AddResetNoise(Rng& rng, double* qpos, double* qvel) const override {
    UniformNoise(rng, qpos, model()->nq, 0.005);
    UniformNoise(rng, qvel, model()->nv, 0.005);
  }
  double ForwardPosition() const override { return d_->qpos[0]; }
  double Reward(double x_before, double x_after, const double* a) const override {
    return (x_after - x_before) / spec().dt + 1.0 - 1e-3 * SumSquares(a, model()->nu);
  }
  void Observe(double* obs) const override {
    obs = Append(obs, d_->qpos + 1, model()->nq - 1);
    Append(obs, d_->qvel, model()->nv, 10.0);
  }
};

class Walker2d final : public PlanarWalker {
 public:
  explicit Walker2d(const MujocoOptions& o) : PlanarWalker(Walker2dTask(), o) {}

 protected:
  bool Terminated() const override {  // v2: strict bounds, no finiteness check
    const double height = d_->qpos[1], angle = d_->qpos[2];
    return !(height > 0.8 && height < 2.0 && angle > -1.0 && angle < 1.0);
  }
};

class Hopper final : public PlanarWalker {
 public:
  explicit Hopper(const MujocoOptions& o) : PlanarWalker(HopperTask(), o) {}

 protected:
  bool Terminated() const override {
    const mjModel* m = model();
    if (!AllFinite(d_->qpos, m->nq) || !AllFinite(d_->qvel, m->nv)) return true;
    for (int i = 2; i < m->nq; ++i) {  // s[2:] of concat(qpos, qvel)
      if (std::abs(d_->qpos[i]) >= 100.0) return true;
    }
    for (int i = 0; i < m->nv; ++i) {
      if (std::abs(d_->qvel[i]) >= 100.0) return true;
    }
    return !(d_->qpos[1] > 0.7 && std::abs(d_->qpos[2]) < 0.2);
  }
};

// --- Humanoid-v2 (§2.5) ---
class Humanoid final : public MujocoEnv {
 public:
  explicit Humanoid(const MujocoOptions& o) : MujocoEnv(HumanoidTask(), o) {
    for (int b = 0; b < model()->nbody; ++b) total_mass_ += model()->body_mass[b];
  }

 protected:
  void AddResetNoise(Rng& rng, double* qpos, double* qvel) const override {
    UniformNoise(rng, qpos, model()->nq, 0.01);
    UniformNoise(rng, qvel, model()->nv, 0.01);
  }
  // Mass-weighted mean x of the body centres of mass (xipos, lagged).
  double ForwardPosition() const override {
    double s = 0.0;
    for (int b = 0; b < model()->nbody; ++b) s += model()->body_mass[b] * d_->xipos[3 * b];
    return s / total_mass_;
  }
  double Reward(double x_before, double x_after, const double* a) const override {
    const mjModel* m = model();
    const double lin_vel_cost = 0.25 * (x_after - x_before) / m->opt.timestep;  // opt.timestep, not dt
    const double quad_ctrl_cost = 0.1 * SumSquares(d_->ctrl, m->nu);
    const double impact_cost =
        std::min(0.5e-6 * SumSquares(cfrc_ext_.data(), static_cast<int>(cfrc_ext_.size())), 10.0);
    return lin_vel_cost - quad_ctrl_cost - impact_cost + 5.0;
  }
  bool Terminated() const override { return d_->qpos[2] < 1.0 || d_->qpos[2] > 2.0; }
  void Observe(double* obs) const override {
    const mjModel* m = model();
    obs = Append(obs, d_->qpos + 2, m->nq - 2);
    obs = Append(obs, d_->qvel, m->nv);
    obs = Append(obs, d_->cinert, 10 * m->nbody);
    obs = Append(obs, d_->cvel, 6 * m->nbody);
    obs = Append(obs, d_->qfrc_actuator, m->nv);
    Append(obs, cfrc_ext_.data(), static_cast<int>(cfrc_ext_.size()));  // unclipped
  }

 private:
  double total_mass_ = 0.0;
};

}  // namespace

const MujocoTask& HalfCheetahTask() {
  static const MujocoTask t{"HalfCheetah-v2", "half_cheetah.xml", 5, 17, 14.0, false, 4800.0};
  return t;
}
const MujocoTask& AntTask() {
  static const MujocoTask t{"Ant-v2", "ant.xml", 5, 111, 0.0, true, 6000.0};
  return t;
}
const MujocoTask& Walker2dTask() {
  static const MujocoTask t{"Walker2d-v2", "walker2d.xml", 4, 17, 0.0, false, NAN};
  return t;
}
const MujocoTask& HopperTask() {
  static const MujocoTask t{"Hopper-v2", "hopper.xml", 4, 11, 0.0, false, 3800.0};
  return t;
}
const MujocoTask& HumanoidTask() {
  static const MujocoTask t{"Humanoid-v2", "humanoid.xml", 5, 376, 0.0, true, NAN};
  return t;
}

std::unique_ptr<MujocoEnv> MakeHalfCheetah(const MujocoOptions& o) { return std::make_unique<HalfCheetah>(o); }
std::unique_ptr<MujocoEnv> MakeAnt(const MujocoOptions& o) { return std::make_unique<Ant>(o); }
std::unique_ptr<MujocoEnv> MakeWalker2d(const MujocoOptions& o) { return std::make_unique<Walker2d>(o); }
std::unique_ptr<MujocoEnv> MakeHopper(const MujocoOptions& o) { return std::make_unique<Hopper>(o); }
std::unique_ptr<MujocoEnv> MakeHumanoid(const MujocoOptions& o) { return std::make_unique<Humanoid>(o); }

}  // namespace vild
