#pragma once
// Generalised advantage estimation over one env's steps in time order (Schulman et al. 2016), with the
// time-limit convention made explicit: truncated steps bootstrap from the final observation unless
// `timeout_as_terminal` (the VILD reference code's rule: every episode end has mask 0).

#include <vector>

namespace vild::rl {

struct GaeResult {
  std::vector<float> advantages;  // (T)
  std::vector<float> returns;     // (T): TD(lambda) targets A + V(s_t)
};

// rewards, values (T): r_t and V(s_t). next_values (T): V(s_{t+1}) for steps that do not end an episode,
// V(final observation) for truncated steps; ignored where terminated. episode_end (T): terminated or
// truncated. The last step, if it ends no episode, bootstraps from next_values[T-1].
GaeResult ComputeGae(const std::vector<float>& rewards, const std::vector<float>& values,
                     const std::vector<float>& next_values, const std::vector<uint8_t>& terminated,
                     const std::vector<uint8_t>& truncated, double gamma, double lambda, bool timeout_as_terminal);

}  // namespace vild::rl
