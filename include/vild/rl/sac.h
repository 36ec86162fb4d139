#pragma once
// Soft actor-critic as the VILD reference code runs it (vild_method.md §2.3 "SAC" and "off-policy", §2.4
// "Policy (SAC)"): twin Q with a soft-updated target, a soft-updated TARGET POLICY that proposes the next
// action, antithetic (+eps / -eps) samples in the target and the policy loss, a Q1-only actor loss with a
// small L2 term on the policy's mean and log-std, and a learned entropy coefficient alpha.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/core/rng.h"
#include "vild/env/env.h"
#include "vild/nn/policies.h"
#include "vild/rl/replay_buffer.h"

namespace vild::rl {

struct SacConfig {
  double gamma = 0.99;                       // discount
  double tau = 0.005;                        // Polyak rate of the target critic and the target policy
  int64_t batch_size = 256;                  // replay mini-batch, drawn with replacement
  int64_t replay_capacity = 1000000;         // replay rows (ring buffer)
  int64_t update_after = 1000;               // one update per env step once total env steps >= this
  int64_t random_steps = 10000;              // uniform actions while steps taken <= this (the ref.: 10001)
  double actor_lr = 3e-4;                    // Adam learning rate of the policy
  double critic_lr = 3e-4;                   // Adam learning rate of the twin Q
  double alpha_lr = 3e-4;                    // Adam learning rate of log alpha
  double init_log_alpha = 0.0;               // log alpha at start (alpha = 1)
  double target_entropy_scale = 1.0;         // target entropy = -act_dim x scale
  double policy_l2 = 0.001;                  // actor loss += coef x (mean mu^2 + mean log_std^2)
  bool antithetic = true;                    // +eps/-eps pairs in target and actor loss (--symmetric)
  bool timeout_as_terminal = false;          // true: time-limit ends do not bootstrap (the reference code)
  std::vector<int64_t> hidden = {100, 100};  // hidden widths of the policy and of each Q net
  std::string activation = "relu";           // hidden activation: "relu" or "tanh"
  // Each update cuts its batch into two halves (nn/sharded.h); 2: the halves run on two threads, 1: in turn.
  // The numbers are the same either way.
  int update_threads = 2;
  void Validate() const;                     // throws std::invalid_argument naming the field and value
};

// What one gradient step reports (losses before the step).
struct SacMetrics {
  double critic_loss = 0.0;    // MSE(Q1) + MSE(Q2) against the soft targets
  double actor_loss = 0.0;     // -mean(Q1 - alpha log pi) + L2 term
  double ent_coef = 0.0;       // alpha used in this step's losses
  double ent_coef_loss = 0.0;  // -mean(log alpha (log pi + target entropy))
  double q1_mean = 0.0;        // mean Q1(s, a) over the batch
  double log_prob_mean = 0.0;  // mean log pi(a~|s) of the actor's (antithetic) samples
};

class Sac {
 public:
  // `seed` drives every draw: network init, policy noise and replay sampling (one torch CPU generator) and
  // the warm-up random actions (a vild::Rng). Nothing global is seeded.
  Sac(const EnvSpec& spec, const SacConfig& config, uint64_t seed);

  // An action in [-1, 1]^act_dim for one observation (obs_dim). deterministic: the greedy tanh(mean); else a
  // uniform random action during warm-up (see SacConfig::random_steps), then a policy sample.
  std::vector<double> Act(const double* obs, bool deterministic);
  void Act(const double* obs, bool deterministic, double* action);  // writes act_dim values, for hot loops

  // Stores one transition; `action` is the agent's action in [-1, 1] (before scaling to the env's bounds).
  void Observe(const double* obs, const double* action, double reward, const double* next_obs,
               bool terminated, bool truncated);

  // Whether an update is due once `total_steps` env steps have been taken (>= update_after, replay not empty).
  bool UpdateDue(int64_t total_steps) const { return total_steps >= config_.update_after && replay_.size() > 0; }
  // One update on a fresh replay mini-batch when UpdateDue; nothing before.
  std::optional<SacMetrics> MaybeUpdate(int64_t total_steps);
  // A replay mini-batch (its rewards the stored env rewards).
  ReplayBatch SampleBatch();
  // One gradient step of the critic, then the actor, then alpha (rewards already final).
  SacMetrics Update(const ReplayBatch& batch);

  // Everything needed to resume bit-identically: networks, targets, optimizers, log alpha, RNG states,
  // counters and the replay buffer.
  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

  // The policy's weights from a saved policy archive; the target policy becomes an exact copy of them.
  void InitPolicy(torch::serialize::InputArchive& policy);

  const SacConfig& config() const { return config_; }
  const EnvSpec& spec() const { return spec_; }
  double alpha() const { return log_alpha_.detach().exp().item<double>(); }
  int64_t num_steps() const { return num_steps_; }      // transitions observed
  int64_t num_updates() const { return num_updates_; }  // gradient steps taken
  nn::SquashedGaussianPolicy& policy() { return policy_; }
  const nn::SquashedGaussianPolicy& policy() const { return policy_; }
  nn::TwinQ& critic() { return critic_; }
  const nn::TwinQ& critic() const { return critic_; }
  ReplayBuffer& replay() { return replay_; }
  const ReplayBuffer& replay() const { return replay_; }
  at::Generator& generator() { return gen_; }

 private:
  // The updates' halves, optimizer passes and copies run on two threads (nn/sharded.h).
  bool parallel() const { return config_.update_threads > 1; }
  // x repeated to match Noise(): (B, ...) -> (2B, ...) when antithetic.
  torch::Tensor Pair(const torch::Tensor& x) const;

  EnvSpec spec_;
  SacConfig config_;
  int64_t obs_dim_;
  int64_t act_dim_;
  at::Generator gen_;
  Rng rng_;
  nn::SquashedGaussianPolicy policy_{nullptr};
  nn::SquashedGaussianPolicy target_policy_{nullptr};
  nn::TwinQ critic_{nullptr};
  nn::TwinQ target_critic_{nullptr};
  torch::Tensor log_alpha_;  // (1), requires grad
  std::unique_ptr<torch::optim::Adam> actor_opt_;
  std::unique_ptr<torch::optim::Adam> critic_opt_;
  std::unique_ptr<torch::optim::Adam> alpha_opt_;
  double target_entropy_;
  ReplayBuffer replay_;
  torch::Tensor obs_scratch_;  // (1, obs_dim) f32, reused by Act
  int64_t num_steps_ = 0;
  int64_t num_updates_ = 0;
};

// Env action for an agent action in [-1, 1]: a * high per dimension (the reference's NormalizeGymWrapper).
void ScaleAction(const EnvSpec& spec, const double* unit_action, double* env_action);

}  // namespace vild::rl
