#pragma once
// Environments by id, as gym's registry: `MakeEnv("HalfCheetah-v2")`.

#include <memory>
#include <string>
#include <vector>

#include "vild/env/env.h"
#include "vild/envs/mujoco/mujoco_env.h"

namespace vild {

// Construction options shared by all ids; each env uses the ones that apply to it.
struct EnvOptions {
  InertiaMode inertia = InertiaMode::kLegacy;  // MuJoCo tasks: legacy 1.50 inertia (v2 default) or 2.2.2
  PhysicsOptions physics;                       // MuJoCo tasks: mjOption variants; ignored by the others
};

// Parses "legacy" / "modern"; throws std::invalid_argument naming the value.
InertiaMode ParseInertiaMode(const std::string& name);

// Registered ids in registration order.
const std::vector<std::string>& RegisteredEnvIds();
bool IsRegisteredEnv(const std::string& id);
// Throws std::invalid_argument listing the known ids when `id` is unknown.
std::unique_ptr<Env> MakeEnv(const std::string& id, const EnvOptions& options = {});
EnvSpec GetEnvSpec(const std::string& id, const EnvOptions& options = {});

}  // namespace vild
