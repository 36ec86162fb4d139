#pragma once
// Run configuration for `vild rl`: algorithm hyper-parameters from per-algorithm YAML files keyed by env id
// (the RL-Zoo convention), then `key=value` overrides; every key and value is checked and named on error.

#include <cstdint>
#include <string>
#include <vector>

#include "vild/config/fields.h"
#include "vild/il/discriminator.h"
#include "vild/il/vild.h"
#include "vild/rl/agent.h"
#include "vild/rl/trainer.h"

namespace vild::config {

struct RlRunConfig {
  std::string algo;  // trpo | ppo | sac
  std::string env;   // registry id
  uint64_t seed = 0;
  std::string inertia = "legacy";  // MuJoCo inertia mode
  std::string physics;             // MuJoCo mjOption variants, "key=value,..." (ParsePhysicsOptions); "" = the model's
  std::string init_policy;         // policy file to warm-start from (`vild rl --init-policy`); "" = fresh init
  rl::TrainerConfig trainer;
  rl::AgentConfigs agent;
  // Imitation learning (`vild train`): il names the method (il/method.h); it adds the demos path, the shared
  // discriminator's `disc.*` keys and the method's own `<method>.*` keys.
  std::string il;     // "" (plain RL) | a registered method: vild, gail, airl, ...
  std::string demos;  // dataset file
  il::DiscriminatorConfig disc;
  il::VildConfig vild;   // VILD's `vild.*` keys (its disc member is set from `disc` at run set-up)
  OptionsPtr options;    // the other methods' `<method>.*` keys
};

// Defaults for `algo` on `env`: the struct defaults, then the file's `default:` section, then its `<env>:`
// section. A missing file is an error; unknown keys or bad values name the file, section, key and value.
RlRunConfig LoadRlConfig(const std::string& yaml_path, const std::string& algo, const std::string& env);
// `vild train`: the RL algorithm is `rl` if given, else the file's `rl:` key for `env` (or its default
// section's, or trpo); its hyper-parameters come from `<rl_config_dir>/<rl>.yaml`, then the VILD file's
// `default:` and `<env>:` sections override RL keys and the nested `vild:` keys (vild.loss, ...).
RlRunConfig LoadVildConfig(const std::string& vild_yaml, const std::string& rl_config_dir, const std::string& env,
                           const std::string& rl);
// The same for any registered method: its defaults, then `method_yaml`'s sections (`disc:` and `<method>:` keys).
RlRunConfig LoadMethodConfig(const std::string& method, const std::string& method_yaml,
                             const std::string& rl_config_dir, const std::string& env, const std::string& rl);
// Applies "key=value" (the algorithm's field names, or trainer keys steps / eval_every / eval_episodes /
// checkpoint_every, or inertia); throws std::invalid_argument naming the key or value.
void ApplyOverride(RlRunConfig& config, const std::string& assignment);
// The key ApplyOverride sets for "key=value" (trimmed), or "" when the assignment has no '='.
std::string OverrideKey(const std::string& assignment);
// The resolved configuration as YAML (written into the run directory).
std::string ToYaml(const RlRunConfig& config);
// Parses a YAML dump written by ToYaml back (used by --resume).
RlRunConfig FromYaml(const std::string& yaml_text, const std::string& origin);

}  // namespace vild::config
