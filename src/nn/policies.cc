#include "vild/nn/policies.h"

#include "vild/nn/sharded.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vild::nn {

namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;  // ½ log 2π
}

torch::Tensor DiagGaussian::LogProb(const torch::Tensor& action) const {
  const torch::Tensor z = (action - mean) * torch::exp(-log_std);  // (B, act_dim)
  return (-0.5 * z.pow(2) - log_std - kHalfLog2Pi).sum(-1);
}

torch::Tensor DiagGaussian::Entropy() const { return (log_std + 0.5 + kHalfLog2Pi).sum(-1); }

torch::Tensor DiagGaussian::KlTo(const DiagGaussian& other) const {
  const torch::Tensor var = torch::exp(2 * log_std), other_var = torch::exp(2 * other.log_std);
  return (other.log_std - log_std + (var + (mean - other.mean).pow(2)) / (2 * other_var) - 0.5).sum(-1);
}

torch::Tensor DiagGaussian::Sample(at::Generator& gen) const {
  return mean + torch::exp(log_std) * at::randn(mean.sizes(), gen, mean.options());
}

bool ParsePolicyMean(const std::string& name) {
  if (name == "tanh") return true;
  if (name == "linear") return false;
  throw std::invalid_argument("unknown policy mean '" + name + "'; expected tanh or linear");
}

GaussianPolicyImpl::GaussianPolicyImpl(const PolicyOptions& options) : options_(options) {
  mean_net_ = register_module(
      "mean", Mlp(MlpOptions{options.obs_dim, options.act_dim, options.hidden, options.activation, 0.1}));
  log_std = register_parameter("log_std", torch::full({1, options.act_dim}, options.log_std_init));
}

DiagGaussian GaussianPolicyImpl::forward(const torch::Tensor& obs) {
  // A rollout or evaluation row: the element-wise part as plain loops, each LibTorch op on (1, act_dim) costing
  // more than its arithmetic.
  if (IsRowInference(obs)) {
    torch::Tensor mean = mean_net_->forward(obs).contiguous();  // (1, act_dim), the tanh (if any) applied below
    torch::Tensor ls = torch::empty_like(mean);                 // (1, act_dim)
    float* m = mean.data_ptr<float>();
    float* l = ls.data_ptr<float>();
    const torch::Tensor log_std_c = log_std.contiguous();
    const float* p = log_std_c.data_ptr<float>();
    for (int64_t d = 0; d < mean.size(1); ++d) {
      if (options_.tanh_mean) m[d] = std::tanh(m[d]);
      l[d] = std::clamp(p[d], static_cast<float>(options_.log_std_min), static_cast<float>(kLogStdMax));
    }
    return DiagGaussian{mean, ls};
  }
  torch::Tensor mean = mean_net_->forward(obs);  // (B, act_dim)
  if (options_.tanh_mean) mean = torch::tanh(mean);
  torch::Tensor ls = torch::clamp(log_std, options_.log_std_min, kLogStdMax).expand_as(mean);  // (B, act_dim)
  return DiagGaussian{mean, ls};
}

double MeanSaturation(const torch::Tensor& mean) {
  torch::NoGradGuard no_grad;
  return (mean.abs() > std::tanh(3.0)).to(torch::kFloat32).mean().item<double>();
}

void GaussianPolicyImpl::ProjectLogStd() {
  torch::NoGradGuard no_grad;
  log_std.clamp_min_(options_.log_std_min);
}

torch::Tensor GaussianPolicyImpl::Act(const torch::Tensor& obs, bool deterministic, at::Generator& gen) {
  const DiagGaussian dist = forward(obs);
  if (deterministic) return dist.mean;
  if (!IsRowInference(obs)) return dist.Sample(gen);
  // The same draw as Sample (one randn of the mean's shape from gen), combined by a loop.
  torch::Tensor a = at::randn(dist.mean.sizes(), gen, dist.mean.options());  // (1, act_dim)
  float* ap = a.data_ptr<float>();
  const float* m = dist.mean.data_ptr<float>();
  const float* l = dist.log_std.data_ptr<float>();
  for (int64_t d = 0; d < a.size(1); ++d) ap[d] = m[d] + std::exp(l[d]) * ap[d];
  return a;
}

SquashedGaussianPolicyImpl::SquashedGaussianPolicyImpl(const PolicyOptions& options) : options_(options) {
  trunk_ = register_module("trunk", Mlp(MlpOptions{options.obs_dim, 0, options.hidden, options.activation, 1.0}));
  const int64_t width = options.hidden.empty() ? options.obs_dim : options.hidden.back();
  mean_head_ = register_module("mean_head", torch::nn::Linear(width, options.act_dim));
  log_std_head_ = register_module("log_std_head", torch::nn::Linear(width, options.act_dim));
  ScaleOutputLayer(mean_head_, 0.1);
  ScaleOutputLayer(log_std_head_, 0.1);
}

DiagGaussian SquashedGaussianPolicyImpl::forward(const torch::Tensor& obs) {
  const torch::Tensor h = trunk_->Features(obs);                                        // (B, hidden)
  torch::Tensor mean = torch::tanh(mean_head_->forward(h));                             // (B, act_dim)
  torch::Tensor ls = torch::clamp(log_std_head_->forward(h), kLogStdMin, kLogStdMax);  // (B, act_dim)
  return DiagGaussian{mean, ls};
}

SquashedSample SquashedGaussianPolicyImpl::SampleWithNoise(const torch::Tensor& obs, const torch::Tensor& eps) {
  DiagGaussian dist = forward(obs);  // (B, act_dim)
  if (eps.size(0) != obs.size(0)) {  // R noise rows per state (antithetic pairs): the Gaussian repeated as blocks
    if (obs.size(0) == 0 || eps.size(0) % obs.size(0) != 0) {
      throw std::invalid_argument("SquashedGaussianPolicy::SampleWithNoise: " + std::to_string(eps.size(0)) +
                                  " noise rows for " + std::to_string(obs.size(0)) + " states");
    }
    const int64_t reps = eps.size(0) / obs.size(0);
    dist = DiagGaussian{dist.mean.repeat({reps, 1}), dist.log_std.repeat({reps, 1})};  // (R B, act_dim)
  }
  const torch::Tensor raw = dist.mean + torch::exp(dist.log_std) * eps;  // (B, act_dim)
  const torch::Tensor action = torch::tanh(raw);
  // log N(raw) - Σ log(1 - tanh(raw)² + 1e-8): the reference code's tanh correction.
  const torch::Tensor log_prob = dist.LogProb(raw) - torch::log(1 - action.pow(2) + 1e-8).sum(-1);
  return SquashedSample{action, log_prob, dist.mean, dist.log_std};
}

SquashedSample SquashedGaussianPolicyImpl::Sample(const torch::Tensor& obs, at::Generator& gen) {
  const torch::Tensor eps = at::randn({obs.size(0), options_.act_dim}, gen, obs.options());
  return SampleWithNoise(obs, eps);
}

torch::Tensor SquashedGaussianPolicyImpl::Greedy(const torch::Tensor& obs) { return torch::tanh(forward(obs).mean); }

ValueNetImpl::ValueNetImpl(int64_t obs_dim, std::vector<int64_t> hidden, Activation activation) {
  net_ = register_module("net", Mlp(MlpOptions{obs_dim, 1, std::move(hidden), activation, 0.1}));
}

torch::Tensor ValueNetImpl::forward(const torch::Tensor& obs) { return net_->forward(obs).squeeze(-1); }

TwinQImpl::TwinQImpl(int64_t obs_dim, int64_t act_dim, std::vector<int64_t> hidden, Activation activation) {
  q1_ = register_module("q1", Mlp(MlpOptions{obs_dim + act_dim, 1, hidden, activation, 0.1}));
  q2_ = register_module("q2", Mlp(MlpOptions{obs_dim + act_dim, 1, hidden, activation, 0.1}));
}

TwinQValues TwinQImpl::forward(const torch::Tensor& obs, const torch::Tensor& action) {
  if (action.size(0) != obs.size(0)) {  // R actions per state: the states' part of the first layer once
    return TwinQValues{q1_->ForwardConcat(obs, action).squeeze(-1), q2_->ForwardConcat(obs, action).squeeze(-1)};
  }
  const torch::Tensor x = torch::cat({obs, action}, -1);  // (B, obs_dim + act_dim)
  return TwinQValues{q1_->forward(x).squeeze(-1), q2_->forward(x).squeeze(-1)};
}

void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau, bool parallel) {
  torch::NoGradGuard no_grad;
  const auto tp = target.parameters(), sp = source.parameters();
  if (tp.size() != sp.size()) throw std::logic_error("SoftUpdate: modules have different parameter counts");
  ForEachParameter(parallel, tp, [&](size_t i) { tp[i].mul_(1.0 - tau).add_(sp[i], tau); });
}

void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  const auto tp = target.parameters(), sp = source.parameters();
  if (tp.size() != sp.size()) throw std::logic_error("HardUpdate: modules have different parameter counts");
  for (size_t i = 0; i < tp.size(); ++i) tp[i].copy_(sp[i]);
}

torch::Tensor FlatParameters(const std::vector<torch::Tensor>& params) {
  std::vector<torch::Tensor> flat;
  for (const auto& p : params) flat.push_back(p.detach().reshape(-1));
  return torch::cat(flat);
}

void SetFlatParameters(const std::vector<torch::Tensor>& params, const torch::Tensor& flat) {
  torch::NoGradGuard no_grad;
  int64_t offset = 0;
  for (const auto& p : params) {
    const int64_t n = p.numel();
    p.copy_(flat.slice(0, offset, offset + n).view_as(p));
    offset += n;
  }
  if (offset != flat.numel()) throw std::logic_error("SetFlatParameters: size mismatch");
}

torch::Tensor FlatGrad(const std::vector<torch::Tensor>& grads) {
  std::vector<torch::Tensor> flat;
  for (const auto& g : grads) flat.push_back(g.reshape(-1));
  return torch::cat(flat);
}

}  // namespace vild::nn
