#include "vild/rl/trainer.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>

#include "vild/envs/box2d/lunar_lander.h"

#include "../testing/csv.h"
#include "../testing/point_env.h"

namespace vild::rl {
namespace {

namespace fs = std::filesystem;
using testing_util::PointEnv;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("vild_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

TrainerConfig Config(int64_t steps, const std::string& dir, bool eval_async) {
  TrainerConfig c;
  c.eval_async = eval_async;
  c.total_steps = steps;
  c.eval_every = 1000;
  c.eval_episodes = 3;
  c.checkpoint_every = 2000;
  c.out_dir = dir;
  return c;
}

// SAC sized for the point task: a short warm-up and small batches.
AgentConfigs SmallConfigs() {
  AgentConfigs configs;
  configs.sac.random_steps = 200;
  configs.sac.update_after = 100;
  configs.sac.batch_size = 32;
  return configs;
}

std::unique_ptr<Trainer> MakeTrainer(const std::string& algo, int64_t steps, const std::string& dir,
                                     bool eval_async = true) {
  auto agent = MakeAgent(algo, std::make_unique<PointEnv>(), SmallConfigs(), 42);
  return std::make_unique<Trainer>(Config(steps, dir, eval_async), std::move(agent), std::make_unique<PointEnv>(), 42);
}

std::vector<double> PolicyOutputs(Agent& agent) {
  std::vector<double> out;
  for (double x : {-0.7, 0.1, 0.9}) {
    const double obs[2] = {x, -x};
    double a[2];
    agent.ActGreedy(obs, a);
    out.insert(out.end(), {a[0], a[1]});
  }
  return out;
}

class ResumeTest : public testing::TestWithParam<std::string> {};

// N steps, stop, resume, N more steps == 2N steps straight: identical policy and identical logged returns.
TEST_P(ResumeTest, TwoThousandPlusResumeEqualsFourThousandStraight) {
  const std::string algo = GetParam();
  const std::string straight_dir = TempDir(algo + "_straight"), split_dir = TempDir(algo + "_split");
  auto straight = MakeTrainer(algo, 4000, straight_dir);
  straight->Run();
  MakeTrainer(algo, 2000, split_dir)->Run();
  auto resumed = MakeTrainer(algo, 4000, split_dir);
  resumed->Run(/*resume=*/true);
  EXPECT_EQ(resumed->steps(), straight->steps());
  EXPECT_EQ(PolicyOutputs(resumed->agent()), PolicyOutputs(straight->agent()));
  EXPECT_EQ(resumed->eval_history(), straight->eval_history());
  // monitor.csv: the same episodes with the same returns (the time column differs).
  auto episodes = [](const std::string& dir) {
    std::ifstream in(dir + "/monitor.csv");
    std::vector<std::string> rows;
    std::string line;
    while (std::getline(in, line)) rows.push_back(line.substr(0, line.rfind(',')));
    return rows;
  };
  EXPECT_EQ(episodes(split_dir), episodes(straight_dir));
  fs::remove_all(straight_dir);
  fs::remove_all(split_dir);
}

INSTANTIATE_TEST_SUITE_P(Algos, ResumeTest, testing::Values("trpo", "ppo", "sac"));

// progress.csv without its wall-clock columns (time/fps, time/time_elapsed: the 4th and 5th).
std::vector<std::string> RowsWithoutTimes(const std::string& dir) {
  std::ifstream in(dir + "/progress.csv");
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells = testing_util::SplitCsvLine(line);
    if (cells.size() > 5) cells.erase(cells.begin() + 3, cells.begin() + 5);
    std::string kept;
    for (const std::string& c : cells) kept += c + ",";
    rows.push_back(kept);
  }
  return rows;
}

// A run killed after a mid-run checkpoint (here: once it has logged the evaluation that follows the checkpoint),
// then resumed, logs exactly a straight run's rows: none twice, the train/* columns of the redone one included.
class KilledResumeTest : public testing::TestWithParam<std::string> {};

TEST_P(KilledResumeTest, KilledAfterMidRunCheckpointThenResumedLogsTheStraightRunsRows) {
  const std::string algo = GetParam();
  const std::string straight_dir = TempDir(algo + "_straight2"), split_dir = TempDir(algo + "_killed");
  MakeTrainer(algo, 4000, straight_dir)->Run();
  struct Killed {};
  auto killed = MakeTrainer(algo, 4000, split_dir);  // checkpoints at 2000, evaluates every 1000
  killed->set_progress_callback([](const ProgressInfo& p) {
    if (p.steps >= 2000) throw Killed{};
  });
  EXPECT_THROW(killed->Run(), Killed);
  killed.reset();
  MakeTrainer(algo, 4000, split_dir)->Run(/*resume=*/true);
  const std::vector<std::string> rows = RowsWithoutTimes(straight_dir);
  EXPECT_EQ(rows.size(), 6u);  // header + evaluations at 0, 1000, 2000, 3000, 4000
  EXPECT_EQ(RowsWithoutTimes(split_dir), rows);
  fs::remove_all(straight_dir);
  fs::remove_all(split_dir);
}

// The trainer's logic, whatever the algorithm; SAC's 4000 one-step iterations would add ~40 s under CTest.
INSTANTIATE_TEST_SUITE_P(Algos, KilledResumeTest, testing::Values("trpo", "ppo"));

// A run resumed by a binary that logs a new column `c` and no longer logs `old`: each value stays under its name.
TEST(AlignCsvColumnsTest, TwoRowsKeepTheirValuesUnderTheirNamesWhenColumnCIsAddedAndOldDropped) {
  const std::string dir = TempDir("align");
  fs::create_directories(dir);
  const std::string path = dir + "/progress.csv";
  std::ofstream(path) << "a,b,old\n1,2,9\n3,,8\n";
  const std::vector<std::string> keys = AlignCsvColumns(path, {"a", "c", "b"});
  EXPECT_EQ(keys, (std::vector<std::string>{"a", "c", "b", "old"}));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "a,c,b,old\n1,,2,9\n3,,,8\n");
  EXPECT_EQ(AlignCsvColumns(path, keys), keys) << "an aligned file is left as it is";
  fs::remove_all(dir);
}

// Resuming a run whose progress.csv lacks one of today's columns (written by an older binary) logs the later
// rows under today's header, the old rows' values under their own names.
TEST(TrainerTest, ResumeUnderAnOlderHeaderRewritesItAndKeepsTheRowsAligned) {
  const std::string dir = TempDir("old_header");
  MakeTrainer("trpo", 2000, dir)->Run();
  const std::string path = dir + "/progress.csv";
  std::vector<std::string> lines;
  {
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
  }
  const std::vector<std::string> header = testing_util::SplitCsvLine(lines[0]);
  const size_t dropped = header.size() - 1;  // the last column, as if the older binary had not logged it
  {
    std::ofstream out(path, std::ios::trunc);
    for (const std::string& l : lines) {
      std::vector<std::string> cells = testing_util::SplitCsvLine(l);
      cells.resize(dropped);
      for (size_t i = 0; i < cells.size(); ++i) out << (i ? "," : "") << cells[i];
      out << "\n";
    }
  }
  MakeTrainer("trpo", 4000, dir)->Run(/*resume=*/true);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(testing_util::SplitCsvLine(line), header);
  int rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = testing_util::SplitCsvLine(line);
    ASSERT_EQ(cells.size(), header.size()) << line;
    EXPECT_EQ(std::stoll(cells[0]), 1000 * rows) << "time/total_timesteps first, in order";
    ++rows;
  }
  EXPECT_EQ(rows, 5);  // evaluations at 0, 1000, 2000, 3000, 4000
  fs::remove_all(dir);
}

// An evaluation's row is logged once its episodes are done, not when the next evaluation starts: with in-line
// evaluation and SAC's one-step iterations, the row of the evaluation at step N arrives at step N + 1 (N + 500 before).
TEST(TrainerTest, EvaluationRowArrivesOneSacStepAfterItsStepNotAtTheNextEvaluation) {
  const std::string dir = TempDir("row_timing");
  auto agent = MakeAgent("sac", std::make_unique<PointEnv>(), SmallConfigs(), 42);
  TrainerConfig config = Config(1500, dir, /*eval_async=*/false);
  config.eval_every = 500;
  Trainer trainer(config, std::move(agent), std::make_unique<PointEnv>(), 42);
  std::vector<std::pair<int64_t, int64_t>> arrivals;  // (row's step, trainer's step when it was logged)
  trainer.set_progress_callback([&](const ProgressInfo& p) { arrivals.emplace_back(p.steps, trainer.steps()); });
  trainer.Run();
  ASSERT_EQ(arrivals.size(), 4u);  // evaluations at 0, 500, 1000, 1500
  for (size_t i = 0; i + 1 < arrivals.size(); ++i) {
    EXPECT_EQ(arrivals[i].second, arrivals[i].first + 1) << "evaluation at step " << arrivals[i].first;
  }
  EXPECT_EQ(arrivals.back().second, 1500);  // the final one is finished when the run ends
  fs::remove_all(dir);
}

class AsyncEvalTest : public testing::TestWithParam<std::string> {};

// The second-thread evaluation of a policy snapshot logs exactly what evaluating in line does: same returns at
// the same steps, same rows, same best model, while the agent trains on during the evaluation.
TEST_P(AsyncEvalTest, SnapshotEvaluationOnASecondThreadEqualsInLineEvaluation) {
  const std::string algo = GetParam();
  const std::string sync_dir = TempDir(algo + "_sync"), async_dir = TempDir(algo + "_async");
  auto in_line = MakeTrainer(algo, 3000, sync_dir, /*eval_async=*/false);
  in_line->Run();
  auto async = MakeTrainer(algo, 3000, async_dir, /*eval_async=*/true);
  async->Run();
  ASSERT_EQ(in_line->eval_history().size(), 4u);  // steps 0, 1000, 2000, 3000
  EXPECT_EQ(async->eval_history(), in_line->eval_history());
  EXPECT_EQ(async->best_eval_return(), in_line->best_eval_return());
  const std::vector<std::string> rows = RowsWithoutTimes(sync_dir);
  EXPECT_EQ(rows.size(), 5u);  // header + 4 evaluation rows
  EXPECT_EQ(RowsWithoutTimes(async_dir), rows);
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  EXPECT_EQ(bytes(async_dir + "/best_model.pt"), bytes(sync_dir + "/best_model.pt"));
  fs::remove_all(sync_dir);
  fs::remove_all(async_dir);
}

INSTANTIATE_TEST_SUITE_P(Algos, AsyncEvalTest, testing::Values("trpo", "sac"));

TEST(TrainerTest, WritesSb3StyleFilesAndEvaluatesAtStepZero) {
  const std::string dir = TempDir("files");
  auto t = MakeTrainer("trpo", 3000, dir);
  t->Run();
  for (const char* f : {"progress.csv", "monitor.csv", "checkpoint.pt", "policy.pt", "best_model.pt"}) {
    EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  }
  std::ifstream in(dir + "/progress.csv");
  std::string header;
  std::getline(in, header);
  for (const char* key : {"time/total_timesteps", "time/fps", "rollout/ep_rew_mean", "eval/mean_reward",
                          "train/value_loss", "train/approx_kl"}) {
    EXPECT_NE(header.find(key), std::string::npos) << key;
  }
  ASSERT_FALSE(t->eval_history().empty());
  EXPECT_EQ(t->eval_history().front().first, 0);  // the untrained policy is evaluated first
  EXPECT_EQ(t->eval_history().back().first, 3000);
  fs::remove_all(dir);
}

TEST(TrainerTest, PolicyFileRoundTripGivesIdenticalActionsAndChecksDims) {
  const std::string dir = TempDir("policy");
  auto t = MakeTrainer("ppo", 1000, dir);
  t->Run();
  auto runner = LoadPolicyFile(dir + "/policy.pt", PointEnv::MakeSpec());
  const double obs[2] = {0.3, -0.2};
  double a[2], b[2];
  runner->ActGreedy(obs, a);
  t->agent().ActGreedy(obs, b);
  EXPECT_EQ(a[0], b[0]);
  EXPECT_EQ(a[1], b[1]);
  EnvSpec other = PointEnv::MakeSpec();
  other.id = "Other";
  other.observation_space = Box::Uniform(3, -1, 1);
  EXPECT_THROW(LoadPolicyFile(dir + "/policy.pt", other), std::invalid_argument);
  EXPECT_THROW(LoadPolicyFile(dir + "/missing.pt", other), std::invalid_argument);
  fs::remove_all(dir);
}

// A linear-mean policy file loads as a linear mean: the same greedy actions to the bit after 3 TRPO iterations
// (a tanh applied on load would change every non-zero one).
TEST(TrainerTest, LinearMeanPolicyFileRoundTripGivesIdenticalActions) {
  const std::string dir = TempDir("policy_linear");
  fs::create_directories(dir);
  AgentConfigs configs = SmallConfigs();
  configs.trpo.policy_mean = "linear";
  auto agent = MakeAgent("trpo", std::make_unique<PointEnv>(), configs, 42);
  for (int i = 0; i < 3; ++i) agent->Iterate();
  SavePolicyFile(*agent, dir + "/policy.pt");
  auto runner = LoadPolicyFile(dir + "/policy.pt", PointEnv::MakeSpec());
  const std::vector<double> expected = PolicyOutputs(*agent);
  std::vector<double> loaded;
  for (double x : {-0.7, 0.1, 0.9}) {
    const double obs[2] = {x, -x};
    double a[2];
    runner->ActGreedy(obs, a);
    loaded.insert(loaded.end(), {a[0], a[1]});
  }
  EXPECT_EQ(loaded, expected);
  fs::remove_all(dir);
}

TEST(TrainerTest, CheckpointGivenAsPolicyFileIsRefusedNamingPolicyPt) {
  const std::string dir = TempDir("checkpoint_as_policy");
  MakeTrainer("ppo", 1000, dir)->Run();
  try {
    LoadPolicyFile(dir + "/checkpoint.pt", PointEnv::MakeSpec());
    ADD_FAILURE() << "a training checkpoint must not load as a policy";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("checkpoint.pt is a training checkpoint"), std::string::npos) << what;
    EXPECT_NE(what.find("policy.pt"), std::string::npos) << what;
  }
  fs::remove_all(dir);
}

class InitPolicyTest : public testing::TestWithParam<std::string> {};

// A warm start gives a fresh agent of another seed the saved policy's greedy actions exactly, and training
// then moves it (the optimizer is bound to the loaded weights).
TEST_P(InitPolicyTest, FreshAgentOfAnotherSeedActsLikeTheSavedPolicyThenTrains) {
  const std::string dir = TempDir("init_" + GetParam());
  auto t = MakeTrainer(GetParam(), 1000, dir);
  t->Run();
  const std::vector<double> saved = PolicyOutputs(t->agent());
  auto fresh = MakeAgent(GetParam(), std::make_unique<PointEnv>(), SmallConfigs(), 7);
  ASSERT_NE(PolicyOutputs(*fresh), saved);
  fresh->InitPolicy(dir + "/policy.pt");
  EXPECT_EQ(PolicyOutputs(*fresh), saved);
  for (int64_t steps = 0; steps < 300;) steps += fresh->Iterate().steps;
  EXPECT_NE(PolicyOutputs(*fresh), saved);
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Algos, InitPolicyTest, testing::Values("trpo", "sac"));

TEST(TrainerTest, InitPolicyNamesTheFileWhenFamilyHiddenActivationOrPolicyMeanDiffer) {
  const std::string dir = TempDir("init_bad");
  auto t = MakeTrainer("trpo", 1000, dir);
  t->Run();
  const std::string file = dir + "/policy.pt";
  auto expect_error = [&](Agent& agent, const std::string& path, const std::string& words) {
    try {
      agent.InitPolicy(path);
      ADD_FAILURE() << "no error for " << words;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  AgentConfigs configs;
  auto sac = MakeAgent("sac", std::make_unique<PointEnv>(), configs, 1);
  expect_error(*sac, file, "trpo policy");
  configs.trpo.hidden = {8};
  auto narrow = MakeAgent("trpo", std::make_unique<PointEnv>(), configs, 1);
  expect_error(*narrow, file, "config's [8]");
  configs = AgentConfigs{};
  configs.trpo.activation = configs.trpo.activation == "tanh" ? "relu" : "tanh";
  auto other_act = MakeAgent("trpo", std::make_unique<PointEnv>(), configs, 1);
  expect_error(*other_act, file, "activation");
  configs = AgentConfigs{};
  configs.trpo.policy_mean = "linear";
  auto linear = MakeAgent("trpo", std::make_unique<PointEnv>(), configs, 1);
  expect_error(*linear, file, "policy_mean tanh differs from the config's linear");
  expect_error(*other_act, dir + "/missing.pt", "does not exist");
  fs::remove_all(dir);
}

// Each evaluation episode reports its length and how it ended: the point task's 50-step time limit, the
// heuristic lander's own landing (well before LunarLander's 1000-step limit).
TEST(EvaluateGreedyTest, LengthsAre50AtTheTimeLimitAndLanderEpisodesEndBefore1000ByTermination) {
  PointEnv point;
  point.Seed(3);
  const EvalResult r = EvaluateGreedy([](const double*, double* a) { a[0] = a[1] = 0.0; }, point, 4);
  EXPECT_EQ(r.lengths, std::vector<int64_t>({50, 50, 50, 50}));
  EXPECT_EQ(r.truncated, std::vector<bool>({true, true, true, true}));
  EXPECT_DOUBLE_EQ(r.mean_length, 50.0);
  LunarLander lander;
  lander.Seed(3);
  const EvalResult l = EvaluateGreedy(
      [](const double* o, double* a) {
        const auto h = LunarLanderHeuristic(o);
        a[0] = h[0], a[1] = h[1];
      },
      lander, 3);
  ASSERT_EQ(l.lengths.size(), 3u);
  double sum = 0.0;
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_LT(l.lengths[i], 1000) << "episode " << i;
    EXPECT_FALSE(l.truncated[i]) << "episode " << i;
    sum += static_cast<double>(l.lengths[i]);
  }
  EXPECT_DOUBLE_EQ(l.mean_length, sum / 3.0);
}

TEST(TrainerTest, MissingCheckpointIsNamed) {
  const std::string dir = TempDir("nockpt");
  auto t = MakeTrainer("trpo", 1000, dir);
  try {
    t->Run(/*resume=*/true);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint.pt"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}


// Issue 32.2: a learner whose loss turns NaN at 3000 steps: the run stops with an error naming the column and the
// step, and keeps the checkpoint of 2000 steps (the last good one).
class NanAfter final : public RewardLearner {
 public:
  explicit NanAfter(int64_t step) : step_(step) {}
  const std::string& name() const override { return name_; }
  void Update(const Experience&, const LearnerContext& context) override { steps_ = context.env_steps; }
  torch::Tensor Reward(const Experience& batch) override { return torch::zeros({batch.size()}); }
  std::vector<std::string> MetricKeys() const override { return {"nan/disc_loss"}; }
  Metrics LastMetrics() const override { return {{"nan/disc_loss", steps_ >= step_ ? NAN : 0.5}}; }
  void Save(torch::serialize::OutputArchive&) const override {}
  void Load(torch::serialize::InputArchive&) override {}

 private:
  std::string name_ = "nan";
  int64_t step_ = 0, steps_ = 0;
};

TEST(TrainerTest, ANanLossAt3000StepsStopsNamingItAndKeepsTheCheckpointOf2000) {
  const std::string dir = TempDir("nan");
  NanAfter learner(3000);
  auto t = MakeTrainer("trpo", 6000, dir);
  t->set_reward_learner(&learner);
  std::string error;
  try {
    t->Run();
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find("training diverged at step 3000: nan/disc_loss is nan"), std::string::npos) << error;
  EXPECT_NE(error.find("the last good checkpoint, step 2000, is " + dir + "/checkpoint.pt"), std::string::npos) << error;
  auto resumed = MakeTrainer("trpo", 6000, dir);
  resumed->LoadCheckpoint(dir + "/checkpoint.pt");
  EXPECT_EQ(resumed->steps(), 2000);
  EXPECT_FALSE(fs::exists(dir + "/policy.pt")) << "a diverged run writes no final policy";
  fs::remove_all(dir);
}

// Issue 32.5: a line cut short by a kill is dropped, the rest kept, and the file rewritten through a rename.
TEST(TruncateCsvAfterTest, KeepsTheHeaderAndRowsUpTo200AndDropsACutShortLine) {
  const std::string dir = TempDir("truncate");
  fs::create_directories(dir);
  const std::string path = dir + "/p.csv";
  std::ofstream(path) << "steps,x\n100,1\n200,2\n300,3\n40";
  ASSERT_TRUE(TruncateCsvAfter(path, 200, 1));
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "steps,x\n100,1\n200,2\n");
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  std::ofstream(dir + "/empty.csv").close();
  EXPECT_FALSE(TruncateCsvAfter(dir + "/empty.csv", 200, 1)) << "a file without its header";
  EXPECT_FALSE(TruncateCsvAfter(dir + "/missing.csv", 200, 1));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vild::rl
