#pragma once
// PPO as the VILD reference code runs it (vild_method.md §2.3): full-batch epochs (up to 80), one Adam step of
// the policy (clipped surrogate - entropy bonus) and one of the separate value net per epoch, early stop once
// the KL estimate of the step exceeds 1.5 x target_kl (the step that crosses it is kept).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/env/env.h"
#include "vild/nn/policies.h"
#include "vild/rl/collective.h"
#include "vild/rl/on_policy.h"

namespace vild::rl {

struct PpoConfig {
  double gamma = 0.99;             // discount
  double gae_lambda = 0.97;        // GAE lambda
  int64_t min_batch_steps = 1000;  // a batch has at least this many steps and ends at an episode end
  double clip = 0.2;               // ratio clip epsilon
  int max_epochs = 80;             // full-batch epochs per iteration
  double target_kl = 0.01;         // early stop when mean(log pi_old - log pi) > 1.5 x target_kl
  // "before_step": an epoch whose KL is over the limit takes no step (Spinning Up, SB3); "after_step": it still
  // takes its step and then stops (the VILD reference code, which tests the pre-step KL after stepping).
  std::string kl_stop = "before_step";
  double entropy_coef = 1e-4;      // loss -= coef x entropy
  double policy_lr = 3e-4;
  double value_lr = 3e-4;
  std::vector<int64_t> hidden = {100, 100};
  std::string activation = "relu";  // the reference code's PPO activation
  double log_std_init = 0.0;
  double log_std_min = -20.0;        // floor of the policy's log-std (the reference's clamp); higher keeps noise
  std::string policy_mean = "tanh";  // "tanh": mean in [-1, 1] (the reference); "linear": unbounded, as SB3
  bool timeout_as_terminal = false;  // true: time-limit ends do not bootstrap (the reference code)
  int update_threads = 2;            // 2: each epoch's value step runs beside its policy step (the same numbers)
  void Validate() const;             // throws std::invalid_argument naming the field and value
};

struct PpoMetrics {
  double policy_loss = 0.0;   // clipped surrogate loss of the last epoch
  double value_loss = 0.0;    // MSE of the last epoch
  double approx_kl = 0.0;     // mean(log pi_old - log pi) after the last step
  double clip_fraction = 0.0;  // fraction of ratios outside [1 - clip, 1 + clip] in the last epoch
  double entropy = 0.0;
  double explained_variance = 0.0;
  int epochs = 0;             // policy steps taken before the KL stop
  double std_mean = 0.0;
  double mean_saturation = 0.0;  // fraction of batch mean entries with |pre-tanh| > 3, after the last step
};

class Ppo {
 public:
  Ppo(const EnvSpec& spec, const PpoConfig& config, uint64_t seed);
  PpoMetrics Update(const OnPolicyBatch& batch);

  nn::GaussianPolicy& policy() { return policy_; }
  const nn::GaussianPolicy& policy() const { return policy_; }
  nn::ValueNet& value() { return value_; }
  at::Generator& generator() { return gen_; }
  const PpoConfig& config() const { return config_; }

  // Data-parallel workers (null: one process), as Trpo::set_collective: each worker's share of the batch, the
  // advantages' normalisation, every epoch's policy and value gradients, the KL of the early stop and the metrics
  // are combined over the workers (means over all their rows), so every worker takes the same steps and stops at
  // the same epoch; the policy and value steps run one after the other. Broadcasts rank 0's parameters; every 20
  // updates the workers compare them and stop with an error if they differ.
  void set_collective(Collective* comm);

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  PpoConfig config_;
  nn::GaussianPolicy policy_{nullptr};
  nn::ValueNet value_{nullptr};
  std::unique_ptr<torch::optim::Adam> policy_opt_;
  std::unique_ptr<torch::optim::Adam> value_opt_;
  at::Generator gen_;
  Collective* comm_ = nullptr;
  int64_t updates_ = 0;  // updates since construction (the clock of the workers' parameter check)
};

}  // namespace vild::rl
