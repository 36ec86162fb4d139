#pragma once
// Mean return of a Gaussian policy's greedy (mean) actions on the point task, for the RL learning tests.

#include <torch/torch.h>

#include "point_env.h"
#include "vild/nn/policies.h"

namespace vild::testing_util {

inline double GreedyReturnOnPointEnv(nn::GaussianPolicyImpl& policy, int episodes, uint64_t seed) {
  PointEnv env;
  torch::NoGradGuard no_grad;
  double total = 0;
  std::vector<double> obs(2), act(2);
  for (int e = 0; e < episodes; ++e) {
    env.Reset(Span<double>(obs), seed + e);
    StepResult r;
    do {
      const torch::Tensor o = torch::tensor({obs[0], obs[1]}, torch::kFloat32).view({1, 2});
      const torch::Tensor a = policy.forward(o).mean;  // (1, 2)
      act = {a[0][0].item<double>(), a[0][1].item<double>()};
      r = env.Step(Span<const double>(act), Span<double>(obs));
      total += r.reward;
    } while (!r.truncated && !r.terminated);
  }
  return total / episodes;
}

}  // namespace vild::testing_util
