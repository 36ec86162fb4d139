#include "vild/envs/classic/pendulum.h"

#include <cmath>

#include <gtest/gtest.h>

namespace vild {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One step from (theta, theta_dot) with torque u, by the formulas of environments.md §3.
struct Expected {
  double theta, theta_dot, reward;
};
Expected Formula(double th, double thdot, double u) {
  u = std::fmax(-2.0, std::fmin(2.0, u));
  double y = th + kPi;
  const double norm = y - 2 * kPi * std::floor(y / (2 * kPi)) - kPi;
  const double cost = norm * norm + 0.1 * thdot * thdot + 0.001 * u * u;
  double new_thdot = thdot + (-3 * 10.0 / 2 * std::sin(th + kPi) + 3.0 * u) * 0.05;
  const double new_th = th + new_thdot * 0.05;
  new_thdot = std::fmax(-8.0, std::fmin(8.0, new_thdot));
  return {new_th, new_thdot, -cost};
}

TEST(PendulumTest, SpecMatchesGym0105) {
  Pendulum env;
  const EnvSpec& s = env.spec();
  EXPECT_EQ(s.id, "Pendulum-v0");
  EXPECT_EQ(s.obs_dim(), 3);
  EXPECT_EQ(s.act_dim(), 1);
  EXPECT_EQ(s.max_episode_steps, 200);
  EXPECT_DOUBLE_EQ(s.dt, 0.05);
  EXPECT_EQ(s.action_space.low[0], -2.0);
  EXPECT_EQ(s.action_space.high[0], 2.0);
  EXPECT_EQ(s.observation_space.high[2], 8.0);
}

TEST(PendulumTest, AngleNormalizeIsFloorModuloInMinusPiPi) {
  EXPECT_NEAR(PendulumAngleNormalize(0.5), 0.5, 1e-15);
  EXPECT_NEAR(PendulumAngleNormalize(-4.0), -4.0 + 2 * kPi, 1e-15);  // C fmod would give -4.0 - ... wrong sign
  EXPECT_NEAR(PendulumAngleNormalize(7.0), 7.0 - 2 * kPi, 1e-15);
  EXPECT_NEAR(PendulumAngleNormalize(-10.0), -10.0 + 4 * kPi, 1e-14);
  EXPECT_NEAR(PendulumAngleNormalize(kPi), -kPi, 1e-15);  // [−π, π)
}

TEST(PendulumTest, StepMatchesFormulasOnHandPickedStates) {
  const double cases[][3] = {{0.0, 0.0, 0.0},   {kPi, 0.0, 1.0},  {-4.0, 3.0, -2.0}, {7.5, -7.9, 1.5},
                             {1.0, 7.99, 2.0},  {-1.0, -7.99, -2.0}, {2.0, 1.0, 5.0}, {-12.0, 0.3, -9.0}};
  for (const auto& c : cases) {
    Pendulum env;
    env.Reset(std::optional<uint64_t>(0));
    EnvState s = env.GetState();
    s.physics = {c[0], c[1]};
    env.SetState(s);
    std::vector<double> obs(3);
    const double action[1] = {c[2]};
    const StepResult r = env.Step(Span<const double>(action, 1), Span<double>(obs));
    const Expected e = Formula(c[0], c[1], c[2]);
    EXPECT_DOUBLE_EQ(r.reward, e.reward) << "theta=" << c[0] << " theta_dot=" << c[1] << " u=" << c[2];
    EXPECT_DOUBLE_EQ(env.theta(), e.theta);
    EXPECT_DOUBLE_EQ(env.theta_dot(), e.theta_dot);
    EXPECT_DOUBLE_EQ(obs[0], std::cos(e.theta));
    EXPECT_DOUBLE_EQ(obs[1], std::sin(e.theta));
    EXPECT_DOUBLE_EQ(obs[2], e.theta_dot);
    EXPECT_FALSE(r.terminated);
  }
}

TEST(PendulumTest, V0MovesAngleWithUnclippedVelocity) {
  // |theta_dot'| > 8: v0 updates theta with the unclipped value, then clips (v1 would clip first).
  Pendulum env;
  env.Reset(std::optional<uint64_t>(0));
  EnvState s = env.GetState();
  s.physics = {kPi / 2, 7.9};
  env.SetState(s);
  std::vector<double> obs(3);
  const double u[1] = {2.0};
  env.Step(Span<const double>(u, 1), Span<double>(obs));
  const double unclipped = 7.9 + (-15.0 * std::sin(kPi / 2 + kPi) + 6.0) * 0.05;  // 8.95
  EXPECT_DOUBLE_EQ(env.theta(), kPi / 2 + unclipped * 0.05);
  EXPECT_DOUBLE_EQ(env.theta_dot(), 8.0);
}

TEST(PendulumTest, ResetDrawsThetaInPiAndVelocityInOne) {
  Pendulum env;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    env.Reset(std::optional<uint64_t>(seed));
    ASSERT_GE(env.theta(), -kPi);
    ASSERT_LT(env.theta(), kPi);
    ASSERT_GE(env.theta_dot(), -1.0);
    ASSERT_LT(env.theta_dot(), 1.0);
  }
}

TEST(PendulumTest, TimeLimitTruncatesAtStep200) {
  Pendulum env;
  std::vector<double> obs = env.Reset(std::optional<uint64_t>(1));
  const double u[1] = {0.0};
  for (int t = 1; t <= 200; ++t) {
    const StepResult r = env.Step(Span<const double>(u, 1), Span<double>(obs));
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.truncated, t == 200) << "step " << t;
  }
}

}  // namespace
}  // namespace vild
