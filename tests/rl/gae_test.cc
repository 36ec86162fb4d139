#include "vild/rl/gae.h"

#include <gtest/gtest.h>

namespace vild::rl {
namespace {

// 4 steps: r = 1, V = 0.5 everywhere, gamma 0.9, lambda 0.8; next_values as stated per case.
TEST(GaeTest, TerminalEndCutsBootstrapHandComputed) {
  const std::vector<float> r = {1, 1, 1, 1}, v = {0.5, 0.5, 0.5, 0.5}, nv = {0.5, 0.5, 0.5, 99};
  const GaeResult g = ComputeGae(r, v, nv, {0, 0, 0, 1}, {0, 0, 0, 0}, 0.9, 0.8, false);
  // delta = 1 + 0.45 - 0.5 = 0.95 for t < 3, delta_3 = 1 - 0.5 = 0.5; A_t = delta_t + 0.72 A_{t+1}.
  const double a3 = 0.5, a2 = 0.95 + 0.72 * a3, a1 = 0.95 + 0.72 * a2, a0 = 0.95 + 0.72 * a1;
  EXPECT_NEAR(g.advantages[3], a3, 1e-6);
  EXPECT_NEAR(g.advantages[2], a2, 1e-6);
  EXPECT_NEAR(g.advantages[1], a1, 1e-6);
  EXPECT_NEAR(g.advantages[0], a0, 1e-6);
  EXPECT_NEAR(g.returns[0], a0 + 0.5, 1e-6);
}

TEST(GaeTest, TruncationBootstrapsFromFinalObservationValue2p0) {
  const std::vector<float> r = {0, 1}, v = {0, 0}, nv = {0, 2.0};
  const GaeResult g = ComputeGae(r, v, nv, {0, 0}, {0, 1}, 0.5, 1.0, false);
  EXPECT_NEAR(g.advantages[1], 1 + 0.5 * 2.0, 1e-6);  // bootstrapped
  EXPECT_NEAR(g.advantages[0], 0 + 0.5 * 0 + 0.5 * 2.0, 1e-6);
  const GaeResult ref = ComputeGae(r, v, nv, {0, 0}, {0, 1}, 0.5, 1.0, true);  // reference code: terminal
  EXPECT_NEAR(ref.advantages[1], 1.0, 1e-6);
}

TEST(GaeTest, EpisodeEndStopsTheRecursionAcrossEpisodes) {
  const std::vector<float> r = {0, 10}, v = {0, 0}, nv = {0, 0};
  const GaeResult g = ComputeGae(r, v, nv, {1, 0}, {0, 1}, 0.99, 0.97, false);
  EXPECT_NEAR(g.advantages[0], 0.0, 1e-6);  // the next episode's reward does not leak back
}

TEST(GaeTest, LengthMismatchIsAnError) {
  EXPECT_THROW(ComputeGae({1, 2}, {1}, {1, 2}, {0, 0}, {0, 0}, 0.9, 0.9, false), std::invalid_argument);
}

}  // namespace
}  // namespace vild::rl
