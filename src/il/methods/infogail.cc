// InfoGAIL (Li et al. 2017) as the reference code runs it (vild_method.md §2.3 "InfoGAIL", §2.6): a context
// c ~ U{0..K-1} drawn per episode and appended one-hot to the policy's and value net's input (the run wraps the
// envs in EpisodeContext; evaluation runs eval_episodes per context), the GAIL loss (or, with disc.loss=linear,
// the Wasserstein-style bounded linear loss the paper used for Humanoid) on (s, a) without the context, and a
// posterior Q(c | s, a) (an MLP with K logits) that takes one cross-entropy Adam step on the agent batch after
// every discriminator step. The RL reward is the discriminator's plus bonus * log Q(c | s, a).
#include "vild/il/adversarial.h"
#include "vild/nn/optim.h"
#include "../../rl/internal.h"

namespace vild::il {
namespace {

struct InfoGailOptions {
  int contexts = 10;       // K, the number of contexts
  double bonus = 0.1;      // weight of log Q(c | s, a) in the reward
  double posterior_lr = 3e-4;
  std::vector<config::Field> Fields() {
    return {config::BindInt("contexts", contexts), config::Bind("bonus", bonus),
            config::Bind("posterior_lr", posterior_lr)};
  }
  void Validate() const {
    rl::internal::Require("infogail", contexts >= 2, "contexts", contexts, ">= 2");
    rl::internal::Require("infogail", bonus >= 0, "bonus", bonus, ">= 0");
    rl::internal::Require("infogail", posterior_lr > 0, "posterior_lr", posterior_lr, "> 0");
  }
};

class InfoGail final : public AdversarialLearner {
 public:
  InfoGail(const MethodSetup& s, const InfoGailOptions& o)
      : AdversarialLearner("infogail", s, MakeRewardNet(s), DiscriminatorRule::FromConfig(s.config.disc)), o_(o) {
    nn::MlpOptions m;
    m.in = s.spec.obs_dim() + s.spec.act_dim();
    m.out = o.contexts;
    m.hidden = s.config.disc.hidden;
    m.activation = nn::ParseActivation(s.config.disc.activation);
    posterior_ = nn::Mlp(m);
    at::Generator gen = at::detail::createCPUGenerator(SeedFor(s.config.seed, 0xB0));
    nn::InitLinears(*posterior_, gen);
    opt_ = std::make_unique<nn::FusedAdam>(posterior_->parameters(), torch::optim::AdamOptions(o.posterior_lr));
  }

  void Update(const rl::Experience& batch, const rl::LearnerContext& context) override {
    batch_ = &batch;
    AdversarialLearner::Update(batch, context);
    batch_ = nullptr;
  }

  torch::Tensor Reward(const rl::Experience& batch) override {
    torch::NoGradGuard no_grad;
    const torch::Tensor log_q = LogQ(batch);  // (B, K)
    return AdversarialLearner::Reward(batch) + o_.bonus * log_q.gather(1, Context(batch).unsqueeze(1)).squeeze(1);
  }

 protected:
  // After each discriminator step: one cross-entropy step of Q(c | s, a) on the agent batch.
  void AfterStep(const DiscriminatorStep&) override {
    const torch::Tensor c = Context(*batch_);  // (B)
    const torch::Tensor loss = torch::nll_loss(LogQ(*batch_), c);
    opt_->zero_grad();
    loss.backward();
    opt_->step();
    {
      torch::NoGradGuard no_grad;
      posterior_loss_ = loss.item<double>();
      accuracy_ = LogQ(*batch_).argmax(1).eq(c).to(torch::kFloat64).mean().item<double>();
    }
  }
  rl::Metrics ExtraMetrics() const override {
    return {{"infogail/posterior_loss", posterior_loss_}, {"infogail/posterior_accuracy", accuracy_}};
  }
  void SaveExtra(torch::serialize::OutputArchive& a) const override {
    rl::internal::WriteSub(a, "posterior", *posterior_);
    rl::internal::WriteSub(a, "posterior_optimizer", *opt_);
    a.write("posterior_metrics", torch::tensor(std::vector<double>{posterior_loss_, accuracy_}, torch::kFloat64));
  }
  void LoadExtra(torch::serialize::InputArchive& a) override {
    rl::internal::ReadSub(a, "posterior", *posterior_);
    rl::internal::ReadSub(a, "posterior_optimizer", *opt_);
    torch::Tensor m;
    a.read("posterior_metrics", m);
    posterior_loss_ = m[0].item<double>();
    accuracy_ = m[1].item<double>();
  }

 private:
  // The episode's context: the index of the one-hot the EpisodeContext wrapper appended. (B) int64.
  torch::Tensor Context(const rl::Experience& b) const { return b.obs.slice(1, obs_dim()).argmax(1); }
  // log Q(. | s, a) on the rows' (s, a) without the context: (B, K).
  torch::Tensor LogQ(const rl::Experience& b) {
    return torch::log_softmax(posterior_->forward(torch::cat({StripContext(b.obs, obs_dim()), b.actions}, 1)), 1);
  }

  InfoGailOptions o_;
  nn::Mlp posterior_{nullptr};
  std::unique_ptr<torch::optim::Optimizer> opt_;
  const rl::Experience* batch_ = nullptr;
  double posterior_loss_ = 0.0, accuracy_ = 0.0;
};

Method MakeInfoGail() {
  Method m;
  m.name = "infogail";
  m.summary = "InfoGAIL: GAIL (or the linear variant) with a per-episode context and its posterior Q(c | s, a)";
  m.options = [] { return std::make_unique<config::OptionsOf<InfoGailOptions>>(); };
  m.defaults = [](config::RlRunConfig& c) { c.disc.loss = "log-sigmoid"; };
  m.contexts = [](const config::RlRunConfig& c) { return c.options.as<InfoGailOptions>().contexts; };
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    return std::make_unique<InfoGail>(s, s.config.options.as<InfoGailOptions>());
  };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeInfoGail());

}  // namespace vild::il
