#include "vild/rl/ppo.h"

#include <sstream>
#include <stdexcept>

#include "internal.h"
#include "vild/nn/optim.h"
#include "vild/nn/sharded.h"

namespace vild::rl {

using internal::Require;

void PpoConfig::Validate() const {
  Require("ppo", gamma > 0 && gamma <= 1, "gamma", gamma, "in (0, 1]");
  Require("ppo", gae_lambda >= 0 && gae_lambda <= 1, "gae_lambda", gae_lambda, "in [0, 1]");
  Require("ppo", min_batch_steps >= 1, "min_batch_steps", min_batch_steps, ">= 1");
  Require("ppo", clip > 0, "clip", clip, "> 0");
  Require("ppo", max_epochs >= 1, "max_epochs", max_epochs, ">= 1");
  Require("ppo", target_kl > 0, "target_kl", target_kl, "> 0");
  Require("ppo", kl_stop == "before_step" || kl_stop == "after_step", "kl_stop", kl_stop,
          "'before_step' or 'after_step'");
  Require("ppo", policy_lr > 0, "policy_lr", policy_lr, "> 0");
  Require("ppo", value_lr > 0, "value_lr", value_lr, "> 0");
  Require("ppo", !hidden.empty(), "hidden", hidden.size(), "a non-empty list of layer widths");
  Require("ppo", update_threads == 1 || update_threads == 2, "update_threads", update_threads, "1 or 2");
  internal::RequireLogStd("ppo", log_std_min, log_std_init);
  Require("ppo", policy_mean == "tanh" || policy_mean == "linear", "policy_mean", policy_mean, "'tanh' or 'linear'");
  nn::ParseActivation(activation);
}

Ppo::Ppo(const EnvSpec& spec, const PpoConfig& config, uint64_t seed)
    : config_(config), gen_(at::detail::createCPUGenerator(seed)) {
  config_.Validate();
  const nn::Activation act = nn::ParseActivation(config_.activation);
  policy_ = nn::GaussianPolicy(
      nn::PolicyOptions{spec.obs_dim(), spec.act_dim(), config_.hidden, act, config_.log_std_init,
                        config_.log_std_min, nn::ParsePolicyMean(config_.policy_mean)});
  value_ = nn::ValueNet(spec.obs_dim(), config_.hidden, act);
  nn::InitLinears(*policy_, gen_);  // one seed fixes the initialisation; nothing global is seeded
  nn::InitLinears(*value_, gen_);
  policy_opt_ = std::make_unique<nn::FusedAdam>(policy_->parameters(), torch::optim::AdamOptions(config_.policy_lr));
  value_opt_ = std::make_unique<nn::FusedAdam>(value_->parameters(), torch::optim::AdamOptions(config_.value_lr));
}

PpoMetrics Ppo::Update(const OnPolicyBatch& batch) {
  PpoMetrics m;
  const torch::Tensor& obs = batch.obs;      // (T, obs_dim)
  const torch::Tensor& act = batch.actions;  // (T, act_dim)

  // --- Advantages: GAE(lambda) with the value net before its update ---
  const Advantages est =
      EstimateAdvantages(*value_, batch, config_.gamma, config_.gae_lambda, config_.timeout_as_terminal, comm_);
  const torch::Tensor& adv = est.advantages;   // (T)
  const torch::Tensor& returns = est.returns;  // (T)
  const int64_t rows = batch.size();
  const bool parallel = comm_ != nullptr && comm_->size() > 1;  // reductions from one thread, in one order
  m.explained_variance = RowMean(comm_, est.explained_variance, rows);
  torch::Tensor old_log_prob;
  {
    torch::NoGradGuard no_grad;
    old_log_prob = policy_->forward(obs).LogProb(act);  // (T)
  }

  // --- Full-batch epochs: one policy step and one value step each, KL early stop ---
  // Each epoch's forward pass also gives the KL of the previous epoch's step (the parameters have not moved
  // since), so the stop test costs no extra pass; the metrics are read once, from the last epoch run.
  const bool step_then_stop = config_.kl_stop == "after_step";
  torch::Tensor policy_loss, value_loss, entropy, ratio;  // of the last epoch run: (), (), (), (T)
  bool kl_current = false;  // m.approx_kl is already the KL of the parameters kept
  for (int epoch = 0; epoch < config_.max_epochs; ++epoch) {
    const nn::DiagGaussian dist = policy_->forward(obs);
    const torch::Tensor log_prob = dist.LogProb(act);  // (T)
    bool over_limit = false;
    if (epoch > 0) {
      m.approx_kl = RowMean(comm_, (old_log_prob - log_prob.detach()).mean().item<double>(), rows);
      over_limit = m.approx_kl > 1.5 * config_.target_kl;
      if (over_limit && !step_then_stop) {  // the previous epoch's step is kept
        kl_current = true;
        break;
      }
    }
    ratio = torch::exp(log_prob - old_log_prob);  // (T)
    const torch::Tensor clipped = torch::clamp(ratio, 1.0 - config_.clip, 1.0 + config_.clip);
    entropy = dist.Entropy().mean();
    policy_loss = -torch::min(ratio * adv, clipped * adv).mean() - config_.entropy_coef * entropy;
    // The value step reads nothing the policy step writes: side by side they give the numbers of one after the other.
    // The mean gradient over every worker's rows (each worker's loss is a mean over its own rows).
    const auto reduce = [&](torch::nn::Module& net) { MeanGradients(comm_, net.parameters(), rows); };
    nn::RunConcurrently(
        config_.update_threads > 1 && !parallel,
        [&] {
          policy_opt_->zero_grad();
          policy_loss.backward();
          reduce(*policy_);
          policy_opt_->step();
          policy_->ProjectLogStd();  // the forward pass clamps to the floor; the parameter follows
        },
        [&] {
          value_loss = (value_->forward(obs) - returns).pow(2).mean();
          value_opt_->zero_grad();
          value_loss.backward();
          reduce(*value_);
          value_opt_->step();
        });
    m.epochs = epoch + 1;
    if (over_limit) break;  // after_step: this epoch's step is kept as well
  }
  if (!kl_current) {  // the last step taken still needs a pass for its KL
    torch::NoGradGuard no_grad;
    m.approx_kl = RowMean(comm_, (old_log_prob - policy_->forward(obs).LogProb(act)).mean().item<double>(), rows);
  }
  m.policy_loss = RowMean(comm_, policy_loss.item<double>(), rows);
  m.value_loss = RowMean(comm_, value_loss.item<double>(), rows);
  m.entropy = RowMean(comm_, entropy.item<double>(), rows);
  m.clip_fraction = RowMean(
      comm_, ((ratio.detach() - 1.0).abs() > config_.clip).to(torch::kFloat32).mean().item<double>(), rows);
  {
    torch::NoGradGuard no_grad;
    const nn::DiagGaussian dist = policy_->forward(obs);  // after the last step: (T, act_dim) each
    m.std_mean = RowMean(comm_, torch::exp(dist.log_std).mean().item<double>(), rows);
    m.mean_saturation = RowMean(comm_, nn::MeanSaturation(dist.mean), rows);
  }
  if (parallel && ++updates_ % kAgreementCheckEvery == 0) {
    std::vector<torch::Tensor> params = policy_->parameters();
    for (const torch::Tensor& p : value_->parameters()) params.push_back(p);
    CheckWorkersAgree(comm_, params, "ppo", updates_);
  }
  return m;
}

void Ppo::set_collective(Collective* comm) {
  comm_ = comm;
  BroadcastParameters(comm_, policy_->parameters());
  BroadcastParameters(comm_, value_->parameters());
}

void Ppo::Save(torch::serialize::OutputArchive& archive) const {
  internal::WriteSub(archive, "policy", *policy_);
  internal::WriteSub(archive, "value", *value_);
  internal::WriteSub(archive, "policy_optimizer", *policy_opt_);
  internal::WriteSub(archive, "value_optimizer", *value_opt_);
  archive.write("generator_state", gen_.get_state());
}

void Ppo::Load(torch::serialize::InputArchive& archive) {
  internal::ReadSub(archive, "policy", *policy_);
  internal::ReadSub(archive, "value", *value_);
  internal::ReadSub(archive, "policy_optimizer", *policy_opt_);
  internal::ReadSub(archive, "value_optimizer", *value_opt_);
  torch::Tensor state;
  archive.read("generator_state", state);
  gen_.set_state(state);
}

}  // namespace vild::rl
