#pragma once
// The environment interface: a constant EnvSpec, kept apart from the mutable Env.
// No LibTorch here: observations and actions are float64 arrays, as gym 0.10.5 returns them.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vild/core/rng.h"
#include "vild/core/span.h"

namespace vild {

// A box space: per-dimension bounds (±inf allowed).
struct Box {
  std::vector<double> low;
  std::vector<double> high;
  int dim() const { return static_cast<int>(low.size()); }
  static Box Uniform(int dim, double low, double high) {
    return Box{std::vector<double>(dim, low), std::vector<double>(dim, high)};
  }
};

// Everything about a task that does not change while it runs.
struct EnvSpec {
  std::string id;             // registry id, e.g. "HalfCheetah-v2"
  Box observation_space;      // (obs_dim)
  Box action_space;           // (act_dim)
  int max_episode_steps = 0;  // TimeLimit: the step that reaches it reports truncated
  double dt = 0.0;            // simulated seconds per env step
  double reward_threshold = 0.0;  // gym's "solved" return; NaN if gym registers none
  std::string physics;            // e.g. "mujoco 2.2.2, legacy (1.50) inertia"

  int obs_dim() const { return observation_space.dim(); }
  int act_dim() const { return action_space.dim(); }
};

// What one env step reports.
struct StepResult {
  double reward = 0.0;
  bool terminated = false;  // MDP terminal state (fall, crash, landing): do not bootstrap
  bool truncated = false;   // time limit reached without termination: bootstrap from the observation
};

// Full resumable state of an env: physics, RNG stream and the time-limit counter.
struct EnvState {
  std::vector<double> physics;  // env-specific layout, see each env's GetPhysicsState
  Rng::State rng{};
  int64_t elapsed_steps = 0;
  bool needs_reset = true;
};

// Base class for all envs. The public, non-virtual methods do what every env shares (input checks, the
// time limit, the RNG); a task implements only the protected hooks.
class Env {
 public:
  explicit Env(EnvSpec spec) : spec_(std::move(spec)) {}
  virtual ~Env() = default;
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const EnvSpec& spec() const { return spec_; }
  int obs_dim() const { return spec_.obs_dim(); }
  int act_dim() const { return spec_.act_dim(); }

  // Seeds the env's own RNG stream (like gym's env.seed); Reset continues the stream.
  void Seed(uint64_t seed) {
    rng_.Seed(seed);
    SeedImpl(seed);
  }
  // Starts an episode and writes the first observation (obs_dim). A seed, if given, reseeds first.
  void Reset(Span<double> obs, std::optional<uint64_t> seed = std::nullopt);
  std::vector<double> Reset(std::optional<uint64_t> seed = std::nullopt);
  // Applies an action (act_dim, finite) and writes the next observation (obs_dim).
  // Throws std::invalid_argument naming the env and the index for a wrong length or a NaN/inf entry.
  StepResult Step(Span<const double> action, Span<double> obs);

  EnvState GetState() const;
  void SetState(const EnvState& state);

  int64_t elapsed_steps() const { return elapsed_steps_; }
  bool needs_reset() const { return needs_reset_; }

 protected:
  // Seeding beyond the env's own stream (wrappers forward it to the env they wrap).
  virtual void SeedImpl(uint64_t seed) { (void)seed; }
  virtual void ResetImpl(Rng& rng, double* obs) = 0;
  // Returns reward and terminated; truncation is handled by the base class.
  virtual StepResult StepImpl(const double* action, double* obs) = 0;
  virtual std::vector<double> GetPhysicsState() const = 0;
  virtual void SetPhysicsState(const std::vector<double>& physics) = 0;
  Rng& rng() { return rng_; }

 private:
  EnvSpec spec_;
  Rng rng_;
  int64_t elapsed_steps_ = 0;
  bool needs_reset_ = true;
};

}  // namespace vild
