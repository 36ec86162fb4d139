#pragma once
// A YAML file's root mapping, with errors that name the file: missing, a directory, unreadable, binary, empty,
// malformed or not a mapping. Shared by the run configs (vild_learn) and the sweep grids (vild_exp).

#include <string>

#include <yaml-cpp/yaml.h>

namespace vild {

// `what` names the file in messages ("config file", "grid file"); `mapping_hint` says what the mapping holds
// ("default:, <env id>:"). Throws std::invalid_argument "<what> <path> ...".
YAML::Node LoadYamlMapping(const std::string& path, const std::string& what, const std::string& mapping_hint);

}  // namespace vild
