#include "vild/rl/trpo.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "internal.h"
#include "vild/nn/optim.h"
#include "vild/nn/sharded.h"

namespace vild::rl {

using internal::Require;

void TrpoConfig::Validate() const {
  Require("trpo", gamma > 0 && gamma <= 1, "gamma", gamma, "in (0, 1]");
  Require("trpo", gae_lambda >= 0 && gae_lambda <= 1, "gae_lambda", gae_lambda, "in [0, 1]");
  Require("trpo", min_batch_steps >= 1, "min_batch_steps", min_batch_steps, ">= 1");
  Require("trpo", max_kl > 0, "max_kl", max_kl, "> 0");
  Require("trpo", damping >= 0, "damping", damping, ">= 0");
  Require("trpo", cg_iterations >= 1, "cg_iterations", cg_iterations, ">= 1");
  Require("trpo", line_search_steps >= 1, "line_search_steps", line_search_steps, ">= 1");
  Require("trpo", accept_ratio >= 0, "accept_ratio", accept_ratio, ">= 0");
  Require("trpo", max_kl_ratio >= 0, "max_kl_ratio", max_kl_ratio, ">= 0 (0 disables the check)");
  Require("trpo", value_lr > 0, "value_lr", value_lr, "> 0");
  Require("trpo", value_epochs >= 0, "value_epochs", value_epochs, ">= 0");
  Require("trpo", value_batch >= 1, "value_batch", value_batch, ">= 1");
  internal::RequireLogStd("trpo", log_std_min, log_std_init);
  Require("trpo", policy_mean == "tanh" || policy_mean == "linear", "policy_mean", policy_mean, "'tanh' or 'linear'");
  Require("trpo", !hidden.empty(), "hidden", hidden.size(), "a non-empty list of layer widths");
  nn::ParseActivation(activation);
  Require("trpo", update_threads == 1 || update_threads == 2, "update_threads", update_threads, "1 or 2");
  Require("trpo", fisher == "analytic" || fisher == "reference" || fisher == "double-backprop", "fisher", fisher,
          "'analytic', 'reference' or 'double-backprop'");
}

torch::Tensor ConjugateGradient(const std::function<torch::Tensor(const torch::Tensor&)>& Av, const torch::Tensor& b,
                                int iterations, double residual_tol) {
  torch::Tensor x = torch::zeros_like(b);
  torch::Tensor r = b.clone();
  torch::Tensor p = b.clone();
  double rr = r.dot(r).item<double>();
  for (int i = 0; i < iterations && rr >= residual_tol; ++i) {
    const torch::Tensor Ap = Av(p);
    const double alpha = rr / p.dot(Ap).item<double>();
    x.add_(p, alpha);
    r.sub_(Ap, alpha);
    const double rr_new = r.dot(r).item<double>();
    p = r + (rr_new / rr) * p;
    rr = rr_new;
  }
  return x;
}

Trpo::Trpo(const EnvSpec& spec, const TrpoConfig& config, uint64_t seed)
    : config_(config), gen_(at::detail::createCPUGenerator(seed)) {
  config_.Validate();
  const nn::Activation act = nn::ParseActivation(config_.activation);
  policy_ = nn::GaussianPolicy(
      nn::PolicyOptions{spec.obs_dim(), spec.act_dim(), config_.hidden, act, config_.log_std_init,
                        config_.log_std_min, nn::ParsePolicyMean(config_.policy_mean)});
  value_ = nn::ValueNet(spec.obs_dim(), config_.hidden, act);
  nn::InitLinears(*policy_, gen_);  // one seed fixes the initialisation; nothing global is seeded
  nn::InitLinears(*value_, gen_);
  value_opt_ = std::make_unique<nn::FusedAdam>(value_->parameters(), torch::optim::AdamOptions(config_.value_lr));
}

double Trpo::UpdateValue(const torch::Tensor& obs, const torch::Tensor& returns) {
  const int64_t n = obs.size(0);
  // Mini-batch bounds: value_batch rows each. Data-parallel workers must take the same number of (reduced) steps:
  // when their row counts differ, each splits its rows evenly into as many mini-batches as the largest needs.
  int64_t count = (n + config_.value_batch - 1) / config_.value_batch;
  bool even = false;
  if (comm_ != nullptr && comm_->size() > 1) {
    const std::vector<double> rows = AllGather(comm_, {static_cast<double>(n)});
    const double most = *std::max_element(rows.begin(), rows.end());
    if (*std::min_element(rows.begin(), rows.end()) != most) {
      even = true;
      count = (static_cast<int64_t>(most) + config_.value_batch - 1) / config_.value_batch;
    }
  }
  double loss_sum = 0.0;
  int batches = 0;
  for (int epoch = 0; epoch < config_.value_epochs; ++epoch) {
    const torch::Tensor perm = torch::randperm(n, gen_, torch::kLong);  // (T)
    for (int64_t b = 0; b < count; ++b) {
      const int64_t start = even ? b * n / count : b * config_.value_batch;
      const int64_t end = even ? (b + 1) * n / count : std::min(n, start + config_.value_batch);
      const torch::Tensor idx = perm.slice(0, start, end);
      value_opt_->zero_grad();
      double local_loss = 0.0;
      if (end > start) {
        const torch::Tensor loss =
            (value_->forward(obs.index_select(0, idx)) - returns.index_select(0, idx)).pow(2).mean();
        loss.backward();
        local_loss = loss.item<double>();
      } else {  // an empty share of a mini-batch: no rows, no weight in the mean
        for (torch::Tensor& p : value_->parameters()) p.mutable_grad() = torch::zeros_like(p);
      }
      MeanGradients(comm_, value_->parameters(), end - start);  // over the workers' mini-batches (one reduction)
      value_opt_->step();
      loss_sum += RowMean(comm_, local_loss, end - start);
      ++batches;
    }
  }
  return batches ? loss_sum / batches : 0.0;
}

std::function<torch::Tensor(const torch::Tensor&)> Trpo::FisherOperator(const torch::Tensor& obs) {
  const std::vector<torch::Tensor> params = policy_->parameters();
  const double damping = config_.damping;
  const nn::DiagGaussian dist = policy_->forward(obs);  // with graph
  if (config_.fisher == "double-backprop") {
    const nn::DiagGaussian fixed{dist.mean.detach(), dist.log_std.detach()};
    const torch::Tensor kl = fixed.KlTo(dist).mean();  // KL(pi_old || pi_theta), zero at theta = theta_old
    const torch::Tensor grad_kl = nn::FlatGrad(torch::autograd::grad({kl}, params, {}, /*retain_graph=*/true,
                                                                     /*create_graph=*/true));  // (P)
    return [params, grad_kl, damping](const torch::Tensor& v) {
      const std::vector<torch::Tensor> hv = torch::autograd::grad({(grad_kl * v).sum()}, params, {}, /*retain_graph=*/true);
      return nn::FlatGrad(hv).detach() + damping * v;
    };
  }
  // Analytic: F = J^T diag(1/sigma^2) J / N on the mean's parameters, 2 I on the log-std, no cross terms; J is
  // the mean's Jacobian, tanh' times the net's (dmean below) for a tanh mean.
  nn::Mlp net = policy_->mean_net();
  const std::vector<torch::Tensor> net_params = net->parameters();
  std::vector<int64_t> net_index(params.size(), -1);  // params[i] is net_params[net_index[i]], or log_std (-1)
  for (size_t i = 0; i < params.size(); ++i) {
    for (size_t j = 0; j < net_params.size(); ++j) {
      if (params[i].is_same(net_params[j])) net_index[i] = static_cast<int64_t>(j);
    }
  }
  const torch::Tensor mean = dist.mean;                                          // (N, act_dim), with graph
  const torch::Tensor inv_var = torch::exp(-2.0 * dist.log_std).detach();        // (N, act_dim)
  const torch::Tensor dmean = policy_->options().tanh_mean ? 1 - mean.detach().pow(2) : torch::ones_like(inv_var);
  const torch::Tensor slope = dmean * inv_var / double(obs.size(0));  // d mean / d net-output / (sigma^2 N)
  // "reference": the reference code adds 2 v to flat entries [std_index, std_index + M.shape[0]) with M of length
  // N x act_dim and the log-std first, so the first N x act_dim entries (log-std, then the mean net's weights and
  // biases in layer order, each weight row-major) get +2 v, not only the log-std's act_dim.
  torch::Tensor extra;  // (P) 2 on the mean-net entries inside that span, else 0; undefined for "analytic"
  if (config_.fisher == "reference") {
    TORCH_CHECK(net_index[0] < 0, "trpo: the log-std must be the policy's first parameter, as in the reference");
    int64_t p_count = 0;
    for (const auto& p : params) p_count += p.numel();
    const int64_t act_dim = mean.size(1);
    extra = torch::zeros({p_count});
    const int64_t rows = static_cast<int64_t>(std::llround(Sum(comm_, static_cast<double>(obs.size(0)))));  // all workers'
    extra.slice(0, act_dim, std::min(rows * act_dim, p_count)).fill_(2.0);  // our order is the reference's
  }
  return [=](const torch::Tensor& v) mutable {  // mutable: net is a non-const handle
    std::vector<torch::Tensor> dtheta(net_params.size());
    std::vector<torch::Tensor> pieces(params.size());
    int64_t offset = 0;
    for (size_t i = 0; i < params.size(); ++i) {
      pieces[i] = v.slice(0, offset, offset + params[i].numel()).view(params[i].sizes());
      offset += params[i].numel();
      if (net_index[i] >= 0) dtheta[static_cast<size_t>(net_index[i])] = pieces[i];
    }
    const torch::Tensor w = net->ForwardWithTangent(obs, dtheta).tangent * slope;  // diag(1/sigma^2) J v / N: (N, act_dim)
    const std::vector<torch::Tensor> jt_w = torch::autograd::grad({mean}, net_params, {w}, /*retain_graph=*/true);
    std::vector<torch::Tensor> fv(params.size());
    for (size_t i = 0; i < params.size(); ++i) {
      fv[i] = net_index[i] >= 0 ? jt_w[static_cast<size_t>(net_index[i])] : 2.0 * pieces[i];
    }
    const torch::Tensor fvp = nn::FlatGrad(fv).detach() + damping * v;  // (P)
    return extra.defined() ? fvp + extra * v : fvp;
  };
}

TrpoMetrics Trpo::Update(const OnPolicyBatch& batch) {
  TrpoMetrics m;
  const torch::Tensor& obs = batch.obs;  // (T, obs_dim)
  const torch::Tensor& act = batch.actions;  // (T, act_dim)

  // --- Advantages: GAE(lambda) with the value net before its update ---
  const Advantages est =
      EstimateAdvantages(*value_, batch, config_.gamma, config_.gae_lambda, config_.timeout_as_terminal, comm_);
  const torch::Tensor& adv = est.advantages;     // (T)
  const torch::Tensor& returns = est.returns;    // (T)
  m.explained_variance = RowMean(comm_, est.explained_variance, batch.size());

  // --- Value net (3 shuffled epochs, batch 128) beside the policy step: neither reads what the other writes ---
  // (the reference trains the value net first; the policy step uses the advantages from the old value net and
  // draws nothing from the generator, so the order does not change a number).
  const bool parallel = comm_ != nullptr && comm_->size() > 1;  // reductions from one thread, in one order
  nn::RunConcurrently(
      config_.update_threads > 1 && !parallel, [&] { m.value_loss = UpdateValue(obs, returns); },
      [&] { PolicyStep(obs, act, adv, m); });
  // Every few updates, data-parallel workers check that their parameters are still identical (issue 34).
  if (parallel && ++updates_ % kAgreementCheckEvery == 0) {
    std::vector<torch::Tensor> params = policy_->parameters();
    for (const torch::Tensor& p : value_->parameters()) params.push_back(p);
    CheckWorkersAgree(comm_, params, "trpo", updates_);
  }
  return m;
}

void Trpo::PolicyStep(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& adv, TrpoMetrics& m) {
  // --- Policy: natural-gradient step on the surrogate ---
  const std::vector<torch::Tensor> params = policy_->parameters();
  torch::Tensor old_log_prob;
  nn::DiagGaussian old_dist;
  {
    torch::NoGradGuard no_grad;
    old_dist = policy_->forward(obs);
    old_log_prob = old_dist.LogProb(act);  // (T)
  }
  auto surrogate = [&]() {
    const nn::DiagGaussian dist = policy_->forward(obs);
    const torch::Tensor ratio = torch::exp(dist.LogProb(act) - old_log_prob);  // (T)
    return (ratio * adv).mean() + config_.entropy_coef * dist.Entropy().mean();
  };
  const int64_t rows = obs.size(0);  // this worker's share; every mean below is over all workers' rows
  const torch::Tensor loss = surrogate();
  m.surrogate_before = RowMean(comm_, loss.item<double>(), rows);
  const torch::Tensor g = RowMean(comm_, nn::FlatGrad(torch::autograd::grad({loss}, params)), rows);  // (P)

  const auto local_fisher = FisherOperator(obs);
  const auto fisher = [&](const torch::Tensor& v) { return RowMean(comm_, local_fisher(v), rows); };  // (P)
  const torch::Tensor step_dir = ConjugateGradient(fisher, g, config_.cg_iterations, config_.cg_residual_tol);  // (P) ~ F^{-1} g
  const double shs = 0.5 * step_dir.dot(fisher(step_dir)).item<double>();
  const torch::Tensor full_step = step_dir * std::sqrt(config_.max_kl / std::max(shs, 1e-12));  // (P)
  const double expected_full = g.dot(full_step).item<double>();

  const torch::Tensor theta_old = nn::FlatParameters(params);  // (P)
  m.surrogate_after = m.surrogate_before;
  {
    torch::NoGradGuard no_grad;
    double fraction = 1.0;
    for (int k = 0; k < config_.line_search_steps; ++k, fraction *= 0.5) {
      nn::SetFlatParameters(params, theta_old + fraction * full_step);
      ++m.line_search_evals;
      const double value = RowMean(comm_, surrogate().item<double>(), rows);
      const double actual = value - m.surrogate_before;
      const double expected = expected_full * fraction;
      const double kl = RowMean(comm_, old_dist.KlTo(policy_->forward(obs)).mean().item<double>(), rows);
      const bool kl_ok = config_.max_kl_ratio <= 0 || kl <= config_.max_kl_ratio * config_.max_kl;
      if (actual > 0 && expected > 0 && actual / expected > config_.accept_ratio && kl_ok) {
        m.step_fraction = fraction;
        m.surrogate_after = value;
        m.kl = kl;
        break;
      }
    }
    if (m.step_fraction == 0.0) nn::SetFlatParameters(params, theta_old);  // no acceptable step: keep the old policy
    policy_->ProjectLogStd();  // the forward pass already clamped to the floor; the parameter follows
    const nn::DiagGaussian dist = policy_->forward(obs);
    m.entropy = RowMean(comm_, dist.Entropy().mean().item<double>(), rows);
    m.std_mean = RowMean(comm_, torch::exp(dist.log_std).mean().item<double>(), rows);
    m.mean_saturation = RowMean(comm_, nn::MeanSaturation(dist.mean), rows);
  }
}

void Trpo::set_collective(Collective* comm) {
  comm_ = comm;
  BroadcastParameters(comm_, policy_->parameters());
  BroadcastParameters(comm_, value_->parameters());
}

void Trpo::Save(torch::serialize::OutputArchive& archive) const {
  internal::WriteSub(archive, "policy", *policy_);
  internal::WriteSub(archive, "value", *value_);
  internal::WriteSub(archive, "value_optimizer", *value_opt_);
  archive.write("generator_state", gen_.get_state());
}

void Trpo::Load(torch::serialize::InputArchive& archive) {
  internal::ReadSub(archive, "policy", *policy_);
  internal::ReadSub(archive, "value", *value_);
  internal::ReadSub(archive, "value_optimizer", *value_opt_);
  torch::Tensor state;
  archive.read("generator_state", state);
  gen_.set_state(state);
}

}  // namespace vild::rl
