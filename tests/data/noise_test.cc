#include "vild/data/noise.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "vild/core/rng.h"

namespace vild::data {
namespace {

// The sigma the reference uses at step t of an episode (vild_method.md §2.8): sigma0 at t = 0 and 1, then
// sigma0 + (sigma_end - sigma0) min(1, (t - 1) / ramp).
double ReferenceSigma(int64_t t, double sigma0, double sigma_end, int64_t ramp) {
  if (t <= 1) return sigma0;
  return sigma0 + (sigma_end - sigma0) * std::min(1.0, static_cast<double>(t - 1) / static_cast<double>(ramp));
}

TEST(NoiseNames, ParseAndName) {
  for (const char* name : {"gaussian", "tsd", "pd-gain"}) EXPECT_EQ(NoiseTypeName(ParseNoiseType(name)), name);
  EXPECT_THROW(ParseNoiseType("normal"), std::invalid_argument);
}

TEST(NoiseGaussian, SampleStdMatchesSigma) {
  const double sigma = 0.3;
  GaussianActionNoise noise(2, sigma);
  Rng rng(11);
  const double a[2] = {0.5, -0.2};
  double u[2];
  double sum = 0.0, sum_sq = 0.0;
  const int calls = 50000;  // 1e5 samples: the std is known to about 0.2%
  for (int i = 0; i < calls; ++i) {
    noise.Apply(a, u, rng);
    for (int j = 0; j < 2; ++j) {
      const double n = u[j] - a[j];
      sum += n;
      sum_sq += n * n;
    }
  }
  const double count = 2.0 * calls;
  const double mean = sum / count;
  const double std = std::sqrt(sum_sq / count - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.01);
  EXPECT_NEAR(std / sigma, 1.0, 0.02);
}

TEST(NoiseTsd, SigmaProfileFollowsTheReference) {
  const double s = 0.4;
  OuProcess p(1, s, 2 * s - 0.01, 1000);  // the TSD process of demonstrator sigma_k = s
  Rng rng(1);
  for (int64_t t = 0; t <= 1500; ++t) {
    ASSERT_NEAR(p.sigma(), ReferenceSigma(t, s, 2 * s - 0.01, 1000), 1e-12) << "step " << t;
    p.Sample(rng);
  }
  // Spot values: steps 0 and 1 use sigma_k; step 1000 uses sigma_k + 0.999 (sigma_k - 0.01); from step 1001
  // on, 2 sigma_k - 0.01.
  p.Reset();
  EXPECT_DOUBLE_EQ(p.sigma(), s);
  p.Sample(rng);
  EXPECT_DOUBLE_EQ(p.sigma(), s);
  for (int t = 1; t < 1000; ++t) p.Sample(rng);
  EXPECT_NEAR(p.sigma(), s + 0.999 * (s - 0.01), 1e-12);
  p.Sample(rng);
  EXPECT_NEAR(p.sigma(), 2 * s - 0.01, 1e-12);
}

TEST(NoiseTsd, VarianceFollowsTheOuRecursion) {
  // With ||a||_1 / d_a = 1 the noise u - a is the process x_t itself; over many episodes its variance at
  // step t must be Var_t = 0.85^2 Var_{t-1} + sigma_t^2 (x_{-1} = 0).
  const double s = 0.3;
  const int episodes = 3000, steps = 1000;
  const std::vector<int> checkpoints = {0, 1, 2, 10, 100, 500, 999};
  std::vector<double> expected(steps);
  double var = 0.0;
  for (int t = 0; t < steps; ++t) {
    const double sigma_t = ReferenceSigma(t, s, 2 * s - 0.01, 1000);
    var = 0.85 * 0.85 * var + sigma_t * sigma_t;
    expected[static_cast<size_t>(t)] = var;
  }
  TsdActionNoise noise(2, s);
  Rng rng(5);
  const double a[2] = {1.0, -1.0};
  double u[2];
  std::vector<double> sum_sq(steps, 0.0);
  for (int e = 0; e < episodes; ++e) {
    noise.Reset();
    for (int t = 0; t < steps; ++t) {
      noise.Apply(a, u, rng);
      sum_sq[static_cast<size_t>(t)] += (u[0] - a[0]) * (u[0] - a[0]) + (u[1] - a[1]) * (u[1] - a[1]);
    }
  }
  // 6000 samples per step: the estimate is within about 1.8% (one standard error); allow 7%.
  for (int t : checkpoints) {
    const double empirical = sum_sq[static_cast<size_t>(t)] / (2.0 * episodes);
    EXPECT_NEAR(empirical / expected[static_cast<size_t>(t)], 1.0, 0.07) << "step " << t;
  }
  // The growth matters: at step 999 a constant sigma_k would give about a quarter of the reference variance.
  EXPECT_GT(expected[999] / (s * s / (1 - 0.85 * 0.85)), 1.2);
}

TEST(NoiseTsd, ScalesWithTheMeanAbsoluteActionAndResets) {
  TsdActionNoise unit(2, 0.5), scaled(2, 0.5);
  Rng r1(9), r2(9);
  const double a1[2] = {1.0, -1.0}, a2[2] = {3.0, -1.0};  // ||a||_1 / 2 = 1 and 2
  double u1[2], u2[2];
  for (int t = 0; t < 50; ++t) {
    unit.Apply(a1, u1, r1);
    scaled.Apply(a2, u2, r2);
    for (int j = 0; j < 2; ++j) EXPECT_NEAR(u2[j] - a2[j], 2.0 * (u1[j] - a1[j]), 1e-12);
  }
  // After Reset the process starts again from x = 0 and sigma_k: the same draws give the same noise.
  unit.Reset();
  TsdActionNoise fresh(2, 0.5);
  Rng r3(21), r4(21);
  for (int t = 0; t < 20; ++t) {
    unit.Apply(a1, u1, r3);
    fresh.Apply(a1, u2, r4);
    EXPECT_EQ(u1[0], u2[0]);
    EXPECT_EQ(u1[1], u2[1]);
  }
}

TEST(NoisePdGain, SigmaDecaysToTheFloorByStep501) {
  const double s = 0.6;
  OuProcess p(1, s, 0.001, 500);  // each of the two gain processes of demonstrator sigma_k = s
  Rng rng(2);
  for (int64_t t = 0; t <= 700; ++t) {
    ASSERT_NEAR(p.sigma(), ReferenceSigma(t, s, 0.001, 500), 1e-12) << "step " << t;
    if (t == 501) {
      EXPECT_DOUBLE_EQ(p.sigma(), 0.001);
    }
    if (t == 500) {
      EXPECT_GT(p.sigma(), 0.001);
    }
    p.Sample(rng);
  }
}

TEST(NoisePdGain, GainsStayInRangeAndSettle) {
  PdGainNoise noise(1.0);
  Rng rng(4);
  double p_min = 1.0, p_max = 0.0, d_min = 2.0, d_max = 0.0;
  double early_sum = 0.0, early_sq = 0.0;
  int early_count = 0;
  double late_dev = 0.0;
  for (int e = 0; e < 500; ++e) {
    noise.Reset();
    for (int t = 0; t <= 700; ++t) {
      const PdGainNoise::Gains g = noise.Sample(rng);
      p_min = std::min(p_min, g.angle_p);
      p_max = std::max(p_max, g.angle_p);
      d_min = std::min(d_min, g.angle_d);
      d_max = std::max(d_max, g.angle_d);
      if (t == 5) {
        early_sum += g.angle_p;
        early_sq += g.angle_p * g.angle_p;
        ++early_count;
      }
      if (t == 700) late_dev = std::max({late_dev, 0.5 - g.angle_p, 1.0 - g.angle_d});
    }
  }
  EXPECT_GE(p_min, 0.0);
  EXPECT_LE(p_max, 0.5);
  EXPECT_GE(d_min, 0.0);
  EXPECT_LE(d_max, 1.0);
  EXPECT_EQ(p_min, 0.0);  // with sigma 1 the clip at 0 is reached
  EXPECT_EQ(d_min, 0.0);
  const double early_mean = early_sum / early_count;
  EXPECT_GT(std::sqrt(early_sq / early_count - early_mean * early_mean), 0.1);  // noisy at the start
  EXPECT_LT(late_dev, 0.02);  // sigma 0.001 from step 501: the gains are back at (0.5, 1.0)
  EXPECT_GE(late_dev, 0.0);
}

}  // namespace
}  // namespace vild::data
