// The MuJoCo physics variants of issue 36: parsing (errors name key and value), what reaches mjOption, and
// that the default leaves the trajectory untouched while a variant changes it.
#include "vild/envs/mujoco/physics_options.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vild/env/registry.h"
#include "vild/envs/mujoco/mujoco_env.h"

namespace vild {
namespace {

std::string ErrorOf(const std::string& text) {
  try {
    ParsePhysicsOptions(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// 200 steps of a fixed action sequence from a seeded reset; the final observation.
std::vector<double> Rollout(const PhysicsOptions& physics) {
  EnvOptions options;
  options.physics = physics;
  auto env = MakeEnv("HalfCheetah-v2", options);
  std::vector<double> obs(env->obs_dim()), action(env->act_dim());
  env->Reset(Span<double>(obs.data(), obs.size()), 3);
  for (int t = 0; t < 200; ++t) {
    for (int i = 0; i < env->act_dim(); ++i) action[i] = std::sin(0.3 * t + i);
    env->Step(Span<const double>(action.data(), action.size()), Span<double>(obs.data(), obs.size()));
  }
  return obs;
}

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(PhysicsOptionsTest, EmptyTextIsTheModelDefault) {
  EXPECT_TRUE(ParsePhysicsOptions("").IsModelDefault());
  EXPECT_TRUE(ParsePhysicsOptions(" solver=model , warmstart=model ").IsModelDefault());
  EXPECT_EQ(ParsePhysicsOptions("").ToString(), "");
}

TEST(PhysicsOptionsTest, ToStringParsesBackToTheSameSevenSettings) {
  const PhysicsOptions o = ParsePhysicsOptions(
      "warmstart=off, integrator=rk4,solver=pgs,iterations=20,tolerance=1e-10,solimp_power=1,solimp_midpoint=0.25");
  EXPECT_EQ(o.ToString(),
            "integrator=rk4,solver=pgs,iterations=20,tolerance=1e-10,warmstart=off,solimp_midpoint=0.25,solimp_power=1");
  EXPECT_EQ(ParsePhysicsOptions(o.ToString()).ToString(), o.ToString());
}

TEST(PhysicsOptionsTest, BadKeysAndValuesAreNamedWithTheAcceptedOnes) {
  EXPECT_NE(ErrorOf("solver=lcp").find("solver='lcp' is unknown; expected one of model, pgs, cg, newton"),
            std::string::npos);
  EXPECT_NE(ErrorOf("substeps=2").find("key 'substeps' is unknown"), std::string::npos);
  EXPECT_NE(ErrorOf("iterations=0").find("iterations='0' must be a whole number >= 1"), std::string::npos);
  EXPECT_NE(ErrorOf("iterations=2.5").find("iterations='2.5'"), std::string::npos);
  EXPECT_NE(ErrorOf("tolerance=-1").find("tolerance='-1' must be a finite number >= 0"), std::string::npos);
  EXPECT_NE(ErrorOf("tolerance=nan").find("tolerance='nan'"), std::string::npos);
  EXPECT_NE(ErrorOf("tolerance=1e-8x").find("tolerance='1e-8x' is not a number"), std::string::npos);
  EXPECT_NE(ErrorOf("pgs").find("'pgs' is not key=value"), std::string::npos);
  EXPECT_NE(ErrorOf("solimp_power=0.5").find("solimp_power='0.5' must be a finite number >= 1"), std::string::npos);
  EXPECT_NE(ErrorOf("solimp_midpoint=1").find("solimp_midpoint='1' must be in (0, 1)"), std::string::npos);
}

TEST(PhysicsOptionsTest, ApplyToSetsOnlyTheSelectedMjOptionFields) {
  auto env = MakeEnv("HalfCheetah-v2");
  const mjModel* base = static_cast<MujocoEnv*>(env.get())->model();
  mjModel* m = mj_copyModel(nullptr, base);
  ParsePhysicsOptions("solver=cg,tolerance=0,warmstart=off").ApplyTo(m);
  EXPECT_EQ(m->opt.solver, mjSOL_CG);
  EXPECT_EQ(m->opt.tolerance, 0.0);
  EXPECT_TRUE(m->opt.disableflags & mjDSBL_WARMSTART);
  EXPECT_EQ(m->opt.integrator, base->opt.integrator);  // half_cheetah.xml: Euler, kept
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_EQ(m->opt.iterations, base->opt.iterations);
  ParsePhysicsOptions("warmstart=on,integrator=implicit,iterations=7").ApplyTo(m);
  EXPECT_FALSE(m->opt.disableflags & mjDSBL_WARMSTART);
  EXPECT_EQ(m->opt.integrator, mjINT_IMPLICIT);
  EXPECT_EQ(m->opt.iterations, 7);
  ParsePhysicsOptions("solimp_power=1").ApplyTo(m);
  for (int g = 0; g < m->ngeom; ++g) {
    EXPECT_EQ(m->geom_solimp[g * mjNIMP + 4], 1.0);
    EXPECT_EQ(m->geom_solimp[g * mjNIMP + 3], base->geom_solimp[g * mjNIMP + 3]);  // midpoint kept
    EXPECT_EQ(m->geom_solimp[g * mjNIMP + 0], base->geom_solimp[g * mjNIMP + 0]);  // dmin kept
  }
  for (int j = 0; j < m->njnt; ++j) EXPECT_EQ(m->jnt_solimp[j * mjNIMP + 4], 1.0);
  mj_deleteModel(m);
}

TEST(PhysicsOptionsTest, TheEnvSpecNamesAVariantAndTheEnvUsesIt) {
  EnvOptions options;
  options.physics = ParsePhysicsOptions("solver=pgs,iterations=3");
  auto env = MakeEnv("HalfCheetah-v2", options);
  EXPECT_NE(env->spec().physics.find("physics solver=pgs,iterations=3"), std::string::npos);
  EXPECT_EQ(static_cast<MujocoEnv*>(env.get())->model()->opt.solver, mjSOL_PGS);
  EXPECT_EQ(MakeEnv("HalfCheetah-v2")->spec().physics.find("physics"), std::string::npos);
}

TEST(PhysicsOptionsTest, ExplicitModelValuesGiveTheDefaultTrajectoryBitForBit) {
  // Newton, 100 iterations, tolerance 1e-8, warm start and solimp (.., 0.5, 2) are half_cheetah.xml's own settings.
  EXPECT_EQ(MaxAbsDiff(Rollout(ParsePhysicsOptions(
                           "solver=newton,iterations=100,tolerance=1e-8,warmstart=on,solimp_midpoint=0.5,solimp_power=2")),
                       Rollout(PhysicsOptions{})),
            0.0);
}

TEST(PhysicsOptionsTest, OneIterationPgsMovesTheState200StepsOnByMoreThan1e3) {
  EXPECT_GT(MaxAbsDiff(Rollout(ParsePhysicsOptions("solver=pgs,iterations=1")), Rollout(PhysicsOptions{})), 1e-3);
}

}  // namespace
}  // namespace vild
