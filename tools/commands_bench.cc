// `vild bench env`: env steps per second next to the raw physics cost (frame_skip × mj_step).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <mujoco/mujoco.h>

#include "commands.h"
#include "vild/env/registry.h"
#include "vild/env/vec_env.h"
#include "vild/envs/mujoco/mujoco_env.h"

namespace vild::cli {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct BenchArgs {
  std::vector<std::string> envs;
  int steps = 5000;       // env steps per measurement
  int rounds = 5;         // interleaved repetitions; medians are reported
  int num_envs = 8;       // VecEnv width
  int threads = 2;        // VecEnv thread pool size
  uint64_t seed = 0;
  std::string inertia = "legacy";
};

std::vector<double> RandomActions(const EnvSpec& spec, int count, Rng& rng) {
  std::vector<double> a(static_cast<size_t>(count) * spec.act_dim());
  for (size_t j = 0; j < a.size(); ++j) {
    const int d = static_cast<int>(j % spec.act_dim());
    a[j] = rng.Uniform(spec.action_space.low[d], spec.action_space.high[d]);
  }
  return a;
}

// One env, random actions: time of Env::Step and, for MuJoCo tasks, of frame_skip × mj_step from the very same
// state (a copy of mjData), alternating which runs first. Returns {env µs/step, raw µs/step}.
std::pair<double, double> SingleEnvRound(Env& env, const std::vector<double>& actions, int steps, uint64_t seed) {
  auto* mj = dynamic_cast<MujocoEnv*>(&env);
  mjData* raw = mj ? mj_makeData(mj->model()) : nullptr;
  std::vector<double> obs(env.obs_dim());
  env.Reset(Span<double>(obs), seed);
  double env_s = 0.0, raw_s = 0.0;
  const int act_dim = env.act_dim();
  for (int t = 0; t < steps; ++t) {
    const double* a = actions.data() + static_cast<size_t>(t) * act_dim;
    auto time_raw = [&] {
      mj_copyData(raw, mj->model(), mj->data());
      std::copy(a, a + act_dim, raw->ctrl);
      const auto t0 = Clock::now();
      for (int k = 0; k < mj->task().frame_skip; ++k) mj_step(mj->model(), raw);
      raw_s += Seconds(t0, Clock::now());
    };
    if (raw && t % 2 == 0) time_raw();
    const auto t0 = Clock::now();
    const StepResult r = env.Step(Span<const double>(a, act_dim), Span<double>(obs));
    env_s += Seconds(t0, Clock::now());
    if (raw && t % 2 == 1) {
      // Raw physics from the pre-step state is not available any more: time it from the new state instead.
      time_raw();
    }
    if (r.terminated || r.truncated) env.Reset(Span<double>(obs));
  }
  if (raw) mj_deleteData(raw);
  return {1e6 * env_s / steps, raw ? 1e6 * raw_s / steps : 0.0};
}

// VecEnv throughput in env steps per second.
double VecEnvRound(VecEnv& venv, const std::vector<double>& actions, int steps) {
  venv.Reset();
  const size_t batch = static_cast<size_t>(venv.num_envs()) * venv.spec().act_dim();
  const int batches = std::max(1, steps / venv.num_envs());
  const size_t available = actions.size() / batch;
  const auto t0 = Clock::now();
  for (int b = 0; b < batches; ++b) {
    venv.Step(Span<const double>(actions.data() + (b % available) * batch, batch));
  }
  return batches * venv.num_envs() / Seconds(t0, Clock::now());
}

void RunBenchEnv(const BenchArgs& args) {
  EnvOptions options;
  options.inertia = ParseInertiaMode(args.inertia);
  const std::vector<std::string> ids = args.envs.empty() ? RegisteredEnvIds() : args.envs;
  for (const std::string& id : ids) MakeEnv(id, options);  // unknown ids fail before any timing
  std::printf("vild bench env: %d steps x %d interleaved rounds (medians), VecEnv %d envs / %d threads, "
              "inertia %s, %u hardware threads\n",
              args.steps, args.rounds, args.num_envs, args.threads, args.inertia.c_str(),
              std::thread::hardware_concurrency());
  std::printf("%-26s %12s %12s %8s %14s %14s %14s\n", "env", "env us/step", "raw us/step", "ratio",
              "1-env steps/s", "sync-vec st/s", "thread-vec st/s");
  for (const std::string& id : ids) {
    auto env = MakeEnv(id, options);
    Rng rng(args.seed);
    const std::vector<double> actions = RandomActions(env->spec(), std::max(args.steps, 1000), rng);
    SyncVecEnv sync(id, args.num_envs, args.seed, options);
    ThreadPoolVecEnv threaded(id, args.num_envs, args.seed, args.threads, options);
    const std::vector<double> vec_actions = RandomActions(env->spec(), args.num_envs * 256, rng);
    std::vector<double> env_us, raw_us, sync_sps, thread_sps;
    SingleEnvRound(*env, actions, std::min(args.steps, 500), args.seed);  // warm-up
    for (int r = 0; r < args.rounds; ++r) {
      const auto single = SingleEnvRound(*env, actions, args.steps, args.seed + r);
      env_us.push_back(single.first);
      raw_us.push_back(single.second);
      sync_sps.push_back(VecEnvRound(sync, vec_actions, args.steps));
      thread_sps.push_back(VecEnvRound(threaded, vec_actions, args.steps));
    }
    const double e = Median(env_us), p = Median(raw_us);
    char ratio[16] = "-", raw[16] = "-";
    if (p > 0) {
      std::snprintf(ratio, sizeof(ratio), "%.3f", e / p);
      std::snprintf(raw, sizeof(raw), "%.2f", p);
    }
    std::printf("%-26s %12.2f %12s %8s %14.0f %14.0f %14.0f\n", id.c_str(), e, raw, ratio, 1e6 / e,
                Median(sync_sps), Median(thread_sps));
    std::fflush(stdout);
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks that print figures (see docs/benchmarks.md)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("env", "Env steps per second vs raw physics (frame_skip x mj_step)");
  auto args = std::make_shared<BenchArgs>();
  cmd->add_option("--env", args->envs, "Env ids (default: all registered)");
  cmd->add_option("--steps", args->steps, "Env steps per measurement")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--rounds", args->rounds, "Interleaved rounds (medians reported)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--num-envs", args->num_envs, "VecEnv width")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--threads", args->threads, "VecEnv threads (caller included)")->capture_default_str()->check(CLI::PositiveNumber);
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str();
  cmd->add_option("--inertia", args->inertia, "legacy or modern")->capture_default_str();
  cmd->callback([args] { RunBenchEnv(*args); });
}

}  // namespace vild::cli
