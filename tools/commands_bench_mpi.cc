// `mpirun -np R vild bench mpi`: one data-parallel TRPO iteration on HalfCheetah-v2 per rank (issue 34), split
// into the rollout (each rank steps its own env for one batch), the update's computation and its communication
// (the time inside the Collective's sums and broadcasts). Without mpirun it measures R = 1 (no reductions).
// Built with VILD_MPI only.
#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vild/env/registry.h"
#include "vild/exp/sweep_mpi.h"
#include "vild/rl/collective_mpi.h"
#include "vild/rl/on_policy.h"
#include "vild/rl/trpo.h"

namespace vild::cli {

namespace {

using Clock = std::chrono::steady_clock;
double Ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

// Accumulates the wall time spent in the wrapped Collective's calls.
class TimedCollective : public rl::Collective {
 public:
  explicit TimedCollective(rl::Collective& inner) : inner_(inner) {}
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  void SumInPlace(double* d, size_t n) override { Time([&] { inner_.SumInPlace(d, n); }); }
  void SumInPlace(float* d, size_t n) override { Time([&] { inner_.SumInPlace(d, n); }); }
  void Broadcast(float* d, size_t n, int root) override { Time([&] { inner_.Broadcast(d, n, root); }); }
  double ms = 0.0;
  int calls = 0;

 private:
  template <typename F>
  void Time(F f) {
    const auto t0 = Clock::now();
    f();
    ms += Ms(t0, Clock::now());
    ++calls;
  }
  rl::Collective& inner_;
};

struct BenchMpiArgs {
  int iterations = 10;
  uint64_t seed = 0;
};

void RunBenchMpi(const BenchMpiArgs& args) {
  const bool mpi = exp::InitMpiIfLaunched();
  std::unique_ptr<rl::MpiCollective> world;
  if (mpi) world = std::make_unique<rl::MpiCollective>();
  const int rank = world ? world->rank() : 0, ranks = world ? world->size() : 1;
  std::unique_ptr<TimedCollective> timed;
  if (world) timed = std::make_unique<TimedCollective>(*world);

  auto env = MakeEnv("HalfCheetah-v2");
  rl::TrpoConfig config;  // the defaults `vild bench rl` uses: one 1000-step episode per rank and iteration
  rl::Trpo algo(env->spec(), config, args.seed);
  if (timed) algo.set_collective(timed.get());
  rl::OnPolicyCollector collector(*env, args.seed + 1000003ull * static_cast<uint64_t>(rank));
  std::vector<double> rollout, compute, comm, calls, rows;
  for (int it = 0; it <= args.iterations; ++it) {
    const auto t0 = Clock::now();
    const rl::OnPolicyBatch batch = collector.Collect(*algo.policy(), config.min_batch_steps, algo.generator());
    const auto t1 = Clock::now();
    const double comm_before = timed ? timed->ms : 0.0;
    const int calls_before = timed ? timed->calls : 0;
    algo.Update(batch);
    const auto t2 = Clock::now();
    if (it == 0) continue;  // warm-up
    const double c = timed ? timed->ms - comm_before : 0.0;
    rollout.push_back(Ms(t0, t1));
    comm.push_back(c);
    compute.push_back(Ms(t1, t2) - c);
    calls.push_back(timed ? timed->calls - calls_before : 0);
    rows.push_back(static_cast<double>(batch.size()));
  }
  const double r = Median(rollout), u = Median(compute), c = Median(comm);
  const double steps = Median(rows) * ranks;  // env steps per iteration over all ranks
  std::printf("rank %d of %d: HalfCheetah-v2 TRPO, %0.f rows here (%0.f over all ranks) per iteration: rollout %.1f ms, "
              "update %.1f ms + communication %.1f ms (%0.f reductions) => %.1f ms/iteration, %.0f env steps/s over all "
              "ranks\n",
              rank, ranks, Median(rows), steps, r, u, c, Median(calls), r + u + c, 1e3 * steps / (r + u + c));
  std::fflush(stdout);
  if (mpi) exp::FinalizeMpi();
}

}  // namespace

void AddBenchMpiCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("mpi", "Data-parallel TRPO iteration per rank (run under mpirun -np R): "
                                          "rollout, update and communication");
  auto a = std::make_shared<BenchMpiArgs>();
  cmd->add_option("--iterations", a->iterations, "Iterations after one warm-up")->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--seed", a->seed, "Seed (rank r's env: seed + 1000003 r)")->capture_default_str();
  cmd->callback([a] { RunBenchMpi(*a); });
}

}  // namespace vild::cli
