#pragma once
// An RL algorithm bound to its training env: the seam the trainer drives. An iteration is Collect (TRPO/PPO: one
// batch of >= min_batch_steps ending at an episode end; SAC: one env step, plus a replay mini-batch when an update
// is due), then, when an update is due, Learn on those transitions, whose rewards a reward learner
// (rl/reward_learner.h) may have replaced in between.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "vild/env/env.h"
#include "vild/rl/ppo.h"
#include "vild/rl/reward_learner.h"
#include "vild/rl/sac.h"
#include "vild/rl/trpo.h"

namespace vild::rl {

struct IterationResult {
  int64_t steps = 0;                     // env steps taken in this iteration
  Metrics metrics;                       // train/* keys of the update (empty if none ran)
  std::vector<double> episode_returns;   // true env returns of the episodes that ended
  std::vector<int64_t> episode_lengths;
};

// What Collect did, and the transitions an update is due on (none: SAC before update_after).
struct Collected {
  int64_t steps = 0;                     // env steps taken
  std::vector<double> episode_returns;   // true env returns of the episodes that ended
  std::vector<int64_t> episode_lengths;
  std::optional<Experience> experience;
};

class Agent : public PolicyDensity {
 public:
  ~Agent() override = default;
  virtual const std::string& algo() const = 0;
  virtual Collected Collect() = 0;
  // One update on the transitions of the last Collect, with `experience.rewards` as their rewards.
  virtual Metrics Learn(const Experience& experience) = 0;
  // Collect, then Learn on the env's rewards (plain RL).
  IterationResult Iterate();
  // The train/* keys Iterate reports (fixed per algorithm: the progress.csv columns).
  virtual std::vector<std::string> MetricKeys() const = 0;
  // The greedy (test) action for one observation, in the units of the agent's env (scaled from [-1, 1]; an env
  // wrapped in RescaleAction has [-1, 1] itself). A policy file's runner acts in the task's units.
  virtual void ActGreedy(const double* obs, double* env_action) = 0;
  // At each evaluation point and after a resume from the checkpoint at `steps` (an offline method's own logs).
  virtual void OnEvaluate(int64_t steps) { (void)steps; }
  virtual void OnResume(int64_t steps) { (void)steps; }
  // The policy's entropy weight: the fixed coefficient (TRPO, PPO) or SAC's current alpha.
  virtual double entropy_coef() const = 0;
  // Data-parallel training (issue 34): this worker of `comm` collects its 1/R share of each batch on its own env
  // and the update combines all shares. Throws std::invalid_argument for an algorithm without a data-parallel
  // update (PPO, SAC: run their seeds as separate jobs, `mpirun vild sweep`).
  virtual void set_collective(Collective* comm);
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

// A squashed (SAC-style, greedy action tanh(mean)) policy as a policy archive: what SAC's SavePolicy writes, and the
// offline methods' (their `algo` names the method; the file's family says squashed).
void WriteSquashedPolicy(torch::serialize::OutputArchive& archive, const std::string& algo, const EnvSpec& spec,
                         const std::vector<int64_t>& hidden, const std::string& activation,
                         const nn::SquashedGaussianPolicyImpl& policy);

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
  std::vector<double> context_means;  // per context (EvaluatePerContext), else empty
};
EvalResult EvaluateGreedy(const std::function<void(const double*, double*)>& act, Env& env, int episodes);
// `episodes` greedy episodes for each context of the EpisodeContext inside `env` in turn (InfoGAIL's protocol):
// mean_return is the mean over contexts, std_error the standard error of the context means.
EvalResult EvaluatePerContext(const std::function<void(const double*, double*)>& act, Env& env, int episodes);

}  // namespace vild::rl
