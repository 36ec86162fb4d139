#pragma once
// The method registry behind `vild train --algo NAME`: each imitation method is one file under src/il/methods/
// that registers itself (VILD_REGISTER_METHOD); nothing else learns its name. An online method makes a reward
// learner for the RL inner loop; an offline one (BC, BC-D, Co-teaching) makes an agent that trains from the
// demonstrations alone, driven by the same trainer (one "step" = one gradient step).

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "vild/config/rl_config.h"
#include "vild/data/dataset.h"
#include "vild/env/env.h"
#include "vild/rl/agent.h"
#include "vild/rl/reward_learner.h"

namespace vild::il {

// What a method's factory gets.
struct MethodSetup {
  const config::RlRunConfig& config;  // resolved: disc.activation is no longer "auto"
  const data::Dataset& demos;         // outlives the learner or agent
  EnvSpec spec;                       // the task's (without any context the run appends)
  std::string out_dir;                // "" for no files
};

struct Method {
  std::string name;
  std::string summary;
  bool offline = false;
  std::function<std::unique_ptr<config::MethodOptions>()> options;  // its `<name>.*` keys; null: none
  std::function<void(config::RlRunConfig&)> defaults;             // before the config file (e.g. GAIL's loss)
  std::function<int(const config::RlRunConfig&)> contexts;         // per-episode contexts to append; null: none
  // The demonstrations as the method wants them (VILD: the reference's next-state pairing, K = N); null: as read.
  std::function<data::Dataset(const config::RlRunConfig&, data::Dataset)> prepare_demos;
  std::function<std::unique_ptr<rl::RewardLearner>(const MethodSetup&)> learner;  // online methods
  std::function<std::unique_ptr<rl::Agent>(const MethodSetup&)> agent;           // offline methods
};

bool RegisterMethod(Method method);
// Throws std::invalid_argument listing the registered names when `name` is unknown.
const Method& FindMethod(const std::string& name);
std::vector<std::string> MethodNames();  // registration order is not fixed: sorted

}  // namespace vild::il

#define VILD_REGISTER_METHOD_CAT2(a, b) a##b
#define VILD_REGISTER_METHOD_CAT(a, b) VILD_REGISTER_METHOD_CAT2(a, b)
// At namespace scope in a method's file: VILD_REGISTER_METHOD(MakeGail()).
#define VILD_REGISTER_METHOD(expr) \
  static const bool VILD_REGISTER_METHOD_CAT(kRegistered_, __LINE__) = ::vild::il::RegisterMethod(expr)
