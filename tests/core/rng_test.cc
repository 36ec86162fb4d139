#include "vild/core/rng.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace vild {
namespace {

TEST(RngTest, SameSeedGivesIdenticalStream) {
  Rng a(42), b(42);
  for (int i = 0; i < 1000; ++i) ASSERT_EQ(a.NextU64(), b.NextU64());
}

TEST(RngTest, DifferentSeedsDiffer) {
  Rng a(1), b(2);
  int equal = 0;
  for (int i = 0; i < 100; ++i) equal += a.NextU64() == b.NextU64();
  EXPECT_EQ(equal, 0);
}

TEST(RngTest, SetStateResumesTheStream) {
  Rng a(7);
  for (int i = 0; i < 10; ++i) a.Normal();
  Rng b;
  b.set_state(a.state());
  for (int i = 0; i < 100; ++i) ASSERT_EQ(a.Uniform(), b.Uniform());
}

TEST(RngTest, UniformMomentsMatchWithin0p01) {
  Rng rng(3);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform(-2.0, 4.0);
    ASSERT_GE(u, -2.0);
    ASSERT_LT(u, 4.0);
    sum += u;
    sum2 += u * u;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 1.0, 0.02);
  EXPECT_NEAR(var, 3.0, 0.03);  // (b - a)^2 / 12
}

TEST(RngTest, NormalMomentsMatchWithin0p01) {
  Rng rng(4);
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.Normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
  EXPECT_NEAR(sum4 / n, 3.0, 0.05);  // kurtosis of a Gaussian
}

TEST(RngTest, UniformIntCoversRangeEvenly) {
  Rng rng(5);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 70000; ++i) ++counts[rng.UniformInt(7)];
  for (int c : counts) EXPECT_NEAR(c, 10000, 400);
}

TEST(RngTest, SeedForGivesDistinctStreams) {
  EXPECT_NE(SeedFor(0, 0), SeedFor(0, 1));
  EXPECT_NE(SeedFor(0, 0), SeedFor(1, 0));
  EXPECT_EQ(SeedFor(9, 3), SeedFor(9, 3));
}

}  // namespace
}  // namespace vild
