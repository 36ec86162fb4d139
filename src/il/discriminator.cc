#include "vild/il/discriminator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "../rl/internal.h"
#include "vild/nn/optim.h"

namespace vild::il {

using rl::internal::Require;

void DiscriminatorConfig::Validate() const {
  const char* p = "disc";
  Require(p, loss == "linear" || loss == "log-sigmoid", "loss", loss, "linear or log-sigmoid");
  Require(p, !negative_reward || loss == "log-sigmoid", "negative_reward", negative_reward,
          "false unless loss is log-sigmoid");
  Require(p, reward_bound > 0 && std::isfinite(reward_bound), "reward_bound", reward_bound, "finite and > 0");
  Require(p, gp_lambda >= 0 && std::isfinite(gp_lambda), "gp_lambda", gp_lambda, "finite and >= 0");
  Require(p, std::isfinite(gp_center), "gp_center", gp_center, "finite");
  Require(p, !hidden.empty(), "hidden", hidden.size(), "a non-empty list");
  Require(p, activation == "auto" || activation == "tanh" || activation == "relu", "activation", activation,
          "tanh, relu or auto (the RL policy's)");
  Require(p, lr > 0 && std::isfinite(lr), "lr", lr, "finite and > 0");
  Require(p, batch_size >= 2, "batch_size", batch_size, ">= 2");
  Require(p, updates >= 1, "updates", updates, ">= 1");
  Require(p, update_threads == 1 || update_threads == 2, "update_threads", update_threads, "1 or 2");
}

DiscriminatorRule DiscriminatorRule::FromConfig(const DiscriminatorConfig& c) {
  DiscriminatorRule r;
  r.loss = c.loss == "linear" ? DiscLoss::kLinear : DiscLoss::kLogistic;
  r.bounded = r.loss == DiscLoss::kLinear;
  r.bound = c.reward_bound;
  r.negative_reward = c.negative_reward;
  return r;
}

torch::Tensor DiscriminatorRule::Output(const torch::Tensor& logit) const {
  return bounded ? bound * torch::sigmoid(logit) : logit;
}

torch::Tensor DiscriminatorRule::Reward(const torch::Tensor& logit) const {
  if (bounded) return bound * torch::sigmoid(logit);  // (0, bound)
  // The -log D -> log(1 - D) substitution: the policy gets -log(1 - D) = softplus(d) > 0; with negative rewards
  // D' = P(agent) and r = log(1 - D') = -softplus(d) <= 0.
  return negative_reward ? -torch::softplus(logit) : torch::softplus(logit);
}

std::pair<torch::Tensor, torch::Tensor> DiscriminatorNet::LogitAndInputGrad(const torch::Tensor& x, int64_t obs_dim,
                                                                            const torch::Tensor& eps) {
  torch::AutoGradMode grad_on(true);
  const torch::Tensor xi = x.detach().requires_grad_(true);  // (n, ds + da)
  const torch::Tensor d = Train(xi.slice(1, 0, obs_dim), xi.slice(1, obs_dim), eps).logit;  // (n)
  const torch::Tensor g = torch::autograd::grad({d.sum()}, {xi}, {}, /*retain_graph=*/true, /*create_graph=*/true)[0];
  return {d, g};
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

DiscriminatorNet::Out RewardNetImpl::Train(const torch::Tensor& obs, const torch::Tensor& action, const torch::Tensor&) {
  return {Logit(obs, action), torch::Tensor()};
}

torch::Tensor RewardNetImpl::RewardLogit(const torch::Tensor& obs, const torch::Tensor& action) {
  return Logit(obs, action);
}

std::pair<torch::Tensor, torch::Tensor> RewardNetImpl::LogitAndInputGrad(const torch::Tensor& x, int64_t,
                                                                         const torch::Tensor&) {
  auto r = net_->ForwardWithInputGrad(x);
  return {r.out, r.grad};
}

// --- the trainer ---

DiscriminatorTrainer::DiscriminatorTrainer(DiscriminatorNet& net, DiscriminatorRule rule,
                                           const DiscriminatorConfig& config, nn::Sharding sharding, at::Generator gen)
    : net_(net),
      rule_(rule),
      gp_lambda_(config.gp_lambda),
      gp_center_(config.gp_center),
      sharding_(sharding),
      gen_(std::move(gen)),
      opt_(std::make_unique<nn::FusedAdam>(net.parameters(), torch::optim::AdamOptions(config.lr), sharding.parallel)) {}

DiscriminatorStep DiscriminatorTrainer::Step(const DiscriminatorBatch& batch, double beta) {
  const torch::Tensor& demo_obs = batch.real_obs;
  const torch::Tensor& demo_actions = batch.real_actions;
  const torch::Tensor& agent_obs = batch.fake_obs;
  const torch::Tensor& agent_actions = batch.fake_actions;
  const torch::Tensor& weight = batch.real_weight;
  // WGAN-GP inputs: per-row mixes of real and fake (s, a); the larger batch is cut to the smaller by a
  // permutation. Drawn here, before the batch is cut into halves; each half then blends its own rows.
  const int64_t b = demo_obs.size(0), f = agent_obs.size(0), n = gp_lambda_ > 0 ? std::min(b, f) : 0;
  torch::Tensor pick, alpha;  // (n) rows of the larger batch, (n, 1) blend weights; the smaller is taken in order
  if (gp_lambda_ > 0) {
    pick = torch::randperm(std::max(b, f), gen_, torch::kLong).slice(0, 0, n);
    alpha = at::rand({n, 1}, gen_, torch::kFloat32);
  }
  // The net's own noise (VAIL's z), all drawn before the cut: real, fake, then the penalty's rows.
  const int64_t z = net_.noise_dim();
  torch::Tensor eps_real, eps_fake, eps_gp;  // (b, z), (f, z), (n, z) or undefined
  if (z > 0) {
    eps_real = at::randn({b, z}, gen_, torch::kFloat32);
    eps_fake = at::randn({f, z}, gen_, torch::kFloat32);
    if (n > 0) eps_gp = at::randn({n, z}, gen_, torch::kFloat32);
  }
  auto rows_of = [](const torch::Tensor& t, int64_t lo, int64_t hi) { return t.defined() ? t.slice(0, lo, hi) : t; };
  // Rows [lo, hi) of the mix alpha x_real + (1 - alpha) x_fake: (hi - lo, ds + da).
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
  const bool linear = rule_.loss == DiscLoss::kLinear;
  const double demo_label = rule_.negative_reward ? 0.0 : 1.0;  // logistic: swapped with negative rewards
  const int64_t obs_dim = demo_obs.size(1);
  std::array<torch::Tensor, 2> loss_part, gp_part, demo_r, agent_r, kl_r, kl_f;  // () each, this half's share
  opt_->zero_grad();  // also drops what other steps wrote into the net (VILD's q_psi step)
  nn::ShardedBackward(sharding_, net_.parameters(), [&](int s) {
    const auto i = static_cast<size_t>(s);
    const auto [dlo, dhi] = nn::ShardRows(b, s, sharding_.shards);
    const auto [alo, ahi] = nn::ShardRows(f, s, sharding_.shards);
    const torch::Tensor w = weight.slice(0, dlo, dhi);  // (b_s)
    const DiscriminatorNet::Out real =
        net_.Train(demo_obs.slice(0, dlo, dhi), demo_actions.slice(0, dlo, dhi), rows_of(eps_real, dlo, dhi));
    const DiscriminatorNet::Out fake =
        net_.Train(agent_obs.slice(0, alo, ahi), agent_actions.slice(0, alo, ahi), rows_of(eps_fake, alo, ahi));
    const torch::Tensor& d_demo = real.logit;
    const torch::Tensor& d_agent = fake.logit;
    torch::Tensor loss;  // ()
    if (linear) {
      // max E_real[w r] - E_fake[r] (VILD's IS gradient of H, §1.8; ME-IRL with w = 1)
      const torch::Tensor r_demo = rule_.bound * torch::sigmoid(d_demo);
      const torch::Tensor r_agent = rule_.bound * torch::sigmoid(d_agent);
      loss = -((w * r_demo).sum() / bd - r_agent.sum() / fd);
    } else {
      // Real label 1, fake label 0 (swapped with negative rewards); each BCE term a mean over its own batch.
      namespace F = torch::nn::functional;
      auto bce = F::BinaryCrossEntropyWithLogitsFuncOptions().reduction(torch::kSum);
      auto bce_demo = bce;
      if (batch.weighted) bce_demo = bce_demo.weight(w);
      torch::Tensor l_demo = rule_.bounded ? rule_.Output(d_demo) : d_demo;
      torch::Tensor l_agent = rule_.bounded ? rule_.Output(d_agent) : d_agent;
      if (batch.real_offset.defined()) l_demo = l_demo - batch.real_offset.slice(0, dlo, dhi);
      if (batch.fake_offset.defined()) l_agent = l_agent - batch.fake_offset.slice(0, alo, ahi);
      loss = F::binary_cross_entropy_with_logits(l_demo, torch::full_like(l_demo, demo_label), bce_demo) / bd +
             F::binary_cross_entropy_with_logits(l_agent, torch::full_like(l_agent, 1 - demo_label), bce) / fd;
    }
    torch::Tensor bottleneck = torch::zeros({});
    kl_r[i] = torch::zeros({});
    kl_f[i] = torch::zeros({});
    if (real.kl.defined()) {
      kl_r[i] = real.kl.sum() / bd;
      kl_f[i] = fake.kl.sum() / fd;
      bottleneck = beta * 0.5 * (kl_r[i] + kl_f[i]);
      kl_r[i] = kl_r[i].detach();
      kl_f[i] = kl_f[i].detach();
    }
    torch::Tensor gp = torch::zeros({});
    if (n > 0) {
      const auto [glo, ghi] = nn::ShardRows(n, s, sharding_.shards);
      // The gradient of D's full output at the mixes (one backward pass for the penalty).
      const auto [d, grad_d] = net_.LogitAndInputGrad(mix_rows(glo, ghi), obs_dim, rows_of(eps_gp, glo, ghi));
      torch::Tensor grad = grad_d;  // (n_s, ds + da)
      if (rule_.bounded) {  // D = bound * sigmoid(d)
        const torch::Tensor sig = torch::sigmoid(d);
        grad = (rule_.bound * sig * (1 - sig)).unsqueeze(1) * grad_d;
      }
      gp = gp_lambda_ * (grad.norm(2, 1) - gp_center_).pow(2).sum() / static_cast<double>(n);
    }
    gp_part[i] = gp.detach();
    {
      torch::NoGradGuard no_grad;
      demo_r[i] = (w * rule_.Reward(d_demo)).sum() / bd;
      agent_r[i] = rule_.Reward(d_agent).sum() / fd;
    }
    loss_part[i] = loss.detach();
    if (real.kl.defined()) return loss + bottleneck + gp;
    return loss + gp;
  });
  opt_->step();
  DiscriminatorStep out;
  for (int s = 0; s < sharding_.shards; ++s) {
    const auto i = static_cast<size_t>(s);
    out.loss += loss_part[i].item<double>();
    out.gradient_penalty += gp_part[i].item<double>();
    out.real_reward += demo_r[i].item<double>();
    out.fake_reward += agent_r[i].item<double>();
    out.real_kl += kl_r[i].item<double>();
    out.fake_kl += kl_f[i].item<double>();
  }
  return out;
}

torch::Tensor DiscriminatorTrainer::Reward(const torch::Tensor& obs, const torch::Tensor& actions) {
  const int64_t b = obs.size(0);
  torch::Tensor r = torch::empty({b});  // (B)
  nn::RunShards(sharding_, [&](int s) {  // rows are independent: the halves on the update threads
    torch::NoGradGuard no_grad;
    const auto [lo, hi] = nn::ShardRows(b, s, sharding_.shards);
    r.slice(0, lo, hi).copy_(rule_.Reward(net_.RewardLogit(obs.slice(0, lo, hi), actions.slice(0, lo, hi))));
  });
  return r;
}

}  // namespace vild::il
