#include "vild/envs/mujoco/assets.h"

#include <stdexcept>

namespace vild {

const EmbeddedFile& FindEmbeddedAsset(const std::string& name) {
  std::string known;
  for (const EmbeddedFile& f : EmbeddedAssets()) {
    if (name == f.name) return f;
    known += (known.empty() ? "" : ", ") + std::string(f.name);
  }
  throw std::invalid_argument("unknown embedded asset '" + name + "'; known: " + known);
}

}  // namespace vild
