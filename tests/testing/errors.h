#pragma once
// The message of the exception `f` throws ("" if none), for tests that check what an error names.

#include <exception>
#include <functional>
#include <string>

namespace vild::testing_util {

inline std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace vild::testing_util
