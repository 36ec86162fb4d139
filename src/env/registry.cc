#include "vild/env/registry.h"

#include <functional>
#include <stdexcept>
#include <utility>

#include "vild/envs/box2d/lunar_lander.h"
#include "vild/envs/classic/pendulum.h"
#include "vild/envs/mujoco/tasks.h"

namespace vild {

namespace {

using Factory = std::function<std::unique_ptr<Env>(const EnvOptions&)>;

MujocoOptions ToMujoco(const EnvOptions& o) { return MujocoOptions{o.inertia, o.physics}; }

const std::vector<std::pair<std::string, Factory>>& Registry() {
  static const std::vector<std::pair<std::string, Factory>> registry = {
      {"HalfCheetah-v2", [](const EnvOptions& o) { return MakeHalfCheetah(ToMujoco(o)); }},
      {"Ant-v2", [](const EnvOptions& o) { return MakeAnt(ToMujoco(o)); }},
      {"Walker2d-v2", [](const EnvOptions& o) { return MakeWalker2d(ToMujoco(o)); }},
      {"Hopper-v2", [](const EnvOptions& o) { return MakeHopper(ToMujoco(o)); }},
      {"Humanoid-v2", [](const EnvOptions& o) { return MakeHumanoid(ToMujoco(o)); }},
      {"Pendulum-v0", [](const EnvOptions&) { return std::make_unique<Pendulum>(); }},
      {"LunarLanderContinuous-v2", [](const EnvOptions&) { return std::make_unique<LunarLander>(); }},
  };
  return registry;
}

}  // namespace

InertiaMode ParseInertiaMode(const std::string& name) {
  if (name == "legacy") return InertiaMode::kLegacy;
  if (name == "modern") return InertiaMode::kModern;
  throw std::invalid_argument("inertia mode '" + name + "' is unknown; expected 'legacy' or 'modern'");
}

const std::vector<std::string>& RegisteredEnvIds() {
  static const std::vector<std::string> ids = [] {
    std::vector<std::string> out;
    for (const auto& entry : Registry()) out.push_back(entry.first);
    return out;
  }();
  return ids;
}

bool IsRegisteredEnv(const std::string& id) {
  for (const auto& entry : Registry()) {
    if (entry.first == id) return true;
  }
  return false;
}

std::unique_ptr<Env> MakeEnv(const std::string& id, const EnvOptions& options) {
  for (const auto& entry : Registry()) {
    if (entry.first == id) return entry.second(options);
  }
  std::string known;
  for (const std::string& k : RegisteredEnvIds()) known += (known.empty() ? "" : ", ") + k;
  throw std::invalid_argument("unknown env id '" + id + "'; known ids: " + known);
}

EnvSpec GetEnvSpec(const std::string& id, const EnvOptions& options) { return MakeEnv(id, options)->spec(); }

}  // namespace vild
