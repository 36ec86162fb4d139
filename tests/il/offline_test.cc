// The offline baselines (BC, BC-D, Co-teaching): Co-teaching's schedule and exchange, learning on the point task,
// BC-D's ranking of the demonstrators, and bit-identical resume through the trainer.
#include "vild/il/offline.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "../testing/point_env.h"
#include "../testing/point_expert.h"
#include "vild/data/generator.h"
#include "vild/il/vild_run.h"
#include "vild/rl/trainer.h"

namespace vild::il {
namespace {

namespace fs = std::filesystem;
using testing_util::PointEnv;

TEST(CoTeachingTest, ForgetRateRampsAsLinspace0To0p4OverTenEpochsThenStays) {
  EXPECT_DOUBLE_EQ(ForgetRate(0, 10.0, 0.4, 10), 0.0);
  EXPECT_DOUBLE_EQ(ForgetRate(9, 10.0, 0.4, 10), 0.0);          // still epoch 0
  EXPECT_DOUBLE_EQ(ForgetRate(30, 10.0, 0.4, 10), 0.4 * 3 / 9);  // epoch 3
  EXPECT_DOUBLE_EQ(ForgetRate(90, 10.0, 0.4, 10), 0.4);          // epoch 9: the ramp's end
  EXPECT_DOUBLE_EQ(ForgetRate(100000, 10.0, 0.4, 10), 0.4);
}

TEST(CoTeachingTest, Keeps153Of256RowsAndEachNetworkGetsTheOthersSmallestLosses) {
  auto gen = at::detail::createCPUGenerator(3);
  const torch::Tensor l1 = at::rand({256}, gen), l2 = at::rand({256}, gen);
  const CoTeachingRows r = SelectSmallLoss(l1, l2, 0.4);
  ASSERT_EQ(r.for_first.size(0), 153);  // int((1 - 0.4) 256)
  ASSERT_EQ(r.for_second.size(0), 153);
  // The first network learns on the rows the second finds cleanest, and back.
  const double cut2 = std::get<0>(l2.sort())[152].item<double>(), cut1 = std::get<0>(l1.sort())[152].item<double>();
  EXPECT_LE(l2.index_select(0, r.for_first).max().item<double>(), cut2);
  EXPECT_LE(l1.index_select(0, r.for_second).max().item<double>(), cut1);
  EXPECT_GT(l1.index_select(0, r.for_first).max().item<double>(), cut1 - 1e-9);  // not the first's own picks
}

data::Dataset PointDemos(const std::vector<double>& levels) {
  testing_util::PointExpert expert;
  PointEnv env;
  data::GeneratorConfig g;
  g.levels = levels;
  g.min_pairs = 500;
  g.seed = 4;
  return data::GenerateDemonstrations(g, expert, env);
}

config::RlRunConfig OfflineConfig(const std::string& method, uint64_t seed,
                                  const std::vector<std::pair<std::string, std::string>>& keys = {}) {
  config::RlRunConfig c;
  c.il = method;
  c.algo = "sac";
  c.seed = seed;
  c.options = FindMethod(method).options();
  for (auto& f : c.options->Fields()) {
    for (const auto& [k, v] : keys) {
      if (f.name == k) f.set(v);
    }
  }
  return c;
}

std::unique_ptr<rl::Agent> MakeOffline(const config::RlRunConfig& c, const data::Dataset& demos, const std::string& dir) {
  return FindMethod(c.il).agent(MethodSetup{c, demos, PointEnv::MakeSpec(), dir});
}

double GreedyReturn(rl::Agent& agent) {
  PointEnv env;
  env.Seed(123);
  return rl::EvaluateGreedy([&](const double* o, double* a) { agent.ActGreedy(o, a); }, env, 10).mean_return;
}

class OfflineLearningTest : public testing::TestWithParam<std::string> {};

// Standing still scores about -33, the expert about -4: a broken regression stays far below -8. Co-teaching runs
// with forget rate 0.1: with the paper's 0.4 it drops the informative early-episode rows of this task (most rows
// lie near the origin, where the expert's action is about 0) and learns to stand still (-31; docs/baselines.md).
TEST_P(OfflineLearningTest, LearnsThePointTaskFromExpertDataToBetterThanMinus8In2000Steps) {
  const data::Dataset demos = PointDemos({0.01});
  auto agent = MakeOffline(OfflineConfig(GetParam(), 5, {{"lr", "0.003"}, {"forget_rate", "0.1"}}), demos, "");
  const double before = GreedyReturn(*agent);
  for (int i = 0; i < 2000; ++i) agent->Iterate();
  const double after = GreedyReturn(*agent);
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -8.0) << GetParam() << ": before " << before;
}

INSTANTIATE_TEST_SUITE_P(Methods, OfflineLearningTest, testing::Values("bc", "bcd", "coteaching"));

TEST(BcdTest, RanksFourDemonstratorsOfNoise0p05To1ByTheirLearnedCWithSpearman1) {
  const data::Dataset demos = PointDemos({0.05, 0.3, 0.6, 1.0});
  auto agent = MakeOffline(OfflineConfig("bcd", 7, {{"posterior_lr", "0.01"}, {"noise_lr", "0.01"}}), demos, "");
  for (int i = 0; i < 1500; ++i) agent->Iterate();
  const auto* ranking = dynamic_cast<const DemonstratorRanking*>(agent.get());
  ASSERT_NE(ranking, nullptr);
  const QualityReport report = MakeQualityReport(ranking->Quality(), demos, 1500);
  EXPECT_DOUBLE_EQ(report.spearman_noise, 1.0) << FormatQualityTable(report, demos);
}

class OfflineResumeTest : public testing::TestWithParam<std::string> {};

TEST_P(OfflineResumeTest, ThreeHundredPlusResumeEqualsSixHundredStraightWithTheRankingLog) {
  const data::Dataset demos = PointDemos({0.05, 0.6});
  const std::string base = (fs::temp_directory_path() / ("vild_off_" + GetParam() + std::to_string(::getpid()))).string();
  const config::RlRunConfig c = OfflineConfig(GetParam(), 9);
  auto run = [&](int64_t steps, const std::string& dir, bool resume) {
    rl::TrainerConfig t;
    t.total_steps = steps;
    t.eval_every = 100;
    t.eval_episodes = 2;
    t.checkpoint_every = 100;
    t.out_dir = dir;
    auto trainer = std::make_unique<rl::Trainer>(t, MakeOffline(c, demos, dir), std::make_unique<PointEnv>(), 9);
    trainer->Run(resume);
    return trainer;
  };
  auto straight = run(600, base + "_a", false);
  run(300, base + "_b", false);
  auto resumed = run(600, base + "_b", true);
  EXPECT_EQ(resumed->eval_history(), straight->eval_history());
  const double obs[2] = {0.4, -0.3};
  double a1[2], a2[2];
  straight->agent().ActGreedy(obs, a1);
  resumed->agent().ActGreedy(obs, a2);
  EXPECT_EQ(a1[0], a2[0]);
  EXPECT_EQ(a1[1], a2[1]);
  if (GetParam() == "bcd") {
    auto lines = [](const std::string& p) {
      std::ifstream in(p);
      std::vector<std::string> out;
      for (std::string l; std::getline(in, l);) out.push_back(l);
      return out;
    };
    EXPECT_EQ(lines(base + "_b/demonstrator_quality.csv"), lines(base + "_a/demonstrator_quality.csv"));
    EXPECT_EQ(lines(base + "_a/demonstrator_quality.csv").size(), 1u + 7 * 2);  // header, 7 evaluations x K = 2
  }
  fs::remove_all(base + "_a");
  fs::remove_all(base + "_b");
}

INSTANTIATE_TEST_SUITE_P(Methods, OfflineResumeTest, testing::Values("bc", "bcd", "coteaching"));

}  // namespace
}  // namespace vild::il
