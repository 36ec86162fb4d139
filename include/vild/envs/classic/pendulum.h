#pragma once
// Pendulum-v0 exactly as gym 0.10.5 (environments.md §3): v0 dynamics order, floor-modulo angle cost.

#include "vild/env/env.h"

namespace vild {

struct PendulumParams {
  double g = 10.0;
  double m = 1.0;
  double l = 1.0;
  double dt = 0.05;
  double max_speed = 8.0;
  double max_torque = 2.0;
};

// angle_normalize of gym: ((x + π) mod 2π) − π with Python's floor modulo, in [−π, π).
double PendulumAngleNormalize(double x);

class Pendulum final : public Env {
 public:
  Pendulum();
  static EnvSpec MakeSpec();

  double theta() const { return theta_; }
  double theta_dot() const { return theta_dot_; }

 protected:
  void ResetImpl(Rng& rng, double* obs) override;
  StepResult StepImpl(const double* action, double* obs) override;
  // Layout: [theta, theta_dot].
  std::vector<double> GetPhysicsState() const override { return {theta_, theta_dot_}; }
  void SetPhysicsState(const std::vector<double>& physics) override;

 private:
  void Observe(double* obs) const;
  PendulumParams p_;
  double theta_ = 0.0;
  double theta_dot_ = 0.0;
};

}  // namespace vild
