#include "vild/il/posterior.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "vild/nn/optim.h"
#include "vild/nn/policies.h"

namespace vild::il {

namespace {

// Head weights drawn like a PyTorch Linear(H, da) per demonstrator, then x0.1 with zero bias (output layers).
torch::Tensor HeadWeights(int64_t k, int64_t da, int64_t h, at::Generator& gen) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(h));
  return torch::empty({k, da, h}).uniform_(-bound, bound, gen).mul_(0.1);  // (K, da, H)
}

// Row-wise head: out[b] = W[k_b] h_b + bias[k_b]. With few heads one GEMM for all of them and a gather is
// several times faster than B tiny matrix-vector products; with many (K = N demonstrators) the gather of the
// rows' own weights is cheaper.
torch::Tensor ApplyHeads(const torch::Tensor& w, const torch::Tensor& b, const torch::Tensor& h,
                         const torch::Tensor& k) {
  const int64_t heads = w.size(0), da = w.size(1);
  if (heads * da <= 1024) {
    const torch::Tensor all = torch::mm(h, w.view({heads * da, -1}).t()).view({-1, heads, da});  // (B, K, da)
    const torch::Tensor index = k.view({-1, 1, 1}).expand({k.size(0), 1, da});                     // (B, 1, da)
    return all.gather(1, index).squeeze(1) + b.index_select(0, k);                                // (B, da)
  }
  const torch::Tensor wk = w.index_select(0, k);                            // (B, da, H)
  return torch::bmm(wk, h.unsqueeze(2)).squeeze(2) + b.index_select(0, k);  // (B, da)
}


}  // namespace

// --- q_psi ---

PosteriorImpl::PosteriorImpl(int64_t obs_dim, int64_t act_dim, int64_t num_demonstrators,
                             const std::vector<int64_t>& hidden, nn::Activation activation, bool state_dependent_std)
    : state_dependent_std_(state_dependent_std) {
  nn::MlpOptions o;
  o.in = obs_dim + act_dim;
  o.out = 0;
  o.hidden = hidden;
  o.activation = activation;
  trunk_ = register_module("trunk", nn::Mlp(o));
  const int64_t h = hidden.back();
  mean_w_ = register_parameter("mean_w", torch::zeros({num_demonstrators, act_dim, h}));
  mean_b_ = register_parameter("mean_b", torch::zeros({num_demonstrators, act_dim}));
  if (state_dependent_std) std_w_ = register_parameter("std_w", torch::zeros({num_demonstrators, act_dim, h}));
  std_b_ = register_parameter("std_b", torch::zeros({num_demonstrators, act_dim}));  // log-std init 0
}

void ResetPosterior(PosteriorImpl& q, at::Generator& gen) {
  nn::InitLinears(q, gen);
  torch::NoGradGuard no_grad;
  for (auto& p : q.named_parameters(/*recurse=*/false)) {
    if (p.key() == "mean_w" || p.key() == "std_w") {
      const auto& s = p.value().sizes();
      p.value().copy_(HeadWeights(s[0], s[1], s[2], gen));
    }
  }
}

PosteriorImpl::Dist PosteriorImpl::forward(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k) {
  const torch::Tensor h = trunk_->Features(torch::cat({obs, u}, 1));  // (B, H)
  Dist d;
  d.mean = torch::tanh(ApplyHeads(mean_w_, mean_b_, h, k));  // (B, da)
  d.log_std = state_dependent_std_
                  ? torch::clamp(ApplyHeads(std_w_, std_b_, h, k), nn::kLogStdMin, nn::kLogStdMax)  // (B, da)
                  : std_b_.index_select(0, k);  // (B, da), not clamped (the reference's parameter)
  return d;
}

PosteriorImpl::Sample PosteriorImpl::SampleWithNoise(const Dist& dist, const torch::Tensor& eps) const {
  const torch::Tensor raw = dist.mean + torch::exp(dist.log_std) * eps;  // (B, da)
  Sample s;
  s.action = torch::tanh(raw);  // (B, da)
  // log N(raw; mean, std): raw - mean = std * eps, so the quadratic term is -eps^2 / 2 (no parameter in it).
  const double da = static_cast<double>(eps.size(1));
  const torch::Tensor gauss = (-0.5 * eps.pow(2) - dist.log_std).sum(1) - 0.5 * std::log(2 * M_PI) * da;  // (B)
  s.log_prob = gauss - torch::log(1 - s.action.pow(2) + 1e-8).sum(1);                                     // (B)
  return s;
}

// --- p_omega ---

NoiseModelImpl::NoiseModelImpl(int64_t num_demonstrators, int64_t act_dim, double log_c_init) {
  log_c = register_parameter("log_c", torch::full({num_demonstrators, act_dim}, log_c_init));
}

torch::Tensor NoiseModelImpl::C(const torch::Tensor& k) const {
  return torch::exp(log_c.index_select(0, k)) + kCFloor;  // (B, da)
}

std::vector<DemonstratorQuality> QualityOf(const NoiseModelImpl& noise, const std::vector<double>& shares) {
  torch::NoGradGuard no_grad;
  const torch::Tensor c = torch::exp(noise.log_c.detach()).to(torch::kFloat64).contiguous();  // (K, da)
  const int64_t num_k = c.size(0), act_dim = c.size(1);
  std::vector<DemonstratorQuality> q(static_cast<size_t>(num_k));
  for (int64_t k = 0; k < num_k; ++k) {
    auto& d = q[static_cast<size_t>(k)];
    d.k = k;
    d.c.assign(c[k].data_ptr<double>(), c[k].data_ptr<double>() + act_dim);
    d.c_mean = std::accumulate(d.c.begin(), d.c.end(), 0.0) / static_cast<double>(act_dim);
  }
  std::vector<size_t> order(q.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return q[a].c_mean < q[b].c_mean; });
  for (size_t r = 0; r < order.size(); ++r) q[order[r]].rank = static_cast<int>(r + 1);
  for (size_t k = 0; k < q.size() && k < shares.size(); ++k) q[k].reward_share = shares[k];
  return q;
}

double PretrainPosteriorMean(PosteriorImpl& q, const torch::Tensor& obs, const torch::Tensor& u,
                             const torch::Tensor& k, int64_t steps, int64_t batch_size, double lr) {
  if (steps == 0) return 0.0;
  const int64_t n = obs.size(0), b = batch_size;
  std::vector<torch::Tensor> params;  // only the mean path learns
  for (auto& p : q.named_parameters()) {
    if (p.key() != "std_w" && p.key() != "std_b") params.push_back(p.value());
  }
  nn::FusedAdam opt(params, torch::optim::AdamOptions(lr));
  const double per_epoch = static_cast<double>(n) / static_cast<double>(b);
  const auto epochs = static_cast<int64_t>(std::ceil(static_cast<double>(steps) / per_epoch));
  double last = 0.0;
  for (int64_t e = 0; e < epochs; ++e) {
    for (int64_t start = 0; start < n; start += b) {  // file order, last batch partial
      const int64_t end = std::min(n, start + b);
      const torch::Tensor o = obs.slice(0, start, end);  // (b, ds)
      const torch::Tensor a = u.slice(0, start, end);    // (b, da)
      const torch::Tensor kk = k.slice(0, start, end);   // (b)
      const torch::Tensor loss = 0.5 * (q.forward(o, a, kk).mean - a).pow(2).mean();
      opt.zero_grad();
      loss.backward();
      opt.step();
      last = loss.item<double>();
    }
  }
  return last;
}

}  // namespace vild::il
