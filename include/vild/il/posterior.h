#pragma once
// VILD's variational posterior q_psi(a | s, u, k) and noise model p_omega(u | a, k) with C(k) = diag(c_k)
// (vild_method.md §2.4), shared by VILD and BC-D.

#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "vild/nn/mlp.h"

namespace vild::il {

constexpr double kCFloor = 1e-8;  // C(k) = exp(log c) + 1e-8 in every loss (not in IS or the reported c)

// q_psi(a | s, u, k): trunk on (s, u), one tanh-mean head per demonstrator, log-std either a free (K, da)
// parameter (on-policy, not clamped) or per-k linear heads clamped to [-20, 2] (SAC). Samples are
// tanh(mean + sigma eps), with the log-Jacobian in the log-density (vild_method.md §2.4).
class PosteriorImpl : public torch::nn::Module {
 public:
  PosteriorImpl(int64_t obs_dim, int64_t act_dim, int64_t num_demonstrators, const std::vector<int64_t>& hidden,
                nn::Activation activation, bool state_dependent_std);
  struct Dist {
    torch::Tensor mean;     // (B, da) tanh-bounded
    torch::Tensor log_std;  // (B, da)
  };
  Dist forward(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k);
  struct Sample {
    torch::Tensor action;    // (B, da) in (-1, 1)
    torch::Tensor log_prob;  // (B) summed over dims, tanh-corrected
  };
  Sample SampleWithNoise(const Dist& dist, const torch::Tensor& eps) const;  // eps (B, da)

 private:
  nn::Mlp trunk_{nullptr};
  torch::Tensor mean_w_, mean_b_;        // (K, da, H), (K, da)
  torch::Tensor std_w_, std_b_;          // heads: (K, da, H), (K, da); parameter: std_b_ (K, da), std_w_ undefined
  bool state_dependent_std_;
};
TORCH_MODULE(Posterior);

// PyTorch's default Linear initialisation of the trunk and the heads (x0.1 on the heads), from `gen`.
void ResetPosterior(PosteriorImpl& q, at::Generator& gen);

// p_omega: log c_{k,d}, one learnable log-variance (Gaussian) or log-scale (Laplace) per demonstrator and dim.
class NoiseModelImpl : public torch::nn::Module {
 public:
  NoiseModelImpl(int64_t num_demonstrators, int64_t act_dim, double log_c_init);
  torch::Tensor C(const torch::Tensor& k) const;  // (B) -> (B, da): exp(log c) + 1e-8
  torch::Tensor log_c;                            // (K, da) parameter
};
TORCH_MODULE(NoiseModel);

// A demonstrator's estimated quality (smaller c = better).
struct DemonstratorQuality {
  int64_t k = 0;
  std::vector<double> c;  // (da) exp(log c_{k,d})
  double c_mean = 0.0;    // ||c_k||_1 / d_a: the arithmetic mean the reference code logs
  int rank = 0;           // 1 = best (smallest c_mean)
  double reward_share = 0.0;  // k's expected share of the reward's demonstration term (sums to 1 over k)
};

// The demonstrators' quality from the noise model: c_k, its mean, the rank by it; `shares` (K) become reward_share.
std::vector<DemonstratorQuality> QualityOf(const NoiseModelImpl& noise, const std::vector<double>& shares);

// Least-squares pre-training of q_psi's mean toward u (the reference's behavior_cloning): ceil(steps / (N / B))
// epochs over the rows in file order, batches of B (the last partial), a fresh Adam (lr) discarded afterwards;
// only the mean path learns. Returns the last batch's loss (0 when steps is 0).
double PretrainPosteriorMean(PosteriorImpl& q, const torch::Tensor& obs, const torch::Tensor& u,
                             const torch::Tensor& k, int64_t steps, int64_t batch_size, double lr);

}  // namespace vild::il
