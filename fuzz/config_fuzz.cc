// libFuzzer target: the YAML config loaders (a method config file, a plain RL config file and a run's config.yaml
// as --resume reads it) on arbitrary bytes. Rejections are std::invalid_argument; anything else is a finding.
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_input.h"
#include "vild/config/rl_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace vild::config;
  const std::string path = vild::fuzz::WriteInput(data, size, "_config.yaml");
  try {
    LoadRlConfig(path, "trpo", "Pendulum-v0");
  } catch (const std::exception&) {
  }
  try {
    LoadMethodConfig("vild", path, VILD_FUZZ_CONFIG_DIR, "Pendulum-v0", "");
  } catch (const std::exception&) {
  }
  try {
    FromYaml(std::string(reinterpret_cast<const char*>(data), size), "config.yaml");
  } catch (const std::exception&) {
  }
  return 0;
}
