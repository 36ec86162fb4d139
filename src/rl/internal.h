#pragma once
// Helpers shared by the RL algorithms' implementations (not part of the public API).

#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "vild/core/rng.h"
#include "vild/nn/policies.h"

namespace vild::rl::internal {

// Throws std::invalid_argument("<prefix>.<field> must be <expectation>, got <value>") unless `ok`.
template <typename T>
void Require(const char* prefix, bool ok, const char* field, const T& value, const std::string& expectation) {
  if (!ok) {
    std::ostringstream msg;
    msg << prefix << "." << field << " must be " << expectation << ", got " << value;
    throw std::invalid_argument(msg.str());
  }
}

// The Gaussian policies' log-std settings (TRPO, PPO): the floor inside the clamp range, the start above the floor.
inline void RequireLogStd(const char* prefix, double log_std_min, double log_std_init) {
  std::ostringstream range;  // the clamp range itself, so the message cannot drift from the constants
  range << "in [" << nn::kLogStdMin << ", " << nn::kLogStdMax << ")";
  Require(prefix, log_std_min >= nn::kLogStdMin && log_std_min < nn::kLogStdMax, "log_std_min", log_std_min,
          range.str());
  Require(prefix, log_std_init >= log_std_min, "log_std_init", log_std_init, ">= log_std_min");
}

inline std::vector<float> ToFloatVector(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous().to(torch::kFloat32);
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

// A module or optimizer as a named sub-archive of `archive`, and back (checkpoints).
template <typename Saveable>
void WriteSub(torch::serialize::OutputArchive& archive, const std::string& key, const Saveable& object) {
  torch::serialize::OutputArchive sub;
  object.save(sub);
  archive.write(key, sub);
}
template <typename Loadable>
void ReadSub(torch::serialize::InputArchive& archive, const std::string& key, Loadable& object) {
  torch::serialize::InputArchive sub;
  archive.read(key, sub);
  object.load(sub);
}

// A vild::Rng's state as a (4) int64 tensor in `archive`, and back.
inline void WriteRng(torch::serialize::OutputArchive& archive, const std::string& key, const Rng& rng) {
  std::vector<int64_t> s(4);
  for (size_t i = 0; i < 4; ++i) s[i] = static_cast<int64_t>(rng.state()[i]);
  archive.write(key, torch::tensor(s, torch::kInt64));
}
inline void ReadRng(torch::serialize::InputArchive& archive, const std::string& key, Rng& rng) {
  torch::Tensor t;
  archive.read(key, t);
  Rng::State s;
  for (size_t i = 0; i < 4; ++i) s[i] = static_cast<uint64_t>(t[static_cast<int64_t>(i)].item<int64_t>());
  rng.set_state(s);
}

}  // namespace vild::rl::internal
