#pragma once
// The offline baselines (BC, BC-D, Co-teaching; vild_method.md §2.3 "BC family", §2.6) as agents that train
// from the demonstrations alone: each trainer iteration is one gradient step on a uniform batch of B rows (no env
// step), so the trainer's evaluations, progress.csv (time/total_timesteps counts gradient steps), best_model.pt,
// checkpoints and bit-identical resume work as for every other run. The policy is the reference's BC policy: a
// tanh mean trained toward u, tested with tanh(tanh-mean) (§4.3), written as a squashed policy file that
// `vild eval` reads.

#include <cstdint>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/config/fields.h"
#include "vild/il/demo_sampler.h"
#include "vild/il/method.h"
#include "vild/nn/policies.h"

namespace vild::il {

// The keys the offline methods share, under the method's name (bc.lr, coteaching.forget_rate, ...).
struct OfflineOptions {
  std::vector<int64_t> hidden = {100, 100};
  std::string activation = "tanh";  // the paper's BC family (relu for Humanoid)
  double lr = 3e-4;
  double weight_decay = 1e-5;       // Adam's coupled L2 (not AdamW), as the reference
  int64_t batch_size = 256;
  std::vector<config::Field> Fields();
  void Validate(const char* method) const;
};

class OfflineAgent : public rl::Agent {
 public:
  OfflineAgent(const std::string& method, const MethodSetup& setup, const OfflineOptions& options);

  const std::string& algo() const override { return method_; }
  rl::Collected Collect() override;                        // no env step: one "step" per gradient step
  rl::Metrics Learn(const rl::Experience& experience) override;  // one gradient step
  std::vector<std::string> MetricKeys() const override;
  void ActGreedy(const double* obs, double* env_action) override;
  double entropy_coef() const override { return 0.0; }
  torch::Tensor LogProb(const torch::Tensor& obs, const torch::Tensor& actions) const override;
  void Save(torch::serialize::OutputArchive& archive) const override;
  void Load(torch::serialize::InputArchive& archive) override;
  void SavePolicy(torch::serialize::OutputArchive& archive) const override;
  void InitPolicy(const std::string& path) override;

 protected:
  // One gradient step on `rows`; its train/* metrics (keys: StepKeys).
  virtual rl::Metrics Step(const DemoRows& rows) = 0;
  virtual std::vector<std::string> StepKeys() const = 0;
  virtual void SaveExtra(torch::serialize::OutputArchive& archive) const { (void)archive; }
  virtual void LoadExtra(torch::serialize::InputArchive& archive) { (void)archive; }

  // 1/2 mean((tanh-mean(s) - target)^2) per row (B), the BC loss before the batch mean.
  torch::Tensor RowLoss(nn::SquashedGaussianPolicyImpl& policy, const DemoRows& rows, const torch::Tensor& target);
  nn::SquashedGaussianPolicy MakePolicy();  // initialised from the agent's generator
  std::unique_ptr<torch::optim::Optimizer> MakeOptimizer(nn::SquashedGaussianPolicyImpl& policy) const;

  const OfflineOptions options_;
  const MethodSetup setup_;
  at::Generator gen_;
  DemoSampler sampler_;
  nn::SquashedGaussianPolicy policy_{nullptr};  // the tested (and saved) policy
  std::unique_ptr<torch::optim::Optimizer> opt_;
  int64_t steps_ = 0;  // gradient steps taken

 private:
  std::string method_;
};

// The registry entry of an offline method: options `Options` (an OfflineOptions with Validate()), agent `AgentT`
// constructed from (setup, options).
template <typename AgentT, typename Options>
Method OfflineMethod(const std::string& name, const std::string& summary) {
  Method m;
  m.name = name;
  m.summary = summary;
  m.offline = true;
  m.options = [] { return std::make_unique<config::OptionsOf<Options>>(); };
  m.agent = [](const MethodSetup& s) -> std::unique_ptr<rl::Agent> {
    return std::make_unique<AgentT>(s, s.config.options.as<Options>());
  };
  return m;
}

// Co-teaching's schedule: the forget rate at gradient step `step` ramps as linspace(0, rate, ramp_epochs) over the
// first ramp_epochs "epochs" of N / B steps, then stays at `rate`.
double ForgetRate(int64_t step, double steps_per_epoch, double rate, int ramp_epochs);
// Each network's int((1 - forget_rate) B) smallest-loss rows, exchanged: net 1 learns on net 2's picks and back.
struct CoTeachingRows {
  torch::Tensor for_first;   // (R) rows picked by the second network's losses
  torch::Tensor for_second;  // (R) rows picked by the first network's losses
};
CoTeachingRows SelectSmallLoss(const torch::Tensor& loss_first, const torch::Tensor& loss_second, double forget_rate);

}  // namespace vild::il
