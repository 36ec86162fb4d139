#include "vild/envs/classic/pendulum.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vild {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double PendulumAngleNormalize(double x) {
  const double y = x + kPi;
  const double two_pi = 2.0 * kPi;
  return (y - two_pi * std::floor(y / two_pi)) - kPi;  // floor modulo, as numpy's %
}

EnvSpec Pendulum::MakeSpec() {
  const PendulumParams p;
  EnvSpec spec;
  spec.id = "Pendulum-v0";
  spec.observation_space = Box{{-1.0, -1.0, -p.max_speed}, {1.0, 1.0, p.max_speed}};
  spec.action_space = Box::Uniform(1, -p.max_torque, p.max_torque);
  spec.max_episode_steps = 200;
  spec.dt = p.dt;
  spec.reward_threshold = std::nan("");
  spec.physics = "analytic (gym 0.10.5 v0 dynamics)";
  return spec;
}

Pendulum::Pendulum() : Env(MakeSpec()) {}

void Pendulum::Observe(double* obs) const {
  obs[0] = std::cos(theta_);
  obs[1] = std::sin(theta_);
  obs[2] = theta_dot_;
}

void Pendulum::ResetImpl(Rng& rng, double* obs) {
  theta_ = rng.Uniform(-kPi, kPi);  // drawn first, as gym's vectorised uniform
  theta_dot_ = rng.Uniform(-1.0, 1.0);
  Observe(obs);
}

StepResult Pendulum::StepImpl(const double* action, double* obs) {
  const double u = std::clamp(action[0], -p_.max_torque, p_.max_torque);
  const double th_norm = PendulumAngleNormalize(theta_);
  const double cost = th_norm * th_norm + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u;  // pre-step state
  double new_theta_dot =
      theta_dot_ +
      (-3.0 * p_.g / (2.0 * p_.l) * std::sin(theta_ + kPi) + 3.0 / (p_.m * p_.l * p_.l) * u) * p_.dt;
  theta_ = theta_ + new_theta_dot * p_.dt;  // v0: the unclipped velocity moves the angle
  theta_dot_ = std::clamp(new_theta_dot, -p_.max_speed, p_.max_speed);
  Observe(obs);
  return StepResult{-cost, false, false};
}

void Pendulum::SetPhysicsState(const std::vector<double>& physics) {
  if (physics.size() != 2) {
    throw std::invalid_argument("Pendulum-v0: physics state has length " + std::to_string(physics.size()) +
                                ", expected 2 (theta, theta_dot)");
  }
  theta_ = physics[0];
  theta_dot_ = physics[1];
}

}  // namespace vild
