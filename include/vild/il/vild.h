#pragma once
// VILD (Tangkaratt et al., ICML 2020) as its reference code runs it (vild_method.md §1.8, §2.5):
// a reward r_phi(s, a), a per-demonstrator noise model p_omega(u | a, k) with covariance C(k) = diag(c_k), and a
// variational posterior q_psi(a | s, u, k) over the intended action. Each "discriminator call" takes q_step
// (q_psi, omega) steps on uniform demo batches, then one reward step whose demo batch is drawn by importance
// sampling toward low-noise demonstrators; the RL agent then maximises r_phi on its own rollouts.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/core/rng.h"
#include "vild/data/dataset.h"
#include "vild/il/demo_sampler.h"
#include "vild/il/discriminator.h"
#include "vild/il/posterior.h"
#include "vild/nn/mlp.h"
#include "vild/nn/policies.h"
#include "vild/nn/sharded.h"

namespace vild::il {

struct VildConfig {
  // The reward net's loss and penalty, the demo batch, the calls per on-policy batch (disc.* keys): shared with the
  // adversarial baselines. The linear loss is VILD's default; log-sigmoid is Eq. (36)'s "BCE" variant.
  DiscriminatorConfig disc;
  double noise_lr = 3e-4;        // Adam for omega, learning_rate_d
  double posterior_lr = 3e-4;    // Adam for q_psi, learning_rate_pv
  int q_steps = 10;              // (q_psi, omega) steps per call early in training
  int q_steps_late = 1;          // ... after q_late_fraction of the total env steps
  double q_late_fraction = 0.25;
  int64_t bc_steps = 1000;       // least-squares pre-training of q_psi's mean toward u
  std::string noise_model = "gaussian";  // gaussian | laplace (appendix A.4)
  double log_c_init = -1.0;      // log c_{k,d} at start
  double execution_noise = 1e-8; // std of the noise the agent's executed action gets (Sigma^{1/2})
  std::string importance_sampling = "truncated";  // none | untruncated | truncated | unit (per_alpha 0/1/2/3)
  std::string is_proposal = "geomean";  // geomean: p(k) ~ 1/geomean_d(c_k) (code) | inverse-l1: ~ ||C^-1||_1 (paper)
  std::string is_draw = "reference";    // reference index arithmetic (in effect with replacement) | without-replacement
  double psi_coef = 1.0;         // divisor of the reward-minus-entropy term in the q_psi loss
  double psi_l2 = 1e-3;          // q_psi's L2 on its mean and log-std
  std::string posterior_std = "auto";  // parameter (on-policy) | heads (SAC) | auto: from the RL algorithm
  bool split_by_episode = false;       // K = N: one demonstrator per episode (demonstrators unknown, §1.7)
  // aligned: u_t with the state it was taken in | next-state: with s_{t+1}, as in the reference's Pendulum and
  // LunarLander files (vild_method.md §4.1)
  std::string demo_pairing = "aligned";
  void Validate() const;               // throws std::invalid_argument naming the field and value
};

// One q_psi step: its loss and the batch's mean pre-tanh sigma (how spread the denoised actions a~ still are).
struct PosteriorStep {
  double loss = 0.0;
  double mean_std = 0.0;
};

struct VildMetrics {
  double posterior_loss = 0.0;  // last q_psi step
  double posterior_std = 0.0;   // q_psi's mean pre-tanh sigma over that step's batch
  double noise_loss = 0.0;      // last omega step
  double reward_loss = 0.0;     // last reward step (before the penalty)
  double gradient_penalty = 0.0;
  double demo_reward = 0.0;     // mean r(s, a~) of the last reward batch (weighted)
  double agent_reward = 0.0;    // mean r(s, a) of the agent batch
  double is_weight_mean = 1.0;
  int q_steps = 0;              // (q_psi, omega) steps per call at the last call
  int64_t calls = 0;            // discriminator calls so far
};

class Vild {
 public:
  // entropy_coef: alpha of the q_psi entropy term (the RL's coefficient; SAC's current alpha is passed per call).
  Vild(const data::Dataset& demos, const VildConfig& config, const std::string& rl_algo, int64_t total_env_steps,
       uint64_t seed);

  // Least-squares pre-training of q_psi's mean toward u: ceil(bc_steps / (N / B)) epochs in file order.
  double PretrainPosterior();
  // One discriminator call on the agent batch (obs (F, ds), pre-noise actions (F, da)); env_steps decides q_step.
  VildMetrics DiscriminatorCall(const torch::Tensor& agent_obs, const torch::Tensor& agent_actions,
                                int64_t env_steps, double entropy_coef);
  // The reward the RL agent maximises, detached: (B).
  torch::Tensor Reward(const torch::Tensor& obs, const torch::Tensor& actions);

  // The building blocks (public for tests).
  torch::Tensor UniformIndex() { return sampler_.UniformIndex(); }  // (B) first B of a fresh permutation
  DemoRows GatherDemos(const torch::Tensor& index) { return sampler_.Gather(index); }
  PosteriorStep UpdatePosterior(const torch::Tensor& index, double entropy_coef);
  PosteriorStep UpdatePosterior(const DemoRows& rows, double entropy_coef);
  double UpdateNoise(const torch::Tensor& index);
  double UpdateNoise(const DemoRows& rows);
  IsBatch ImportanceSample();
  std::vector<double> Proposal() const;                           // (K) p~(k)
  std::vector<double> RewardShares() const;                       // (K) DemonstratorQuality::reward_share
  double UpdateReward(const torch::Tensor& demo_obs, const torch::Tensor& demo_actions, const torch::Tensor& weight,
                      const torch::Tensor& agent_obs, const torch::Tensor& agent_actions, VildMetrics* metrics);
  torch::Tensor RewardFromLogit(const torch::Tensor& logit) const;  // the RL reward of a logit

  // Loss terms (for tests): the q_psi loss of one antithetic pair batch and the omega loss.
  // mean_std, when given, receives the batch's mean pre-tanh sigma.
  torch::Tensor PosteriorLoss(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                              const torch::Tensor& eps, double entropy_coef, double* mean_std = nullptr);
  torch::Tensor NoiseLoss(const torch::Tensor& u, const torch::Tensor& a, const torch::Tensor& k);

  // One half-batch's share of PosteriorLoss: its means run over the whole batch of batch_rows rows, with the
  // whole batch's min(c); std_sum (if given) receives the sum of its rows' pre-tanh sigma.
  torch::Tensor PosteriorLossPart(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                                  const torch::Tensor& eps, double entropy_coef, const torch::Tensor& c_min,
                                  int64_t batch_rows, torch::Tensor* std_sum);

  std::vector<DemonstratorQuality> Quality() const;
  const VildConfig& config() const { return config_; }
  const DemoTensors& demos() const { return sampler_.demos(); }
  RewardNet& reward_net() { return reward_net_; }
  Posterior& q_psi() { return q_psi_; }
  NoiseModel& noise_model() { return noise_; }
  at::Generator& generator() { return gen_; }
  int64_t calls() const { return calls_; }

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  int QSteps(int64_t env_steps) const;
  // One q_psi sample a = tanh(mean + sigma eps) per demo row, detached: (B, da), the halves on the update threads.
  torch::Tensor SamplePosterior(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                                const torch::Tensor& eps);
  torch::Tensor ErrorTerm(const torch::Tensor& u, const torch::Tensor& a, const torch::Tensor& c) const;  // (B', da)

  VildConfig config_;
  int64_t obs_dim_, act_dim_, num_k_;
  int64_t total_env_steps_;
  bool on_policy_;
  bool laplace_;
  nn::Sharding sharding_;  // two halves with SAC (update_threads: on two threads), one piece on-policy
  at::Generator gen_;
  DemoSampler sampler_;  // uniform batches from gen_; importance sampling on its own stream
  IsWeights is_weights_;
  RewardNet reward_net_{nullptr};
  Posterior q_psi_{nullptr};
  NoiseModel noise_{nullptr};
  std::unique_ptr<DiscriminatorTrainer> disc_;
  std::unique_ptr<torch::optim::Adam> posterior_opt_, noise_opt_;
  int64_t calls_ = 0;
};

}  // namespace vild::il
