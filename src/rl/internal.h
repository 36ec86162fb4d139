#pragma once
// Helpers shared by the RL algorithms' implementations (not part of the public API).

#include <sstream>
#include <stdexcept>
#include <vector>

#include <torch/torch.h>

namespace vild::rl::internal {

// Throws std::invalid_argument("<prefix>.<field> must be <expectation>, got <value>") unless `ok`.
template <typename T>
void Require(const char* prefix, bool ok, const char* field, const T& value, const char* expectation) {
  if (!ok) {
    std::ostringstream msg;
    msg << prefix << "." << field << " must be " << expectation << ", got " << value;
    throw std::invalid_argument(msg.str());
  }
}

inline std::vector<float> ToFloatVector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

}  // namespace vild::rl::internal
