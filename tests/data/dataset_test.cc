#include "vild/data/dataset.h"

#include <cmath>
#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../testing/errors.h"
#include "make_dataset.h"

namespace vild::data {
namespace {

using ::testing::HasSubstr;
using testing_util::ErrorOf;
using testing_util::MakeDataset;

// The message of Validate("demos.h5") after `mutate` breaks a valid dataset.
std::string ValidationError(const std::function<void(Dataset&)>& mutate) {
  Dataset d = MakeDataset();  // K = 2, 2 episodes of 4 rows each: 16 rows, obs 3, act 2
  mutate(d);
  try {
    d.Validate("demos.h5");
  } catch (const DatasetError& e) {
    return e.what();
  }
  return "";
}

TEST(DatasetValidate, AcceptsAValidDataset) {
  EXPECT_NO_THROW(MakeDataset().Validate("demos.h5"));
  EXPECT_NO_THROW(MakeDataset(3, 1, 1, 1, 1, false, false).Validate("demos.h5"));
}

TEST(DatasetValidate, RejectsNonPositiveDims) {
  EXPECT_THAT(ValidationError([](Dataset& d) { d.meta.obs_dim = 0; }), HasSubstr("demos.h5: obs_dim must be > 0"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.meta.act_dim = -1; }), HasSubstr("demos.h5: act_dim must be > 0"));
}

TEST(DatasetValidate, RejectsAnEmptyDataset) {
  const Dataset full = MakeDataset();
  Dataset d;
  d.meta = full.meta;
  d.demonstrators = full.demonstrators;
  EXPECT_THAT(ErrorOf([&] { d.Validate("demos.h5"); }), HasSubstr("demos.h5: no transitions (N = 0)"));
}

TEST(DatasetValidate, RejectsArraySizesThatDoNotMatchN) {
  EXPECT_THAT(ValidationError([](Dataset& d) { d.observations.pop_back(); }),
              HasSubstr("observations has 47 values, expected N x obs_dim = 16 x 3 = 48"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.actions.push_back(0); }),
              HasSubstr("actions has 33 values, expected N x act_dim = 16 x 2 = 32"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.next_observations.resize(3); }),
              HasSubstr("next_observations has 3 values, expected N x obs_dim = 16 x 3 = 48 (or none)"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.rewards.pop_back(); }), HasSubstr("rewards has 15 values"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.step.pop_back(); }), HasSubstr("step has 15 values, expected N = 16"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.truncated.pop_back(); }), HasSubstr("truncated has 15 values"));
  // Optional arrays may be empty.
  EXPECT_EQ(ValidationError([](Dataset& d) {
              d.next_observations.clear();
              d.rewards.clear();
            }),
            "");
}

TEST(DatasetValidate, NamesTheFieldRowAndColumnOfNonFiniteValues) {
  EXPECT_EQ(ValidationError([](Dataset& d) { d.actions[7 * 2 + 1] = NAN; }), "demos.h5: actions[7][1]: NaN");
  EXPECT_EQ(ValidationError([](Dataset& d) { d.observations[5 * 3 + 2] = -INFINITY; }),
            "demos.h5: observations[5][2]: -inf");
  EXPECT_EQ(ValidationError([](Dataset& d) { d.next_observations[3] = INFINITY; }),
            "demos.h5: next_observations[1][0]: inf");
  EXPECT_EQ(ValidationError([](Dataset& d) { d.rewards[9] = NAN; }), "demos.h5: rewards[9]: NaN");
}

TEST(DatasetValidate, RejectsDemonstratorIdsOutOfRangeOrNotGrouped) {
  EXPECT_THAT(ValidationError([](Dataset& d) { d.demonstrator[15] = 2; }),
              HasSubstr("demonstrator[15]: 2 out of range [0, 2)"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.demonstrator[0] = -1; }),
              HasSubstr("demonstrator[0]: -1 out of range"));
  EXPECT_THAT(ValidationError([](Dataset& d) {
                for (int i = 0; i < 8; ++i) d.demonstrator[i] = 1;
                for (int i = 8; i < 16; ++i) d.demonstrator[i] = 0;
              }),
              HasSubstr("demonstrator[8]: 0 after 1: rows must be grouped by demonstrator in ascending order"));
}

TEST(DatasetValidate, RejectsADemonstratorWithoutRows) {
  EXPECT_EQ(ValidationError([](Dataset& d) { d.demonstrators.push_back({"idle", "", std::nullopt, std::nullopt}); }),
            "demos.h5: demonstrator 2 ('idle') has no rows");
  Dataset d = MakeDataset();
  d.demonstrators.clear();
  EXPECT_THAT(ErrorOf([&] { d.Validate("x"); }), HasSubstr("no demonstrators listed"));
}

TEST(DatasetValidate, RejectsEpisodesThatAreNotNumberedInRowOrder) {
  EXPECT_THAT(ValidationError([](Dataset& d) {
                for (auto& e : d.episode) e += 1;
              }),
              HasSubstr("episode[0]: 1, expected 0"));
  EXPECT_THAT(ValidationError([](Dataset& d) {
                for (int i = 8; i < 16; ++i) d.episode[i] += 1;
              }),
              HasSubstr("episode[8]: 3, expected 2 (episodes are numbered 0, 1, ... in row order)"));
}

TEST(DatasetValidate, RejectsAnEpisodeSpanningTwoDemonstrators) {
  // Rows 8..11 are episode 2 of demonstrator 1; relabel them episode 1 (demonstrator 0's last).
  EXPECT_THAT(ValidationError([](Dataset& d) {
                d.terminated[7] = d.truncated[7] = 0;
                for (int i = 8; i < 16; ++i) d.episode[i] -= 1;
                for (int i = 8; i < 12; ++i) d.step[i] = 4 + (i - 8);
              }),
              HasSubstr("episode 1 spans demonstrators 0 and 1 (row 8)"));
}

TEST(DatasetValidate, RejectsStepsThatDoNotCountFromZero) {
  EXPECT_THAT(ValidationError([](Dataset& d) { d.step[4] = 1; }),
              HasSubstr("step[4]: 1, expected 0 (first row of episode 1)"));
  EXPECT_THAT(ValidationError([](Dataset& d) { d.step[6] = 3; }), HasSubstr("step[6]: 3, expected 2 (episode 1)"));
}

TEST(DatasetValidate, RejectsEpisodeEndsInTheWrongPlace) {
  EXPECT_EQ(ValidationError([](Dataset& d) { d.truncated[7] = 0; }),
            "demos.h5: episode 1 (rows 4..7) has no end (neither terminated nor truncated on its last row)");
  EXPECT_EQ(ValidationError([](Dataset& d) { d.terminated[13] = 1; }),
            "demos.h5: terminated[13]: set inside episode 3 (rows 12..15), not on its last row");
  EXPECT_THAT(ValidationError([](Dataset& d) { d.truncated[3] = 2; }), HasSubstr("truncated[3]: 2 (must be 0 or 1)"));
  // Both flags on a last row is allowed (the MDP ended at the time limit).
  EXPECT_EQ(ValidationError([](Dataset& d) { d.truncated[3] = 1; }), "");
}

TEST(DatasetValidate, ValidateForChecksTheEnv) {
  Dataset d = MakeDataset();
  EXPECT_NO_THROW(d.ValidateFor("Test-v0", 3, 2, "demos.h5"));
  EXPECT_EQ(ErrorOf([&] { d.ValidateFor("Test-v0", 111, 2, "demos.h5"); }),
            "demos.h5: obs_dim 3 does not match Test-v0 (111)");
  EXPECT_EQ(ErrorOf([&] { d.ValidateFor("Test-v0", 3, 8, "demos.h5"); }),
            "demos.h5: act_dim 2 does not match Test-v0 (8)");
  EXPECT_EQ(ErrorOf([&] { d.ValidateFor("Ant-v2", 3, 2, "demos.h5"); }),
            "demos.h5: the data are for Test-v0, not Ant-v2");
  d.meta.env_id = "";
  EXPECT_EQ(ErrorOf([&] { d.ValidateFor("Ant-v2", 111, 8, "demos.h5"); }),
            "demos.h5: obs_dim 3 does not match Ant-v2 (111)");
}

TEST(DatasetRanges, GivesEachDemonstratorsBlock) {
  Dataset d = MakeDataset(3, 2, 4);
  const std::vector<IndexRange> r = d.DemonstratorRanges();
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].begin, 0);
  EXPECT_EQ(r[0].end, 8);
  EXPECT_EQ(r[1].begin, 8);
  EXPECT_EQ(r[1].end, 16);
  EXPECT_EQ(r[2].begin, 16);
  EXPECT_EQ(r[2].end, 24);
  EXPECT_EQ(r[2].size(), 8);
}

TEST(DatasetStats, CountsPairsEpisodesReturnsAndActionRanges) {
  Dataset d = MakeDataset(2, 2, 4);
  // Demonstrator 1: episode returns 0.25 * (8+9+10+11) = 9.5 and 0.25 * (12+...+15) = 13.5.
  const std::vector<DemonstratorStats> s = d.ComputeStats();
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].pairs, 8);
  EXPECT_EQ(s[1].episodes, 2);
  EXPECT_DOUBLE_EQ(s[1].mean_return, 11.5);
  EXPECT_DOUBLE_EQ(s[1].std_return, 2.0);  // population std
  EXPECT_DOUBLE_EQ(s[1].min_return, 9.5);
  EXPECT_DOUBLE_EQ(s[1].max_return, 13.5);
  ASSERT_EQ(s[1].action_min.size(), 2u);
  EXPECT_DOUBLE_EQ(s[1].action_min[0], -15.0);
  EXPECT_DOUBLE_EQ(s[1].action_max[0], -8.0);
  EXPECT_FLOAT_EQ(static_cast<float>(s[1].action_min[1]), -15.01f);
  EXPECT_FLOAT_EQ(static_cast<float>(s[1].action_max[1]), -8.01f);
  EXPECT_DOUBLE_EQ(s[0].mean_return, 0.25 * (6 + 22) / 2.0);

  d.rewards.clear();
  const std::vector<DemonstratorStats> no_rewards = d.ComputeStats();
  EXPECT_TRUE(std::isnan(no_rewards[0].mean_return));
  EXPECT_TRUE(std::isnan(no_rewards[0].std_return));
  EXPECT_EQ(no_rewards[0].episodes, 2);
}

TEST(DatasetSort, GroupsRowsByDemonstratorAndRenumbersEpisodes) {
  // Three episodes, interleaved: (k=1, label 7), (k=0, label 3), (k=1, label 2); the sort keeps each
  // episode's rows in order, orders k = 0 first, and inside k = 1 the label order 2 < 7.
  Dataset d = MakeDataset(1, 3, 2, 1, 1);
  d.demonstrators.push_back({"second", "", std::nullopt, std::nullopt});
  d.demonstrator = {1, 1, 0, 0, 1, 1};
  d.episode = {7, 7, 3, 3, 2, 2};
  SortByDemonstrator(d);
  EXPECT_EQ(d.demonstrator, (std::vector<int32_t>{0, 0, 1, 1, 1, 1}));
  EXPECT_EQ(d.episode, (std::vector<int32_t>{0, 0, 1, 1, 2, 2}));
  EXPECT_EQ(d.observations, (std::vector<float>{2, 3, 4, 5, 0, 1}));
  EXPECT_EQ(d.actions, (std::vector<float>{-2, -3, -4, -5, -0.0f, -1}));
  EXPECT_EQ(d.next_observations, (std::vector<float>{2.5, 3.5, 4.5, 5.5, 0.5, 1.5}));
  EXPECT_EQ(d.rewards, (std::vector<double>{0.5, 0.75, 1.0, 1.25, 0.0, 0.25}));
  EXPECT_EQ(d.step, (std::vector<int32_t>{0, 1, 0, 1, 0, 1}));
  EXPECT_EQ(d.terminated, (std::vector<uint8_t>{0, 0, 0, 1, 0, 1}));
  EXPECT_EQ(d.truncated, (std::vector<uint8_t>{0, 1, 0, 0, 0, 0}));
  EXPECT_NO_THROW(d.Validate("sorted"));
}

TEST(DatasetSort, RejectsInconsistentSizes) {
  Dataset d = MakeDataset();
  d.episode.pop_back();
  EXPECT_THAT(ErrorOf([&] { SortByDemonstrator(d); }), HasSubstr("episode has 15 values"));
}

}  // namespace
}  // namespace vild::data

namespace vild::data {
namespace {

TEST(DatasetSplit, OneDemonstratorPerEpisodeKeepsNamesNoiseAndOwnReturns) {
  const Dataset d = testing_util::MakeDataset();  // K = 2 demonstrators x 2 episodes
  const Dataset s = SplitByEpisode(d);
  ASSERT_EQ(s.num_demonstrators(), 4);
  EXPECT_NO_THROW(s.Validate("split"));
  EXPECT_EQ(s.demonstrators[2].name, d.demonstrators[1].name + "/ep2");
  EXPECT_EQ(s.demonstrators[3].noise_level, d.demonstrators[1].noise_level);
  const auto stats = s.ComputeStats();
  for (size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(stats[k].episodes, 1);
    ASSERT_TRUE(s.demonstrators[k].true_mean_return.has_value());
    EXPECT_NEAR(*s.demonstrators[k].true_mean_return, stats[k].mean_return, 1e-9);
  }
}

TEST(DatasetPairing, NextStatePairsEachActionWithTheStateAfterIt) {
  const Dataset d = MakeDataset();  // row i: obs i + j/10, next obs i + 0.5 + j/10, action -(i + j/100)
  const Dataset p = PairWithNextState(d, "demos.h5");
  EXPECT_NO_THROW(p.Validate("paired"));
  EXPECT_FLOAT_EQ(p.observations[7 * 3 + 1], 7.6f);  // row 7, column 1: its s_{t+1}
  EXPECT_EQ(p.observations, d.next_observations);
  EXPECT_EQ(p.actions, d.actions);
  EXPECT_EQ(p.next_observations, d.next_observations);
  EXPECT_EQ(p.demonstrator, d.demonstrator);
}

TEST(DatasetPairing, NextStateWithoutNextObservationsNamesTheFileAndField) {
  const Dataset d = MakeDataset(2, 2, 4, 3, 2, /*next=*/false);
  EXPECT_THAT(ErrorOf([&] { PairWithNextState(d, "demos.h5"); }), HasSubstr("demos.h5: next_observations: missing"));
}

}  // namespace
}  // namespace vild::data
