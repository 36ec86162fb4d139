// VAIL (Peng et al. 2019) as the reference code runs it (vild_method.md §2.3 "VAIL", §4.8): a variational
// discriminator bottleneck. The encoder maps (s, a) to (mu, l) in R^128, z = mu + e^l eps, d = score(z); loss =
// BCE(real) + BCE(fake) + beta ((KL_real + KL_fake) / 2 - I_c) + GP, KL = 1/2 sum(-l + e^l + mu^2 - 1) per row
// (the reference's formula, which reads l as a log-variance although the sample uses it as a log-std); after each
// step beta <- max(0, beta + step (KL - I_c)). The RL reward is GAIL's on score(mu), without sampling.
#include <algorithm>

#include "vild/il/adversarial.h"

namespace vild::il {
namespace {

struct VailOptions {
  int64_t z_dim = 128;        // bottleneck width
  double info_constraint = 0.5;  // I_c
  double beta_init = 0.0;
  double dual_step = 1e-5;    // beta's step size
  std::vector<config::Field> Fields() {
    return {config::BindInt("z_dim", z_dim), config::Bind("info_constraint", info_constraint),
            config::Bind("beta_init", beta_init), config::Bind("dual_step", dual_step)};
  }
  void Validate() const {
    if (z_dim < 1) throw std::invalid_argument("vail.z_dim must be >= 1, got " + std::to_string(z_dim));
    if (!(info_constraint >= 0)) throw std::invalid_argument("vail.info_constraint must be >= 0");
    if (!(beta_init >= 0)) throw std::invalid_argument("vail.beta_init must be >= 0");
    if (!(dual_step >= 0)) throw std::invalid_argument("vail.dual_step must be >= 0");
  }
};

class VdbNet final : public DiscriminatorNet {
 public:
  VdbNet(int64_t obs_dim, int64_t act_dim, const DiscriminatorConfig& c, int64_t z) : z_(z) {
    nn::MlpOptions o;
    o.in = obs_dim + act_dim;
    o.out = 0;
    o.hidden = c.hidden;
    o.activation = nn::ParseActivation(c.activation);
    trunk_ = register_module("trunk", nn::Mlp(o));
    mu_ = register_module("mu", torch::nn::Linear(c.hidden.back(), z));
    log_std_ = register_module("log_std", torch::nn::Linear(c.hidden.back(), z));
    score_ = register_module("score", torch::nn::Linear(z, 1));
    for (auto* head : {&mu_, &log_std_, &score_}) nn::ScaleOutputLayer(*head, 0.1);
  }
  int64_t noise_dim() const override { return z_; }
  Out Train(const torch::Tensor& obs, const torch::Tensor& action, const torch::Tensor& eps) override {
    const torch::Tensor h = trunk_->Features(torch::cat({obs, action}, 1));  // (B, H)
    const torch::Tensor mu = mu_(h), l = log_std_(h);                          // (B, z)
    const torch::Tensor z = mu + torch::exp(l) * eps;                          // (B, z)
    const torch::Tensor kl = 0.5 * (-l + torch::exp(l) + mu.pow(2) - 1).sum(1);  // (B)
    return {score_(z).squeeze(1), kl};
  }
  torch::Tensor RewardLogit(const torch::Tensor& obs, const torch::Tensor& action) override {
    return score_(mu_(trunk_->Features(torch::cat({obs, action}, 1)))).squeeze(1);  // (B) at the encoder mean
  }

 private:
  int64_t z_;
  nn::Mlp trunk_{nullptr};
  torch::nn::Linear mu_{nullptr}, log_std_{nullptr}, score_{nullptr};
};

std::shared_ptr<DiscriminatorNet> MakeVdb(const MethodSetup& s, int64_t z) {
  auto net = std::make_shared<VdbNet>(s.spec.obs_dim(), s.spec.act_dim(), s.config.disc, z);
  at::Generator gen = LearnerGenerator(s.config);
  nn::InitLinears(*net, gen);
  return net;
}

class Vail final : public AdversarialLearner {
 public:
  Vail(const MethodSetup& s, const VailOptions& o)
      : AdversarialLearner("vail", s, MakeVdb(s, o.z_dim), DiscriminatorRule::FromConfig(s.config.disc)),
        o_(o),
        beta_(o.beta_init) {}

 protected:
  double Beta() const override { return beta_; }
  void AfterStep(const DiscriminatorStep& step) override {  // the dual step (the loss used the pre-update beta)
    kl_ = 0.5 * (step.real_kl + step.fake_kl);
    beta_ = std::max(0.0, beta_ + o_.dual_step * (kl_ - o_.info_constraint));
  }
  rl::Metrics ExtraMetrics() const override { return {{"vail/beta", beta_}, {"vail/kl", kl_}}; }
  void SaveExtra(torch::serialize::OutputArchive& a) const override {
    a.write("beta", torch::tensor(std::vector<double>{beta_, kl_}, torch::kFloat64));
  }
  void LoadExtra(torch::serialize::InputArchive& a) override {
    torch::Tensor t;
    a.read("beta", t);
    beta_ = t[0].item<double>();
    kl_ = t[1].item<double>();
  }

 private:
  VailOptions o_;
  double beta_;
  double kl_ = 0.0;
};

Method MakeVail() {
  Method m;
  m.name = "vail";
  m.summary = "VAIL: GAIL with a variational discriminator bottleneck and its dual step on beta";
  m.options = [] { return std::make_unique<config::OptionsOf<VailOptions>>(); };
  m.defaults = [](config::RlRunConfig& c) { c.disc.loss = "log-sigmoid"; };
  m.learner = [](const MethodSetup& s) -> std::unique_ptr<rl::RewardLearner> {
    return std::make_unique<Vail>(s, s.config.options.as<VailOptions>());
  };
  return m;
}

}  // namespace

VILD_REGISTER_METHOD(MakeVail());

}  // namespace vild::il
