#include "vild/core/stats.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vild {
namespace {

TEST(SpearmanTest, RanksWithTiesAndConstantInput) {
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4}, {10, 20, 30, 40}), 1.0, 1e-12);
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 3, 4}, {4, 3, 2, 1}), -1.0, 1e-12);
  EXPECT_NEAR(SpearmanCorrelation({1, 2, 2, 3}, {1, 2, 3, 4}), 0.9486832980505138, 1e-12);
  EXPECT_TRUE(std::isnan(SpearmanCorrelation({1, 1, 1}, {1, 2, 3})));
}

TEST(StatsTest, MeanAndStandardErrorUseTheSampleStd) {
  const MeanSe m = MeanAndStandardError({1, 2, 3, 4, 5});
  EXPECT_DOUBLE_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.se, std::sqrt(2.5 / 5.0), 1e-12);
  EXPECT_TRUE(std::isnan(MeanAndStandardError({7}).se));
}

// Tabulated quantiles: t(1) is Cauchy (CDF(1) = 3/4); t_{0.975}(8) = 2.306004, t_{0.995}(8) = 3.355387.
TEST(StatsTest, StudentTCdfMatchesTabulatedQuantiles) {
  EXPECT_NEAR(StudentTCdf(1.0, 1.0), 0.75, 1e-12);
  EXPECT_NEAR(StudentTCdf(2.306004, 8.0), 0.975, 1e-6);
  EXPECT_NEAR(StudentTCdf(3.355387, 8.0), 0.995, 1e-6);
  EXPECT_NEAR(StudentTCdf(-3.355387, 8.0), 0.005, 1e-6);
  EXPECT_DOUBLE_EQ(StudentTCdf(0.0, 5.0), 0.5);
}

// a = 1..5, b = {2, 3, 4, 5, 9}: pooled variance 4.9, t = -1.142857 with 8 dof, p = 0.286.
TEST(StatsTest, StudentTTestPooledPIs0_286) {
  EXPECT_NEAR(StudentTTestP({1, 2, 3, 4, 5}, {2, 3, 4, 5, 9}), 0.28613, 1e-4);
  EXPECT_DOUBLE_EQ(StudentTTestP({2, 2}, {2, 2}), 1.0);
  EXPECT_TRUE(std::isnan(StudentTTestP({1}, {2, 3})));
}

// Table 3's HalfCheetah column (docs/benchmarks.md): VILD's nine seeds against GAIL's three, Welch p = 0.0014.
TEST(StatsTest, WelchTTestVildAgainstGailIs0_0014) {
  EXPECT_NEAR(WelchTTestP({4246, 4165, 3780, 4202, 4123, 3767, 4142, 4018, 4276}, {204, 691, 859}), 0.0014, 1e-4);
}

TEST(StatsTest, InterquartileMeanCutsAQuarterFromEachEnd) {
  EXPECT_DOUBLE_EQ(InterquartileMean({8, 1, 7, 2, 6, 3, 5, 4}), 4.5);
  EXPECT_DOUBLE_EQ(InterquartileMean({1, 2, 3, 4, 5, 6, 7, 8, 9, 100}), 5.5);
  EXPECT_DOUBLE_EQ(InterquartileMean({3}), 3.0);
}

TEST(StatsTest, StratifiedBootstrapCiIsDeterministicAndBracketsTheIqm) {
  const std::vector<std::vector<double>> strata = {{0.1, 0.5, 0.9, 0.4, 0.6}, {1.0, 1.2, 0.8, 1.1, 0.9}};
  const Interval a = StratifiedBootstrapIqmCi(strata, 2000, 7), b = StratifiedBootstrapIqmCi(strata, 2000, 7);
  EXPECT_EQ(a.lo, b.lo);
  EXPECT_EQ(a.hi, b.hi);
  const double iqm = InterquartileMean({0.1, 0.5, 0.9, 0.4, 0.6, 1.0, 1.2, 0.8, 1.1, 0.9});
  EXPECT_LT(a.lo, iqm);
  EXPECT_GT(a.hi, iqm);
  const Interval flat = StratifiedBootstrapIqmCi({{2, 2, 2}}, 100, 1);
  EXPECT_DOUBLE_EQ(flat.lo, 2.0);
  EXPECT_DOUBLE_EQ(flat.hi, 2.0);
}

}  // namespace
}  // namespace vild
