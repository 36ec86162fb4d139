#pragma once
// The five gym v2 MuJoCo tasks (environments.md §2): observation layout, reward terms, termination and
// reset noise of gym 0.10.5.

#include <memory>

#include "vild/envs/mujoco/mujoco_env.h"

namespace vild {

const MujocoTask& HalfCheetahTask();
const MujocoTask& AntTask();
const MujocoTask& Walker2dTask();
const MujocoTask& HopperTask();
const MujocoTask& HumanoidTask();

std::unique_ptr<MujocoEnv> MakeHalfCheetah(const MujocoOptions& options = {});
std::unique_ptr<MujocoEnv> MakeAnt(const MujocoOptions& options = {});
std::unique_ptr<MujocoEnv> MakeWalker2d(const MujocoOptions& options = {});
std::unique_ptr<MujocoEnv> MakeHopper(const MujocoOptions& options = {});
std::unique_ptr<MujocoEnv> MakeHumanoid(const MujocoOptions& options = {});

}  // namespace vild
