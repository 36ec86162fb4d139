#include "vild/il/vild.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "../rl/internal.h"
#include "vild/nn/optim.h"

namespace vild::il {

using rl::internal::Require;

void VildConfig::Validate() const {
  disc.Validate();
  const char* p = "vild";
  Require(p, noise_lr > 0, "noise_lr", noise_lr, "> 0");
  Require(p, posterior_lr > 0, "posterior_lr", posterior_lr, "> 0");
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
  Require(p, demo_pairing == "aligned" || demo_pairing == "next-state", "demo_pairing", demo_pairing,
          "aligned or next-state");
}

namespace {

IsWeights ParseIsWeights(const std::string& mode) {
  return mode == "untruncated" ? IsWeights::kUntruncated : mode == "unit" ? IsWeights::kUnit : IsWeights::kTruncated;
}

nn::Sharding ShardingFor(const std::string& rl_algo, const VildConfig& c) {
  return nn::Sharding{rl_algo != "sac" ? 1 : nn::kShards, c.disc.update_threads > 1};
}

}  // namespace

// --- VILD ---

Vild::Vild(const data::Dataset& demos, const VildConfig& config, const std::string& rl_algo, int64_t total_env_steps,
           uint64_t seed)
    : config_((config.Validate(), config)),
      obs_dim_(demos.meta.obs_dim),
      act_dim_(demos.meta.act_dim),
      total_env_steps_(total_env_steps),
      on_policy_(rl_algo != "sac"),
      laplace_(config.noise_model == "laplace"),
      sharding_(ShardingFor(rl_algo, config)),
      gen_(at::detail::createCPUGenerator(seed)),
      sampler_(ToTensors(demos), config.disc.batch_size, sharding_, gen_, SeedFor(seed, 0x1D)),
      is_weights_(ParseIsWeights(config.importance_sampling)) {
  if (rl_algo != "trpo" && rl_algo != "ppo" && rl_algo != "sac") {
    throw std::invalid_argument("vild: unknown RL algorithm '" + rl_algo + "'; expected trpo, ppo or sac");
  }
  num_k_ = sampler_.demos().num_demonstrators();
  const nn::Activation act = nn::ParseActivation(
      config_.disc.activation != "auto" ? config_.disc.activation : (rl_algo == "trpo" ? "tanh" : "relu"));
  const bool heads = config_.posterior_std == "heads" || (config_.posterior_std == "auto" && !on_policy_);
  reward_net_ = RewardNet(obs_dim_, act_dim_, config_.disc.hidden, act);
  q_psi_ = Posterior(obs_dim_, act_dim_, num_k_, config_.disc.hidden, act, heads);
  noise_ = NoiseModel(num_k_, act_dim_, config_.log_c_init);
  nn::InitLinears(*reward_net_, gen_);  // one seed fixes every initialisation
  ResetPosterior(*q_psi_, gen_);
  disc_ = std::make_unique<DiscriminatorTrainer>(*reward_net_, DiscriminatorRule::FromConfig(config_.disc), config_.disc,
                                                 sharding_, gen_);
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
  const DemoTensors& d = sampler_.demos();
  return PretrainPosteriorMean(*q_psi_, d.obs, d.actions, d.k, config_.bc_steps, config_.disc.batch_size,
                               config_.posterior_lr);
}

torch::Tensor Vild::RewardFromLogit(const torch::Tensor& logit) const { return disc_->rule().Reward(logit); }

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
        mode == "none"          ? static_cast<double>(demos().ranges[static_cast<size_t>(k)].size()) / demos().size()
        : mode == "truncated"   ? std::min(pk, 1.0 / kk)
        : mode == "untruncated" ? 1.0 / kk
                                : pk;  // unit weights
  }
  const double total = std::accumulate(share.begin(), share.end(), 0.0);
  for (double& x : share) x /= total;
  return share;
}

IsBatch Vild::ImportanceSample() {
  return sampler_.ImportanceSample(Proposal(), is_weights_, config_.is_draw == "reference");
}

double Vild::UpdateReward(const torch::Tensor& demo_obs, const torch::Tensor& demo_actions, const torch::Tensor& weight,
                          const torch::Tensor& agent_obs, const torch::Tensor& agent_actions, VildMetrics* metrics) {
  DiscriminatorBatch batch;
  batch.real_obs = demo_obs;
  batch.real_actions = demo_actions;
  batch.real_weight = weight;
  batch.fake_obs = agent_obs;
  batch.fake_actions = agent_actions;
  // Eq. (36): IS weights inside the logistic loss only for IS modes 1 and 2.
  batch.weighted = config_.importance_sampling == "truncated" || config_.importance_sampling == "untruncated";
  const DiscriminatorStep step = disc_->Step(batch);
  if (metrics != nullptr) {
    metrics->reward_loss = step.loss;
    metrics->gradient_penalty = step.gradient_penalty;
    metrics->demo_reward = step.real_reward;
    metrics->agent_reward = step.fake_reward;
    metrics->is_weight_mean = weight.mean().item<double>();
  }
  return step.loss;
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

torch::Tensor Vild::Reward(const torch::Tensor& obs, const torch::Tensor& actions) { return disc_->Reward(obs, actions); }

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

std::vector<DemonstratorQuality> Vild::Quality() const { return QualityOf(*noise_, RewardShares()); }

void Vild::Save(torch::serialize::OutputArchive& archive) const {
  rl::internal::WriteSub(archive, "reward_net", *reward_net_);
  rl::internal::WriteSub(archive, "q_psi", *q_psi_);
  rl::internal::WriteSub(archive, "noise_model", *noise_);
  rl::internal::WriteSub(archive, "reward_optimizer", disc_->optimizer());
  rl::internal::WriteSub(archive, "posterior_optimizer", *posterior_opt_);
  rl::internal::WriteSub(archive, "noise_optimizer", *noise_opt_);
  archive.write("generator_state", gen_.get_state());
  rl::internal::WriteRng(archive, "is_rng_state", sampler_.is_rng());
  archive.write("calls", torch::tensor(calls_, torch::kInt64));
}

void Vild::Load(torch::serialize::InputArchive& archive) {
  rl::internal::ReadSub(archive, "reward_net", *reward_net_);
  rl::internal::ReadSub(archive, "q_psi", *q_psi_);
  rl::internal::ReadSub(archive, "noise_model", *noise_);
  rl::internal::ReadSub(archive, "reward_optimizer", disc_->optimizer());
  rl::internal::ReadSub(archive, "posterior_optimizer", *posterior_opt_);
  rl::internal::ReadSub(archive, "noise_optimizer", *noise_opt_);
  torch::Tensor gen_state, calls;
  archive.read("generator_state", gen_state);
  gen_.set_state(gen_state);
  rl::internal::ReadRng(archive, "is_rng_state", sampler_.is_rng());
  archive.read("calls", calls);
  calls_ = calls.item<int64_t>();
}

}  // namespace vild::il
