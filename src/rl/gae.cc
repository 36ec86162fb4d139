#include "vild/rl/gae.h"

#include <stdexcept>

namespace vild::rl {

GaeResult ComputeGae(const std::vector<float>& rewards, const std::vector<float>& values,
                     const std::vector<float>& next_values, const std::vector<uint8_t>& terminated,
                     const std::vector<uint8_t>& truncated, double gamma, double lambda, bool timeout_as_terminal) {
  const size_t n = rewards.size();
  if (values.size() != n || next_values.size() != n || terminated.size() != n || truncated.size() != n) {
    throw std::invalid_argument("ComputeGae: rewards, values, next_values, terminated and truncated must have "
                                "the same length " + std::to_string(n));
  }
  GaeResult out;
  out.advantages.assign(n, 0.0f);
  out.returns.assign(n, 0.0f);
  double carried = 0.0;  // A_{t+1}
  for (size_t i = n; i-- > 0;) {
    const bool ended = terminated[i] || truncated[i];
    const bool bootstrap = !terminated[i] && !(truncated[i] && timeout_as_terminal);
    const double delta = rewards[i] + (bootstrap ? gamma * next_values[i] : 0.0) - values[i];
    carried = delta + (ended ? 0.0 : gamma * lambda * carried);  // an episode end cuts the recursion
    out.advantages[i] = static_cast<float>(carried);
    out.returns[i] = static_cast<float>(carried + values[i]);
  }
  return out;
}

}  // namespace vild::rl
