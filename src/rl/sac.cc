#include "vild/rl/sac.h"

#include "internal.h"

#include <array>
#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "vild/nn/optim.h"
#include "vild/nn/sharded.h"

namespace vild::rl {

namespace {

using internal::Require;

void FreezeParameters(torch::nn::Module& module) {
  for (auto& p : module.parameters()) p.set_requires_grad(false);
}


torch::Tensor ReadTensor(torch::serialize::InputArchive& archive, const std::string& key) {
  torch::Tensor t;  // undefined, so read() hands over the stored tensor instead of rebinding one of ours
  archive.read(key, t, /*is_buffer=*/true);
  return t;
}

}  // namespace

void SacConfig::Validate() const {
  Require("sac", gamma >= 0 && gamma <= 1, "gamma", gamma, "in [0, 1]");
  Require("sac", tau > 0 && tau <= 1, "tau", tau, "in (0, 1]");
  Require("sac", batch_size >= 1, "batch_size", batch_size, ">= 1");
  Require("sac", replay_capacity >= 1, "replay_capacity", replay_capacity, ">= 1");
  Require("sac", update_after >= 0, "update_after", update_after, ">= 0");
  Require("sac", random_steps >= -1, "random_steps", random_steps, ">= -1 (-1: no random actions)");
  Require("sac", actor_lr > 0 && std::isfinite(actor_lr), "actor_lr", actor_lr, "finite and > 0");
  Require("sac", critic_lr > 0 && std::isfinite(critic_lr), "critic_lr", critic_lr, "finite and > 0");
  Require("sac", alpha_lr > 0 && std::isfinite(alpha_lr), "alpha_lr", alpha_lr, "finite and > 0");
  Require("sac", std::isfinite(init_log_alpha), "init_log_alpha", init_log_alpha, "finite");
  Require("sac", std::isfinite(target_entropy_scale), "target_entropy_scale", target_entropy_scale, "finite");
  Require("sac", policy_l2 >= 0 && std::isfinite(policy_l2), "policy_l2", policy_l2, "finite and >= 0");
  Require("sac", !hidden.empty(), "hidden", hidden.size(), "a non-empty list of layer widths (size)");
  for (int64_t width : hidden) Require("sac", width >= 1, "hidden", width, "a list of widths >= 1");
  Require("sac", update_threads == 1 || update_threads == 2, "update_threads", update_threads, "1 or 2");
  try {
    nn::ParseActivation(activation);
  } catch (const std::invalid_argument&) {
    Require("sac", false, "activation", "'" + activation + "'", "'relu' or 'tanh'");
  }
}

Sac::Sac(const EnvSpec& spec, const SacConfig& config, uint64_t seed)
    : spec_(spec),
      config_((config.Validate(), config)),
      obs_dim_(spec.obs_dim()),
      act_dim_(spec.act_dim()),
      gen_(at::detail::createCPUGenerator(seed)),
      rng_(SeedFor(seed, 1)),
      target_entropy_(-static_cast<double>(spec.act_dim()) * config.target_entropy_scale),
      replay_(config.replay_capacity, spec.obs_dim(), spec.act_dim()) {
  for (int d = 0; d < spec.act_dim(); ++d) {
    const double high = spec.action_space.high[d];
    if (!(std::isfinite(high) && high > 0)) {
      throw std::invalid_argument("Sac: " + spec.id + " action_space.high[" + std::to_string(d) +
                                  "] must be finite and > 0 to scale [-1, 1] actions, got " +
                                  std::to_string(high));
    }
  }
  const nn::PolicyOptions policy_options{obs_dim_, act_dim_, config_.hidden,
                                         nn::ParseActivation(config_.activation), 0.0};
  policy_ = nn::SquashedGaussianPolicy(policy_options);
  critic_ = nn::TwinQ(obs_dim_, act_dim_, config_.hidden, policy_options.activation);
  nn::InitLinears(*policy_, gen_);
  nn::InitLinears(*critic_, gen_);
  // Targets start as exact copies and only ever move by Polyak averaging.
  target_policy_ = nn::SquashedGaussianPolicy(policy_options);
  target_critic_ = nn::TwinQ(obs_dim_, act_dim_, config_.hidden, policy_options.activation);
  nn::HardUpdate(*target_policy_, *policy_);
  nn::HardUpdate(*target_critic_, *critic_);
  FreezeParameters(*target_policy_);
  FreezeParameters(*target_critic_);

  log_alpha_ = torch::full({1}, config_.init_log_alpha, torch::TensorOptions().dtype(torch::kFloat32))
                   .requires_grad_(true);
  actor_opt_ = std::make_unique<nn::FusedAdam>(policy_->parameters(), torch::optim::AdamOptions(config_.actor_lr),
                                               parallel());
  critic_opt_ = std::make_unique<nn::FusedAdam>(critic_->parameters(), torch::optim::AdamOptions(config_.critic_lr),
                                                parallel());
  alpha_opt_ = std::make_unique<nn::FusedAdam>(std::vector<torch::Tensor>{log_alpha_},
                                               torch::optim::AdamOptions(config_.alpha_lr));
  obs_scratch_ = torch::zeros({1, obs_dim_}, torch::kFloat32);
}

void Sac::InitPolicy(torch::serialize::InputArchive& policy) {
  policy_->load(policy);
  nn::HardUpdate(*target_policy_, *policy_);
}

std::vector<double> Sac::Act(const double* obs, bool deterministic) {
  std::vector<double> action(static_cast<size_t>(act_dim_));
  Act(obs, deterministic, action.data());
  return action;
}

void Sac::Act(const double* obs, bool deterministic, double* action) {
  // Warm-up: the reference draws action_space.sample() while total_step <= random_steps.
  if (!deterministic && num_steps_ <= config_.random_steps) {
    for (int64_t d = 0; d < act_dim_; ++d) action[d] = rng_.Uniform(-1.0, 1.0);
    return;
  }
  torch::NoGradGuard no_grad;
  float* o = obs_scratch_.data_ptr<float>();
  for (int64_t i = 0; i < obs_dim_; ++i) o[i] = static_cast<float>(obs[i]);
  const torch::Tensor a = deterministic ? policy_->Greedy(obs_scratch_)                // (1, act_dim)
                                        : policy_->Sample(obs_scratch_, gen_).action;  // (1, act_dim)
  const auto p = a.accessor<float, 2>();
  for (int64_t d = 0; d < act_dim_; ++d) action[d] = p[0][d];
}

void Sac::Observe(const double* obs, const double* action, double reward, const double* next_obs,
                  bool terminated, bool truncated) {
  // Never bootstrap from a terminal state; a time-limit end does unless timeout_as_terminal (the reference).
  const bool stop = terminated || (truncated && config_.timeout_as_terminal);
  replay_.Add(obs, action, reward, next_obs, stop ? 0.0 : 1.0);
  ++num_steps_;
}

std::optional<SacMetrics> Sac::MaybeUpdate(int64_t total_steps) {
  if (!UpdateDue(total_steps)) return std::nullopt;
  return Update(SampleBatch());
}

ReplayBatch Sac::SampleBatch() { return replay_.Sample(config_.batch_size, gen_, parallel()); }

torch::Tensor Sac::Pair(const torch::Tensor& x) const { return config_.antithetic ? torch::cat({x, x}) : x; }

SacMetrics Sac::Update(const ReplayBatch& batch) {
  const int64_t b = batch.size();
  // The entropy coefficient is a constant in the critic and actor losses; it moves only in its own step.
  const double alpha = log_alpha_.exp().item<double>();
  // Every draw first, in a fixed order, so that the two half-batches (nn/sharded.h) see the same noise as one.
  const torch::Tensor eps_next = at::randn({b, act_dim_}, gen_, torch::kFloat32);   // (B, act_dim)
  const torch::Tensor eps_actor = at::randn({b, act_dim_}, gen_, torch::kFloat32);  // (B, act_dim)
  const double rows = static_cast<double>(config_.antithetic ? 2 * b : b);          // the losses' mean is over these
  auto noise = [&](const torch::Tensor& eps) { return config_.antithetic ? torch::cat({eps, -eps}) : eps; };
  const nn::Sharding sharding{nn::kShards, parallel()};

  // --- Critic: soft TD target, with the next action from the TARGET policy, antithetic pairs stacked ---
  std::array<torch::Tensor, nn::kShards> q1_sum;  // () per shard, for the metric
  critic_opt_->zero_grad();
  std::array<double, nn::kShards> critic_part{};
  nn::ShardedBackward(sharding, critic_->parameters(), [&](int s) {
    const auto [lo, hi] = nn::ShardRows(b, s, sharding.shards);
    torch::Tensor target;  // (2b_s)
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_obs = batch.next_obs.slice(0, lo, hi);  // (b_s, obs_dim)
      // The antithetic halves share their states: the networks' state parts run once on the b_s rows.
      const nn::SquashedSample next = target_policy_->SampleWithNoise(next_obs, noise(eps_next.slice(0, lo, hi)));
      const nn::TwinQValues next_q = target_critic_->forward(next_obs, next.action);  // q1, q2: (2b_s)
      const torch::Tensor soft_v = torch::min(next_q.q1, next_q.q2) - alpha * next.log_prob;
      target = Pair(batch.reward.slice(0, lo, hi)) + config_.gamma * Pair(batch.mask.slice(0, lo, hi)) * soft_v;
    }
    const nn::TwinQValues q = critic_->forward(batch.obs.slice(0, lo, hi), batch.action.slice(0, lo, hi));
    // Q(s, a) is the same for both antithetic halves: repeating the (b_s) values equals a (2b_s) forward pass.
    const auto sum = torch::Reduction::Sum;
    const torch::Tensor loss = (torch::mse_loss(Pair(q.q1), target, sum) + torch::mse_loss(Pair(q.q2), target, sum)) /
                               rows;  // its share of MSE(Q1) + MSE(Q2)
    q1_sum[static_cast<size_t>(s)] = q.q1.detach().sum();
    critic_part[static_cast<size_t>(s)] = loss.item<double>();
    return loss;
  });
  critic_opt_->step();
  nn::SoftUpdate(*target_critic_, *critic_, config_.tau, sharding.parallel);

  // --- Actor: maximise Q1 - alpha log pi on reparameterised antithetic samples, plus a small L2 term ---
  std::array<torch::Tensor, nn::kShards> log_pi_part;  // (2b_s) each
  std::array<double, nn::kShards> actor_part{};
  {
    const nn::FrozenParameters critic_off(*critic_);  // the actor's gradient flows through Q1 into the action only
    actor_opt_->zero_grad();
    nn::ShardedBackward(sharding, policy_->parameters(), [&](int s) {
      const auto [lo, hi] = nn::ShardRows(b, s, sharding.shards);
      const torch::Tensor obs = batch.obs.slice(0, lo, hi);                                       // (b_s, obs_dim)
      const nn::SquashedSample pi = policy_->SampleWithNoise(obs, noise(eps_actor.slice(0, lo, hi)));  // (2b_s, da)
      const torch::Tensor q1_pi = critic_->forward(obs, pi.action).q1;                             // (2b_s)
      // mu is the tanh mean; both it and log sigma are means over (rows, act_dim)
      const torch::Tensor l2 = (pi.mean.pow(2).sum() + pi.log_std.pow(2).sum()) / static_cast<double>(act_dim_);
      const torch::Tensor loss = (-(q1_pi - alpha * pi.log_prob).sum() + config_.policy_l2 * l2) / rows;  // ()
      log_pi_part[static_cast<size_t>(s)] = pi.log_prob.detach();
      actor_part[static_cast<size_t>(s)] = loss.item<double>();
      return loss;
    });
    actor_opt_->step();
  }
  nn::SoftUpdate(*target_policy_, *policy_, config_.tau, sharding.parallel);
  const torch::Tensor log_pi = torch::cat({log_pi_part[0], log_pi_part[1]});  // (2B)

  // --- Entropy coefficient: raise alpha when the policy's entropy -log pi falls below the target ---
  const torch::Tensor alpha_loss = -(log_alpha_ * (log_pi + target_entropy_)).mean();  // ()
  alpha_opt_->zero_grad();
  alpha_loss.backward();
  alpha_opt_->step();
  ++num_updates_;

  SacMetrics m;
  for (int s = 0; s < sharding.shards; ++s) {
    m.critic_loss += critic_part[static_cast<size_t>(s)];
    m.actor_loss += actor_part[static_cast<size_t>(s)];
    m.q1_mean += q1_sum[static_cast<size_t>(s)].item<double>() / static_cast<double>(b);
  }
  m.ent_coef = alpha;
  m.ent_coef_loss = alpha_loss.item<double>();
  m.log_prob_mean = log_pi.mean().item<double>();
  return m;
}

void Sac::Save(torch::serialize::OutputArchive& archive) const {
  internal::WriteSub(archive, "policy", *policy_);
  internal::WriteSub(archive, "target_policy", *target_policy_);
  internal::WriteSub(archive, "critic", *critic_);
  internal::WriteSub(archive, "target_critic", *target_critic_);
  internal::WriteSub(archive, "actor_opt", *actor_opt_);
  internal::WriteSub(archive, "critic_opt", *critic_opt_);
  internal::WriteSub(archive, "alpha_opt", *alpha_opt_);
  archive.write("log_alpha", log_alpha_.detach().clone(), /*is_buffer=*/true);
  archive.write("generator", gen_.get_state(), true);
  torch::Tensor rng = torch::empty({4}, torch::kInt64);  // the 4 uint64 words, bit for bit
  std::memcpy(rng.data_ptr<int64_t>(), rng_.state().data(), sizeof(Rng::State));
  archive.write("rng", rng, true);
  archive.write("counters", torch::tensor({num_steps_, num_updates_}, torch::kInt64), true);
  torch::serialize::OutputArchive replay;
  replay_.Save(replay);
  archive.write("replay", replay);
}

void Sac::Load(torch::serialize::InputArchive& archive) {
  internal::ReadSub(archive, "policy", *policy_);
  internal::ReadSub(archive, "target_policy", *target_policy_);
  internal::ReadSub(archive, "critic", *critic_);
  internal::ReadSub(archive, "target_critic", *target_critic_);
  internal::ReadSub(archive, "actor_opt", *actor_opt_);
  internal::ReadSub(archive, "critic_opt", *critic_opt_);
  internal::ReadSub(archive, "alpha_opt", *alpha_opt_);
  {
    torch::NoGradGuard no_grad;
    log_alpha_.copy_(ReadTensor(archive, "log_alpha"));  // in place: alpha_opt_ holds this tensor
  }
  gen_.set_state(ReadTensor(archive, "generator"));
  const torch::Tensor rng = ReadTensor(archive, "rng").contiguous();
  if (rng.numel() != 4 || rng.scalar_type() != torch::kInt64) {
    throw std::invalid_argument("Sac::Load: 'rng' must hold 4 int64 words");
  }
  Rng::State state;
  std::memcpy(state.data(), rng.data_ptr<int64_t>(), sizeof(Rng::State));
  rng_.set_state(state);
  const torch::Tensor counters = ReadTensor(archive, "counters");
  num_steps_ = counters[0].item<int64_t>();
  num_updates_ = counters[1].item<int64_t>();
  torch::serialize::InputArchive replay;
  archive.read("replay", replay);
  replay_.Load(replay);
}

void ScaleAction(const EnvSpec& spec, const double* unit_action, double* env_action) {
  for (int d = 0; d < spec.act_dim(); ++d) env_action[d] = unit_action[d] * spec.action_space.high[d];
}

}  // namespace vild::rl
