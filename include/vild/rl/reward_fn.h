#pragma once
// The reward hook through which imitation learning replaces the env reward.

#include <functional>

#include <torch/torch.h>

namespace vild::rl {

// (obs (B, obs_dim), action (B, act_dim), next_obs (B, obs_dim)) -> rewards (B). On-policy algorithms apply it
// to a collected batch before GAE; off-policy ones to every replay mini-batch at sample time.
using RewardFn = std::function<torch::Tensor(const torch::Tensor& obs, const torch::Tensor& action,
                                             const torch::Tensor& next_obs)>;

}  // namespace vild::rl
