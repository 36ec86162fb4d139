#pragma once
// The discriminator (reward) trainer every adversarial method shares: VILD, ME-IRL, GAIL, AIRL, VAIL and
// InfoGAIL (vild_method.md §2.3, §2.5 step 4, §2.6). One Adam step per call on real rows (demonstrations, with a
// weight per row) against fake rows (the agent's batch): the linear loss -(E_real[w r] - E_fake[r]) on the bounded
// output r = bound sigmoid(d), or the logistic loss (two separately averaged BCE terms), plus the WGAN-GP
// penalty lambda (||grad_x D(x^)|| - center)^2 on per-row mixes of real and fake inputs. With SAC the batch is cut
// into two halves (nn/sharded.h) whose gradients are summed in a fixed order.

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "vild/nn/mlp.h"
#include "vild/nn/sharded.h"

namespace vild::il {

// The keys every discriminator shares (`disc.*` in the configs).
struct DiscriminatorConfig {
  std::string loss = "linear";   // linear: r = bound sigmoid(d) | log-sigmoid: logistic loss, r = -log(1 - D) (GAIL)
  bool negative_reward = false;  // log-sigmoid only: labels swapped, r = log(1 - D') <= 0 (LunarLander)
  double reward_bound = 5.0;     // the bounded output's scale (clip_discriminator)
  double gp_lambda = 10.0;       // gradient penalty weight (0 with PPO in the paper)
  double gp_center = 1.0;        // penalty (||grad|| - center)^2
  std::vector<int64_t> hidden = {100, 100};  // the discriminator's (and VILD's q_psi trunk's) hidden widths
  std::string activation = "auto";  // tanh | relu | auto: the RL policy's (tanh for TRPO, relu for PPO/SAC)
  double lr = 3e-4;              // Adam (learning_rate_d)
  int64_t batch_size = 256;      // demo mini-batch of every update
  int updates = 5;               // discriminator calls per on-policy batch (SAC: one per env step)
  // With SAC, the steps cut their batch into two halves; 2: on two threads, 1: in turn (the same numbers).
  int update_threads = 2;
  void Validate() const;         // throws std::invalid_argument naming the field and value
};

enum class DiscLoss { kLinear, kLogistic };

// How a logit d becomes the discriminator's output (what the penalty differentiates) and the RL reward.
struct DiscriminatorRule {
  DiscLoss loss = DiscLoss::kLinear;
  bool bounded = true;            // output bound sigmoid(d); else d itself
  double bound = 5.0;
  bool negative_reward = false;   // logistic labels swapped, reward -softplus(d)
  // linear -> bounded linear loss; log-sigmoid -> unbounded logistic loss (the config's two variants).
  static DiscriminatorRule FromConfig(const DiscriminatorConfig& c);
  torch::Tensor Output(const torch::Tensor& logit) const;  // (B)
  // bounded: bound sigmoid(d); else -log(1 - D) = softplus(d), or log(1 - D') = -softplus(d) when negative.
  torch::Tensor Reward(const torch::Tensor& logit) const;  // (B)
};

// A network the trainer can train: the logit of rows (s, a), optionally through sampled noise (VAIL's z).
class DiscriminatorNet : public torch::nn::Module {
 public:
  struct Out {
    torch::Tensor logit;  // (B)
    torch::Tensor kl;     // (B) the bottleneck's KL per row (VAIL), undefined otherwise
  };
  // Width of the noise each row needs (0: deterministic). The trainer draws it before cutting the batch.
  virtual int64_t noise_dim() const { return 0; }
  virtual Out Train(const torch::Tensor& obs, const torch::Tensor& action, const torch::Tensor& eps) = 0;
  // The logit the reward is computed from, without sampling (VAIL: at the encoder mean).
  virtual torch::Tensor RewardLogit(const torch::Tensor& obs, const torch::Tensor& action) = 0;
  // The training logit at rows x = (s, a) (B, ds + da) and its gradient with respect to x (the penalty).
  // Default: a double-backward through Train.
  virtual std::pair<torch::Tensor, torch::Tensor> LogitAndInputGrad(const torch::Tensor& x, int64_t obs_dim,
                                                                    const torch::Tensor& eps);
};

// r_phi / D: MLP(s, a) -> logit d (output x0.1), 2 x 100 in the paper.
class RewardNetImpl : public DiscriminatorNet {
 public:
  RewardNetImpl(int64_t obs_dim, int64_t act_dim, const std::vector<int64_t>& hidden, nn::Activation activation);
  // (B, ds), (B, da) -> (B); or action (R B, da) -> (R B), row r B + i paired with state i.
  torch::Tensor Logit(const torch::Tensor& obs, const torch::Tensor& action);
  Out Train(const torch::Tensor& obs, const torch::Tensor& action, const torch::Tensor& eps) override;
  torch::Tensor RewardLogit(const torch::Tensor& obs, const torch::Tensor& action) override;
  // Analytic (no double backward): the MLP's own input gradient.
  std::pair<torch::Tensor, torch::Tensor> LogitAndInputGrad(const torch::Tensor& x, int64_t obs_dim,
                                                            const torch::Tensor& eps) override;

 private:
  nn::Mlp net_{nullptr};
};
TORCH_MODULE(RewardNet);

// One discriminator step's input. Weights scale the real rows' terms (linear loss always, logistic loss only with
// `weighted`); offsets, when defined, are subtracted from the output before the logistic loss (AIRL: alpha log pi).
struct DiscriminatorBatch {
  torch::Tensor real_obs, real_actions;  // (b, ds), (b, da)
  torch::Tensor real_weight;             // (b)
  torch::Tensor fake_obs, fake_actions;  // (f, ds), (f, da)
  torch::Tensor real_offset, fake_offset;  // (b), (f) or undefined
  bool weighted = false;
};

struct DiscriminatorStep {
  double loss = 0.0;              // before the penalty (and before the bottleneck term)
  double gradient_penalty = 0.0;
  double real_reward = 0.0;       // mean w r(s, a) over the real rows
  double fake_reward = 0.0;       // mean r(s, a) over the fake rows
  double real_kl = 0.0;           // mean bottleneck KL of the real and the fake rows (VAIL)
  double fake_kl = 0.0;
};

class DiscriminatorTrainer {
 public:
  // `net` is not owned; `gen` draws the penalty's mixes and the net's noise.
  DiscriminatorTrainer(DiscriminatorNet& net, DiscriminatorRule rule, const DiscriminatorConfig& config,
                       nn::Sharding sharding, at::Generator gen);
  // One Adam step. beta > 0 adds beta * (KL_real + KL_fake) / 2 (VAIL's bottleneck; its constant I_c is the caller's).
  DiscriminatorStep Step(const DiscriminatorBatch& batch, double beta = 0.0);
  // The RL reward of rows (s, a), detached, the halves on the update threads: (B).
  torch::Tensor Reward(const torch::Tensor& obs, const torch::Tensor& actions);
  const DiscriminatorRule& rule() const { return rule_; }
  torch::optim::Optimizer& optimizer() { return *opt_; }
  const torch::optim::Optimizer& optimizer() const { return *opt_; }

 private:
  DiscriminatorNet& net_;
  DiscriminatorRule rule_;
  double gp_lambda_, gp_center_;
  nn::Sharding sharding_;
  at::Generator gen_;
  std::unique_ptr<torch::optim::Optimizer> opt_;
};

// The demonstrations' rows of `obs` without a trailing context (InfoGAIL's one-hot): (B, obs_dim).
inline torch::Tensor StripContext(const torch::Tensor& obs, int64_t obs_dim) {
  return obs.size(1) == obs_dim ? obs : obs.slice(1, 0, obs_dim);
}

}  // namespace vild::il
