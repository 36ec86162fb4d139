#pragma once
// The common part of the adversarial baselines (ME-IRL, GAIL, AIRL, VAIL, InfoGAIL), as the reference code runs
// them (vild_method.md §2.6): each call takes a uniform batch of B demonstration rows with the raw noisy u as the
// action (no q_psi, no IS, no k) as the real rows and the agent's batch as the fake rows, and takes one
// discriminator step (disc.updates calls per on-policy batch, one per SAC step); the RL reward is the
// discriminator's. A method is this class plus what differs: its network, its rule, a hook on the batch.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/il/demo_sampler.h"
#include "vild/il/discriminator.h"
#include "vild/il/method.h"
#include "vild/rl/reward_learner.h"

namespace vild::il {

class AdversarialLearner : public rl::RewardLearner {
 public:
  // `net` is the method's discriminator (registered and initialised from `gen`'s seed before this call).
  AdversarialLearner(std::string name, const MethodSetup& setup, std::shared_ptr<DiscriminatorNet> net,
                     DiscriminatorRule rule);

  const std::string& name() const override { return name_; }
  void Update(const rl::Experience& batch, const rl::LearnerContext& context) override;
  torch::Tensor Reward(const rl::Experience& batch) override;
  std::vector<std::string> MetricKeys() const override;
  rl::Metrics LastMetrics() const override;
  void Save(torch::serialize::OutputArchive& archive) const override;
  void Load(torch::serialize::InputArchive& archive) override;

 protected:
  // Before each step: a method's additions to the batch (AIRL's alpha log pi offsets). Default: nothing.
  virtual void Prepare(DiscriminatorBatch& batch, const rl::LearnerContext& context) { (void)batch, (void)context; }
  // The bottleneck weight of the step (VAIL's beta); 0: none.
  virtual double Beta() const { return 0.0; }
  // After each step (VAIL's dual update of beta). Default: nothing.
  virtual void AfterStep(const DiscriminatorStep& step) { (void)step; }
  // The method's own metrics (keys under "<name>/"), its state in the checkpoint.
  virtual rl::Metrics ExtraMetrics() const { return {}; }
  virtual void SaveExtra(torch::serialize::OutputArchive& archive) const { (void)archive; }
  virtual void LoadExtra(torch::serialize::InputArchive& archive) { (void)archive; }

  int64_t obs_dim() const { return obs_dim_; }
  at::Generator& generator() { return gen_; }
  DiscriminatorNet& net() { return *net_; }

 private:
  std::string name_;
  int64_t obs_dim_;
  int updates_;
  at::Generator gen_;
  std::shared_ptr<DiscriminatorNet> net_;
  DemoSampler sampler_;
  std::unique_ptr<DiscriminatorTrainer> trainer_;
  DiscriminatorStep last_;
  int64_t steps_ = 0;
};

// The learner's sharding: two halves with SAC (on two threads when disc.update_threads is 2), one piece on-policy.
nn::Sharding AdversarialSharding(const config::RlRunConfig& config);
// A RewardNet for the task's (s, a), initialised from a generator seeded like the learner's.
std::shared_ptr<RewardNetImpl> MakeRewardNet(const MethodSetup& setup);
// A method that is AdversarialLearner itself on a RewardNet with the config's rule, `loss` its default disc.loss
// (GAIL: log-sigmoid, ME-IRL: linear).
Method PlainAdversarialMethod(const std::string& name, const std::string& summary, const std::string& loss);
// The generator every adversarial learner's network is initialised from: SeedFor(seed, 0xAD).
at::Generator LearnerGenerator(const config::RlRunConfig& config);

}  // namespace vild::il
