#pragma once
// On-policy batches (TRPO, PPO): collected from one env until at least `min_steps` steps and an episode end,
// as the reference code's `big_batch_size` rule.

#include <cstdint>
#include <functional>
#include <vector>

#include <torch/torch.h>

#include "vild/core/rng.h"
#include "vild/env/env.h"
#include "vild/nn/policies.h"

namespace vild::rl {

struct OnPolicyBatch {
  torch::Tensor obs;       // (T, obs_dim) f32
  torch::Tensor actions;   // (T, act_dim) f32, the policy's samples in its own [-1, 1] units (unsquashed)
  torch::Tensor rewards;   // (T) f32: env rewards, or the reward hook's
  torch::Tensor next_obs;  // (T, obs_dim) f32: s_{t+1}; the final observation where an episode ended
  std::vector<uint8_t> terminated;  // (T)
  std::vector<uint8_t> truncated;   // (T)
  std::vector<double> episode_returns;  // true env returns of the episodes that ended in this batch
  std::vector<int64_t> episode_lengths;
  int64_t size() const { return obs.size(0); }
};

// Collects steps with `policy` on `env` (which must be mid-episode or freshly reset: `obs` holds its
// observation). Actions are scaled by the action bound before the env sees them (the reference code's
// wrapper: the agent acts in [-1, 1]).
class OnPolicyCollector {
 public:
  OnPolicyCollector(Env& env, uint64_t seed);
  OnPolicyBatch Collect(nn::GaussianPolicyImpl& policy, int64_t min_steps, at::Generator& gen);
  int64_t total_steps() const { return total_steps_; }
  double env_seconds() const { return env_seconds_; }  // wall time inside Env::Step (for the benchmarks)
  // The collector's own state (current observation, running return, step count); the env saves its own.
  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  Env& env_;
  std::vector<double> obs_;
  std::vector<double> scaled_action_;
  double episode_return_ = 0.0;
  int64_t total_steps_ = 0;
  double env_seconds_ = 0.0;
};

struct Advantages {
  torch::Tensor advantages;  // (T) GAE(lambda), normalised per batch: (A - mean) / (std + 1e-8)
  torch::Tensor returns;     // (T) TD(lambda) targets A + V(s_t), from the unnormalised A
  double explained_variance = 0.0;
};

class Collective;
// GAE with the value net as it is before this iteration's update (the reference code's order). With data-parallel
// workers (`comm`) each holds its own trajectories; the normalisation uses the mean and std over all of them.
Advantages EstimateAdvantages(nn::ValueNetImpl& value, const OnPolicyBatch& batch, double gamma, double lambda,
                              bool timeout_as_terminal, Collective* comm = nullptr);

// 1 - Var(returns - values) / Var(returns): SB3's explained_variance.
double ExplainedVariance(const torch::Tensor& values, const torch::Tensor& returns);

}  // namespace vild::rl
