#pragma once
// A small valid Dataset for the data tests: K demonstrators, `episodes` episodes each of `length` rows,
// distinct deterministic values in every field (row i, column j: obs = i + j / 10, action = -(i + j / 100)).

#include <cstdint>
#include <string>
#include <vector>

#include "vild/data/dataset.h"

namespace vild::testing_util {

inline data::Dataset MakeDataset(int32_t k_count = 2, int32_t episodes = 2, int32_t length = 4, int64_t obs_dim = 3,
                                 int64_t act_dim = 2, bool next = true, bool rewards = true) {
  data::Dataset d;
  d.meta.env_id = "Test-v0";
  d.meta.obs_dim = obs_dim;
  d.meta.act_dim = act_dim;
  d.meta.source = "test";
  for (int32_t k = 0; k < k_count; ++k) {
    d.demonstrators.push_back({"demo_" + std::to_string(k), "gaussian", 0.1 * (k + 1), std::nullopt});
  }
  int32_t e = 0;
  int64_t i = 0;
  for (int32_t k = 0; k < k_count; ++k) {
    for (int32_t ep = 0; ep < episodes; ++ep, ++e) {
      for (int32_t t = 0; t < length; ++t, ++i) {
        for (int64_t j = 0; j < obs_dim; ++j) d.observations.push_back(static_cast<float>(i) + 0.1f * j);
        for (int64_t j = 0; j < act_dim; ++j) d.actions.push_back(-(static_cast<float>(i) + 0.01f * j));
        if (next) {
          for (int64_t j = 0; j < obs_dim; ++j) d.next_observations.push_back(static_cast<float>(i) + 0.5f + 0.1f * j);
        }
        d.demonstrator.push_back(k);
        d.episode.push_back(e);
        d.step.push_back(t);
        const bool last = t + 1 == length;
        d.terminated.push_back(last && ep % 2 == 0 ? 1 : 0);
        d.truncated.push_back(last && ep % 2 == 1 ? 1 : 0);
        if (rewards) d.rewards.push_back(0.25 * static_cast<double>(i));
      }
    }
  }
  return d;
}

}  // namespace vild::testing_util
