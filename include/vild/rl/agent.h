#pragma once
// An RL algorithm bound to its training env: the seam the trainer (and later the IL trainer) drives.
// TRPO/PPO iterate one batch (>= min_batch_steps, ending at an episode end); SAC iterates one env step.

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "vild/env/env.h"
#include "vild/rl/ppo.h"
#include "vild/rl/reward_fn.h"
#include "vild/rl/sac.h"
#include "vild/rl/trpo.h"

namespace vild::rl {

// Ordered (key, value) pairs with SB3 key names, e.g. {"train/value_loss", 0.3}.
using Metrics = std::vector<std::pair<std::string, double>>;

struct IterationResult {
  int64_t steps = 0;                     // env steps taken in this iteration
  Metrics metrics;                       // train/* keys of the update (empty if none ran)
  std::vector<double> episode_returns;   // true env returns of the episodes that ended
  std::vector<int64_t> episode_lengths;
};

class Agent {
 public:
  virtual ~Agent() = default;
  virtual const std::string& algo() const = 0;
  virtual IterationResult Iterate() = 0;
  // The train/* keys Iterate reports (fixed per algorithm: the progress.csv columns).
  virtual std::vector<std::string> MetricKeys() const = 0;
  // The greedy (test) action for one observation, in the env's units (scaled from [-1, 1]).
  virtual void ActGreedy(const double* obs, double* env_action) = 0;
  virtual void set_reward_fn(RewardFn fn) = 0;
  // The policy's entropy weight: the fixed coefficient (TRPO, PPO) or SAC's current alpha.
  virtual double entropy_coef() const = 0;
  // Executes a + std N(0, I) while storing the pre-noise a (VILD's Sigma^{1/2}); 0 (default): a itself.
  virtual void set_execution_noise(double stddev) = 0;
  // Everything to resume bit-identically: algorithm, training env and collector state.
  virtual void Save(torch::serialize::OutputArchive& archive) const = 0;
  virtual void Load(torch::serialize::InputArchive& archive) = 0;
  // The policy alone, with what `LoadPolicy` needs to rebuild it (algo, dims, architecture).
  virtual void SavePolicy(torch::serialize::OutputArchive& archive) const = 0;
  // Warm start from a policy file (`vild rl --init-policy`): the policy's weights only (SAC: and its target
  // copy); value net, critics, optimizers and counters stay fresh. Throws std::invalid_argument naming `path`
  // when the file's policy family (Gaussian: trpo/ppo; squashed: sac), dims, hidden sizes or activation differ.
  virtual void InitPolicy(const std::string& path) = 0;
};

// A policy loaded for evaluation: greedy actions in env units.
class PolicyRunner {
 public:
  virtual ~PolicyRunner() = default;
  virtual void ActGreedy(const double* obs, double* env_action) = 0;
  // The policy's action in its own [-1, 1] units: a sample (the rollout action) or the greedy one.
  virtual void Act(const double* obs, bool deterministic, at::Generator& gen, double* unit_action) = 0;
};

// Reads a file written by SavePolicy (via SavePolicyFile); checks it matches `spec`.
std::unique_ptr<PolicyRunner> LoadPolicyFile(const std::string& path, const EnvSpec& spec);
// Writes agent.SavePolicy to `path` atomically (temporary file, then rename).
void SavePolicyFile(const Agent& agent, const std::string& path);
// The bytes SavePolicyFile would write, and a runner made from them: a snapshot of the policy that another
// thread can evaluate while the agent trains on (`what` names the source in errors).
std::string SerializePolicy(const Agent& agent);
std::unique_ptr<PolicyRunner> PolicyFromBytes(const std::string& bytes, const EnvSpec& spec, const std::string& what);

struct AgentConfigs {
  TrpoConfig trpo;
  PpoConfig ppo;
  SacConfig sac;
};

// algo: "trpo" | "ppo" | "sac"; throws std::invalid_argument naming an unknown algo.
std::unique_ptr<Agent> MakeAgent(const std::string& algo, std::unique_ptr<Env> env, const AgentConfigs& configs,
                                 uint64_t seed);

// Env state <-> archive (physics, RNG, counters), used by agents and the trainer for checkpoints.
void WriteEnvState(torch::serialize::OutputArchive& archive, const std::string& key, const EnvState& state);
EnvState ReadEnvState(torch::serialize::InputArchive& archive, const std::string& key);

// Mean and standard error (population std / sqrt(n), as the reference code logs) of greedy returns on
// `episodes` episodes of `env`, which is not reseeded (successive evaluations see new start states).
struct EvalResult {
  double mean_return = 0.0;
  double std_error = 0.0;
  double mean_length = 0.0;
  std::vector<double> returns;
  std::vector<int64_t> lengths;  // steps per episode
  std::vector<bool> truncated;   // the episode ended at the time limit, not by the env's own termination
};
EvalResult EvaluateGreedy(const std::function<void(const double*, double*)>& act, Env& env, int episodes);

}  // namespace vild::rl
