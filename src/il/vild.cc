#include "vild/il/vild.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "../rl/internal.h"
#include "vild/nn/optim.h"

namespace vild::il {

namespace {

using rl::internal::Require;

constexpr double kCFloor = 1e-8;  // C(k) = exp(log c) + 1e-8 in every loss (not in IS or the reported c)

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

void VildConfig::Validate() const {
  const char* p = "vild";
  Require(p, loss == "linear" || loss == "log-sigmoid", "loss", loss, "linear or log-sigmoid");
  Require(p, !negative_reward || loss == "log-sigmoid", "negative_reward", negative_reward,
          "false unless loss is log-sigmoid");
  Require(p, reward_bound > 0, "reward_bound", reward_bound, "> 0");
  Require(p, gp_lambda >= 0, "gp_lambda", gp_lambda, ">= 0");
  Require(p, !hidden.empty(), "hidden", hidden.size(), "a non-empty list");
  Require(p, activation == "auto" || activation == "tanh" || activation == "relu", "activation", activation,
          "tanh, relu or auto (the RL policy's)");
  Require(p, reward_lr > 0, "reward_lr", reward_lr, "> 0");
  Require(p, noise_lr > 0, "noise_lr", noise_lr, "> 0");
  Require(p, posterior_lr > 0, "posterior_lr", posterior_lr, "> 0");
  Require(p, batch_size >= 2, "batch_size", batch_size, ">= 2");
  Require(p, reward_updates >= 1, "reward_updates", reward_updates, ">= 1");
  Require(p, q_steps >= 1, "q_steps", q_steps, ">= 1");
  Require(p, q_steps_late >= 1, "q_steps_late", q_steps_late, ">= 1");
  Require(p, q_late_fraction >= 0 && q_late_fraction <= 1, "q_late_fraction", q_late_fraction, "in [0, 1]");
  Require(p, bc_steps >= 0, "bc_steps", bc_steps, ">= 0");
  Require(p, noise_model == "gaussian" || noise_model == "laplace", "noise_model", noise_model, "gaussian or laplace");
  Require(p, std::isfinite(log_c_init), "log_c_init", log_c_init, "finite");
  Require(p, execution_noise >= 0, "execution_noise", execution_noise, ">= 0");
  Require(p,
          importance_sampling == "none" || importance_sampling == "untruncated" ||
              importance_sampling == "truncated" || importance_sampling == "unit",
          "importance_sampling", importance_sampling, "none, untruncated, truncated or unit");
  Require(p, is_proposal == "geomean" || is_proposal == "inverse-l1", "is_proposal", is_proposal,
          "geomean or inverse-l1");
  Require(p, is_draw == "reference" || is_draw == "without-replacement", "is_draw", is_draw,
          "reference or without-replacement");
  Require(p, psi_coef > 0, "psi_coef", psi_coef, "> 0");
  Require(p, psi_l2 >= 0, "psi_l2", psi_l2, ">= 0");
  Require(p, posterior_std == "auto" || posterior_std == "parameter" || posterior_std == "heads", "posterior_std",
          posterior_std, "auto, parameter or heads");
  Require(p, update_threads == 1 || update_threads == 2, "update_threads", update_threads, "1 or 2");
  Require(p, demo_pairing == "aligned" || demo_pairing == "next-state", "demo_pairing", demo_pairing,
          "aligned or next-state");
}

DemoTensors ToTensors(const data::Dataset& dataset) {
  dataset.Validate(dataset.meta.source.empty() ? "demonstrations" : dataset.meta.source);
  const int64_t n = dataset.size();
  DemoTensors t;
  t.obs = torch::from_blob(const_cast<float*>(dataset.observations.data()), {n, dataset.meta.obs_dim},
                           torch::kFloat32)
              .clone();  // (N, ds)
  t.actions = torch::from_blob(const_cast<float*>(dataset.actions.data()), {n, dataset.meta.act_dim},
                               torch::kFloat32)
                  .clone();  // (N, da)
  t.k = torch::from_blob(const_cast<int32_t*>(dataset.demonstrator.data()), {n}, torch::kInt32)
            .to(torch::kInt64);  // (N)
  t.ranges = dataset.DemonstratorRanges();
  return t;
}

// --- r_phi ---

RewardNetImpl::RewardNetImpl(int64_t obs_dim, int64_t act_dim, const std::vector<int64_t>& hidden,
                             nn::Activation activation) {
  nn::MlpOptions o;
  o.in = obs_dim + act_dim;
  o.out = 1;
  o.hidden = hidden;
  o.activation = activation;
  net_ = register_module("net", nn::Mlp(o));
}

torch::Tensor RewardNetImpl::Logit(const torch::Tensor& obs, const torch::Tensor& action) {
  if (action.size(0) != obs.size(0)) return net_->ForwardConcat(obs, action).squeeze(1);  // (R B): R actions per state
  return net_->forward(torch::cat({obs, action}, 1)).squeeze(1);                         // (B)
}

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

namespace {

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

}  // namespace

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

// --- VILD ---

Vild::Vild(const data::Dataset& demos, const VildConfig& config, const std::string& rl_algo, int64_t total_env_steps,
           uint64_t seed)
    : config_(config), gen_(at::detail::createCPUGenerator(seed)), rng_(SeedFor(seed, 0x1D)) {
  config_.Validate();
  if (rl_algo != "trpo" && rl_algo != "ppo" && rl_algo != "sac") {
    throw std::invalid_argument("vild: unknown RL algorithm '" + rl_algo + "'; expected trpo, ppo or sac");
  }
  demos_ = ToTensors(demos);
  obs_dim_ = demos.meta.obs_dim;
  act_dim_ = demos.meta.act_dim;
  num_k_ = demos_.num_demonstrators();
  total_env_steps_ = total_env_steps;
  on_policy_ = rl_algo != "sac";
  sharding_ = nn::Sharding{on_policy_ ? 1 : nn::kShards, config_.update_threads > 1};
  laplace_ = config_.noise_model == "laplace";
  const nn::Activation act = nn::ParseActivation(
      config_.activation != "auto" ? config_.activation : (rl_algo == "trpo" ? "tanh" : "relu"));
  const bool heads = config_.posterior_std == "heads" || (config_.posterior_std == "auto" && !on_policy_);
  reward_net_ = RewardNet(obs_dim_, act_dim_, config_.hidden, act);
  q_psi_ = Posterior(obs_dim_, act_dim_, num_k_, config_.hidden, act, heads);
  noise_ = NoiseModel(num_k_, act_dim_, config_.log_c_init);
  nn::InitLinears(*reward_net_, gen_);  // one seed fixes every initialisation
  ResetPosterior(*q_psi_, gen_);
  reward_opt_ = std::make_unique<nn::FusedAdam>(reward_net_->parameters(),
                                                torch::optim::AdamOptions(config_.reward_lr), sharding_.parallel);
  posterior_opt_ = std::make_unique<nn::FusedAdam>(q_psi_->parameters(),
                                                   torch::optim::AdamOptions(config_.posterior_lr), sharding_.parallel);
  noise_opt_ = std::make_unique<nn::FusedAdam>(noise_->parameters(), torch::optim::AdamOptions(config_.noise_lr));
}

int Vild::QSteps(int64_t env_steps) const {
  if (!on_policy_) return config_.q_steps_late;  // SAC: one (q_psi, omega) step per call throughout
  const auto switch_at = static_cast<int64_t>(static_cast<double>(total_env_steps_) * config_.q_late_fraction);
  return env_steps > switch_at ? config_.q_steps_late : config_.q_steps;
}

double Vild::PretrainPosterior() {
  if (config_.bc_steps == 0) return 0.0;
  const int64_t n = demos_.size(), b = config_.batch_size;
  // Only the mean path learns; a fresh Adam, discarded afterwards (the reference's behavior_cloning).
  std::vector<torch::Tensor> params;
  for (auto& p : q_psi_->named_parameters()) {
    if (p.key() != "std_w" && p.key() != "std_b") params.push_back(p.value());
  }
  nn::FusedAdam opt(params, torch::optim::AdamOptions(config_.posterior_lr));
  const double per_epoch = static_cast<double>(n) / static_cast<double>(b);
  const auto epochs = static_cast<int64_t>(std::ceil(static_cast<double>(config_.bc_steps) / per_epoch));
  double last = 0.0;
  for (int64_t e = 0; e < epochs; ++e) {
    for (int64_t start = 0; start < n; start += b) {  // file order, last batch partial
      const int64_t end = std::min(n, start + b);
      const torch::Tensor obs = demos_.obs.slice(0, start, end);  // (b, ds)
      const torch::Tensor u = demos_.actions.slice(0, start, end);  // (b, da)
      const torch::Tensor k = demos_.k.slice(0, start, end);        // (b)
      const torch::Tensor loss = 0.5 * (q_psi_->forward(obs, u, k).mean - u).pow(2).mean();
      opt.zero_grad();
      loss.backward();
      opt.step();
      last = loss.item<double>();
    }
  }
  return last;
}

torch::Tensor Vild::UniformIndex() {
  const int64_t n = demos_.size();
  return torch::randperm(n, gen_, torch::kLong).slice(0, 0, std::min(n, config_.batch_size));  // (B)
}

torch::Tensor Vild::RewardFromLogit(const torch::Tensor& logit) const {
  if (config_.loss == "linear") return config_.reward_bound * torch::sigmoid(logit);  // (0, bound)
  // log-sigmoid with the -log D -> log(1 - D) substitution: the policy gets -log(1 - D) = softplus(d) > 0;
  // with negative rewards D' = P(agent) and r = log(1 - D') = -softplus(d) <= 0.
  return config_.negative_reward ? -torch::softplus(logit) : torch::softplus(logit);
}

torch::Tensor Vild::ErrorTerm(const torch::Tensor& u, const torch::Tensor& a, const torch::Tensor& c) const {
  // Gaussian: 1/2 ||u - a||^2_{C^-1}; Laplace (appendix A.4): ||(u - a) / c||_1.
  return laplace_ ? (u - a).abs() / c : 0.5 * (u - a).pow(2) / c;  // (B', da)
}

torch::Tensor Vild::PosteriorLoss(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                                  const torch::Tensor& eps, double entropy_coef, double* mean_std) {
  const torch::Tensor c_min = noise_->C(k).detach().min();  // ()
  torch::Tensor std_sum;
  const torch::Tensor loss = PosteriorLossPart(obs, u, k, eps, entropy_coef, c_min, obs.size(0), &std_sum);
  if (mean_std != nullptr) *mean_std = std_sum.item<double>() / static_cast<double>(obs.size(0) * act_dim_);
  return loss;
}

torch::Tensor Vild::PosteriorLossPart(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                                      const torch::Tensor& eps, double entropy_coef, const torch::Tensor& c_min,
                                      int64_t batch_rows, torch::Tensor* std_sum) {
  const PosteriorImpl::Dist dist = q_psi_->forward(obs, u, k);  // (b, da)
  if (std_sum != nullptr) *std_sum = dist.log_std.detach().exp().sum();
  // The antithetic pair (+eps, -eps) as one (2b) sample of the stacked distribution.
  const PosteriorImpl::Dist dist2{torch::cat({dist.mean, dist.mean}), torch::cat({dist.log_std, dist.log_std})};
  const auto sample = q_psi_->SampleWithNoise(dist2, torch::cat({eps, -eps}));
  const torch::Tensor& a = sample.action;        // (2b, da)
  const torch::Tensor& log_q = sample.log_prob;  // (2b)
  const torch::Tensor u2 = torch::cat({u, u}), k2 = torch::cat({k, k});
  const torch::Tensor r = RewardFromLogit(reward_net_->Logit(obs, a));  // (2b): both halves on obs; gradient into a
  const torch::Tensor c = noise_->C(k2).detach();                       // (2b, da)
  const double da = static_cast<double>(act_dim_);
  const double pair_rows = 2.0 * static_cast<double>(batch_rows);  // the batch's means run over its 2B pair rows
  const torch::Tensor objective = (r.sum() - entropy_coef * log_q.sum()) / pair_rows / da / config_.psi_coef;
  // x min(c): the error term keeps a roughly constant size as the c_k shrink.
  const torch::Tensor loss = (-objective + ErrorTerm(u2, a, c).sum() / (pair_rows * da)) * c_min;
  const torch::Tensor l2 =
      config_.psi_l2 * (dist.mean.pow(2).sum() + dist.log_std.pow(2).sum()) / (static_cast<double>(batch_rows) * da);
  return loss + l2;
}

DemoRows Vild::GatherDemos(const torch::Tensor& index) {
  const int64_t b = index.size(0);
  DemoRows rows{torch::empty({b, obs_dim_}, demos_.obs.options()), torch::empty({b, act_dim_}, demos_.actions.options()),
                demos_.k.index_select(0, index)};
  nn::RunShards(sharding_, [&](int s) {  // copies of random rows: the halves on the update threads
    torch::NoGradGuard no_grad;
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    const torch::Tensor part = index.slice(0, lo, hi);
    torch::Tensor obs = rows.obs.slice(0, lo, hi), u = rows.u.slice(0, lo, hi);  // views written in place
    torch::index_select_out(obs, demos_.obs, 0, part);
    torch::index_select_out(u, demos_.actions, 0, part);
  });
  return rows;
}

PosteriorStep Vild::UpdatePosterior(const torch::Tensor& index, double entropy_coef) {
  return UpdatePosterior(GatherDemos(index), entropy_coef);
}

PosteriorStep Vild::UpdatePosterior(const DemoRows& rows, double entropy_coef) {
  const torch::Tensor& obs = rows.obs;  // (B, ds)
  const torch::Tensor& u = rows.u;      // (B, da)
  const torch::Tensor& k = rows.k;      // (B)
  const int64_t b = obs.size(0);
  const torch::Tensor eps = at::randn({b, act_dim_}, gen_, torch::kFloat32);  // (B, da)
  const torch::Tensor c_min = noise_->C(k).detach().min();                 // () over the whole batch, like the means
  nn::FrozenParameters frozen(*reward_net_);  // r_phi is a constant here (the reference computes and discards its grads)
  std::array<torch::Tensor, 2> std_sum, loss_part;
  posterior_opt_->zero_grad();
  nn::ShardedBackward(sharding_, q_psi_->parameters(), [&](int s) {
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    const auto i = static_cast<size_t>(s);
    loss_part[i] = PosteriorLossPart(obs.slice(0, lo, hi), u.slice(0, lo, hi), k.slice(0, lo, hi),
                                     eps.slice(0, lo, hi), entropy_coef, c_min, b, &std_sum[i]);
    return loss_part[i];
  });
  posterior_opt_->step();
  PosteriorStep step;
  for (int s = 0; s < sharding_.shards; ++s) {
    step.loss += loss_part[static_cast<size_t>(s)].item<double>();
    step.mean_std += std_sum[static_cast<size_t>(s)].item<double>();
  }
  step.mean_std /= static_cast<double>(b * act_dim_);
  return step;
}

torch::Tensor Vild::NoiseLoss(const torch::Tensor& u, const torch::Tensor& a, const torch::Tensor& k) {
  const torch::Tensor c = noise_->C(k);  // (B, da)
  const double sigma = config_.execution_noise;
  if (laplace_) {
    // NLL of the Laplace model, minus the trace term sqrt(2/pi) Tr(C^-1 Sigma^1/2) (appendix A.4).
    return (u - a).abs().div(c).mean() - std::sqrt(2.0 / M_PI) * sigma * c.reciprocal().mean() + c.log().mean();
  }
  // Gaussian NLL (the regulariser L(omega) is the 1/2 log c term), minus 1/2 Tr(C^-1 Sigma) (§2.5 step 2).
  return 0.5 * (u - a).pow(2).div(c).mean() - 0.5 * sigma * sigma * c.reciprocal().mean() + 0.5 * c.log().mean();
}

double Vild::UpdateNoise(const torch::Tensor& index) { return UpdateNoise(GatherDemos(index)); }

double Vild::UpdateNoise(const DemoRows& rows) {
  const torch::Tensor& obs = rows.obs;  // (B, ds)
  const torch::Tensor& u = rows.u;      // (B, da)
  const torch::Tensor& k = rows.k;      // (B)
  const torch::Tensor eps = at::randn({obs.size(0), act_dim_}, gen_, torch::kFloat32);  // (B, da)
  const torch::Tensor a = SamplePosterior(obs, u, k, eps);  // (B, da): one fresh q_psi sample
  const torch::Tensor loss = NoiseLoss(u, a, k);
  noise_opt_->zero_grad();
  loss.backward();
  noise_opt_->step();
  return loss.item<double>();
}

std::vector<double> Vild::Proposal() const {
  torch::NoGradGuard no_grad;
  const torch::Tensor log_c = noise_->log_c.detach();  // (K, da)
  torch::Tensor score;                                 // (K), unnormalised p~(k)
  if (config_.is_proposal == "geomean") {
    score = torch::exp(-log_c.mean(1)).to(torch::kFloat64);  // 1 / geomean_d(c_k), from the raw parameter
  } else {
    score = (torch::exp(log_c) + kCFloor).reciprocal().sum(1).to(torch::kFloat64);  // ||C(k)^-1||_1 (the paper)
  }
  score = score / score.sum();
  return std::vector<double>(score.data_ptr<double>(), score.data_ptr<double>() + num_k_);
}

std::vector<double> Vild::RewardShares() const {
  // Expected weight per batch slot that k carries: P(slot from k) x its weight (vild_method.md §1.8 step 3).
  std::vector<double> share(static_cast<size_t>(num_k_));
  const std::string& mode = config_.importance_sampling;
  const double kk = static_cast<double>(num_k_);
  const std::vector<double> p = Proposal();
  for (int64_t k = 0; k < num_k_; ++k) {
    const double pk = p[static_cast<size_t>(k)];
    share[static_cast<size_t>(k)] =
        mode == "none"          ? static_cast<double>(demos_.ranges[static_cast<size_t>(k)].size()) / demos_.size()
        : mode == "truncated"   ? std::min(pk, 1.0 / kk)
        : mode == "untruncated" ? 1.0 / kk
                                : pk;  // unit weights
  }
  const double total = std::accumulate(share.begin(), share.end(), 0.0);
  for (double& x : share) x /= total;
  return share;
}

IsBatch Vild::ImportanceSample() {
  IsBatch out;
  out.proposal = Proposal();
  std::vector<double> cdf(out.proposal.size());
  std::partial_sum(out.proposal.begin(), out.proposal.end(), cdf.begin());
  const bool reference = config_.is_draw == "reference";
  std::vector<std::vector<int64_t>> pools(static_cast<size_t>(num_k_));  // this call's copies, filled on first use
  std::vector<bool> filled(static_cast<size_t>(num_k_), false);
  const int64_t b = config_.batch_size;
  std::vector<int64_t> index(static_cast<size_t>(b));
  std::vector<float> weight(static_cast<size_t>(b));
  const double kk = static_cast<double>(num_k_);
  for (int64_t slot = 0; slot < b; ++slot) {
    const double x = rng_.Uniform() * cdf.back();
    const auto k = static_cast<size_t>(
        std::min<int64_t>(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin(), num_k_ - 1));
    std::vector<int64_t>& pool = pools[k];
    if (!filled[k] || pool.empty()) {  // an exhausted pool starts over (only with >= B draws from one block)
      const data::IndexRange& r = demos_.ranges[k];
      pool.resize(static_cast<size_t>(r.size()));
      std::iota(pool.begin(), pool.end(), r.begin);
      filled[k] = true;
    }
    const auto i = static_cast<int64_t>(rng_.UniformInt(static_cast<uint64_t>(pool.size())));
    // The reference returns position + first remaining element, not the element at that position: in effect
    // a draw with replacement from a window that shrinks at its top end (vild_method.md §1.8 step 2, §4.7).
    index[static_cast<size_t>(slot)] = reference ? i + pool.front() : pool[static_cast<size_t>(i)];
    pool.erase(pool.begin() + i);
    const double w = 1.0 / (kk * out.proposal[k]);
    const std::string& mode = config_.importance_sampling;
    weight[static_cast<size_t>(slot)] =
        static_cast<float>(mode == "truncated" ? std::min(1.0, w) : mode == "untruncated" ? w : 1.0);
  }
  out.index = torch::tensor(index, torch::kLong);    // (B)
  out.weight = torch::tensor(weight, torch::kFloat32);  // (B)
  return out;
}

double Vild::UpdateReward(const torch::Tensor& demo_obs, const torch::Tensor& demo_actions, const torch::Tensor& weight,
                          const torch::Tensor& agent_obs, const torch::Tensor& agent_actions, VildMetrics* metrics) {
  // WGAN-GP inputs: per-row mixes of (s, a~) and agent (s, a); the larger batch is cut to the smaller by a
  // permutation. Drawn here, before the batch is cut into halves; each half then blends its own rows.
  const int64_t b = demo_obs.size(0), f = agent_obs.size(0), n = config_.gp_lambda > 0 ? std::min(b, f) : 0;
  torch::Tensor pick, alpha;  // (n) rows of the larger batch, (n, 1) blend weights; the smaller is taken in order
  if (config_.gp_lambda > 0) {
    pick = torch::randperm(std::max(b, f), gen_, torch::kLong).slice(0, 0, n);
    alpha = at::rand({n, 1}, gen_, torch::kFloat32);
  }
  // Rows [lo, hi) of the mix alpha (s, a~) + (1 - alpha) (s, a): (hi - lo, ds + da).
  auto mix_rows = [&](int64_t lo, int64_t hi) {
    torch::NoGradGuard no_grad;  // the inputs are detached, as the reference's
    auto rows = [&](const torch::Tensor& obs, const torch::Tensor& act, bool picked) {
      const torch::Tensor r = pick.slice(0, lo, hi);
      return picked ? torch::cat({obs.index_select(0, r), act.index_select(0, r)}, 1)
                    : torch::cat({obs.slice(0, lo, hi), act.slice(0, lo, hi)}, 1);
    };
    const torch::Tensor real = rows(demo_obs, demo_actions, b >= f), fake = rows(agent_obs, agent_actions, b < f);
    const torch::Tensor w = alpha.slice(0, lo, hi);
    return (w * real + (1 - w) * fake).detach();
  };
  const double bd = static_cast<double>(b), fd = static_cast<double>(f);
  const bool linear = config_.loss == "linear";
  const double demo_label = config_.negative_reward ? 0.0 : 1.0;  // log-sigmoid: swapped with negative rewards
  const bool weighted = config_.importance_sampling == "truncated" || config_.importance_sampling == "untruncated";
  std::array<torch::Tensor, 2> loss_part, gp_part, demo_r, agent_r;  // () each, this half's share
  reward_opt_->zero_grad();  // also drops what the q_psi step wrote into r_phi
  nn::ShardedBackward(sharding_, reward_net_->parameters(), [&](int s) {
    const auto i = static_cast<size_t>(s);
    const auto [dlo, dhi] = nn::ShardRows(b, s, sharding_.shards);
    const auto [alo, ahi] = nn::ShardRows(f, s, sharding_.shards);
    const torch::Tensor w = weight.slice(0, dlo, dhi);                                                     // (b_s)
    const torch::Tensor d_demo = reward_net_->Logit(demo_obs.slice(0, dlo, dhi), demo_actions.slice(0, dlo, dhi));
    const torch::Tensor d_agent = reward_net_->Logit(agent_obs.slice(0, alo, ahi), agent_actions.slice(0, alo, ahi));
    torch::Tensor loss;  // ()
    if (linear) {
      // max_phi E_demo[w r] - E_agent[r] (the IS gradient of H, §1.8)
      const torch::Tensor r_demo = config_.reward_bound * torch::sigmoid(d_demo);
      const torch::Tensor r_agent = config_.reward_bound * torch::sigmoid(d_agent);
      loss = -((w * r_demo).sum() / bd - r_agent.sum() / fd);
    } else {
      // Eq. (36): demo label 1, agent label 0; weights only for IS modes 1 and 2. Means over each batch.
      namespace F = torch::nn::functional;
      auto bce = F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kSum);
      auto bce_demo = bce;
      if (weighted) bce_demo = bce_demo.weight(w);
      loss = F::binary_cross_entropy_with_logits(d_demo, torch::full_like(d_demo, demo_label), bce_demo) / bd +
             F::binary_cross_entropy_with_logits(d_agent, torch::full_like(d_agent, 1 - demo_label), bce) / fd;
    }
    torch::Tensor gp = torch::zeros({});
    if (n > 0) {
      const auto [glo, ghi] = nn::ShardRows(n, s, sharding_.shards);
      // Gradient of D's full output at the mixes, by the chain rule as ordinary ops (one backward pass for gp).
      const auto [d, grad_d] = reward_net_->LogitAndInputGrad(mix_rows(glo, ghi));  // (n_s), (n_s, ds + da)
      torch::Tensor grad = grad_d;
      if (linear) {  // D = bound * sigmoid(d)
        const torch::Tensor sig = torch::sigmoid(d);
        grad = (config_.reward_bound * sig * (1 - sig)).unsqueeze(1) * grad_d;
      }
      gp = config_.gp_lambda * (grad.norm(2, 1) - config_.gp_center).pow(2).sum() / static_cast<double>(n);
    }
    gp_part[i] = gp.detach();
    {
      torch::NoGradGuard no_grad;
      demo_r[i] = (w * RewardFromLogit(d_demo)).sum() / bd;
      agent_r[i] = RewardFromLogit(d_agent).sum() / fd;
    }
    loss_part[i] = loss.detach();
    return loss + gp;
  });
  reward_opt_->step();
  double loss = 0.0, gp = 0.0, demo_reward = 0.0, agent_reward = 0.0;
  for (int s = 0; s < sharding_.shards; ++s) {
    const auto i = static_cast<size_t>(s);
    loss += loss_part[i].item<double>();
    gp += gp_part[i].item<double>();
    demo_reward += demo_r[i].item<double>();
    agent_reward += agent_r[i].item<double>();
  }
  if (metrics != nullptr) {
    metrics->reward_loss = loss;
    metrics->gradient_penalty = gp;
    metrics->demo_reward = demo_reward;
    metrics->agent_reward = agent_reward;
    metrics->is_weight_mean = weight.mean().item<double>();
  }
  return loss;
}

VildMetrics Vild::DiscriminatorCall(const torch::Tensor& agent_obs, const torch::Tensor& agent_actions,
                                    int64_t env_steps, double entropy_coef) {
  torch::AutoGradMode enable_grad(true);  // the agents call the reward hook under NoGradGuard
  VildMetrics m;
  m.q_steps = QSteps(env_steps);
  torch::Tensor first_index;
  for (int i = 0; i < m.q_steps; ++i) {  // q_psi, then omega, each repetition on its own uniform batch
    const torch::Tensor index = UniformIndex();
    if (i == 0) first_index = index;
    const DemoRows rows = GatherDemos(index);  // one gather for both steps
    const PosteriorStep q = UpdatePosterior(rows, entropy_coef);
    m.posterior_loss = q.loss;
    m.posterior_std = q.mean_std;
    m.noise_loss = UpdateNoise(rows);
  }
  torch::Tensor index, weight;
  if (config_.importance_sampling == "none") {
    index = first_index;  // VILD w/o IS reuses the call's first uniform batch
    weight = torch::ones({index.size(0)});
  } else {
    IsBatch is = ImportanceSample();  // after the (q_psi, omega) steps: uses the fresh c
    index = is.index;
    weight = is.weight;
  }
  const DemoRows rows = GatherDemos(index);
  const torch::Tensor eps = at::randn({index.size(0), act_dim_}, gen_, torch::kFloat32);  // (B, da)
  const torch::Tensor a_tilde = SamplePosterior(rows.obs, rows.u, rows.k, eps);  // (B, da): one q_psi sample per demo
  UpdateReward(rows.obs, a_tilde, weight, agent_obs, agent_actions, &m);
  m.calls = ++calls_;
  return m;
}

torch::Tensor Vild::Reward(const torch::Tensor& obs, const torch::Tensor& actions) {
  const int64_t b = obs.size(0);
  torch::Tensor r = torch::empty({b});  // (B)
  nn::RunShards(sharding_, [&](int s) {  // rows are independent: the halves on the update threads
    torch::NoGradGuard no_grad;
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    r.slice(0, lo, hi).copy_(RewardFromLogit(reward_net_->Logit(obs.slice(0, lo, hi), actions.slice(0, lo, hi))));
  });
  return r;
}

torch::Tensor Vild::SamplePosterior(const torch::Tensor& obs, const torch::Tensor& u, const torch::Tensor& k,
                                    const torch::Tensor& eps) {
  const int64_t b = obs.size(0);
  torch::Tensor a = torch::empty({b, act_dim_});  // (B, da)
  nn::RunShards(sharding_, [&](int s) {
    torch::NoGradGuard no_grad;
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    const PosteriorImpl::Dist dist = q_psi_->forward(obs.slice(0, lo, hi), u.slice(0, lo, hi), k.slice(0, lo, hi));
    a.slice(0, lo, hi).copy_(q_psi_->SampleWithNoise(dist, eps.slice(0, lo, hi)).action);
  });
  return a;
}

std::vector<DemonstratorQuality> Vild::Quality() const {
  torch::NoGradGuard no_grad;
  const torch::Tensor c = torch::exp(noise_->log_c.detach()).to(torch::kFloat64).contiguous();  // (K, da)
  std::vector<DemonstratorQuality> q(static_cast<size_t>(num_k_));
  for (int64_t k = 0; k < num_k_; ++k) {
    auto& d = q[static_cast<size_t>(k)];
    d.k = k;
    d.c.assign(c[k].data_ptr<double>(), c[k].data_ptr<double>() + act_dim_);
    d.c_mean = std::accumulate(d.c.begin(), d.c.end(), 0.0) / static_cast<double>(act_dim_);
  }
  std::vector<size_t> order(q.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return q[a].c_mean < q[b].c_mean; });
  for (size_t r = 0; r < order.size(); ++r) q[order[r]].rank = static_cast<int>(r + 1);
  const std::vector<double> share = RewardShares();
  for (size_t k = 0; k < q.size(); ++k) q[k].reward_share = share[k];
  return q;
}

void Vild::Save(torch::serialize::OutputArchive& archive) const {
  rl::internal::WriteSub(archive, "reward_net", *reward_net_);
  rl::internal::WriteSub(archive, "q_psi", *q_psi_);
  rl::internal::WriteSub(archive, "noise_model", *noise_);
  rl::internal::WriteSub(archive, "reward_optimizer", *reward_opt_);
  rl::internal::WriteSub(archive, "posterior_optimizer", *posterior_opt_);
  rl::internal::WriteSub(archive, "noise_optimizer", *noise_opt_);
  archive.write("generator_state", gen_.get_state());
  rl::internal::WriteRng(archive, "is_rng_state", rng_);
  archive.write("calls", torch::tensor(calls_, torch::kInt64));
}

void Vild::Load(torch::serialize::InputArchive& archive) {
  rl::internal::ReadSub(archive, "reward_net", *reward_net_);
  rl::internal::ReadSub(archive, "q_psi", *q_psi_);
  rl::internal::ReadSub(archive, "noise_model", *noise_);
  rl::internal::ReadSub(archive, "reward_optimizer", *reward_opt_);
  rl::internal::ReadSub(archive, "posterior_optimizer", *posterior_opt_);
  rl::internal::ReadSub(archive, "noise_optimizer", *noise_opt_);
  torch::Tensor gen_state, calls;
  archive.read("generator_state", gen_state);
  gen_.set_state(gen_state);
  rl::internal::ReadRng(archive, "is_rng_state", rng_);
  archive.read("calls", calls);
  calls_ = calls.item<int64_t>();
}

}  // namespace vild::il
