// Sweep grids: loading, expansion into jobs, the `vild train` arguments and the status read from run directories.
#include "vild/exp/sweep.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../data/h5_writer.h"
#include "../testing/errors.h"
#include "vild/core/files.h"

namespace vild::exp {
namespace {

namespace fs = std::filesystem;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using testing_util::ErrorOf;
using testing_util::TempDir;

class SweepTest : public ::testing::Test {
 protected:
  SweepTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = dir_.File(name);
    fs::create_directories(fs::path(path).parent_path());
    std::ofstream(path) << text;
    return path;
  }
  TempDir dir_;
};

TEST_F(SweepTest, ShippedTable3GridHas500JobsAnd10Datasets) {
  const SweepGrid g = LoadSweepGrid(std::string(VILD_TEST_SOURCE_DIR) + "/configs/sweeps/table3.yaml");
  EXPECT_EQ(g.tasks.size(), 6u);
  EXPECT_EQ(g.methods.size(), 10u);
  EXPECT_THAT(g.seeds, ElementsAre(1, 2, 3, 4, 5));
  EXPECT_FALSE(g.steps.has_value());  // the configs' (the paper's) budgets
  EXPECT_EQ(ExpandJobs(g).size(), 500u);  // (4 x 2 + 1 + 1) task-noise pairs x 10 methods x 5 seeds
  EXPECT_EQ(ExpandData(g).size(), 10u);
  EXPECT_EQ(fs::path(g.data_dir).filename(), "datasets");  // relative to the grid file
  EXPECT_EQ(g.methods[1].name, "vild-nois");
  EXPECT_EQ(g.methods[1].algo, "vild");
  EXPECT_THAT(g.methods[1].overrides, ElementsAre("vild.importance_sampling=none"));
}

TEST_F(SweepTest, JobsComeInTaskNoiseMethodSeedOrderWithRunDirectoriesUnderOut) {
  const std::string grid = Write("g.yaml",
                                 "out: /tmp/o\ndata: d\nseeds: [1, 3]\nsteps: 2k\n"
                                 "tasks:\n  - {env: Pendulum-v0, noise: [gaussian, tsd]}\nmethods: [vild, gail]\n");
  const SweepGrid g = LoadSweepGrid(grid);
  EXPECT_EQ(*g.steps, 2000);
  const std::vector<SweepJob> jobs = ExpandJobs(g);
  ASSERT_EQ(jobs.size(), 8u);
  EXPECT_EQ(jobs[0].id, "Pendulum-v0/gaussian/vild/s1");
  EXPECT_EQ(jobs[1].id, "Pendulum-v0/gaussian/vild/s3");
  EXPECT_EQ(jobs[2].id, "Pendulum-v0/gaussian/gail/s1");
  EXPECT_EQ(jobs[4].id, "Pendulum-v0/tsd/vild/s1");
  EXPECT_EQ(jobs[4].run_dir, "/tmp/o/Pendulum-v0/tsd/vild/s1");
  EXPECT_EQ(jobs[4].log, "/tmp/o/Pendulum-v0/tsd/vild/s1.log");
  EXPECT_EQ(jobs[4].demos, fs::absolute(dir_.File("d/Pendulum-v0_tsd.h5")).lexically_normal().string());
}

TEST_F(SweepTest, SeedRangesAndStepSuffixesParse) {
  EXPECT_THAT(ParseSeedList("1-3,7", "x"), ElementsAre(1, 2, 3, 7));
  EXPECT_EQ(ParseStepCount("1M", "x"), 1000000);
  EXPECT_EQ(ParseStepCount("5e6", "x"), 5000000);
  EXPECT_EQ(ParseStepCount("500k", "x"), 500000);
  EXPECT_THAT(ErrorOf([] { ParseStepCount("0.5", "g.yaml"); }), HasSubstr("g.yaml: steps: '0.5' is not a positive"));
  EXPECT_THAT(ErrorOf([] { ParseSeedList("3-1", "g.yaml"); }), HasSubstr("'3-1' is not a range"));
  EXPECT_THAT(ErrorOf([] { ParseSeedList("-1", "g.yaml"); }), HasSubstr("g.yaml: seeds: '' is not a seed"));
}

TEST_F(SweepTest, GridErrorsNameTheFileAndKey) {
  const auto error = [&](const std::string& text) { return ErrorOf([&] { LoadSweepGrid(Write("bad.yaml", text)); }); };
  const std::string ok_tail = "methods: [vild]\nseeds: [1]\n";
  EXPECT_THAT(error("tasks: [{env: Pendulum-v0, noise: [gauss]}]\n" + ok_tail),
              HasSubstr("bad.yaml: tasks: Pendulum-v0: unknown noise type 'gauss'"));
  EXPECT_THAT(error("tasks: [{env: Pendulum-v0}]\n" + ok_tail + "jobs: 3\n"), HasSubstr("bad.yaml: unknown key 'jobs'"));
  EXPECT_THAT(error("tasks: [{env: Pendulum-v0, nosie: [tsd]}]\n" + ok_tail), HasSubstr("tasks[0]: unknown key 'nosie'"));
  EXPECT_THAT(error("tasks: [{env: Pendulum-v0}]\nmethods: [vild, vild]\nseeds: [1]\n"),
              HasSubstr("methods: 'vild' appears twice"));
  EXPECT_THAT(error("tasks: [{env: ../x}]\n" + ok_tail), HasSubstr("tasks: '../x' is not an env id"));
  EXPECT_THAT(error("tasks: [{env: Pendulum-v0}]\nmethods: [vild]\n"), HasSubstr("seeds: none"));
  EXPECT_THAT(error("tasks: [unclosed\n"), HasSubstr("grid file " + dir_.File("bad.yaml") + ": yaml-cpp: error"));
  EXPECT_THAT(ErrorOf([&] { LoadSweepGrid(dir_.File("missing.yaml")); }), HasSubstr("grid file " + dir_.File("missing.yaml") + " does not exist"));
}

TEST_F(SweepTest, TrainArgsStartOrResumeWithThreadsAndScaledSteps) {
  SweepGrid g;
  g.steps = 1000000;
  SweepJob j;
  j.algo = "vild";
  j.env = "HalfCheetah-v2";
  j.demos = "d.h5";
  j.seed = 2;
  j.run_dir = "o/x";
  j.overrides = {"vild.importance_sampling=none"};
  EXPECT_THAT(TrainArgs(j, g, 1, false),
              ElementsAre("train", "--algo", "vild", "--env", "HalfCheetah-v2", "--demos", "d.h5", "--seed", "2", "--out",
                          "o/x", "--quiet-ranking", "--set", "vild.importance_sampling=none", "--threads", "1",
                          "--steps", "1000000"));
  EXPECT_THAT(TrainArgs(j, g, 2, true), ElementsAre("train", "--resume", "o/x", "--threads", "2", "--steps", "1000000"));
}

TEST_F(SweepTest, StatusIsReadFromTheRunDirectoryAndLog) {
  SweepJob j;
  j.run_dir = dir_.File("run");
  j.log = j.run_dir + ".log";
  EXPECT_EQ(ReadJobStatus(j).state, JobState::kPending);  // nothing on disk
  Write("run.log", "steps 10/20\nvild: error: demos.h5: no such file\n");
  JobStatus s = ReadJobStatus(j);
  EXPECT_EQ(s.state, JobState::kFailed);
  EXPECT_EQ(s.error, "demos.h5: no such file");
  fs::remove(j.log);
  Write("run/config.yaml", "algo: trpo\nsteps: 5000\n");
  Write("run/progress.csv", "time/total_timesteps,eval/mean_reward\n1000,-900.5\n2000,\n3000,-700.25\n4000,\n40");
  Write("run/checkpoint.pt", "x");
  s = ReadJobStatus(j);
  EXPECT_EQ(s.state, JobState::kInterrupted);
  EXPECT_EQ(s.steps, 4000);  // the last whole row; "40" was cut short by a kill
  EXPECT_EQ(s.total_steps, 5000);
  EXPECT_DOUBLE_EQ(s.last_eval, -700.25);
  {
    DirLock held(j.run_dir);  // as a running `vild train` holds it
    EXPECT_EQ(ReadJobStatus(j).state, JobState::kRunning);
    EXPECT_EQ(ReadJobStatus(j, /*probe_lock=*/false).state, JobState::kInterrupted);
  }
  Write("run/report.json", "{}");
  EXPECT_EQ(ReadJobStatus(j).state, JobState::kDone);
}

}  // namespace
}  // namespace vild::exp
