#include "vild/il/offline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "../rl/internal.h"
#include "vild/core/rng.h"

namespace vild::il {

using rl::internal::Require;

std::vector<config::Field> OfflineOptions::Fields() {
  return {config::Bind("hidden", hidden), config::Bind("activation", activation), config::Bind("lr", lr),
          config::Bind("weight_decay", weight_decay), config::BindInt("batch_size", batch_size)};
}

void OfflineOptions::Validate(const char* method) const {
  Require(method, !hidden.empty(), "hidden", hidden.size(), "a non-empty list");
  Require(method, activation == "tanh" || activation == "relu", "activation", activation, "tanh or relu");
  Require(method, lr > 0 && std::isfinite(lr), "lr", lr, "finite and > 0");
  Require(method, weight_decay >= 0 && std::isfinite(weight_decay), "weight_decay", weight_decay, "finite and >= 0");
  Require(method, batch_size >= 2, "batch_size", batch_size, ">= 2");
}

OfflineAgent::OfflineAgent(const std::string& method, const MethodSetup& setup, const OfflineOptions& options)
    : options_(options),
      setup_(setup),
      gen_(at::detail::createCPUGenerator(SeedFor(setup.config.seed, 0xB1))),
      sampler_(ToTensors(setup.demos), options.batch_size, nn::Sharding{}, gen_, SeedFor(setup.config.seed, 0xB2)),
      method_(method) {
  policy_ = MakePolicy();
  opt_ = MakeOptimizer(*policy_);
}

nn::SquashedGaussianPolicy OfflineAgent::MakePolicy() {
  const nn::PolicyOptions o{setup_.spec.obs_dim(), setup_.spec.act_dim(), options_.hidden,
                            nn::ParseActivation(options_.activation), 0.0};
  nn::SquashedGaussianPolicy p(o);
  nn::InitLinears(*p, gen_);
  return p;
}

std::unique_ptr<torch::optim::Optimizer> OfflineAgent::MakeOptimizer(nn::SquashedGaussianPolicyImpl& policy) const {
  return std::make_unique<torch::optim::Adam>(policy.parameters(),
                                              torch::optim::AdamOptions(options_.lr).weight_decay(options_.weight_decay));
}

rl::Collected OfflineAgent::Collect() {
  rl::Collected c;
  c.steps = 1;
  c.experience = rl::Experience{};  // an update is due; it learns from the demonstrations
  return c;
}

rl::Metrics OfflineAgent::Learn(const rl::Experience&) {
  torch::AutoGradMode grad_on(true);
  const DemoRows rows = sampler_.Gather(sampler_.UniformIndex());  // (B) rows without replacement
  rl::Metrics m = Step(rows);
  ++steps_;
  return m;
}

std::vector<std::string> OfflineAgent::MetricKeys() const { return StepKeys(); }

torch::Tensor OfflineAgent::RowLoss(nn::SquashedGaussianPolicyImpl& policy, const DemoRows& rows,
                                    const torch::Tensor& target) {
  return 0.5 * (policy.forward(rows.obs).mean - target).pow(2).mean(1);  // (B)
}

void OfflineAgent::ActGreedy(const double* obs, double* env_action) {
  torch::NoGradGuard no_grad;
  torch::Tensor o = torch::empty({1, setup_.spec.obs_dim()});  // (1, obs_dim)
  float* op = o.data_ptr<float>();
  for (int i = 0; i < setup_.spec.obs_dim(); ++i) op[i] = static_cast<float>(obs[i]);
  const torch::Tensor a = policy_->Greedy(o).contiguous();  // (1, act_dim): tanh(tanh-mean), the reference's
  const float* ap = a.data_ptr<float>();
  for (int i = 0; i < setup_.spec.act_dim(); ++i) {
    env_action[i] = ap[i] * std::abs(setup_.spec.action_space.high[static_cast<size_t>(i)]);
  }
}

torch::Tensor OfflineAgent::LogProb(const torch::Tensor&, const torch::Tensor&) const {
  throw std::logic_error(method_ + ": an offline method's policy has no rollouts to score");
}

void OfflineAgent::Save(torch::serialize::OutputArchive& archive) const {
  rl::internal::WriteSub(archive, "policy", *policy_);
  rl::internal::WriteSub(archive, "optimizer", *opt_);
  archive.write("generator_state", gen_.get_state());
  rl::internal::WriteRng(archive, "is_rng_state", const_cast<DemoSampler&>(sampler_).is_rng());
  archive.write("gradient_steps", torch::tensor(steps_, torch::kInt64));
  SaveExtra(archive);
}

void OfflineAgent::Load(torch::serialize::InputArchive& archive) {
  rl::internal::ReadSub(archive, "policy", *policy_);
  rl::internal::ReadSub(archive, "optimizer", *opt_);
  torch::Tensor gen_state, steps;
  archive.read("generator_state", gen_state);
  gen_.set_state(gen_state);
  rl::internal::ReadRng(archive, "is_rng_state", sampler_.is_rng());
  archive.read("gradient_steps", steps);
  steps_ = steps.item<int64_t>();
  LoadExtra(archive);
}

void OfflineAgent::SavePolicy(torch::serialize::OutputArchive& archive) const {
  rl::WriteSquashedPolicy(archive, method_, setup_.spec, options_.hidden, options_.activation, *policy_);
}

void OfflineAgent::InitPolicy(const std::string& path) {
  throw std::invalid_argument("--init-policy " + path + ": the offline method " + method_ +
                              " learns its policy from the demonstrations alone");
}

double ForgetRate(int64_t step, double steps_per_epoch, double rate, int ramp_epochs) {
  const auto epoch = static_cast<int64_t>(std::floor(static_cast<double>(step) / steps_per_epoch));
  if (epoch >= ramp_epochs) return rate;
  return ramp_epochs <= 1 ? rate : rate * static_cast<double>(epoch) / static_cast<double>(ramp_epochs - 1);
}

CoTeachingRows SelectSmallLoss(const torch::Tensor& loss_first, const torch::Tensor& loss_second, double forget_rate) {
  const int64_t b = loss_first.size(0);
  const auto keep = static_cast<int64_t>((1.0 - forget_rate) * static_cast<double>(b));
  CoTeachingRows r;
  r.for_second = std::get<1>(loss_first.detach().sort()).slice(0, 0, keep);  // the first network's clean rows
  r.for_first = std::get<1>(loss_second.detach().sort()).slice(0, 0, keep);
  return r;
}

}  // namespace vild::il
