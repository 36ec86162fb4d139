#pragma once
// Helpers for the parity tests: the original gym 0.10.5 models, loaded for comparison only.

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "vild/envs/mujoco/mujoco_env.h"

namespace vild::testing_util {

using ModelPtr = std::unique_ptr<mjModel, decltype(&mj_deleteModel)>;

// Folder of the gym reference files (CMake cache VILD_GYM_ASSETS_DIR, or env var VILD_GYM_ASSETS).
std::string GymAssetsDir();
// The gym file for a task: hopper/walker2d from gym_0.24.1_pos_fix (the 0.10.5 files do not load in 2.2.2).
std::string GymXmlPath(const MujocoTask& task);
// Compiles the gym model; legacy inertia applied when asked (the same §1.5 rule as the library).
ModelPtr LoadGymModel(const MujocoTask& task, InertiaMode inertia);

}  // namespace vild::testing_util
