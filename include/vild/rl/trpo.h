#pragma once
// TRPO as the VILD reference code runs it (vild_method.md §2.3): value net first (3 epochs of Adam, batch 128,
// to TD(lambda) targets), then one natural-gradient policy step (conjugate gradients on Fisher-vector
// products, analytic or by double backprop, step scaled to the KL radius, backtracking line search).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/env/env.h"
#include "vild/nn/policies.h"
#include "vild/rl/collective.h"
#include "vild/rl/on_policy.h"

namespace vild::rl {

struct TrpoConfig {
  double gamma = 0.995;            // discount (the reference code's TRPO value)
  double gae_lambda = 0.97;        // GAE lambda
  int64_t min_batch_steps = 1000;  // a batch has at least this many steps and ends at an episode end
  double max_kl = 0.01;            // KL radius of the policy step
  double damping = 0.1;            // added to the Fisher matrix: (F + damping I) v
  int cg_iterations = 10;          // conjugate-gradient iterations
  double cg_residual_tol = 1e-10;  // CG stops when r^T r falls below this
  int line_search_steps = 10;      // backtracking fractions 0.5^0 ... 0.5^(n-1)
  double accept_ratio = 0.1;       // actual / expected improvement needed to accept a fraction
  double max_kl_ratio = 1.5;       // also reject fractions whose KL exceeds ratio x max_kl (0: off, as the reference)
  double entropy_coef = 1e-4;      // surrogate += coef x entropy
  double value_lr = 3e-4;          // Adam learning rate of the value net
  int value_epochs = 3;            // shuffled passes over the batch per iteration
  int64_t value_batch = 128;       // value-net mini-batch
  std::vector<int64_t> hidden = {100, 100};
  std::string activation = "tanh";
  double log_std_init = 0.0;
  double log_std_min = -20.0;        // floor of the policy's log-std (the reference's clamp); higher keeps noise
  std::string policy_mean = "tanh";  // "tanh": mean in [-1, 1] (the reference); "linear": unbounded, as SB3
  bool timeout_as_terminal = false;  // true: time-limit ends do not bootstrap (the reference code)
  // Fisher-vector products: "analytic" (the Gaussian Fisher, J^T diag(1/sigma^2) J / N on the mean's parameters and
  // 2 on each log-std, J v by forward mode), "reference" (the same plus the reference code's extra 2 v on the flat
  // entries up to N x act_dim: the log-std and the first mean-net weights) or "double-backprop" (Hessian of the KL).
  std::string fisher = "analytic";
  int update_threads = 2;            // 2: the value net's epochs run beside the policy step (the same numbers)
  void Validate() const;             // throws std::invalid_argument naming the field and value
};

struct TrpoMetrics {
  double surrogate_before = 0.0;  // policy objective before the step
  double surrogate_after = 0.0;   // after the accepted step (= before if none)
  double kl = 0.0;                // mean KL(old || new) of the accepted step
  double entropy = 0.0;           // mean policy entropy
  double value_loss = 0.0;        // mean MSE over the value epochs
  double explained_variance = 0.0;
  double step_fraction = 0.0;     // accepted line-search fraction (0: step rejected)
  int line_search_evals = 0;
  double std_mean = 0.0;          // mean policy standard deviation
  double mean_saturation = 0.0;   // fraction of batch mean entries with |pre-tanh| > 3, after the step
};

// x ~= A^{-1} b by conjugate gradients on the matrix-vector product `Av` (A symmetric positive definite).
torch::Tensor ConjugateGradient(const std::function<torch::Tensor(const torch::Tensor&)>& Av, const torch::Tensor& b,
                                int iterations, double residual_tol);

class Trpo {
 public:
  Trpo(const EnvSpec& spec, const TrpoConfig& config, uint64_t seed);

  // One iteration's update on a collected batch (rewards already replaced by the hook, if any).
  TrpoMetrics Update(const OnPolicyBatch& batch);

  // v -> (F + damping I) v at the current parameters, F the Fisher matrix of the mean KL on `obs` (config.fisher);
  // what does not depend on v (the forward pass, for double backprop the KL's gradient graph) is built once.
  std::function<torch::Tensor(const torch::Tensor&)> FisherOperator(const torch::Tensor& obs);
  torch::Tensor FisherVectorProduct(const torch::Tensor& obs, const torch::Tensor& v) { return FisherOperator(obs)(v); }

  nn::GaussianPolicy& policy() { return policy_; }
  const nn::GaussianPolicy& policy() const { return policy_; }
  nn::ValueNet& value() { return value_; }
  at::Generator& generator() { return gen_; }
  const TrpoConfig& config() const { return config_; }

  // Data-parallel workers (null: one process). Each worker updates on its own share of the batch (shares may differ
  // in size: every mean is over all the workers' rows); the gradient, every Fisher-vector product, the surrogate and KL of the line search and the
  // advantages' normalisation are combined over the workers, so each takes the same step (the one a single process
  // takes on the whole batch, up to float32 summation order), and the value net's mini-batch gradients are
  // averaged (unequal shares are split into equally many mini-batches). The policy step and the value epochs then
  // run one after the other (the reductions keep one order). Every 20 updates the workers compare their parameters
  // and stop with an error if they differ. Call before the first update; it broadcasts rank 0's parameters.
  void set_collective(Collective* comm);

  void Save(torch::serialize::OutputArchive& archive) const;
  void Load(torch::serialize::InputArchive& archive);

 private:
  double UpdateValue(const torch::Tensor& obs, const torch::Tensor& returns);
  // The natural-gradient step on the surrogate; fills the policy fields of m.
  void PolicyStep(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& adv, TrpoMetrics& m);

  TrpoConfig config_;
  nn::GaussianPolicy policy_{nullptr};
  nn::ValueNet value_{nullptr};
  std::unique_ptr<torch::optim::Adam> value_opt_;
  at::Generator gen_;
  Collective* comm_ = nullptr;
  int64_t updates_ = 0;  // updates since construction (the clock of the workers' parameter check)
};

}  // namespace vild::rl
