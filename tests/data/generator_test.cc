#include "vild/data/generator.h"

#include <algorithm>
#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "../testing/point_env.h"

namespace vild::data {
namespace {

using testing_util::PointEnv;

// Deterministic proportional controller on the point task: a = clip(-5 x, -1, 1).
class PointExpert final : public Expert {
 public:
  void Seed(uint64_t) override {}
  void Act(const double* obs, double* a) override {
    for (int i = 0; i < 2; ++i) a[i] = std::clamp(-5.0 * obs[i], -1.0, 1.0);
  }
  std::string name() const override { return "point"; }
};

Dataset Generate(const std::vector<double>& levels, int64_t pairs, const std::string& noise = "gaussian") {
  PointExpert expert;
  PointEnv env;
  GeneratorConfig g;
  g.levels = levels;
  g.min_pairs = pairs;
  g.noise = noise;
  return GenerateDemonstrations(g, expert, env);
}

TEST(GeneratorTest, EveryLevelRunsWholeEpisodesToAtLeast120PairsAndStartsFromTheSameState) {
  const Dataset d = Generate({0.0, 0.5, 2.0}, 120);
  const auto ranges = d.DemonstratorRanges();
  ASSERT_EQ(ranges.size(), 3u);
  for (const auto& r : ranges) {
    EXPECT_EQ(r.size(), 150) << "3 whole 50-step episodes";
    EXPECT_EQ(d.truncated[static_cast<size_t>(r.end - 1)], 1);
    // Reseeded per level: the first state is the same for every demonstrator.
    EXPECT_EQ(d.observations[static_cast<size_t>(2 * r.begin)], d.observations[0]);
    EXPECT_EQ(d.observations[static_cast<size_t>(2 * r.begin + 1)], d.observations[1]);
  }
  EXPECT_EQ(d.demonstrators[1].name, "gaussian_0.50");
  EXPECT_EQ(*d.demonstrators[2].noise_level, 2.0);
}

TEST(GeneratorTest, StoresTheUnclippedActionNextToTheStateItWasTakenIn) {
  const Dataset d = Generate({0.0, 2.0}, 50);
  float max_abs = 0;
  for (int64_t i = 0; i < d.size(); ++i) {
    const auto row = static_cast<size_t>(i);
    if (d.demonstrator[row] == 1) max_abs = std::max(max_abs, std::abs(d.actions[2 * row]));
    if (d.demonstrator[row] == 0) {  // no noise: u is the expert's action at the stored state
      EXPECT_FLOAT_EQ(d.actions[2 * row], std::clamp(-5.0f * d.observations[2 * row], -1.0f, 1.0f));
    }
    const bool last = d.terminated[row] || d.truncated[row];
    if (!last) {  // the next row's state is this row's next state
      EXPECT_EQ(d.observations[2 * row + 2], d.next_observations[2 * row]);
    }
  }
  EXPECT_GT(max_abs, 2.0f) << "sigma 2 noise is stored unclipped (the env saw clip(u, -1, 1))";
}

TEST(GeneratorTest, RecordsEachDemonstratorsTrueMeanReturnAndRejectsPdGainOffLunarLander) {
  const Dataset d = Generate({0.0, 1.0}, 100);
  ASSERT_TRUE(d.demonstrators[0].true_mean_return.has_value());
  EXPECT_GT(*d.demonstrators[0].true_mean_return, *d.demonstrators[1].true_mean_return);
  const auto stats = d.ComputeStats();
  EXPECT_NEAR(stats[0].mean_return, *d.demonstrators[0].true_mean_return, 1e-6);
  EXPECT_THAT(testing_util::ErrorOf([] { Generate({0.1}, 10, "pd-gain"); }), testing::HasSubstr("LunarLander"));
}

}  // namespace
}  // namespace vild::data
