#include "vild/data/importers.h"

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "h5_writer.h"

namespace vild::data {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing_util::ErrorOf;
using testing_util::H5Writer;

// obs 2, act 1, time limit 5.
const EnvTarget kEnv{"Test-v0", 2, 1, 5};

class ImportTest : public ::testing::Test {
 protected:
  ImportTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  std::string File(const std::string& name) const { return dir_.File(name); }
  testing_util::TempDir dir_;
};

// --- vild-h5 ---

// Row i: state (i, -i), action 0.5 i, reward i; mask 0 where an episode ends.
void WriteVildFile(const std::string& path, const std::vector<double>& masks, bool float32 = false,
                   bool rewards = true) {
  const auto n = static_cast<hsize_t>(masks.size());
  std::vector<double> s, a, r;
  for (size_t i = 0; i < masks.size(); ++i) {
    s.push_back(static_cast<double>(i));
    s.push_back(-static_cast<double>(i));
    a.push_back(0.5 * static_cast<double>(i));
    r.push_back(static_cast<double>(i));
  }
  H5Writer w(path);
  if (float32) {
    w.F32("expert_states", std::vector<float>(s.begin(), s.end()), {n, 2});
    w.F32("expert_actions", std::vector<float>(a.begin(), a.end()), {n, 1});
    w.I64("expert_masks", std::vector<int64_t>(masks.begin(), masks.end()), {n});
  } else {
    w.F64("expert_states", s, {n, 2});
    w.F64("expert_actions", a, {n, 1});
    w.I32("expert_masks", std::vector<int32_t>(masks.begin(), masks.end()), {n});
  }
  if (rewards) w.F64("expert_rewards", r, {n});
  w.VlenStrings("expert_source_path", "some_expert.p", {});
}

TEST_F(ImportTest, VildH5FilesBecomeDemonstratorsInTheGivenOrder) {
  const std::string a = File("Test-v0_TRAJ-N1000_normal0.25.h5"), b = File("Test-v0_TRAJ-N1000_SDNTN1.00.h5");
  WriteVildFile(a, {1, 1, 1, 1, 0, 1, 1, 0});  // episodes of 5 (the time limit) and 3 rows
  WriteVildFile(b, {1, 0}, /*float32=*/true);
  const ImportResult r = ImportVildH5({a, b}, kEnv);
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.size(), 10);
  ASSERT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[0].name, "Test-v0_TRAJ-N1000_normal0.25");
  EXPECT_EQ(d.demonstrators[0].noise_type, "gaussian");
  EXPECT_EQ(d.demonstrators[0].noise_level, 0.25);
  EXPECT_EQ(d.demonstrators[1].noise_type, "tsd");
  EXPECT_EQ(d.demonstrators[1].noise_level, 1.0);
  EXPECT_EQ(d.demonstrators[0].true_mean_return, 28.0 / 2);  // (0 + ... + 7) over 2 episodes
  EXPECT_EQ(d.demonstrators[1].true_mean_return, 1.0);
  EXPECT_EQ(d.demonstrator, (std::vector<int32_t>{0, 0, 0, 0, 0, 0, 0, 0, 1, 1}));
  EXPECT_EQ(d.episode, (std::vector<int32_t>{0, 0, 0, 0, 0, 1, 1, 1, 2, 2}));
  EXPECT_EQ(d.step, (std::vector<int32_t>{0, 1, 2, 3, 4, 0, 1, 2, 0, 1}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 0, 0, 0, 1, 0, 0, 0, 0, 0}));
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0, 1, 0, 1}));
  EXPECT_EQ(d.observations[3 * 2], 3.0f);
  EXPECT_EQ(d.observations[3 * 2 + 1], -3.0f);
  EXPECT_EQ(d.actions[9], 0.5f);
  EXPECT_EQ(d.rewards[9], 1.0);
  EXPECT_FALSE(d.has_next_observations());  // the last row's next state is not stored
  EXPECT_EQ(d.meta.env_id, "Test-v0");
  EXPECT_THAT(d.meta.source, HasSubstr("vild-h5:"));
  EXPECT_TRUE(r.warnings.empty());
}

TEST_F(ImportTest, VildH5RealignPairsEachActionWithTheStateItWasTakenIn) {
  const std::string path = File("Pendulum_TRAJ-N1000_normal0.10.h5");
  WriteVildFile(path, {1, 1, 1, 1, 0, 1, 1, 0, 0});  // episodes of 5, 3 and 1 rows
  const ImportResult r = ImportVildH5({path}, kEnv, VildH5Options{true});
  const Dataset& d = r.dataset;
  // Episode 1: pairs (state[j-1], action[j]) for j = 1..4; episode 2: j = 6, 7; episode 3 has no pair.
  ASSERT_EQ(d.size(), 6);
  EXPECT_EQ(d.observations, (std::vector<float>{0, 0, 1, -1, 2, -2, 3, -3, 5, -5, 6, -6}));
  EXPECT_EQ(d.next_observations, (std::vector<float>{1, -1, 2, -2, 3, -3, 4, -4, 6, -6, 7, -7}));
  EXPECT_EQ(d.actions, (std::vector<float>{0.5, 1.0, 1.5, 2.0, 3.0, 3.5}));
  EXPECT_EQ(d.rewards, (std::vector<double>{1, 2, 3, 4, 6, 7}));
  EXPECT_EQ(d.step, (std::vector<int32_t>{0, 1, 2, 3, 0, 1}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 0, 0, 1, 0, 0}));  // 5 env steps: the time limit
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(r.dropped_rows, 3);
  EXPECT_EQ(r.dropped_episodes, 1);
  EXPECT_EQ(d.demonstrators[0].true_mean_return, 36.0 / 3);  // every stored reward, over the 3 episodes
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("realigned"));
}

TEST_F(ImportTest, VildH5WithoutRewards) {
  const std::string a = File("a.h5"), b = File("b.h5");
  WriteVildFile(a, {1, 0});
  WriteVildFile(b, {0}, false, /*rewards=*/false);
  const ImportResult r = ImportVildH5({a, b}, kEnv);
  EXPECT_FALSE(r.dataset.has_rewards());
  EXPECT_TRUE(r.dataset.demonstrators[0].true_mean_return.has_value());
  EXPECT_FALSE(r.dataset.demonstrators[1].true_mean_return.has_value());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("b.h5: no expert_rewards"));
  EXPECT_EQ(r.dataset.demonstrators[1].noise_type, "");  // no level in the name
}

TEST_F(ImportTest, VildH5MalformedFiles) {
  const std::string path = File("bad.h5");
  WriteVildFile(path, {1, 1, 0});
  H5Writer(path, true).Delete("expert_masks");
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }), HasSubstr(path + ": expert_masks: missing dataset"));

  WriteVildFile(path, {1, 1, 0});
  H5Writer(path, true).F64("expert_states", std::vector<double>(9, 0.0), {3, 3});
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }),
              HasSubstr("expert_states: shape (3, 3), expected (N, 2): Test-v0 has obs_dim 2"));

  WriteVildFile(path, {1, 1, 0});
  H5Writer(path, true).F64("expert_actions", {0.0, 0.0, NAN}, {3, 1});
  EXPECT_EQ(ErrorOf([&] { ImportVildH5({path}, kEnv); }), path + ": expert_actions[2][0]: NaN");

  WriteVildFile(path, {1, 1, 0});
  H5Writer(path, true).F64("expert_actions", {0.0, 0.0}, {2, 1});
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }), HasSubstr("expert_actions: 2 rows, expected 3"));

  WriteVildFile(path, {1, 0, 1});
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }),
              HasSubstr("expert_masks[2]: 1 on the last row, so the last episode has no end"));

  WriteVildFile(path, {1, 0});
  H5Writer(path, true).F64("expert_masks", {0.5, 0.0}, {2});
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }), HasSubstr("expert_masks[0]: 0.5"));

  WriteVildFile(path, {1, 0});
  H5Writer(path, true).VlenStrings("expert_states", "x", {2, 2});
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({path}, kEnv); }), HasSubstr("expert_states: has dtype class string"));

  EXPECT_THAT(ErrorOf([&] { ImportVildH5({File("absent.h5")}, kEnv); }), HasSubstr("absent.h5: no such file"));
  EXPECT_THAT(ErrorOf([&] { ImportVildH5({}, kEnv); }), HasSubstr("no input files"));
}

TEST(ImportVildNames, ParsesNoiseFromTheFileName) {
  const VildFileName a = ParseVildFileName("x/HalfCheetah-v2_TRAJ-N1000_normal0.25.h5");
  EXPECT_EQ(a.name, "HalfCheetah-v2_TRAJ-N1000_normal0.25");
  EXPECT_EQ(a.noise_type, "gaussian");
  EXPECT_EQ(a.noise_level, 0.25);
  const VildFileName b = ParseVildFileName("LunarLanderContinuous-v2_TRAJ-N2000_heuristic0.40.h5");
  EXPECT_EQ(b.noise_type, "pd-gain");
  EXPECT_EQ(b.noise_level, 0.4);
  EXPECT_EQ(ParseVildFileName("Ant-v2_TRAJ-N1000_SDNTN1.00.h5").noise_type, "tsd");
  const VildFileName c = ParseVildFileName("robo/Lift_reach_TRAJ-ID12.h5");
  EXPECT_EQ(c.name, "Lift_reach_TRAJ-ID12");
  EXPECT_EQ(c.noise_type, "");
  EXPECT_FALSE(c.noise_level.has_value());
}

TEST(ImportVildNames, SortsByNoiseLevelWhenEveryNameHasOne) {
  EXPECT_THAT(SortVildFiles({"X_TRAJ-N1000_normal1.00.h5", "X_TRAJ-N1000_SDNTN0.25.h5", "X_TRAJ-N1000_normal0.05.h5"}),
              ElementsAre("X_TRAJ-N1000_normal0.05.h5", "X_TRAJ-N1000_SDNTN0.25.h5", "X_TRAJ-N1000_normal1.00.h5"));
  // One name without a level: lexicographic.
  EXPECT_THAT(SortVildFiles({"X_TRAJ-N1000_normal0.05.h5", "X_TRAJ-N1000_SDNTN0.25.h5", "clean.h5"}),
              ElementsAre("X_TRAJ-N1000_SDNTN0.25.h5", "X_TRAJ-N1000_normal0.05.h5", "clean.h5"));
}

// --- d4rl ---

// 9 rows: an episode ending by terminals at row 2, one ending by timeouts at row 6, and 2 trailing rows.
void WriteD4rl(const std::string& path, bool timeouts = true) {
  std::vector<float> obs, act, next;
  std::vector<double> rewards;
  for (int i = 0; i < 9; ++i) {
    obs.insert(obs.end(), {static_cast<float>(i), 0.5f});
    next.insert(next.end(), {static_cast<float>(i) + 1, 0.5f});
    act.push_back(-static_cast<float>(i));
    rewards.push_back(i);
  }
  H5Writer w(path);
  w.F32("observations", obs, {9, 2});
  w.F32("actions", act, {9, 1});
  w.F32("next_observations", next, {9, 2});
  w.F64("rewards", rewards, {9, 1});
  w.Bool("terminals", {0, 0, 1, 0, 0, 0, 0, 0, 0});
  if (timeouts) w.Bool("timeouts", {0, 0, 0, 0, 0, 0, 1, 0, 0});
}

TEST_F(ImportTest, D4rlOneDemonstratorPerEpisode) {
  const std::string path = File("hopper-medium-v2.hdf5");
  WriteD4rl(path);
  const ImportResult r = ImportD4rl(path, kEnv);
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.size(), 7);
  EXPECT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[1].name, "episode_1");
  EXPECT_EQ(d.demonstrators[0].true_mean_return, 3.0);
  EXPECT_EQ(d.demonstrators[1].true_mean_return, 18.0);
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{0, 0, 1, 0, 0, 0, 0}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(d.next_observations[2 * 6], 7.0f);
  EXPECT_EQ(r.dropped_rows, 2);
  EXPECT_EQ(r.dropped_episodes, 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("the last 2 rows (rows 7..8) have no terminals/timeouts flag"));
  EXPECT_EQ(d.meta.source, "d4rl:" + path);

  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv, D4rlOptions{"", true}); }),
              HasSubstr("the final episode has no end"));
}

TEST_F(ImportTest, D4rlDemonstratorIdsFromAKey) {
  const std::string path = File("ids.hdf5");
  WriteD4rl(path);
  H5Writer(path, true).I64("infos/demonstrator", {5, 5, 5, 2, 2, 2, 2, 9, 9}, {9});
  const Dataset d = ImportD4rl(path, kEnv, D4rlOptions{"infos/demonstrator", false}).dataset;
  ASSERT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[0].name, "id_2");
  EXPECT_EQ(d.demonstrators[1].name, "id_5");
  // Demonstrator id 2 (the file's rows 3..6) comes first.
  EXPECT_EQ(d.demonstrator, (std::vector<int32_t>{0, 0, 0, 0, 1, 1, 1}));
  EXPECT_EQ(d.observations[0], 3.0f);
  EXPECT_EQ(d.observations[4 * 2], 0.0f);
  EXPECT_EQ(d.truncated[3], 1);
  EXPECT_EQ(d.terminated[6], 1);

  H5Writer(path, true).F64("infos/demonstrator", {5, 5, 4, 2, 2, 2, 2, 9, 9}, {9});
  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv, D4rlOptions{"infos/demonstrator", false}); }),
              HasSubstr("infos/demonstrator[2]: 4 inside an episode (rows 0..2) whose first row has 5"));
  H5Writer(path, true).F64("infos/demonstrator", {0.5, 0.5, 0.5, 2, 2, 2, 2, 9, 9}, {9});
  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv, D4rlOptions{"infos/demonstrator", false}); }),
              HasSubstr("infos/demonstrator[0]: 0.5 is not a demonstrator id"));
  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv, D4rlOptions{"infos/none", false}); }),
              HasSubstr("infos/none: missing dataset"));
}

TEST_F(ImportTest, D4rlMalformedFiles) {
  const std::string path = File("bad.hdf5");
  WriteD4rl(path, /*timeouts=*/false);
  const ImportResult r = ImportD4rl(path, kEnv);  // without timeouts only terminals end episodes
  EXPECT_EQ(r.dataset.size(), 3);
  EXPECT_EQ(r.dropped_rows, 6);

  H5Writer(path, true).Delete("terminals");
  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv); }), HasSubstr(path + ": terminals: missing dataset"));
  WriteD4rl(path);
  H5Writer(path, true).F32("observations", std::vector<float>(27, 0.0f), {9, 3});
  EXPECT_THAT(ErrorOf([&] { ImportD4rl(path, kEnv); }),
              HasSubstr("observations: shape (9, 3), expected (N, 2): Test-v0 has obs_dim 2"));
  WriteD4rl(path);
  std::vector<double> rewards(9, 0.0);
  rewards[4] = INFINITY;
  H5Writer(path, true).F64("rewards", rewards, {9});
  EXPECT_EQ(ErrorOf([&] { ImportD4rl(path, kEnv); }), path + ": rewards[4]: inf");
}

// --- robomimic ---

// demo_0 (3 steps, done), demo_1, demo_2, demo_10 (2 steps each, not done). obs/a (T, 1) f8 = 10 d + t,
// obs/b (T,) f4 = -(10 d + t), obs/image uint8 (T, 2, 2, 3) ignored; next_obs the same + 0.5.
void WriteRobomimic(const std::string& path) {
  H5Writer w(path);
  for (int d : {0, 1, 2, 10}) {
    const std::string g = "data/demo_" + std::to_string(d);
    const int t_count = d == 0 ? 3 : 2;
    const auto t = static_cast<hsize_t>(t_count);
    std::vector<double> a, na, rewards, dones;
    std::vector<float> b, nb, act;
    for (int i = 0; i < t_count; ++i) {
      a.push_back(10 * d + i);
      b.push_back(-static_cast<float>(10 * d + i));
      na.push_back(10 * d + i + 0.5);
      nb.push_back(-static_cast<float>(10 * d + i) + 0.5f);
      act.push_back(static_cast<float>(i));
      rewards.push_back(1.0);
      dones.push_back(d == 0 && i + 1 == t_count ? 1 : 0);
    }
    w.F64(g + "/obs/a", a, {t, 1});
    w.F32(g + "/obs/b", b, {t});
    w.U8(g + "/obs/image", std::vector<uint8_t>(t * 12, 0), {t, 2, 2, 3});
    w.F64(g + "/next_obs/a", na, {t, 1});
    w.F32(g + "/next_obs/b", nb, {t});
    w.F32(g + "/actions", act, {t, 1});
    w.F64(g + "/rewards", rewards, {t});
    w.I64(g + "/dones", std::vector<int64_t>(dones.begin(), dones.end()), {t});
  }
  w.FixedStrings("mask/worse", {"demo_0", "demo_2"});
  w.FixedStrings("mask/better", {"demo_1"});
  w.FixedStrings("mask/okay", {"demo_0"});
}

TEST_F(ImportTest, RobomimicOneDemonstratorPerDemoWithDefaultKeys) {
  const std::string path = File("lift_mh.hdf5");
  WriteRobomimic(path);
  const Dataset d = ImportRobomimic(path, kEnv).dataset;
  ASSERT_EQ(d.num_demonstrators(), 4);
  EXPECT_EQ(d.demonstrators[2].name, "demo_2");
  EXPECT_EQ(d.demonstrators[3].name, "demo_10");
  ASSERT_EQ(d.size(), 9);
  // obs = (a, b): keys by name, the uint8 image left out.
  EXPECT_EQ(d.observations[0], 0.0f);
  EXPECT_EQ(d.observations[3 * 2], 10.0f);
  EXPECT_EQ(d.observations[3 * 2 + 1], -10.0f);
  EXPECT_EQ(d.observations[8 * 2], 101.0f);
  EXPECT_EQ(d.next_observations[8 * 2], 101.5f);
  EXPECT_EQ(d.terminated[2], 1);  // demo_0: dones[-1] = 1
  EXPECT_EQ(d.truncated[4], 1);   // demo_1: dones[-1] = 0
  EXPECT_EQ(d.demonstrators[0].true_mean_return, 3.0);
}

TEST_F(ImportTest, RobomimicGroupsByFilterKeys) {
  const std::string path = File("lift_mh.hdf5");
  WriteRobomimic(path);
  const ImportResult r = ImportRobomimic(path, kEnv, RobomimicOptions{{}, {"better", "worse"}});
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[0].name, "better");
  EXPECT_EQ(d.demonstrators[1].name, "worse");
  EXPECT_EQ(d.demonstrator, (std::vector<int32_t>{0, 0, 1, 1, 1, 1, 1}));
  EXPECT_EQ(d.observations[0], 10.0f);      // demo_1
  EXPECT_EQ(d.observations[5 * 2], 20.0f);  // demo_2 after demo_0
  EXPECT_EQ(r.dropped_episodes, 1);         // demo_10 is in no group
  EXPECT_EQ(r.dropped_rows, 2);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("1 demos (2 steps) are in none of the filter keys"));

  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(path, kEnv, RobomimicOptions{{}, {"worse", "okay"}}); }),
              HasSubstr("demo_0 is in both mask/worse and mask/okay"));
  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(path, kEnv, RobomimicOptions{{}, {"best"}}); }),
              HasSubstr("mask/best: missing (filter keys in the file: better, okay, worse)"));
}

TEST_F(ImportTest, RobomimicObsKeysAndMalformedFiles) {
  const std::string path = File("lift_mh.hdf5");
  WriteRobomimic(path);
  const Dataset d = ImportRobomimic(path, kEnv, RobomimicOptions{{"b", "a"}, {}}).dataset;
  EXPECT_EQ(d.observations[3 * 2], -10.0f);
  EXPECT_EQ(d.observations[3 * 2 + 1], 10.0f);
  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(path, kEnv, RobomimicOptions{{"a"}, {}}); }),
              HasSubstr("data/demo_0/obs: the keys a (1) give 1 values per step; Test-v0 has obs_dim 2"));
  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(path, kEnv, RobomimicOptions{{"a", "c"}, {}}); }),
              HasSubstr("data/demo_0/obs/c: missing (obs key 'c')"));
  H5Writer(path, true).Delete("data/demo_1/dones");
  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(path, kEnv); }), HasSubstr("data/demo_1/dones: missing dataset"));
  H5Writer(File("empty.hdf5")).Group("other");
  EXPECT_THAT(ErrorOf([&] { ImportRobomimic(File("empty.hdf5"), kEnv); }), HasSubstr("data: missing group"));
}

// --- minari ---

void WriteMinari(const std::string& path, bool end_last = true) {
  H5Writer w(path);
  // episode_0: 3 steps, terminated; episode_1: 2 steps, truncated.
  w.F64("episode_0/observations", {0, 0, 1, 1, 2, 2, 3, 3}, {4, 2});
  w.F32("episode_0/actions", {0.1f, 0.2f, 0.3f}, {3, 1});
  w.F64("episode_0/rewards", {1, 2, 3}, {3});
  w.Bool("episode_0/terminations", {0, 0, 1});
  w.Bool("episode_0/truncations", {0, 0, 0});
  w.F64("episode_1/observations", {10, 10, 11, 11, 12, 12}, {3, 2});
  w.F32("episode_1/actions", {0.4f, 0.5f}, {2, 1});
  w.F64("episode_1/rewards", {4, 5}, {2});
  w.Bool("episode_1/terminations", {0, 0});
  w.Bool("episode_1/truncations", {0, end_last ? uint8_t{1} : uint8_t{0}});
}

TEST_F(ImportTest, MinariEpisodesBecomeDemonstrators) {
  fs::create_directories(dir_.path() / "pen-human-v1" / "data");
  const std::string dataset_dir = (dir_.path() / "pen-human-v1").string();
  WriteMinari(dataset_dir + "/data/main_data.hdf5");
  const ImportResult r = ImportMinari(dataset_dir, kEnv);
  const Dataset& d = r.dataset;
  ASSERT_EQ(d.size(), 5);
  ASSERT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[1].name, "episode_1");
  EXPECT_EQ(d.demonstrators[1].true_mean_return, 9.0);
  EXPECT_EQ(d.observations, (std::vector<float>{0, 0, 1, 1, 2, 2, 10, 10, 11, 11}));
  EXPECT_EQ(d.next_observations, (std::vector<float>{1, 1, 2, 2, 3, 3, 11, 11, 12, 12}));
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{0, 0, 1, 0, 0}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 0, 0, 0, 1}));

  const Dataset one = ImportMinari(dataset_dir + "/data/main_data.hdf5", kEnv, MinariOptions{true}).dataset;
  ASSERT_EQ(one.num_demonstrators(), 1);
  EXPECT_EQ(one.demonstrators[0].true_mean_return, 7.5);
  const Dataset named = ImportMinari(dataset_dir, kEnv, MinariOptions{true}).dataset;
  EXPECT_EQ(named.demonstrators[0].name, "pen-human-v1");
}

TEST_F(ImportTest, MinariMalformedFiles) {
  const std::string path = File("main_data.hdf5");
  WriteMinari(path, /*end_last=*/false);
  const ImportResult r = ImportMinari(path, kEnv);
  EXPECT_EQ(r.dataset.truncated[4], 1);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_THAT(r.warnings[0], HasSubstr("1 episodes end with neither"));

  H5Writer(path, true).F64("episode_1/observations", {10, 10, 11, 11}, {2, 2});
  EXPECT_THAT(ErrorOf([&] { ImportMinari(path, kEnv); }),
              HasSubstr("episode_1/observations: 2 rows, expected 3 (one more than actions"));
  WriteMinari(path);
  H5Writer(path, true).Bool("episode_0/terminations", {0, 1, 1});
  EXPECT_THAT(ErrorOf([&] { ImportMinari(path, kEnv); }),
              HasSubstr("episode_0/terminations[1]: set before the episode's last step (2)"));
  WriteMinari(path);
  {
    H5Writer w(path, true);
    w.Delete("episode_0/observations");
    w.Group("episode_0/observations/pixels");
  }
  EXPECT_THAT(ErrorOf([&] { ImportMinari(path, kEnv); }), HasSubstr("Dict observation space"));
  fs::create_directories(dir_.path() / "no_data");
  EXPECT_THAT(ErrorOf([&] { ImportMinari((dir_.path() / "no_data").string(), kEnv); }), HasSubstr("found neither"));
}

// --- csv ---

std::string WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

const char* kCsv =
    "episode,demonstrator,obs_0,obs_1,act_0,reward,terminated,truncated\r\n"
    "0,1,0.0,0.1,1.0,1,0,0\r\n"
    "0,1,1.0,1.1,2.0,2,0,1\r\n"
    "0,0,2.0,2.1,3.0,3,0,0\r\n"
    "1,0,3.0,3.1,4.0,4,0,0\r\n"
    "1,0,4.0,4.1,5.0,5,1,0\r\n"
    "\r\n";

TEST_F(ImportTest, CsvRowsBecomeEpisodesOfTheirDemonstrators) {
  const std::string path = WriteText(File("demos.csv"), kCsv);
  const Dataset d = ImportCsv(path, kEnv).dataset;
  ASSERT_EQ(d.size(), 5);
  ASSERT_EQ(d.num_demonstrators(), 2);
  EXPECT_EQ(d.demonstrators[0].name, "demonstrator_0");
  EXPECT_EQ(d.demonstrators[0].true_mean_return, 6.0);
  EXPECT_EQ(d.demonstrators[1].true_mean_return, 3.0);
  EXPECT_EQ(d.demonstrator, (std::vector<int32_t>{0, 0, 0, 1, 1}));
  EXPECT_EQ(d.episode, (std::vector<int32_t>{0, 1, 1, 2, 2}));
  EXPECT_EQ(d.observations, (std::vector<float>{2.0f, 2.1f, 3.0f, 3.1f, 4.0f, 4.1f, 0.0f, 0.1f, 1.0f, 1.1f}));
  EXPECT_EQ(d.actions, (std::vector<float>{3, 4, 5, 1, 2}));
  // No flag on an episode's last row: terminated; truncated = 1: truncated.
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{1, 0, 1, 0, 0}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 0, 0, 0, 1}));
  EXPECT_FALSE(d.has_next_observations());
}

TEST_F(ImportTest, CsvWithNextObservationsAndNoRewards) {
  const std::string path = WriteText(File("next.csv"),
                                     "demonstrator,episode,obs_0,obs_1,act_0,next_obs_0,next_obs_1\n"
                                     "0,0,1,2,3,4,5\n");
  const Dataset d = ImportCsv(path, kEnv).dataset;
  EXPECT_EQ(d.next_observations, (std::vector<float>{4, 5}));
  EXPECT_FALSE(d.has_rewards());
  EXPECT_EQ(d.terminated[0], 1);
}

TEST_F(ImportTest, CsvErrorsNameLineAndColumn) {
  const std::string head = "demonstrator,episode,obs_0,obs_1,act_0,terminated\n";
  auto error = [&](const std::string& name, const std::string& text) {
    return ErrorOf([&] { ImportCsv(WriteText(File(name), text), kEnv); });
  };
  EXPECT_THAT(error("a.csv", "demonstrator,episode,obs_0,obs_1,act_0,rewards\n0,0,1,2,3,4\n"),
              HasSubstr("a.csv: line 1, column 6: unknown column 'rewards'"));
  EXPECT_THAT(error("b.csv", "demonstrator,episode,obs_0,obs_1\n0,0,1,2\n"), HasSubstr("line 1: missing column 'act_0'"));
  EXPECT_THAT(error("c.csv", "demonstrator,episode,obs_0,obs_1,obs_2,act_0\n0,0,1,2,3,4\n"),
              HasSubstr("line 1, column 5: obs_2 is beyond Test-v0's obs_dim 2"));
  EXPECT_THAT(error("d.csv", head + "0,0,1,2,3,0\n0,0,nan,2,3,0\n"), HasSubstr("d.csv: line 3, column 3 (obs_0): NaN"));
  EXPECT_THAT(error("e.csv", head + "0,0,1,x2,3,0\n"), HasSubstr("line 2, column 4 (obs_1): 'x2' is not a number"));
  EXPECT_THAT(error("f.csv", head + "0,0,1,2,3\n"), HasSubstr("line 2: 5 fields, the header has 6"));
  EXPECT_THAT(error("g.csv", head + "0,0,1,2,3,0\n0,1,1,2,3,0\n0,0,1,2,3,0\n"),
              HasSubstr("line 4: episode 0 of demonstrator 0 continues after other rows"));
  EXPECT_THAT(error("h.csv", head + "0,0,1,2,3,1\n0,0,1,2,3,0\n"),
              HasSubstr("line 2, column 6 (terminated): set, but the row is not the last of episode 0"));
  EXPECT_THAT(error("i.csv", head + "-1,0,1,2,3,0\n"), HasSubstr("line 2, column 1 (demonstrator): '-1' is not an integer id"));
  EXPECT_THAT(error("j.csv", head), HasSubstr("no data rows"));
  EXPECT_THAT(error("k.csv", "demonstrator,episode,obs_0,obs_0,obs_1,act_0\n"), HasSubstr("column 'obs_0' appears twice"));
  EXPECT_THAT(ErrorOf([&] { ImportCsv(File("absent.csv"), kEnv); }), HasSubstr("absent.csv: cannot open"));
}

// --- env target ---

TEST(ImportEnvTarget, ReadsTheRegistry) {
  const EnvTarget t = EnvTargetFor("Pendulum-v0");
  EXPECT_EQ(t.obs_dim, 3);
  EXPECT_EQ(t.act_dim, 1);
  EXPECT_EQ(t.max_episode_steps, 200);
  EXPECT_THROW(EnvTargetFor("NoSuchEnv-v0"), std::invalid_argument);
  const std::string dir = (fs::temp_directory_path() / "vild_import_dims.csv").string();
  WriteText(dir, "demonstrator,episode,obs_0,obs_1,act_0\n0,0,1,2,3\n");
  EXPECT_THAT(ErrorOf([&] { ImportCsv(dir, t); }), HasSubstr("line 1: missing column 'obs_2'"));
  fs::remove(dir);
}

}  // namespace
}  // namespace vild::data
