#pragma once
// LunarLanderContinuous-v2 as gym 0.10.5 ran it, on Box2D 2.4.1 (environments.md §4): gym's constants,
// observation scaling (s1 divided by W/2 = 10, the 0.10.5 variant), action mapping, shaping reward,
// fuel costs, ±100 endings and sleep termination. Actions outside [-1, 1] are clipped (gym >= 0.10.6
// behaviour; VILD wraps 0.10.5 in a clipping wrapper), NaN/inf are rejected by Env::Step.

#include <array>
#include <memory>

#include "vild/env/env.h"

namespace vild {

// Gains of gym's heuristic PD controller (environments.md §4.4); VILD's noisy demonstrators perturb the
// two angle gains.
struct LunarLanderHeuristicGains {
  double angle_p = 0.5;  // angle_todo = (angle_targ - s4) * angle_p - s5 * angle_d
  double angle_d = 1.0;
  double hover_p = 0.5;  // hover_todo = (hover_targ - s1) * hover_p - s3 * hover_d
  double hover_d = 0.5;
};

// gym's heuristic(env, s), continuous branch: obs (8) -> action (2) in [-1, 1].
std::array<double, 2> LunarLanderHeuristic(const double* obs, const LunarLanderHeuristicGains& gains = {});

class LunarLander final : public Env {
 public:
  LunarLander();
  ~LunarLander() override;
  static EnvSpec MakeSpec();

  // Diagnostics for tests: how the last episode ended.
  enum class Ending { kNone, kCrash, kOutOfScreen, kLanded };
  Ending ending() const { return ending_; }

 protected:
  void ResetImpl(Rng& rng, double* obs) override;
  StepResult StepImpl(const double* action, double* obs) override;
  // Box2D's solver caches (contacts, warm starting, sleep timers) cannot be written back, so the state is
  // the RNG state at reset plus the episode's actions; SetPhysicsState replays them (exact, O(steps)).
  std::vector<double> GetPhysicsState() const override;
  void SetPhysicsState(const std::vector<double>& physics) override;

 private:
  struct World;  // Box2D objects
  // Rebuilds the bodies like gym's reset(), including its internal step([0, 0]); draws from rng.
  void Build(Rng& rng, double* obs);
  // One gym step with an action already in [-1, 1]^2; sets ending_.
  StepResult Advance(Rng& rng, const double* action, double* obs);
  std::unique_ptr<World> world_;
  Ending ending_ = Ending::kNone;
};

}  // namespace vild
