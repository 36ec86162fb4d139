#pragma once
// A cheap learning task for RL tests: a 2-D point pushed toward the origin. obs = position (2), action (2) in
// [-1, 1], x' = x + 0.1 a, reward = -|x'|^2, 50 steps per episode, start uniform in [-1, 1]^2.
// A random policy scores about -35 per episode; moving straight to the origin scores about -4.

#include <algorithm>
#include <cmath>

#include "vild/env/env.h"

namespace vild::testing_util {

class PointEnv final : public Env {
 public:
  PointEnv() : Env(MakeSpec()) {}
  static EnvSpec MakeSpec() {
    EnvSpec s;
    s.id = "Point-test";
    s.observation_space = Box::Uniform(2, -INFINITY, INFINITY);
    s.action_space = Box::Uniform(2, -1.0, 1.0);
    s.max_episode_steps = 50;
    s.dt = 0.1;
    return s;
  }

 protected:
  void ResetImpl(Rng& rng, double* obs) override {
    x_[0] = rng.Uniform(-1, 1);
    x_[1] = rng.Uniform(-1, 1);
    obs[0] = x_[0];
    obs[1] = x_[1];
  }
  StepResult StepImpl(const double* a, double* obs) override {
    for (int i = 0; i < 2; ++i) x_[i] += 0.1 * std::clamp(a[i], -1.0, 1.0);
    obs[0] = x_[0];
    obs[1] = x_[1];
    return StepResult{-(x_[0] * x_[0] + x_[1] * x_[1]), false, false};
  }
  std::vector<double> GetPhysicsState() const override { return {x_[0], x_[1]}; }
  void SetPhysicsState(const std::vector<double>& s) override {
    x_[0] = s.at(0);
    x_[1] = s.at(1);
  }

 private:
  double x_[2] = {0, 0};
};

}  // namespace vild::testing_util
