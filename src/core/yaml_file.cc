#include "vild/core/yaml_file.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace vild {

YAML::Node LoadYamlMapping(const std::string& path, const std::string& what, const std::string& mapping_hint) {
  namespace fs = std::filesystem;
  const std::string name = what + " " + path;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw std::invalid_argument(name + " does not exist");
  if (fs::is_directory(path, ec)) throw std::invalid_argument(name + " is a directory, not a YAML file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  if (!in || !(buffer << in.rdbuf())) {
    if (in && fs::file_size(path, ec) == 0) throw std::invalid_argument(name + " is empty");
    throw std::invalid_argument(name + " is unreadable");
  }
  const std::string text = buffer.str();
  for (size_t i = 0; i < text.size(); ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u == 0 || (u < 0x20 && u != '\t' && u != '\n' && u != '\r')) {
      throw std::invalid_argument(name + " is not a YAML text file (byte " + std::to_string(u) + " at offset " +
                                  std::to_string(i) + ")");
    }
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(name + ": " + e.what());
  }
  if (root.IsNull()) throw std::invalid_argument(name + " is empty (no keys)");
  if (!root.IsMap()) throw std::invalid_argument(name + " must be a mapping (" + mapping_hint + ")");
  return root;
}

}  // namespace vild
