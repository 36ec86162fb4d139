// Data-parallel TRPO on MPI (issue 34), run by CTest under `mpirun -np 2`: each rank updates on its half of a batch
// and must take the step one process takes on the whole batch, and both ranks must end with identical parameters.
#include <mpi.h>

#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "vild/env/registry.h"
#include "vild/rl/collective_mpi.h"
#include "vild/rl/trpo.h"

namespace vild::rl {
namespace {

// A batch of 2 x `half` rows from a fixed generator (the same on every rank): two episodes, each ending at a half's
// last row, so that cutting it in halves cuts no trajectory (GAE is the same in the halves and in the whole).
OnPolicyBatch SyntheticBatch(const EnvSpec& spec, int64_t half) {
  at::Generator gen = at::detail::createCPUGenerator(7);
  const int64_t t = 2 * half;
  OnPolicyBatch b;
  b.obs = torch::randn({t, spec.obs_dim()}, gen);                 // (T, obs_dim)
  b.next_obs = torch::randn({t, spec.obs_dim()}, gen);            // (T, obs_dim)
  b.actions = torch::randn({t, spec.act_dim()}, gen).clamp(-2, 2);  // (T, act_dim)
  b.rewards = torch::randn({t}, gen);                             // (T)
  b.terminated.assign(static_cast<size_t>(t), 0);
  b.truncated.assign(static_cast<size_t>(t), 0);
  b.terminated[static_cast<size_t>(half - 1)] = 1;
  b.terminated[static_cast<size_t>(t - 1)] = 1;
  return b;
}

OnPolicyBatch Rows(const OnPolicyBatch& b, int64_t from, int64_t to) {
  OnPolicyBatch s;
  s.obs = b.obs.slice(0, from, to);
  s.next_obs = b.next_obs.slice(0, from, to);
  s.actions = b.actions.slice(0, from, to);
  s.rewards = b.rewards.slice(0, from, to);
  s.terminated.assign(b.terminated.begin() + from, b.terminated.begin() + to);
  s.truncated.assign(b.truncated.begin() + from, b.truncated.begin() + to);
  return s;
}

class TrpoDataParallelTest : public ::testing::TestWithParam<const char*> {};

// Tolerance: the workers' float32 partial sums (gradient, each of the 10 conjugate-gradient Fisher products, the
// line search's surrogate and KL) are added in another order than one process's sums over 2000 rows; each such sum
// differs by a few float32 ulps (~1e-7 relative), and the conjugate-gradient solve amplifies that by at most its
// condition number over 10 iterations. Measured: about 1e-6 of the step; 1e-4 of the step is the bound asserted,
// far below what a missing or double-counted reduction gives (the step of one half alone differs by ~0.3 of it).
TEST_P(TrpoDataParallelTest, UpdateOnTwoHalvesEqualsOneProcessOnTheWholeBatchTo1em4OfTheStep) {
  MpiCollective comm;
  ASSERT_EQ(comm.size(), 2) << "run under mpirun -np 2";
  const EnvSpec spec = MakeEnv("HalfCheetah-v2")->spec();
  TrpoConfig config;
  config.fisher = GetParam();
  const int64_t half = 1000;
  const OnPolicyBatch whole = SyntheticBatch(spec, half);

  Trpo single(spec, config, 1);
  const torch::Tensor before = nn::FlatParameters(single.policy()->parameters()).clone();  // (P)
  const TrpoMetrics ms = single.Update(whole);
  const torch::Tensor after_single = nn::FlatParameters(single.policy()->parameters());  // (P)

  Trpo parallel(spec, config, 1);
  parallel.set_collective(&comm);
  const TrpoMetrics mp = parallel.Update(Rows(whole, comm.rank() * half, (comm.rank() + 1) * half));
  const torch::Tensor after_parallel = nn::FlatParameters(parallel.policy()->parameters());  // (P)

  const double step = (after_single - before).abs().max().item<double>();
  const double diff = (after_parallel - after_single).abs().max().item<double>();
  std::printf("rank %d, fisher %s: step %.3e, data-parallel minus single %.3e (%.2e of the step)\n", comm.rank(),
              GetParam(), step, diff, diff / step);
  ASSERT_GT(step, 1e-4) << "the update should move the policy";
  EXPECT_LT(diff, 1e-4 * step);
  EXPECT_NEAR(mp.surrogate_before, ms.surrogate_before, 1e-5 * std::max(1.0, std::abs(ms.surrogate_before)));
  EXPECT_NEAR(mp.kl, ms.kl, 1e-3 * ms.kl);
  EXPECT_EQ(mp.step_fraction, ms.step_fraction);
  // Both ranks hold the same bits: no drift to correct.
  EXPECT_EQ(ParameterDivergence(&comm, parallel.policy()->parameters()), 0.0);
  EXPECT_EQ(ParameterDivergence(&comm, parallel.value()->parameters()), 0.0);
}

TEST_P(TrpoDataParallelTest, OneHalfAloneIsNotTheWholeBatchsStepSoTheTestCanFail) {
  MpiCollective comm;
  const EnvSpec spec = MakeEnv("HalfCheetah-v2")->spec();
  TrpoConfig config;
  config.fisher = GetParam();
  const OnPolicyBatch whole = SyntheticBatch(spec, 1000);
  Trpo single(spec, config, 1), alone(spec, config, 1);
  const torch::Tensor before = nn::FlatParameters(single.policy()->parameters()).clone();
  single.Update(whole);
  alone.Update(Rows(whole, comm.rank() * 1000, (comm.rank() + 1) * 1000));  // no reductions
  const torch::Tensor a = nn::FlatParameters(single.policy()->parameters());
  const torch::Tensor b = nn::FlatParameters(alone.policy()->parameters());
  const double step = (a - before).abs().max().item<double>();
  EXPECT_GT((b - a).abs().max().item<double>(), 1e-2 * step);
}

TEST(CollectiveTest, RowMeanOfTwoWorkersWeighsByRows1And3Gives2p5) {
  MpiCollective comm;
  // rank 0: mean 1 over 1 row; rank 1: mean 3 over 3 rows -> (1 + 9) / 4 = 2.5
  const double local = comm.rank() == 0 ? 1.0 : 3.0;
  const int64_t rows = comm.rank() == 0 ? 1 : 3;
  EXPECT_DOUBLE_EQ(RowMean(&comm, local, rows), 2.5);
  const torch::Tensor t = RowMean(&comm, torch::full({2}, local), rows);
  EXPECT_FLOAT_EQ(t[1].item<float>(), 2.5f);
}

INSTANTIATE_TEST_SUITE_P(Fisher, TrpoDataParallelTest, ::testing::Values("analytic", "reference"));

}  // namespace
}  // namespace vild::rl

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (rank != 0) {  // one copy of gtest's report; every rank's failures still fail the run
    delete ::testing::UnitTest::GetInstance()->listeners().Release(
        ::testing::UnitTest::GetInstance()->listeners().default_result_printer());
  }
  const int failed = RUN_ALL_TESTS();
  int any = failed;
  MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  MPI_Finalize();
  return any;
}
