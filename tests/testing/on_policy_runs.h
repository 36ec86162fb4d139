#pragma once
// Shared drivers for the on-policy algorithm tests (TRPO, PPO): collect a batch with the algorithm's own
// policy, batch size and generator; run a few updates on the point task and flatten chosen metrics.

#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>

#include "point_env.h"
#include "vild/rl/on_policy.h"

namespace vild::testing_util {

template <class Algo>
rl::OnPolicyBatch Collect(Algo& algo, rl::OnPolicyCollector& collector) {
  return collector.Collect(*algo.policy(), algo.config().min_batch_steps, algo.generator());
}

// The metrics of `iterations` updates on the point task, seed 11, with `threads` update threads; `fields`
// turns one update's metrics into the numbers compared.
template <class Algo, class Config, class Fields>
std::vector<double> RunPointIterations(int iterations, int threads, Fields fields) {
  PointEnv env;
  Config cfg;
  cfg.update_threads = threads;
  Algo algo(env.spec(), cfg, 11);
  rl::OnPolicyCollector collector(env, 11);
  std::vector<double> out;
  for (int it = 0; it < iterations; ++it) {
    const std::vector<double> f = fields(algo.Update(Collect(algo, collector)));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

// The mean policy std after `iterations` updates on the point task (seed 7) and the smallest log-std entry.
struct StdAfterUpdates {
  double std_mean = 0.0;
  double log_std_min_entry = 0.0;
};
template <class Algo, class Config>
StdAfterUpdates RunPointStd(const Config& cfg, int iterations) {
  PointEnv env;
  Algo algo(env.spec(), cfg, 7);
  rl::OnPolicyCollector collector(env, 7);
  StdAfterUpdates out;
  for (int it = 0; it < iterations; ++it) out.std_mean = algo.Update(Collect(algo, collector)).std_mean;
  out.log_std_min_entry = algo.policy()->log_std.min().template item<double>();
  return out;
}

// 30 point-task iterations without a floor drive the std below 0.7; with log_std_min = log 0.7 every entry
// stays at or above 0.7 and the parameter itself is raised to the floor. `config(log_std_min)` builds the config.
template <class Algo, class MakeConfig>
void ExpectLogStdMinHoldsStdAtOrAbove0p7(MakeConfig config) {
  const StdAfterUpdates free = RunPointStd<Algo>(config(-20.0), 30);
  const StdAfterUpdates floored = RunPointStd<Algo>(config(std::log(0.7)), 30);
  std::printf("  mean std after 30 iterations: %.3f free, %.3f with the 0.7 floor\n", free.std_mean, floored.std_mean);
  EXPECT_LT(free.std_mean, 0.7);
  EXPECT_GE(floored.std_mean, 0.7 - 1e-6);
  EXPECT_GE(floored.log_std_min_entry, std::log(0.7) - 1e-6);
  EXPECT_LT(free.log_std_min_entry, std::log(0.7));
}

}  // namespace vild::testing_util
