#include "vild/config/rl_config.h"

#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "../testing/errors.h"

namespace vild::config {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  std::ofstream(path) << text;
  return path;
}

using testing_util::ErrorOf;

TEST(RlConfigTest, EnvSectionOverridesDefaultWhichOverridesStruct) {
  const std::string path =
      WriteFile("vild_cfg1.yaml", "default:\n  max_kl: 0.02\n  steps: 1e6\nHalfCheetah-v2:\n  max_kl: 0.05\n");
  const RlRunConfig c = LoadRlConfig(path, "trpo", "HalfCheetah-v2");
  EXPECT_DOUBLE_EQ(c.agent.trpo.max_kl, 0.05);
  EXPECT_EQ(c.trainer.total_steps, 1000000);
  EXPECT_DOUBLE_EQ(c.agent.trpo.gamma, 0.995);  // struct default
  const RlRunConfig d = LoadRlConfig(path, "trpo", "Ant-v2");
  EXPECT_DOUBLE_EQ(d.agent.trpo.max_kl, 0.02);
}

TEST(RlConfigTest, UnknownKeyNamesFileSectionAndKey) {
  const std::string path = WriteFile("vild_cfg2.yaml", "default:\n  max_kll: 0.02\n");
  const std::string msg = ErrorOf([&] { LoadRlConfig(path, "trpo", "HalfCheetah-v2"); });
  EXPECT_NE(msg.find(path + ": default.max_kll: unknown key 'max_kll' for trpo"), std::string::npos) << msg;
}

TEST(RlConfigTest, BadValueNamesKeyAndValue) {
  const std::string path = WriteFile("vild_cfg3.yaml", "default:\n  cg_iterations: ten\n");
  const std::string msg = ErrorOf([&] { LoadRlConfig(path, "trpo", "Hopper-v2"); });
  EXPECT_NE(msg.find("cg_iterations: 'ten' is not an integer"), std::string::npos) << msg;
}

TEST(RlConfigTest, OverrideAppliesAndValidates) {
  RlRunConfig c = LoadRlConfig(WriteFile("vild_cfg4.yaml", "default: {}\n"), "sac", "Pendulum-v0");
  ApplyOverride(c, "tau=0.01");
  EXPECT_DOUBLE_EQ(c.agent.sac.tau, 0.01);
  ApplyOverride(c, "sac.hidden=[64, 64]");
  EXPECT_EQ(c.agent.sac.hidden, (std::vector<int64_t>{64, 64}));
  EXPECT_NE(ErrorOf([&] { ApplyOverride(c, "tau=1.5"); }).find("sac.tau"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ApplyOverride(c, "tau"); }).find("key=value"), std::string::npos);
}

// Issue 32.4: values are range-checked in their own type (no wrap-around of 2^32 + 1 to 1).
TEST(RlConfigTest, AnIntKeyOf4294967297IsOutOfRangeNot1) {
  RlRunConfig c = LoadRlConfig(WriteFile("vild_cfg_range.yaml", "default: {}\n"), "trpo", "Pendulum-v0");
  EXPECT_NE(ErrorOf([&] { ApplyOverride(c, "eval_episodes=4294967297"); })
                .find("eval_episodes: 4294967297 is out of range (at most 2147483647)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ApplyOverride(c, "steps=99999999999999999999"); }).find("is out of range (a 64-bit integer)"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ApplyOverride(c, "steps=2500.5"); }).find("steps: '2500.5' is not an integer"), std::string::npos);
  ApplyOverride(c, "steps=2e3");  // an integer written as a float, as YAML users do
  EXPECT_EQ(c.trainer.total_steps, 2000);
  EXPECT_EQ(c.trainer.eval_episodes, 10) << "a rejected value leaves the config as it was";
}

// Issue 32.8/11: config files that are no config name the file.
TEST(RlConfigTest, EmptyCommentOnlyListAndBinaryFilesAreNamed) {
  for (const auto& [name, text, expected] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"vild_cfg_empty.yaml", "", "is empty"},
           {"vild_cfg_comment.yaml", "# nothing\n", "is empty"},
           {"vild_cfg_list.yaml", "- a\n- b\n", "must be a mapping"},
           {"vild_cfg_binary.yaml", std::string("ab\0cd", 5), "is not a YAML text file (byte 0 at offset 2)"}}) {
    const std::string path = WriteFile(name, text);
    const std::string msg = ErrorOf([&] { LoadRlConfig(path, "trpo", "Pendulum-v0"); });
    EXPECT_NE(msg.find("config file " + path + " " + expected), std::string::npos) << name << ": " << msg;
  }
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_NE(ErrorOf([&] { LoadRlConfig(dir, "trpo", "Pendulum-v0"); }).find("is a directory"), std::string::npos);
}

TEST(RlConfigTest, MissingFileIsNamed) {
  const std::string msg = ErrorOf([] { LoadRlConfig("/nonexistent/trpo.yaml", "trpo", "HalfCheetah-v2"); });
  EXPECT_NE(msg.find("/nonexistent/trpo.yaml does not exist"), std::string::npos) << msg;
}

TEST(RlConfigTest, UnknownAlgoIsNamed) {
  EXPECT_NE(ErrorOf([] { LoadRlConfig("x.yaml", "ddpg", "Pendulum-v0"); }).find("unknown algo 'ddpg'"),
            std::string::npos);
}

TEST(RlConfigTest, OverrideKeyIsTheTrimmedKeyApplyOverrideSets) {
  EXPECT_EQ(OverrideKey(" steps = 5000"), "steps");
  EXPECT_EQ(OverrideKey("disc.gp_lambda=5"), "disc.gp_lambda");
  EXPECT_EQ(OverrideKey("steps"), "");
}

TEST(RlConfigTest, YamlDumpRoundTrips) {
  RlRunConfig c = LoadRlConfig(WriteFile("vild_cfg5.yaml", "default:\n  clip: 0.3\n"), "ppo", "Pendulum-v0");
  c.seed = 9;
  const RlRunConfig d = FromYaml(ToYaml(c), "dump");
  EXPECT_EQ(ToYaml(d), ToYaml(c));
  EXPECT_DOUBLE_EQ(d.agent.ppo.clip, 0.3);
  EXPECT_EQ(d.seed, 9u);
}

TEST(RlConfigTest, InitPolicyPathWithQuoteAndBackslashRoundTrips) {
  RlRunConfig c = LoadRlConfig(WriteFile("vild_cfg6.yaml", "default: {}\n"), "trpo", "Pendulum-v0");
  c.init_policy = "/runs/a \"b\": c\\d.pt";
  EXPECT_EQ(FromYaml(ToYaml(c), "dump").init_policy, c.init_policy);
  c.init_policy.clear();
  EXPECT_EQ(ToYaml(c).find("init_policy"), std::string::npos);  // a fresh-init run's dump has no such key
}

// Issue 36: the MuJoCo physics variant is one key, checked when set, kept in the dump (and empty by default).
TEST(RlConfigTest, PhysicsKeyRoundTripsAndABadVariantIsNamed) {
  RlRunConfig c = LoadRlConfig(WriteFile("vild_cfg7.yaml", "default: {}\n"), "trpo", "HalfCheetah-v2");
  EXPECT_EQ(FromYaml(ToYaml(c), "dump").physics, "");
  ApplyOverride(c, "physics=solver=pgs,iterations=20");
  EXPECT_EQ(c.physics, "solver=pgs,iterations=20");
  EXPECT_EQ(FromYaml(ToYaml(c), "dump").physics, "solver=pgs,iterations=20");
  const std::string msg = ErrorOf([&] { ApplyOverride(c, "physics=solver=lcp"); });
  EXPECT_NE(msg.find("physics: solver='lcp' is unknown"), std::string::npos) << msg;
}

}  // namespace
}  // namespace vild::config
