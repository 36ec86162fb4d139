#pragma once
// The seam between the RL inner loop and imitation learning: a reward learner the trainer drives explicitly.
// Each iteration the trainer hands it the transitions the agent is about to learn from (the whole on-policy
// batch, or SAC's replay mini-batch), lets it update on them with gradients on, then replaces their rewards by
// its detached reward. Nothing in rl/ knows any imitation method by name.

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

namespace vild::rl {

// Ordered (key, value) pairs with SB3 key names, e.g. {"train/value_loss", 0.3}.
using Metrics = std::vector<std::pair<std::string, double>>;

// The transitions one agent update learns from.
struct Experience {
  torch::Tensor obs;       // (B, obs_dim) f32, what the policy saw (with any context the env appended)
  torch::Tensor actions;   // (B, act_dim) f32, the policy's pre-noise actions in its [-1, 1] units
  torch::Tensor next_obs;  // (B, obs_dim) f32
  torch::Tensor rewards;   // (B) f32: the env's, until a reward learner replaces them
  bool replay = false;     // a replay mini-batch (SAC: one per env step) rather than a whole on-policy batch
  int64_t size() const { return obs.size(0); }
};

// The current policy's log-density of given actions, for learners that need it (AIRL's log pi(a|s)).
class PolicyDensity {
 public:
  virtual ~PolicyDensity() = default;
  // (B, obs_dim), (B, act_dim) in the policy's [-1, 1] units -> (B) log pi(a|s), detached.
  virtual torch::Tensor LogProb(const torch::Tensor& obs, const torch::Tensor& actions) const = 0;
};

// What the trainer knows at an update.
struct LearnerContext {
  int64_t env_steps = 0;        // the env-step counter after this iteration's collection
  double entropy_coef = 0.0;    // the policy's entropy weight: TRPO/PPO's constant, SAC's current alpha
  const PolicyDensity* policy = nullptr;
};

class RewardLearner {
 public:
  virtual ~RewardLearner() = default;
  virtual const std::string& name() const = 0;
  // Optional pre-training before the first iteration (VILD: q_psi's mean toward u); its final loss, NaN if none.
  virtual double Pretrain() { return NAN; }
  // The std of the Gaussian noise the agent's executed actions get (VILD's Sigma^{1/2}); 0: none. The run wraps
  // the training env in env/wrappers.h's ActionNoise accordingly, so the agent stores the pre-noise action.
  virtual double execution_noise() const { return 0.0; }
  // Training on the agent's transitions, with gradients on (called before Reward on the same batch).
  virtual void Update(const Experience& batch, const LearnerContext& context) = 0;
  // The reward the agent maximises on `batch`, detached: (B).
  virtual torch::Tensor Reward(const Experience& batch) = 0;
  // progress.csv columns (fixed per run) and their values after the last update (empty before the first).
  virtual std::vector<std::string> MetricKeys() const = 0;
  virtual Metrics LastMetrics() const = 0;
  // At each evaluation point, before the evaluation's result is known (VILD writes its demonstrator ranking).
  virtual void OnEvaluate(int64_t steps) { (void)steps; }
  // After a resume has loaded the checkpoint taken at `steps`: drop what was logged after it.
  virtual void OnResume(int64_t steps) { (void)steps; }
  // Everything to resume bit-identically, inside the trainer's checkpoint.
  virtual void Save(torch::serialize::OutputArchive& archive) const = 0;
  virtual void Load(torch::serialize::InputArchive& archive) = 0;
};

}  // namespace vild::rl
