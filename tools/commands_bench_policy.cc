// `vild bench policy`: greedy actions of a policy file for a batch of observations, µs per batch, from C++ (the
// loop the Python module's Policy.__call__ runs; bench/python_env.py --policy times the same from Python).
#include <chrono>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"

namespace vild::cli {

namespace {

struct BenchPolicyArgs {
  std::string policy, env;
  int batch = 256, rounds = 5, repeats = 20;
};

void RunBenchPolicy(const BenchPolicyArgs& a) {
  const EnvSpec spec = MakeEnv(a.env)->spec();
  std::unique_ptr<rl::PolicyRunner> runner = rl::LoadPolicyFile(a.policy, spec);
  std::mt19937_64 gen(0);
  std::normal_distribution<double> normal;
  std::vector<double> obs(static_cast<size_t>(a.batch) * spec.obs_dim()), act(static_cast<size_t>(a.batch) * spec.act_dim());
  for (double& o : obs) o = normal(gen);
  std::vector<double> us;
  for (int r = 0; r < a.rounds; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < a.repeats; ++k) {
      for (int i = 0; i < a.batch; ++i) runner->ActGreedy(&obs[static_cast<size_t>(i) * spec.obs_dim()], &act[static_cast<size_t>(i) * spec.act_dim()]);
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / a.repeats);
  }
  const double m = Median(us);
  std::printf("vild bench policy: %s on %s, batch %d: %.1f us per batch (%.2f us per row), median of %d rounds\n",
              a.policy.c_str(), a.env.c_str(), a.batch, m, m / a.batch, a.rounds);
}

}  // namespace

void AddBenchPolicyCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("policy", "Greedy actions of a policy file for a batch of observations (us per batch)");
  auto a = std::make_shared<BenchPolicyArgs>();
  cmd->add_option("--policy", a->policy, "Policy file (policy.pt, best_model.pt, experts/*.pt)")->required();
  cmd->add_option("--env", a->env, "Env id")->required();
  cmd->add_option("--batch", a->batch, "Observations per batch")->capture_default_str()->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--rounds", a->rounds, "Rounds (median reported)")->capture_default_str()->check(CLI::Range(1, 1000));
  cmd->add_option("--repeats", a->repeats, "Batches per round")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->callback([a] { RunBenchPolicy(*a); });
}

}  // namespace vild::cli
