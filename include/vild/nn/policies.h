#pragma once
// The paper's policy, value and Q networks (vild_method.md §2.4), as LibTorch modules.

#include <cstdint>
#include <string>

#include <torch/torch.h>

#include "vild/nn/mlp.h"

namespace vild::nn {

constexpr double kLogStdMin = -20.0;
constexpr double kLogStdMax = 2.0;

// A diagonal Gaussian over actions.
struct DiagGaussian {
  torch::Tensor mean;     // (B, act_dim)
  torch::Tensor log_std;  // (B, act_dim)
  torch::Tensor LogProb(const torch::Tensor& action) const;  // action (B, act_dim) -> (B)
  torch::Tensor Entropy() const;                              // (B)
  // KL(this || other), summed over action dims -> (B).
  torch::Tensor KlTo(const DiagGaussian& other) const;
  torch::Tensor Sample(at::Generator& gen) const;  // (B, act_dim), unsquashed
};

struct PolicyOptions {
  int64_t obs_dim = 0;
  int64_t act_dim = 0;
  std::vector<int64_t> hidden = {100, 100};
  Activation activation = Activation::kTanh;
  double log_std_init = 0.0;
  double log_std_min = kLogStdMin;  // lower clamp of the TRPO/PPO log-std (the reference's -20)
  bool tanh_mean = true;            // TRPO/PPO mean = tanh(MLP(s)) (the reference); false: MLP(s), as SB3
};

// "tanh" or "linear" (the TRPO/PPO configs' policy_mean) -> PolicyOptions::tanh_mean; throws naming the value.
bool ParsePolicyMean(const std::string& name);

// TRPO/PPO policy: mean = tanh(MLP(s)) in [-1, 1] (or MLP(s) unbounded, tanh_mean = false); state-independent
// log-std (init 0) clamped to [log_std_min, 2] in the forward pass; actions are unsquashed Gaussian samples (the
// env clips them); the test action is the mean.
class GaussianPolicyImpl : public torch::nn::Module {
 public:
  explicit GaussianPolicyImpl(const PolicyOptions& options);
  DiagGaussian forward(const torch::Tensor& obs);  // obs (B, obs_dim)
  torch::Tensor Act(const torch::Tensor& obs, bool deterministic, at::Generator& gen);  // (B, act_dim)
  const PolicyOptions& options() const { return options_; }
  Mlp& mean_net() { return mean_net_; }  // mean = tanh(mean_net(s)), or mean_net(s) without tanh_mean
  // Raises log-std entries below log_std_min to it, so a saved policy holds the std it acts with.
  void ProjectLogStd();
  torch::Tensor log_std;  // (1, act_dim) parameter

 private:
  PolicyOptions options_;
  Mlp mean_net_{nullptr};
};
TORCH_MODULE(GaussianPolicy);

// Fraction of the entries of a mean (B, act_dim) with |mean| > tanh(3): for a tanh mean its pre-tanh value has
// |x| > 3 (tanh' < 0.01), so a policy-gradient step barely moves it and a run stuck there stays; for a linear mean
// the entries the env clips to its bound.
double MeanSaturation(const torch::Tensor& mean);

// What a SAC policy sample returns.
struct SquashedSample {
  torch::Tensor action;     // (B, act_dim) in (-1, 1)
  torch::Tensor log_prob;   // (B), with the tanh change of variables
  torch::Tensor mean;       // (B, act_dim) tanh-bounded mean before the squash
  torch::Tensor log_std;    // (B, act_dim)
};

// SAC policy: mean = tanh(head(h)), log-std = clamp(head(h), -20, 2), action = tanh(mean + sigma * eps).
// The greedy action is tanh(mean) (|a| <= tanh(1), as the reference code).
class SquashedGaussianPolicyImpl : public torch::nn::Module {
 public:
  explicit SquashedGaussianPolicyImpl(const PolicyOptions& options);
  DiagGaussian forward(const torch::Tensor& obs);  // pre-squash Gaussian (mean already tanh-bounded)
  // Reparameterised sample from noise eps (B, act_dim); antithetic pairs pass -eps. eps may hold R rows per
  // state (R B, act_dim), row r B + i for state i: the network then runs once on the B states.
  SquashedSample SampleWithNoise(const torch::Tensor& obs, const torch::Tensor& eps);
  SquashedSample Sample(const torch::Tensor& obs, at::Generator& gen);
  torch::Tensor Greedy(const torch::Tensor& obs);  // (B, act_dim)
  const PolicyOptions& options() const { return options_; }

 private:
  PolicyOptions options_;
  Mlp trunk_{nullptr};
  torch::nn::Linear mean_head_{nullptr};
  torch::nn::Linear log_std_head_{nullptr};
};
TORCH_MODULE(SquashedGaussianPolicy);

// V(s): MLP(s) -> 1, output x0.1.
class ValueNetImpl : public torch::nn::Module {
 public:
  ValueNetImpl(int64_t obs_dim, std::vector<int64_t> hidden, Activation activation);
  torch::Tensor forward(const torch::Tensor& obs);  // (B, obs_dim) -> (B)

 private:
  Mlp net_{nullptr};
};
TORCH_MODULE(ValueNet);

struct TwinQValues {
  torch::Tensor q1;  // (B)
  torch::Tensor q2;  // (B)
};

// Twin Q(s, a): two independent MLPs on concat(s, a), outputs x0.1.
class TwinQImpl : public torch::nn::Module {
 public:
  TwinQImpl(int64_t obs_dim, int64_t act_dim, std::vector<int64_t> hidden, Activation activation);
  // obs (B, obs_dim) with action (B, act_dim), or (R B, act_dim): row r B + i pairs with state i.
  TwinQValues forward(const torch::Tensor& obs, const torch::Tensor& action);

 private:
  Mlp q1_{nullptr};
  Mlp q2_{nullptr};
};
TORCH_MODULE(TwinQ);

// Polyak averaging: target <- (1 - tau) target + tau source, parameter by parameter (on the two update threads
// when `parallel`, nn/sharded.h; the same numbers either way).
void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau, bool parallel = false);
// Copies every parameter and buffer of source into target.
void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source);

// All parameters flattened into one vector, and back (TRPO).
torch::Tensor FlatParameters(const std::vector<torch::Tensor>& params);
void SetFlatParameters(const std::vector<torch::Tensor>& params, const torch::Tensor& flat);
torch::Tensor FlatGrad(const std::vector<torch::Tensor>& grads);

}  // namespace vild::nn
