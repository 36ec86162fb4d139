#include "vild/il/method.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace vild::il {

namespace {

std::map<std::string, Method>& Registry() {
  static std::map<std::string, Method> registry;  // built during static initialisation, read-only afterwards
  return registry;
}

}  // namespace

bool RegisterMethod(Method method) {
  const std::string name = method.name;
  if (!Registry().emplace(name, std::move(method)).second) {
    throw std::logic_error("imitation method '" + name + "' is registered twice");
  }
  return true;
}

const Method& FindMethod(const std::string& name) {
  const auto it = Registry().find(name);
  if (it == Registry().end()) {
    std::string known;
    for (const std::string& n : MethodNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("--algo '" + name + "' is unknown; expected one of: " + known);
  }
  return it->second;
}

std::vector<std::string> MethodNames() {
  std::vector<std::string> names;
  for (const auto& kv : Registry()) names.push_back(kv.first);
  return names;
}

}  // namespace vild::il
