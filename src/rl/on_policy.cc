#include "vild/rl/on_policy.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "internal.h"
#include "vild/rl/collective.h"
#include "vild/rl/gae.h"

namespace vild::rl {

OnPolicyCollector::OnPolicyCollector(Env& env, uint64_t seed)
    : env_(env), obs_(env.obs_dim()), scaled_action_(env.act_dim()) {
  env_.Reset(Span<double>(obs_), seed);
}

OnPolicyBatch OnPolicyCollector::Collect(nn::GaussianPolicyImpl& policy, int64_t min_steps, at::Generator& gen) {
  torch::NoGradGuard no_grad;
  const int obs_dim = env_.obs_dim(), act_dim = env_.act_dim();
  const Box& bounds = env_.spec().action_space;
  std::vector<float> obs, actions, rewards, next_obs;
  OnPolicyBatch batch;
  const auto options = torch::TensorOptions().dtype(torch::kFloat32);
  torch::Tensor obs_t = torch::empty({1, obs_dim}, options);  // (1, obs_dim), reused every step
  for (int64_t t = 0;; ++t) {
    float* o = obs_t.data_ptr<float>();
    for (int i = 0; i < obs_dim; ++i) o[i] = static_cast<float>(obs_[i]);
    obs.insert(obs.end(), o, o + obs_dim);
    const torch::Tensor a = policy.Act(obs_t, /*deterministic=*/false, gen).contiguous();  // (1, act_dim)
    const float* ap = a.data_ptr<float>();
    actions.insert(actions.end(), ap, ap + act_dim);
    for (int i = 0; i < act_dim; ++i) scaled_action_[i] = ap[i] * std::abs(bounds.high[i]);
    const auto t0 = std::chrono::steady_clock::now();
    const StepResult r = env_.Step(Span<const double>(scaled_action_), Span<double>(obs_));
    env_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++total_steps_;
    rewards.push_back(static_cast<float>(r.reward));
    for (int i = 0; i < obs_dim; ++i) next_obs.push_back(static_cast<float>(obs_[i]));
    batch.terminated.push_back(r.terminated);
    batch.truncated.push_back(r.truncated);
    episode_return_ += r.reward;
    if (r.terminated || r.truncated) {
      batch.episode_returns.push_back(episode_return_);
      batch.episode_lengths.push_back(env_.elapsed_steps());
      episode_return_ = 0.0;
      env_.Reset(Span<double>(obs_));
      if (t + 1 >= min_steps) break;  // at least min_steps, ending at an episode boundary
    }
  }
  const int64_t n = static_cast<int64_t>(rewards.size());
  batch.obs = torch::from_blob(obs.data(), {n, obs_dim}, options).clone();
  batch.actions = torch::from_blob(actions.data(), {n, act_dim}, options).clone();
  batch.rewards = torch::from_blob(rewards.data(), {n}, options).clone();
  batch.next_obs = torch::from_blob(next_obs.data(), {n, obs_dim}, options).clone();
  return batch;
}

void OnPolicyCollector::Save(torch::serialize::OutputArchive& archive) const {
  archive.write("collector_obs", torch::tensor(obs_, torch::kFloat64));
  archive.write("collector_episode_return", torch::tensor(episode_return_, torch::kFloat64));
  archive.write("collector_total_steps", torch::tensor(total_steps_, torch::kInt64));
}

void OnPolicyCollector::Load(torch::serialize::InputArchive& archive) {
  torch::Tensor obs, ret, steps;
  archive.read("collector_obs", obs);
  archive.read("collector_episode_return", ret);
  archive.read("collector_total_steps", steps);
  if (obs.numel() != static_cast<int64_t>(obs_.size())) {
    throw std::invalid_argument("checkpoint: collector observation has " + std::to_string(obs.numel()) +
                                " entries, the env has obs_dim " + std::to_string(obs_.size()));
  }
  std::copy(obs.data_ptr<double>(), obs.data_ptr<double>() + obs.numel(), obs_.begin());
  episode_return_ = ret.item<double>();
  total_steps_ = steps.item<int64_t>();
}

Advantages EstimateAdvantages(nn::ValueNetImpl& value, const OnPolicyBatch& batch, double gamma, double lambda,
                              bool timeout_as_terminal, Collective* comm) {
  torch::Tensor values, next_values;
  {
    torch::NoGradGuard no_grad;
    values = value.forward(batch.obs);                 // (T)
    next_values = value.forward(batch.next_obs);  // (T)
  }
  const GaeResult gae =
      ComputeGae(internal::ToFloatVector(batch.rewards), internal::ToFloatVector(values),
                 internal::ToFloatVector(next_values), batch.terminated, batch.truncated, gamma, lambda,
                 timeout_as_terminal);
  Advantages out;
  torch::Tensor adv = torch::tensor(gae.advantages);  // (T)
  out.returns = torch::tensor(gae.returns);            // (T)
  out.explained_variance = ExplainedVariance(values, out.returns);
  if (comm == nullptr || comm->size() == 1) {
    out.advantages = (adv - adv.mean()) / (adv.std() + 1e-8);
    return out;
  }
  // The batch's mean and (unbiased, as torch's std) standard deviation over every worker's rows.
  double moments[3] = {static_cast<double>(adv.size(0)), adv.sum().item<double>(), adv.pow(2).sum().item<double>()};
  comm->SumInPlace(moments, 3);
  const double mean = moments[1] / moments[0];
  const double std = std::sqrt(std::max(0.0, (moments[2] - moments[0] * mean * mean) / (moments[0] - 1.0)));
  out.advantages = (adv - mean) / (std + 1e-8);
  return out;
}

double ExplainedVariance(const torch::Tensor& values, const torch::Tensor& returns) {
  const double var = returns.var(/*unbiased=*/false).item<double>();
  if (var == 0.0) return std::nan("");
  return 1.0 - (returns - values).var(/*unbiased=*/false).item<double>() / var;
}

}  // namespace vild::rl
