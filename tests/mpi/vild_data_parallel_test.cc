// Data-parallel VILD-TRPO through the trainer (issue 34), run by CTest under `mpirun -np 2`: each rank collects its
// own half of every batch, the reward learner trains on both halves gathered, the TRPO update reduces over the
// ranks. The run must learn, rank the demonstrators, and leave identical parameters on both ranks.
#include <mpi.h>

#include <cstdio>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "../testing/point_env.h"
#include "../testing/point_expert.h"
#include "vild/core/rng.h"
#include "vild/data/generator.h"
#include "vild/env/wrappers.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"
#include "vild/rl/collective_mpi.h"
#include "vild/rl/trainer.h"

namespace vild::il {
namespace {

using testing_util::PointEnv;

data::Dataset PointDemos() {
  testing_util::PointExpert expert;
  PointEnv env;
  data::GeneratorConfig g;
  g.levels = {0.05, 0.3, 0.6, 1.0};
  g.min_pairs = 300;
  g.seed = 4;
  return data::GenerateDemonstrations(g, expert, env);
}

double GreedyReturn(rl::Agent& agent) {
  PointEnv env;
  env.Seed(123);
  return rl::EvaluateGreedy([&](const double* o, double* a) { agent.ActGreedy(o, a); }, env, 20).mean_return;
}

// The run set-up's pieces for the point task (as tests/il/vild_test.cc's MakePointRun), on `comm`'s workers.
struct PointRun {
  std::unique_ptr<VildLearner> learner;
  std::unique_ptr<rl::Trainer> trainer;
};

PointRun MakeRun(const data::Dataset& demos, rl::Collective* comm, int64_t steps, uint64_t seed) {
  VildConfig cfg;  // CI-sized learning rates (vild_test.cc's FastConfig)
  cfg.noise_lr = 0.01;
  cfg.posterior_lr = 0.01;
  PointRun r;
  auto env = std::make_unique<ActionNoise>(std::make_unique<RescaleAction>(std::make_unique<PointEnv>()),
                                           cfg.execution_noise);
  const uint64_t agent_seed = comm == nullptr || comm->rank() == 0 ? seed : SeedFor(seed, comm->rank());
  auto agent = rl::MakeAgent("trpo", std::move(env), rl::AgentConfigs{}, agent_seed);
  if (comm != nullptr) agent->set_collective(comm);
  r.learner = std::make_unique<VildLearner>(std::make_unique<Vild>(demos, cfg, "trpo", steps, seed), demos, "");
  rl::TrainerConfig t;
  t.total_steps = steps;
  t.eval_every = 2000;
  t.eval_episodes = 3;
  r.trainer = std::make_unique<rl::Trainer>(t, std::move(agent), std::make_unique<PointEnv>(), seed);
  r.trainer->set_reward_learner(r.learner.get());
  if (comm != nullptr) r.trainer->set_collective(comm);
  return r;
}

// Plain RL through the data-parallel trainer: each rank collects half of each 1,000-step batch on its own env.
// Returns the greedy return before and after `steps`.
std::pair<double, double> PointTaskOnTwoRanks(rl::MpiCollective& comm, const std::string& algo, int64_t steps) {
  rl::AgentConfigs agents;
  agents.trpo.gamma = 0.99;  // as tests/rl/trpo_test.cc
  const uint64_t seed = comm.rank() == 0 ? 7 : SeedFor(7, 1);
  auto agent = rl::MakeAgent(algo, std::make_unique<PointEnv>(), agents, seed);
  agent->set_collective(&comm);
  rl::TrainerConfig t;
  t.total_steps = steps;
  t.eval_every = 10000;
  t.eval_episodes = 5;
  rl::Trainer trainer(t, std::move(agent), std::make_unique<PointEnv>(), 7);
  trainer.set_collective(&comm);
  const double before = GreedyReturn(trainer.agent());
  trainer.Run();
  const double after = GreedyReturn(trainer.agent());
  std::printf("rank %d: %s on 2 ranks, %lld steps: greedy return %.2f -> %.2f\n", comm.rank(), algo.c_str(),
              static_cast<long long>(trainer.steps()), before, after);
  EXPECT_EQ(trainer.steps(), steps);  // both ranks' steps: batches of 2 x 500
  return {before, after};
}

// One process reaches better than -6 in 30 iterations (tests/rl/trpo_test.cc, measured -1.9); an untrained policy
// scores about -40, and a reduction that is missing or counted twice stops the run or leaves it far below.
TEST(TrpoDataParallelTrainerTest, TwoRanksLearnThePointTaskPastMinus6In30000Steps) {
  rl::MpiCollective comm;
  ASSERT_EQ(comm.size(), 2) << "run under mpirun -np 2";
  const auto [before, after] = PointTaskOnTwoRanks(comm, "trpo", 30000);
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -6.0);
}

// PPO: one process reaches better than -8 in 40 iterations (tests/rl/ppo_test.cc).
TEST(PpoDataParallelTrainerTest, TwoRanksLearnThePointTaskPastMinus8In40000Steps) {
  rl::MpiCollective comm;
  ASSERT_EQ(comm.size(), 2) << "run under mpirun -np 2";
  const auto [before, after] = PointTaskOnTwoRanks(comm, "ppo", 40000);
  EXPECT_LT(before, -20.0);
  EXPECT_GT(after, -8.0);
}

// VILD-TRPO: the reward learner trains on both ranks' rows gathered, so every rank's learner is the same (the c_k
// agree to the bit, with no reduction of their own) and the demonstrators are ranked exactly, as one process ranks
// them (tests/il/vild_test.cc).
TEST(VildDataParallelTest, TwoRanksRankFourDemonstratorsExactlyWithTheSameCkAndPolicyOnBoth) {
  rl::MpiCollective comm;
  ASSERT_EQ(comm.size(), 2) << "run under mpirun -np 2";
  const data::Dataset demos = PointDemos();
  PointRun run = MakeRun(demos, &comm, 20000, 11);
  run.learner->vild().PretrainPosterior();
  run.trainer->Run();
  const double greedy = GreedyReturn(run.trainer->agent());
  const QualityReport report = MakeQualityReport(run.learner->vild(), demos, run.trainer->steps());
  std::printf("rank %d: VILD-TRPO on 2 ranks, %lld steps: greedy return %.2f, Spearman %.2f, c_0 %.5f\n",
              comm.rank(), static_cast<long long>(run.trainer->steps()), greedy, report.spearman_noise,
              report.quality[0].c_mean);
  EXPECT_GE(run.trainer->steps(), 20000);
  EXPECT_DOUBLE_EQ(report.spearman_noise, 1.0);
  const size_t k = report.quality.size();
  std::vector<double> mine(2 * (k + 1), 0.0);  // rank r's greedy return and c_k in its half
  const size_t base = static_cast<size_t>(comm.rank()) * (k + 1);
  mine[base] = greedy;
  for (size_t i = 0; i < k; ++i) mine[base + 1 + i] = report.quality[i].c_mean;
  comm.SumInPlace(mine.data(), mine.size());
  for (size_t i = 0; i <= k; ++i) EXPECT_EQ(mine[i], mine[k + 1 + i]) << (i == 0 ? "greedy return" : "c_k");
}

}  // namespace
}  // namespace vild::il

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
  MPI_Finalize();
  return result;
}
