#pragma once
// One run set-up path for `vild rl` and `vild train` (and the tests): config resolution, the demonstrations,
// the envs, the agent, the reward learner and the trainer, wired together and ready to Run.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vild/config/rl_config.h"
#include "vild/data/dataset.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"
#include "vild/rl/trainer.h"

namespace vild::il {

struct RunRequest {
  std::string method;   // "": plain RL on the env reward (`vild rl`); else an imitation method
  std::string rl;       // trpo | ppo | sac; "": the method config's choice for the env
  std::string env;
  std::string demos;    // dataset file (imitation methods)
  uint64_t seed = 0;
  std::string out;      // run directory ("" with resume: the resumed one)
  std::string config;   // the config file; "": configs/<method>.yaml (or configs/<rl>.yaml for plain RL)
  std::string config_dir;  // where configs/ lives
  std::vector<std::string> overrides;  // key=value, applied in order
  std::string resume;   // a run directory to continue from its checkpoint
  std::string init_policy;  // absolute path of a policy file to warm-start from
};

class Run {
 public:
  virtual ~Run() = default;
  virtual const config::RlRunConfig& config() const = 0;
  virtual rl::Trainer& trainer() = 0;
  virtual bool resumed() const = 0;
  virtual double Pretrain() = 0;  // the method's pre-training (VILD: q_psi's mean); NaN when it has none
  virtual Vild& vild() = 0;
  virtual VildHooks& hooks() = 0;
  virtual const data::Dataset& demos() const = 0;
};

std::unique_ptr<Run> SetUpRun(const RunRequest& request);

}  // namespace vild::il
