#include "vild/env/vec_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace vild {

VecEnv::VecEnv(const std::string& id, int num_envs, uint64_t seed, const EnvOptions& options) : seed_(seed) {
  if (num_envs < 1) {
    throw std::invalid_argument("VecEnv(" + id + "): num_envs must be >= 1, got " + std::to_string(num_envs));
  }
  for (int i = 0; i < num_envs; ++i) envs_.push_back(MakeEnv(id, options));
  const size_t n = envs_.size(), obs_dim = spec().obs_dim();
  step_.obs.assign(n * obs_dim, 0.0);
  step_.final_obs.assign(n * obs_dim, 0.0);
  step_.reward.assign(n, 0.0);
  step_.terminated.assign(n, 0);
  step_.truncated.assign(n, 0);
  step_.episode_return.assign(n, 0.0);
  step_.episode_length.assign(n, 0);
  running_return_.assign(n, 0.0);
}

const std::vector<double>& VecEnv::Reset() {
  const int obs_dim = spec().obs_dim();
  ParallelFor(num_envs(), [&](int i) {
    envs_[i]->Reset(Span<double>(step_.obs.data() + static_cast<size_t>(i) * obs_dim, obs_dim),
                    SeedFor(seed_, static_cast<uint64_t>(i)));
    running_return_[i] = 0.0;
  });
  return step_.obs;
}

void VecEnv::StepOne(int i, const double* action) {
  Env& env = *envs_[i];
  const int obs_dim = env.obs_dim();
  double* obs = step_.obs.data() + static_cast<size_t>(i) * obs_dim;
  const StepResult r = env.Step(Span<const double>(action, env.act_dim()), Span<double>(obs, obs_dim));
  step_.reward[i] = r.reward;
  step_.terminated[i] = r.terminated;
  step_.truncated[i] = r.truncated;
  running_return_[i] += r.reward;
  if (r.terminated || r.truncated) {
    std::copy(obs, obs + obs_dim, step_.final_obs.data() + static_cast<size_t>(i) * obs_dim);
    step_.episode_return[i] = running_return_[i];
    step_.episode_length[i] = env.elapsed_steps();
    running_return_[i] = 0.0;
    env.Reset(Span<double>(obs, obs_dim));  // continues env i's RNG stream
  }
}

const VecStep& VecEnv::Step(Span<const double> actions) {
  const size_t act_dim = spec().act_dim();
  if (actions.size() != envs_.size() * act_dim) {
    throw std::invalid_argument(spec().id + ": VecEnv actions have length " + std::to_string(actions.size()) +
                                ", expected num_envs * act_dim = " + std::to_string(envs_.size()) + " * " +
                                std::to_string(act_dim));
  }
  // Checked here too, so that a bad entry stops the batch before any env has moved.
  for (size_t j = 0; j < actions.size(); ++j) {
    if (!std::isfinite(actions[j])) {
      throw std::invalid_argument(spec().id + ": VecEnv action of env " + std::to_string(j / act_dim) + ", index " +
                                  std::to_string(j % act_dim) + " is " + std::to_string(actions[j]) +
                                  " (not finite)");
    }
  }
  ParallelFor(num_envs(), [&](int i) { StepOne(i, actions.data() + i * act_dim); });
  return step_;
}

std::unique_ptr<VecEnv> MakeVecEnv(const std::string& id, int num_envs, uint64_t seed, int num_threads,
                                   const EnvOptions& options) {
  if (num_threads <= 1) return std::make_unique<SyncVecEnv>(id, num_envs, seed, options);
  return std::make_unique<ThreadPoolVecEnv>(id, num_envs, seed, num_threads, options);
}

}  // namespace vild
