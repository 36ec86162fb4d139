#pragma once
// One run set-up path for `vild rl` and `vild train` (and the tests): config resolution, the demonstrations,
// the envs and their wrappers, the agent, the reward learner and the trainer, wired together and ready to Run.

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vild/config/rl_config.h"
#include "vild/data/dataset.h"
#include "vild/rl/reward_learner.h"
#include "vild/rl/trainer.h"

namespace vild::il {

struct RunRequest {
  std::string method;   // "": plain RL on the env reward (`vild rl`); else a registered imitation method
  std::string rl;       // trpo | ppo | sac; "": the method config's choice for the env (plain RL: trpo)
  std::string env;
  std::string demos;    // dataset file (imitation methods)
  uint64_t seed = 0;
  std::string out;      // run directory ("" with resume: the resumed one)
  std::string config;   // the config file; "": configs/<method>.yaml (plain RL: configs/<rl>.yaml)
  std::string config_dir;  // the folder of the shipped configs
  std::vector<std::string> overrides;  // key=value, applied in order
  std::string resume;   // a run directory to continue from its checkpoint
  std::string init_policy;  // absolute path of a policy file to warm-start from
  // Data-parallel workers (not owned; null or one worker: a single process). Every rank sets up the same run;
  // rank 0 alone creates and writes the run directory, the others read it (resume). Rank r > 0 seeds its agent
  // and training env with SeedFor(seed, r); the reward learner keeps the run's seed on every rank.
  rl::Collective* comm = nullptr;
};

class Run {
 public:
  virtual ~Run() = default;
  virtual const config::RlRunConfig& config() const = 0;
  virtual rl::Trainer& trainer() = 0;
  virtual bool resumed() const = 0;
  // The method's pre-training (VILD: q_psi's mean) on a fresh run; NaN when it has none or the run resumed.
  virtual double Pretrain() = 0;
  virtual rl::RewardLearner* learner() = 0;  // nullptr for plain RL and offline methods
  virtual const data::Dataset& demos() const = 0;  // empty for plain RL
};

// Throws std::invalid_argument naming the flag, file, key or value that is wrong.
std::unique_ptr<Run> SetUpRun(const RunRequest& request);

// What a run leaves when it ends, beside the trainer's files: report.json (final, best and last-100 evaluation
// returns beside the demonstrators', the method, env, seed), and for a method that ranks the demonstrators
// (VILD, BC-D) demonstrator_quality.json. FinishRun writes both (atomically) after trainer().Run and returns what
// it wrote, for the CLI to print and the Python module to return.
struct RunOutcome {
  double final_eval = NAN, last100 = NAN, best_eval = NAN;
  size_t last_count = 0;        // evaluations in last100 (up to 100)
  int known_demonstrators = 0;  // with a stored return
  double best_demonstrator = NAN, mean_demonstrator = NAN;
  std::string quality_table;    // the ranking as a text table; "" when the method ranks none
  std::string report_json;      // report.json's text
};
RunOutcome FinishRun(Run& run);

// The resolved configuration a run wrote into its directory (for --resume); names the file when missing.
config::RlRunConfig ReadRunConfig(const std::string& run_dir);

}  // namespace vild::il
