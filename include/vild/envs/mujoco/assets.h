#pragma once
// The project's MJCF models, compiled into the library (generated from assets/mujoco/ at build time).

#include <cstddef>
#include <string>
#include <vector>

namespace vild {

struct EmbeddedFile {
  const char* name;  // file name, e.g. "half_cheetah.xml"
  const char* text;  // file contents
  size_t size;       // bytes
};

const std::vector<EmbeddedFile>& EmbeddedAssets();
// The contents of an embedded asset; throws std::invalid_argument listing the known names.
const EmbeddedFile& FindEmbeddedAsset(const std::string& name);

}  // namespace vild
