#pragma once
// Test-name generator for suites parameterised by env id ("HalfCheetah-v2" -> "HalfCheetah_v2").

#include <string>

#include <gtest/gtest.h>

namespace vild::testing_util {

inline std::string EnvIdName(const testing::TestParamInfo<std::string>& p) {
  std::string name = p.param;
  for (char& c : name) {
    if (c == '-') c = '_';
  }
  return name;
}

}  // namespace vild::testing_util
