#pragma once
// The point task's proportional expert (a = clamp(-5 x, -1, 1)), for generating demonstrations in tests.

#include <algorithm>
#include <string>

#include "vild/data/generator.h"

namespace vild::testing_util {

class PointExpert final : public data::Expert {
 public:
  void Seed(uint64_t) override {}
  void Act(const double* obs, double* a) override {
    for (int i = 0; i < 2; ++i) a[i] = std::clamp(-5.0 * obs[i], -1.0, 1.0);
  }
  std::string name() const override { return "point-expert"; }
};

}  // namespace vild::testing_util
