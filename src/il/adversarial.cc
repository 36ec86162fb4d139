#include "vild/il/adversarial.h"

#include "../rl/internal.h"
#include "vild/core/rng.h"

namespace vild::il {

at::Generator LearnerGenerator(const config::RlRunConfig& config) {
  return at::detail::createCPUGenerator(SeedFor(config.seed, 0xAD));
}

nn::Sharding AdversarialSharding(const config::RlRunConfig& config) {
  return nn::Sharding{config.algo == "sac" ? nn::kShards : 1, config.disc.update_threads > 1};
}

std::shared_ptr<RewardNetImpl> MakeRewardNet(const MethodSetup& setup) {
  auto net = std::make_shared<RewardNetImpl>(setup.spec.obs_dim(), setup.spec.act_dim(), setup.config.disc.hidden,
                                             nn::ParseActivation(setup.config.disc.activation));
  at::Generator gen = LearnerGenerator(setup.config);
  nn::InitLinears(*net, gen);
  return net;
}

Method PlainAdversarialMethod(const std::string& name, const std::string& summary, const std::string& loss) {
  Method m;
  m.name = name;
  m.summary = summary;
  m.defaults = [loss](config::RlRunConfig& c) { c.disc.loss = loss; };
  m.learner = [name](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    return std::make_unique<AdversarialLearner>(name, s, MakeRewardNet(s), DiscriminatorRule::FromConfig(s.config.disc));
  };
  return m;
}

AdversarialLearner::AdversarialLearner(std::string name, const MethodSetup& setup,
                                       std::shared_ptr<DiscriminatorNet> net, DiscriminatorRule rule)
    : name_(std::move(name)),
      obs_dim_(setup.spec.obs_dim()),
      updates_(setup.config.disc.updates),
      gen_(at::detail::createCPUGenerator(SeedFor(setup.config.seed, 0xAE))),
      net_(std::move(net)),
      sampler_(ToTensors(setup.demos), setup.config.disc.batch_size, AdversarialSharding(setup.config), gen_,
               SeedFor(setup.config.seed, 0xAF)),
      trainer_(std::make_unique<DiscriminatorTrainer>(*net_, rule, setup.config.disc, AdversarialSharding(setup.config),
                                                      gen_)) {}

void AdversarialLearner::Update(const rl::Experience& batch, const rl::LearnerContext& context) {
  const int calls = batch.replay ? 1 : updates_;
  const torch::Tensor fake_obs = StripContext(batch.obs, obs_dim_);  // (F, ds): InfoGAIL's one-hot removed
  for (int i = 0; i < calls; ++i) {
    const DemoRows rows = sampler_.Gather(sampler_.UniformIndex());  // (B) rows with their noisy u
    DiscriminatorBatch d;
    d.real_obs = rows.obs;
    d.real_actions = rows.u;
    d.real_weight = torch::ones({rows.obs.size(0)});
    d.fake_obs = fake_obs;
    d.fake_actions = batch.actions;
    Prepare(d, context);
    last_ = trainer_->Step(d, Beta());
    AfterStep(last_);
    ++steps_;
  }
}

torch::Tensor AdversarialLearner::Reward(const rl::Experience& batch) {
  return trainer_->Reward(StripContext(batch.obs, obs_dim_), batch.actions);  // (B)
}

std::vector<std::string> AdversarialLearner::MetricKeys() const {
  std::vector<std::string> keys = {name_ + "/disc_loss", name_ + "/gradient_penalty", name_ + "/demo_reward",
                                   name_ + "/agent_reward"};
  for (const auto& kv : ExtraMetrics()) keys.push_back(kv.first);
  return keys;
}

rl::Metrics AdversarialLearner::LastMetrics() const {
  if (steps_ == 0) return {};
  rl::Metrics m = {{name_ + "/disc_loss", last_.loss},
                   {name_ + "/gradient_penalty", last_.gradient_penalty},
                   {name_ + "/demo_reward", last_.real_reward},
                   {name_ + "/agent_reward", last_.fake_reward}};
  for (auto& kv : ExtraMetrics()) m.push_back(std::move(kv));
  return m;
}

void AdversarialLearner::Save(torch::serialize::OutputArchive& archive) const {
  rl::internal::WriteSub(archive, "discriminator", *net_);
  rl::internal::WriteSub(archive, "discriminator_optimizer", trainer_->optimizer());
  archive.write("generator_state", gen_.get_state());
  rl::internal::WriteRng(archive, "is_rng_state", const_cast<DemoSampler&>(sampler_).is_rng());
  archive.write("steps", torch::tensor(steps_, torch::kInt64));
  SaveExtra(archive);
}

void AdversarialLearner::Load(torch::serialize::InputArchive& archive) {
  rl::internal::ReadSub(archive, "discriminator", *net_);
  rl::internal::ReadSub(archive, "discriminator_optimizer", trainer_->optimizer());
  torch::Tensor gen_state, steps;
  archive.read("generator_state", gen_state);
  gen_.set_state(gen_state);
  rl::internal::ReadRng(archive, "is_rng_state", sampler_.is_rng());
  archive.read("steps", steps);
  steps_ = steps.item<int64_t>();
  LoadExtra(archive);
}

}  // namespace vild::il
