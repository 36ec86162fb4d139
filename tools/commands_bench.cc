// `vild bench env`: env steps per second next to the raw physics cost (frame_skip × mj_step).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <mujoco/mujoco.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/core/runtime.h"
#include "vild/env/registry.h"
#include "vild/env/vec_env.h"
#include "vild/envs/mujoco/mujoco_env.h"
#include "vild/rl/ppo.h"
#include "vild/rl/sac.h"
#include "vild/rl/trpo.h"

namespace vild::cli {

namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }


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

// The physics state an episode starts from, so that raw mj_step can replay the env's exact trajectory.
struct EpisodeStart {
  int step;  // env step index at which this episode starts
  std::vector<double> qpos, qvel, warmstart;
};

// Records where the episodes of a random-action run start (an untimed pass that also warms up).
std::vector<EpisodeStart> RecordEpisodeStarts(MujocoEnv& env, const std::vector<double>& actions, int steps,
                                              uint64_t seed) {
  std::vector<EpisodeStart> starts;
  const mjModel* m = env.model();
  const mjData* d = env.data();
  auto record = [&](int t) {
    starts.push_back({t, std::vector<double>(d->qpos, d->qpos + m->nq), std::vector<double>(d->qvel, d->qvel + m->nv),
                      std::vector<double>(d->qacc_warmstart, d->qacc_warmstart + m->nv)});
  };
  std::vector<double> obs(env.obs_dim());
  env.Reset(Span<double>(obs), seed);
  record(0);
  for (int t = 0; t < steps; ++t) {
    const StepResult r = env.Step(Span<const double>(actions.data() + static_cast<size_t>(t) * m->nu, m->nu),
                                  Span<double>(obs));
    if (r.terminated || r.truncated) {
      env.Reset(Span<double>(obs));
      record(t + 1);
    }
  }
  return starts;
}

struct PairedTiming {
  double env_us = 0.0;  // mean Env::Step time over the pass
  double raw_us = 0.0;  // mean frame_skip x mj_step time over the same trajectory (0: not a MuJoCo env)
  std::vector<double> chunk_ratios;  // env/raw per chunk of steps
};

// Env::Step and, for MuJoCo tasks, raw frame_skip x mj_step along the very same trajectory (same episode
// starts, same actions), interleaved in chunks of `chunk` steps with alternating order, so that the machine's
// speed swings hit both alike.
PairedTiming PairedRollout(Env& env, mjData* raw, const std::vector<double>& actions, int steps, uint64_t seed,
                           const std::vector<EpisodeStart>& starts, int chunk) {
  auto* mj = dynamic_cast<MujocoEnv*>(&env);
  const mjModel* m = mj ? mj->model() : nullptr;
  std::vector<double> obs(env.obs_dim());
  const int act_dim = env.act_dim();
  env.Reset(Span<double>(obs), seed);
  int env_t = 0, raw_t = 0;
  size_t next_start = 0;
  double env_total = 0.0, raw_total = 0.0;
  PairedTiming out;
  auto run_env = [&](int n) {
    double sec = 0.0;
    for (int k = 0; k < n; ++k, ++env_t) {
      const auto t0 = Clock::now();
      const StepResult r = env.Step(Span<const double>(actions.data() + static_cast<size_t>(env_t) * act_dim, act_dim),
                                    Span<double>(obs));
      sec += Seconds(t0, Clock::now());
      if (r.terminated || r.truncated) env.Reset(Span<double>(obs));
    }
    return sec;
  };
  auto run_raw = [&](int n) {
    double sec = 0.0;
    for (int k = 0; k < n; ++k, ++raw_t) {
      if (next_start < starts.size() && starts[next_start].step == raw_t) {
        const EpisodeStart& st = starts[next_start++];
        mj_resetData(m, raw);
        std::copy(st.qpos.begin(), st.qpos.end(), raw->qpos);
        std::copy(st.qvel.begin(), st.qvel.end(), raw->qvel);
        std::copy(st.warmstart.begin(), st.warmstart.end(), raw->qacc_warmstart);
      }
      std::copy(actions.begin() + static_cast<size_t>(raw_t) * act_dim,
                actions.begin() + static_cast<size_t>(raw_t + 1) * act_dim, raw->ctrl);
      const auto t0 = Clock::now();
      for (int f = 0; f < mj->task().frame_skip; ++f) mj_step(m, raw);
      sec += Seconds(t0, Clock::now());
    }
    return sec;
  };
  for (int c = 0; env_t < steps; ++c) {
    const int n = std::min(chunk, steps - env_t);
    double e = 0.0, p = 0.0;
    if (mj && c % 2 == 1) p = run_raw(n);
    e = run_env(n);
    if (mj && c % 2 == 0) p = run_raw(n);
    env_total += e;
    raw_total += p;
    if (mj) out.chunk_ratios.push_back(e / p);
  }
  out.env_us = 1e6 * env_total / steps;
  out.raw_us = mj ? 1e6 * raw_total / steps : 0.0;
  return out;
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
  std::printf("ratio = median over 50-step chunks of env time / raw physics time on the same trajectory\n");
  std::printf("%-26s %12s %12s %8s %14s %14s %14s\n", "env", "env us/step", "raw us/step", "ratio",
              "1-env steps/s", "sync-vec st/s", "thread-vec st/s");
  for (const std::string& id : ids) {
    auto env = MakeEnv(id, options);
    Rng rng(args.seed);
    const std::vector<double> actions = RandomActions(env->spec(), std::max(args.steps, 1000), rng);
    SyncVecEnv sync(id, args.num_envs, args.seed, options);
    ThreadPoolVecEnv threaded(id, args.num_envs, args.seed, args.threads, options);
    const std::vector<double> vec_actions = RandomActions(env->spec(), args.num_envs * 256, rng);
    std::vector<double> env_us, raw_us, ratios, sync_sps, thread_sps;
    auto* mj = dynamic_cast<MujocoEnv*>(env.get());
    const std::vector<EpisodeStart> starts =
        mj ? RecordEpisodeStarts(*mj, actions, args.steps, args.seed) : std::vector<EpisodeStart>{};
    // One mjData for all raw rounds, warmed like the env's own (fresh pages would be charged to the physics).
    std::unique_ptr<mjData, decltype(&mj_deleteData)> raw(mj ? mj_makeData(mj->model()) : nullptr, mj_deleteData);
    for (int r = 0; r < args.rounds; ++r) {
      const PairedTiming t = PairedRollout(*env, raw.get(), actions, args.steps, args.seed, starts, 50);
      env_us.push_back(t.env_us);
      raw_us.push_back(t.raw_us);
      ratios.insert(ratios.end(), t.chunk_ratios.begin(), t.chunk_ratios.end());
      sync_sps.push_back(VecEnvRound(sync, vec_actions, args.steps));
      thread_sps.push_back(VecEnvRound(threaded, vec_actions, args.steps));
    }
    const double e = Median(env_us), p = Median(raw_us);
    char ratio[16] = "-", raw_text[16] = "-";
    if (p > 0) {
      std::snprintf(ratio, sizeof(ratio), "%.3f", Median(ratios));
      std::snprintf(raw_text, sizeof(raw_text), "%.2f", p);
    }
    std::printf("%-26s %12.2f %12s %8s %14.0f %14.0f %14.0f\n", id.c_str(), e, raw_text, ratio, 1e6 / e,
                Median(sync_sps), Median(thread_sps));
    std::fflush(stdout);
  }
}

struct BenchRlArgs {
  int iterations = 10;  // on-policy iterations per algorithm (after one warm-up)
  int sac_updates = 200;
  int threads = 1;
  uint64_t seed = 0;
};

// PPO's update runs a data-dependent number of epochs (KL early stop); TRPO has none.
int EpochsOf(const rl::PpoMetrics& m) { return m.epochs; }
int EpochsOf(const rl::TrpoMetrics&) { return 0; }

// Milliseconds per on-policy iteration, split into physics (Env::Step), policy inference (the rest of the
// collection) and the update; the same for TRPO and PPO on HalfCheetah-v2.
template <typename Algo, typename Config>
void BenchOnPolicy(const char* name, const Config& config, const BenchRlArgs& args) {
  auto env = MakeEnv("HalfCheetah-v2");
  Algo algo(env->spec(), config, args.seed);
  rl::OnPolicyCollector collector(*env, args.seed);
  std::vector<double> physics, inference, update, steps, per_epoch;
  for (int it = 0; it <= args.iterations; ++it) {
    const double env_before = collector.env_seconds();
    const auto t0 = Clock::now();
    const rl::OnPolicyBatch batch = collector.Collect(*algo.policy(), config.min_batch_steps, algo.generator());
    const auto t1 = Clock::now();
    const int epochs = EpochsOf(algo.Update(batch));
    const auto t2 = Clock::now();
    if (it == 0) continue;  // warm-up
    if (epochs > 0) per_epoch.push_back(1e3 * Seconds(t1, t2) / epochs);
    const double env_s = collector.env_seconds() - env_before;
    physics.push_back(1e3 * env_s);
    inference.push_back(1e3 * (Seconds(t0, t1) - env_s));
    update.push_back(1e3 * Seconds(t1, t2));
    steps.push_back(static_cast<double>(batch.size()));
  }
  const double total = Median(physics) + Median(inference) + Median(update);
  std::printf("%-7s HalfCheetah-v2  batch %5.0f steps  physics %7.2f ms  inference %7.2f ms  update %7.2f ms  "
              "=> %6.1f ms/iteration, %6.0f env steps/s, 5M steps in %.1f min\n",
              name, Median(steps), Median(physics), Median(inference), Median(update), total,
              1e3 * Median(steps) / total, 5e6 / (1e3 * Median(steps) / total) / 60.0);
  if (!per_epoch.empty()) {  // compare with bench/ppo_update.py, which times whole epochs
    std::printf("%-7s update per epoch (incl. its share of GAE): %.3f ms\n", name, Median(per_epoch));
  }
}

void BenchSac(const BenchRlArgs& args) {
  auto env = MakeEnv("Humanoid-v2");
  rl::SacConfig cfg;
  rl::Sac sac(env->spec(), cfg, args.seed);
  FillReplaysWithRandomTransitions(*env, args.seed, 2000, {&sac});
  std::vector<double> obs(env->obs_dim()), a(env->act_dim());
  std::vector<double> sample_ms, update_ms, act_us;
  for (int u = 0; u < args.sac_updates; ++u) {
    const auto t0 = Clock::now();
    const rl::ReplayBatch batch = sac.SampleBatch();
    const auto t1 = Clock::now();
    sac.Update(batch);
    const auto t2 = Clock::now();
    sac.Act(obs.data(), /*deterministic=*/true, a.data());  // the policy network (warm-up actions are random)
    const auto t3 = Clock::now();
    sample_ms.push_back(1e3 * Seconds(t0, t1));
    update_ms.push_back(1e3 * Seconds(t1, t2));
    act_us.push_back(1e6 * Seconds(t2, t3));
  }
  const double per_step = Median(sample_ms) + Median(update_ms) + 1e-3 * Median(act_us);
  std::printf("sac     Humanoid-v2     batch 256  sample %6.3f ms  update %7.2f ms  act %6.1f us  "
              "=> %6.2f ms of learning per env step, 1M steps in %.2f h (+ physics)\n",
              Median(sample_ms), Median(update_ms), Median(act_us), per_step, per_step * 1e6 / 3.6e6);
}

void RunBenchRl(const BenchRlArgs& args) {
  torch::set_num_threads(args.threads);
  std::printf("vild bench rl: medians over %d iterations / %d SAC updates, %d LibTorch thread(s), %s\n",
              args.iterations, args.sac_updates, args.threads, RuntimeLabel().c_str());
  BenchOnPolicy<rl::Trpo>("trpo", rl::TrpoConfig{}, args);
  rl::TrpoConfig double_backprop;  // the other Fisher-vector product, for comparison (bench/trpo_update.py's)
  double_backprop.fisher = "double-backprop";
  BenchOnPolicy<rl::Trpo>("trpo/db", double_backprop, args);
  BenchOnPolicy<rl::Ppo>("ppo", rl::PpoConfig{}, args);
  BenchSac(args);
}

}  // namespace

void AddBenchCommand(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks that print figures (see docs/benchmarks.md)");
  bench->require_subcommand(1);
  auto* cmd = bench->add_subcommand("env", "Env steps per second vs raw physics (frame_skip x mj_step)");
  auto args = std::make_shared<BenchArgs>();
  cmd->add_option("--env", args->envs, "Env ids (default: all registered)");
  cmd->add_option("--steps", args->steps, "Env steps per measurement")->capture_default_str()->check(CountCheck());
  cmd->add_option("--rounds", args->rounds, "Interleaved rounds (medians reported)")->capture_default_str()->check(CountCheck());
  cmd->add_option("--num-envs", args->num_envs, "VecEnv width")->capture_default_str()->check(CountCheck());
  cmd->add_option("--threads", args->threads, "VecEnv threads (caller included)")->capture_default_str()->check(CountCheck());
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str()->check(SeedCheck());
  cmd->add_option("--inertia", args->inertia, "legacy or modern")->capture_default_str();
  cmd->callback([args] { RunBenchEnv(*args); });

  auto* rl = bench->add_subcommand("rl", "TRPO/PPO iteration and SAC update timing, split by phase");
  auto rargs = std::make_shared<BenchRlArgs>();
  rl->add_option("--iterations", rargs->iterations, "On-policy iterations")->capture_default_str()->check(CountCheck());
  rl->add_option("--sac-updates", rargs->sac_updates, "SAC updates")->capture_default_str()->check(CountCheck());
  rl->add_option("--threads", rargs->threads, "LibTorch intra-op threads")->capture_default_str()->check(CLI::Range(1, 1024));
  rl->add_option("--seed", rargs->seed, "Seed")->capture_default_str()->check(SeedCheck());
  rl->callback([rargs] { RunBenchRl(*rargs); });
  AddBenchVildCommand(*bench);
  AddBenchMethodsCommand(*bench);
  AddBenchPolicyCommand(*bench);
#ifdef VILD_WITH_MPI
  AddBenchMpiCommand(*bench);
#endif
}

}  // namespace vild::cli
