// `vild table`'s statistics on fixture run directories: the last-100 score, InfoGAIL's best context, the paper's
// bold rule, the counts of missing and failed runs, the scaled-budget label and the paper's column.
#include "vild/exp/table.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../data/h5_writer.h"
#include "../testing/errors.h"

namespace vild::exp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_util::ErrorOf;
using testing_util::TempDir;

class TableTest : public ::testing::Test {
 protected:
  TableTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  // A finished run: `evals` evaluations returning base + i (i = 0..evals-1), optional context columns.
  std::string Run(const std::string& name, const std::string& method, uint64_t seed, int evals, double base,
                  int64_t steps = 5000000, bool done = true, int contexts = 0) const {
    const std::string d = dir_.File(name);
    fs::create_directories(d);
    std::ofstream(d + "/config.yaml") << "algo: trpo\nenv: HalfCheetah-v2\nseed: " << seed << "\nil: " << method
                                      << "\nsteps: " << steps << "\ndemos: /x/HalfCheetah-v2_tsd.h5\n";
    std::ofstream p(d + "/progress.csv");
    p << "time/total_timesteps,eval/mean_reward";
    for (int c = 0; c < contexts; ++c) p << ",eval/context_" << c;
    p << "\n";
    for (int i = 0; i < evals; ++i) {
      p << (i + 1) * 1000 << "," << base + i;
      for (int c = 0; c < contexts; ++c) p << "," << base + i + 10 * c;
      p << "\n";
    }
    if (done) std::ofstream(d + "/report.json") << "{}";
    return d;
  }
  TempDir dir_;
};

TEST_F(TableTest, ScoreIsTheMeanOfTheLast100EvaluationsAndInfoGailsBestContext) {
  Run("g", "gail", 1, 150, 0.0);  // last 100: 50..149, mean 99.5
  Run("i", "infogail", 1, 150, 0.0, 5000000, true, 3);
  const std::vector<RunRecord> runs = CollectRuns({dir_.path().string()});
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_DOUBLE_EQ(runs[0].score, 99.5);
  EXPECT_EQ(runs[0].noise, "tsd");  // from the dataset's file name
  EXPECT_EQ(runs[0].state, JobState::kDone);
  EXPECT_DOUBLE_EQ(*runs[1].best_context, 119.5);  // context 2: base + 20
  const Table t = BuildTable(runs, {});
  EXPECT_DOUBLE_EQ(t.cells.at({"HalfCheetah-v2", "tsd", "infogail-best"}).ours.mean, 119.5);
}

// Best: a (about 100); b (about 50) differs at p < 1e-6; c (98..104) cannot be told from a at 1 %.
TEST_F(TableTest, BoldIsTheBestAndMethodsNotSignificantlyWorseAt1Percent) {
  const std::vector<double> a = {100, 101, 99, 100, 100}, b = {50, 51, 49, 50, 50}, c = {98, 103, 95, 104, 99};
  for (int s = 0; s < 5; ++s) {
    Run("a" + std::to_string(s), "vild", s + 1, 1, a[s]);
    Run("b" + std::to_string(s), "gail", s + 1, 1, b[s]);
    Run("c" + std::to_string(s), "airl", s + 1, 1, c[s]);
  }
  const Table t = BuildTable(CollectRuns({dir_.path().string()}), {});
  const Cell& va = t.cells.at({"HalfCheetah-v2", "tsd", "vild"});
  const Cell& vb = t.cells.at({"HalfCheetah-v2", "tsd", "gail"});
  const Cell& vc = t.cells.at({"HalfCheetah-v2", "tsd", "airl"});
  EXPECT_TRUE(va.bold);
  EXPECT_FALSE(vb.bold);
  EXPECT_LT(vb.p_vs_best, 1e-6);
  EXPECT_TRUE(vc.bold);
  EXPECT_GT(vc.p_vs_best, 0.01);
  EXPECT_EQ(va.done, 5);
  EXPECT_NEAR(va.ours.se, std::sqrt(0.5 / 5.0), 1e-12);
  EXPECT_EQ(t.methods.front(), "vild");  // the paper's row order
  EXPECT_THAT(TableMarkdown(t), HasSubstr("| VILD (IS) | **100 (0)** [5] |"));
}

TEST_F(TableTest, SweepCountsMissingFailedAndRunningJobs) {
  const fs::path sweep = dir_.path() / "sweep";
  fs::create_directories(sweep / "HalfCheetah-v2/gaussian/vild");
  std::ofstream(sweep / "sweep.json")
      << R"({"format": "vild-sweep", "jobs": [
        {"id": "HalfCheetah-v2/gaussian/vild/s1", "env": "HalfCheetah-v2", "noise": "gaussian", "method": "vild", "seed": 1},
        {"id": "HalfCheetah-v2/gaussian/vild/s2", "env": "HalfCheetah-v2", "noise": "gaussian", "method": "vild", "seed": 2},
        {"id": "HalfCheetah-v2/gaussian/vild/s3", "env": "HalfCheetah-v2", "noise": "gaussian", "method": "vild", "seed": 3},
        {"id": "HalfCheetah-v2/gaussian/vild/s4", "env": "HalfCheetah-v2", "noise": "gaussian", "method": "vild", "seed": 4}]})";
  Run("sweep/HalfCheetah-v2/gaussian/vild/s1", "vild", 1, 10, 4000.0);
  Run("sweep/HalfCheetah-v2/gaussian/vild/s2", "vild", 2, 10, 3000.0, 5000000, /*done=*/false);
  std::ofstream(sweep / "HalfCheetah-v2/gaussian/vild/s2/checkpoint.pt") << "x";
  std::ofstream(sweep / "HalfCheetah-v2/gaussian/vild/s3.log") << "vild: error: demos.h5: no such file\n";
  const Table t = BuildTable(CollectRuns({sweep.string()}), {});
  const Cell& c = t.cells.at({"HalfCheetah-v2", "gaussian", "vild"});
  EXPECT_EQ(c.done, 1);
  EXPECT_EQ(c.running, 1);  // interrupted: not scored unless partial
  EXPECT_EQ(c.failed, 1);
  EXPECT_EQ(c.missing, 1);
  EXPECT_DOUBLE_EQ(c.ours.mean, 4004.5);
  TableOptions partial;
  partial.partial = true;
  EXPECT_EQ(BuildTable(CollectRuns({sweep.string()}), partial).cells.at({"HalfCheetah-v2", "gaussian", "vild"}).done, 2);
  EXPECT_THAT(TableMarkdown(t), HasSubstr("[1, 1 running, 1 failed, 1 missing]"));
}

TEST_F(TableTest, RunsBelowThePapersBudgetAreLabelledScaled) {
  Run("short", "gail", 1, 5, 1.0, 1000000);
  Run("bc", "bc", 1, 5, 1.0, 1000000);  // the offline methods' budget is 1M gradient steps
  const Table t = BuildTable(CollectRuns({dir_.path().string()}), {});
  EXPECT_TRUE(t.cells.at({"HalfCheetah-v2", "tsd", "gail"}).scaled);
  EXPECT_FALSE(t.cells.at({"HalfCheetah-v2", "tsd", "bc"}).scaled);
  EXPECT_THAT(TableMarkdown(t), HasSubstr("†: a scaled budget"));
  EXPECT_EQ(PaperBudget("Humanoid-v2", "vild"), 1000000);
}

TEST_F(TableTest, PaperColumnComesFromTheShippedCsv) {
  Run("v", "vild", 1, 5, 1.0);
  TableOptions o;
  o.paper = LoadPaperScores(std::string(VILD_TEST_SOURCE_DIR) + "/configs/sweeps/table3_paper.csv");
  EXPECT_EQ(o.paper.size(), 99u);
  const Table t = BuildTable(CollectRuns({dir_.path().string()}), o);
  EXPECT_DOUBLE_EQ(t.cells.at({"HalfCheetah-v2", "tsd", "vild"}).paper->mean, 4394.0);
  EXPECT_THAT(TableMarkdown(t), HasSubstr("| 4394 (136) |"));
  EXPECT_THAT(TableCsv(t), HasSubstr("HalfCheetah-v2,tsd,vild,1,0,0,0,3,,1,,5000000,0,4394,136"));
}

TEST_F(TableTest, ByTaskTableHasOneRowPerTaskOursAndPaperForOneMethod) {
  Run("v1", "vild", 1, 5, 1.0);  // scores 3 and 5: 4 ± 1
  Run("v2", "vild", 2, 5, 3.0);
  Run("g", "gail", 1, 5, 0.0);
  TableOptions o;
  o.paper = LoadPaperScores(std::string(VILD_TEST_SOURCE_DIR) + "/configs/sweeps/table3_paper.csv");
  const std::string md = TableByTaskMarkdown(BuildTable(CollectRuns({dir_.path().string()}), o), {"vild"});
  EXPECT_THAT(md, HasSubstr("| task | ours | paper |\n|---|---|---|\n| HalfCheetah-v2 (TSD) | 4.0 ± 1.0 (2) | 4394 ± 136 |\n"));
  EXPECT_THAT(md, Not(HasSubstr("GAIL")));
}

// Pendulum runs on the shipped dataset: a run at the best demonstrator's return normalises to 1, one at the
// random policy's to 0; five runs at 1 give an IQM of 1 and a degenerate interval.
TEST_F(TableTest, NormalisedScoreIsZeroForRandomAndOneForTheBestDemonstrator) {
  const std::string demos = std::string(VILD_TEST_SOURCE_DIR) + "/datasets/Pendulum-v0_gaussian.h5";
  const double random = RandomPolicyReturn("Pendulum-v0", 10);
  EXPECT_LT(random, -900.0);  // a random pendulum swings without control
  const auto run = [&](const std::string& name, const std::string& method, uint64_t seed, double score) {
    const std::string d = dir_.File(name);
    fs::create_directories(d);
    std::ofstream(d + "/config.yaml") << "algo: trpo\nenv: Pendulum-v0\nseed: " << seed << "\nil: " << method
                                      << "\nsteps: 5000000\ndemos: " << demos << "\n";
    std::ofstream progress(d + "/progress.csv");
    progress.precision(17);  // the score exactly, so the normalisation is exact too
    progress << "time/total_timesteps,eval/mean_reward\n1000," << score << "\n";
    std::ofstream(d + "/report.json") << "{}";
  };
  TableOptions o;
  o.normalise = true;
  run("probe", "gail", 9, 0.0);
  const double best = BuildTable(CollectRuns({dir_.File("probe")}), o).references.begin()->second.best_demonstrator;
  EXPECT_NEAR(best, -191.0, 1.0);  // datasets/README.md: k = 0's mean return
  for (int s = 0; s < 5; ++s) run("v" + std::to_string(s), "vild", s + 1, best);
  run("r", "bc", 1, random);
  fs::remove_all(dir_.File("probe"));
  const Table t = BuildTable(CollectRuns({dir_.path().string()}), o);
  ASSERT_EQ(t.normalised.size(), 2u);
  EXPECT_EQ(t.normalised[0].method, "vild");
  EXPECT_NEAR(t.normalised[0].iqm, 1.0, 1e-9);
  EXPECT_NEAR(t.normalised[0].ci.lo, 1.0, 1e-9);
  EXPECT_NEAR(t.normalised[0].ci.hi, 1.0, 1e-9);
  EXPECT_EQ(t.normalised[0].runs, 5);
  EXPECT_NEAR(t.normalised[1].iqm, 0.0, 1e-9);
  EXPECT_THAT(TableMarkdown(t), HasSubstr("| VILD (IS) | 1.00 | [1.00, 1.00] | 5 | 1 |"));
}

// Tables 1-2 from the shipped sets (datasets/README.md): Pendulum's k = 0 returns -191 (paper -193), HalfCheetah
// TSD's k = 0 4804 (paper 4362).
TEST_F(TableTest, DemonstratorTableShowsStoredReturnsBesideThePapers) {
  const std::string root = std::string(VILD_TEST_SOURCE_DIR);
  const std::string md = DemonstratorTableMarkdown(
      {root + "/datasets/Pendulum-v0_gaussian.h5", root + "/datasets/HalfCheetah-v2_tsd.h5"},
      root + "/configs/sweeps/demonstrators_paper.csv");
  EXPECT_THAT(md, HasSubstr("| Gaussian noise: k (σ_k) | Pendulum-v0 | paper |"));
  EXPECT_THAT(md, HasSubstr("| 0 (0.01) | −191 | −193 |"));
  EXPECT_THAT(md, HasSubstr("| TSD noise: k (σ_k) | HalfCheetah-v2 | paper |"));
  EXPECT_THAT(md, HasSubstr("| 0 (0.01) | 4804 | 4362 |"));
  EXPECT_THAT(ErrorOf([&] { DemonstratorTableMarkdown({dir_.File("none.h5")}, ""); }), HasSubstr("none.h5"));
}

TEST_F(TableTest, ErrorsNameThePath) {
  EXPECT_THAT(ErrorOf([&] { CollectRuns({dir_.File("nope")}); }), HasSubstr("nope: not a run or sweep directory"));
  fs::create_directories(dir_.File("empty"));
  EXPECT_THAT(ErrorOf([&] { CollectRuns({dir_.File("empty")}); }), HasSubstr("empty: holds no run"));
  std::ofstream(dir_.File("p.csv")) << "env,noise,method,mean,se\nAnt-v2,tsd,vild,abc,1\n";
  EXPECT_THAT(ErrorOf([&] { LoadPaperScores(dir_.File("p.csv")); }), HasSubstr("p.csv: line 2: mean 'abc'"));
}

}  // namespace
}  // namespace vild::exp
