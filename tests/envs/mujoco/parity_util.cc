#include "parity_util.h"

#include <cstdlib>
#include <stdexcept>

#include "vild/envs/mujoco/legacy_inertia.h"

namespace vild::testing_util {

std::string GymAssetsDir() {
  if (const char* dir = std::getenv("VILD_GYM_ASSETS")) return dir;
  return VILD_GYM_ASSETS_DIR;
}

std::string GymXmlPath(const MujocoTask& task) {
  const std::string dir = GymAssetsDir();
  if (task.asset == "hopper.xml" || task.asset == "walker2d.xml") return dir + "/gym_0.24.1_pos_fix/" + task.asset;
  return dir + "/" + task.asset;
}

ModelPtr LoadGymModel(const MujocoTask& task, InertiaMode inertia) {
  char error[1000] = "";
  const std::string path = GymXmlPath(task);
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m == nullptr) throw std::runtime_error("cannot load gym reference model " + path + ": " + error);
  if (inertia == InertiaMode::kLegacy) ApplyLegacyInertia(m, task.total_mass);
  return ModelPtr(m, mj_deleteModel);
}

}  // namespace vild::testing_util
