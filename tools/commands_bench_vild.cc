// `vild bench vild`: the cost of VILD's updates, split into q_psi, omega, importance sampling and the reward
// step, on the shapes of the paper's runs (HalfCheetah + TRPO: 10 x 1000 demos, 1000-row agent batches;
// Humanoid + SAC: 256-row replay batches), and one whole VILD-SAC env step of updates (discriminator call and
// SAC update) on one and two threads, next to the reference PyTorch code's figures on this machine.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/core/runtime.h"
#include "vild/env/registry.h"
#include "vild/il/method.h"
#include "vild/il/vild.h"
#include "vild/nn/mlp.h"
#include "vild/nn/optim.h"
#include "vild/rl/sac.h"

namespace vild::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct BenchVildArgs {
  int rounds = 5;
  int threads = 1;
  uint64_t seed = 0;
  int profile = 0;  // calls to profile per shape (0: none)
};

// Random demonstrations of the given shape (the cost does not depend on the values).
data::Dataset SyntheticDemos(int64_t ds, int64_t da, int64_t k_count, int64_t per_k, uint64_t seed) {
  data::Dataset d;
  d.meta.env_id = "synthetic";
  d.meta.obs_dim = ds;
  d.meta.act_dim = da;
  d.meta.source = "bench";
  Rng rng(seed);
  for (int64_t k = 0; k < k_count; ++k) {
    d.demonstrators.push_back({"k" + std::to_string(k), "gaussian", 0.1 * double(k), std::nullopt});
    for (int64_t i = 0; i < per_k; ++i) {
      for (int64_t j = 0; j < ds; ++j) d.observations.push_back(static_cast<float>(rng.Normal()));
      for (int64_t j = 0; j < da; ++j) d.actions.push_back(static_cast<float>(rng.Normal()));
      d.demonstrator.push_back(static_cast<int32_t>(k));
      d.episode.push_back(static_cast<int32_t>(k));
      d.step.push_back(static_cast<int32_t>(i));
      d.terminated.push_back(i + 1 == per_k ? 1 : 0);
      d.truncated.push_back(0);
    }
  }
  return d;
}

double Ms(Clock::time_point a, Clock::time_point b) { return 1e3 * std::chrono::duration<double>(b - a).count(); }

struct Split {
  std::vector<double> posterior, noise, is, reward, call;
};

// One discriminator call's parts, timed separately with the same work as Vild::DiscriminatorCall.
void TimeCall(il::Vild& v, const torch::Tensor& agent_obs, const torch::Tensor& agent_act, int q_steps, Split& s) {
  const auto t0 = Clock::now();
  double posterior = 0, noise = 0;
  for (int i = 0; i < q_steps; ++i) {
    const auto a = Clock::now();
    const torch::Tensor index = v.UniformIndex();
    v.UpdatePosterior(index, 1e-4);
    const auto b = Clock::now();
    v.UpdateNoise(index);
    noise += Ms(b, Clock::now());
    posterior += Ms(a, b);
  }
  const auto c = Clock::now();
  const il::IsBatch is = v.ImportanceSample();
  const auto d = Clock::now();
  torch::Tensor a_tilde;
  const torch::Tensor obs = v.demos().obs.index_select(0, is.index);
  {
    torch::NoGradGuard no_grad;
    const torch::Tensor u = v.demos().actions.index_select(0, is.index), k = v.demos().k.index_select(0, is.index);
    a_tilde = v.q_psi()->SampleWithNoise(v.q_psi()->forward(obs, u, k), torch::randn_like(u)).action;
  }
  v.UpdateReward(obs, a_tilde, is.weight, agent_obs, agent_act, nullptr);
  const auto e = Clock::now();
  s.posterior.push_back(posterior);
  s.noise.push_back(noise);
  s.is.push_back(Ms(c, d));
  s.reward.push_back(Ms(d, e));
  s.call.push_back(Ms(t0, e));
}

void Report(const char* name, const Split& s, int calls, double paper_ms) {
  const double call = Median(s.call);
  std::printf("%-34s call %7.2f ms = q_psi %6.2f + omega %6.2f + IS %5.2f + reward %6.2f | x%d calls = %7.1f ms",
              name, call, Median(s.posterior), Median(s.noise), Median(s.is), Median(s.reward), calls, calls * call);
  if (paper_ms > 0) std::printf("  (reference PyTorch %.1f ms: %.1fx)", paper_ms, paper_ms / (calls * call));
  std::printf("\n");
}

// Self time per ATen op (inclusive time minus that of the ops nested in it) over `calls` discriminator calls,
// from LibTorch's legacy CPU profiler: where the milliseconds of one call go.
void ProfileCalls(const char* name, il::Vild& v, const torch::Tensor& obs, const torch::Tensor& act, int q_steps,
                  int calls) {
  struct OpTime {
    double self_us = 0.0;
    int64_t count = 0;
  };
  std::map<std::string, OpTime> ops;
  double total_us = 0.0;
  {
    namespace prof = torch::autograd::profiler;
    prof::TLSLegacyProfilerGuard guard(
        torch::profiler::impl::ProfilerConfig(torch::profiler::impl::ProfilerState::CPU),
        [&](const prof::thread_event_lists& lists) {
          for (const auto& events : lists) {
            std::vector<std::pair<const prof::LegacyEvent*, double>> stack;  // open range, its children's time
            for (const prof::LegacyEvent& e : events) {
              if (e.kindStr() == "push") {
                stack.emplace_back(&e, 0.0);
              } else if (e.kindStr() == "pop" && !stack.empty()) {
                const auto [open, children_us] = stack.back();
                stack.pop_back();
                const double us = open->cpuElapsedUs(e);
                OpTime& t = ops[open->name()];
                t.self_us += us - children_us;
                ++t.count;
                if (stack.empty()) {
                  total_us += us;
                } else {
                  stack.back().second += us;
                }
              }
            }
          }
        });
    Split unused;
    for (int i = 0; i < calls; ++i) TimeCall(v, obs, act, q_steps, unused);
  }
  std::vector<std::pair<std::string, OpTime>> sorted(ops.begin(), ops.end());
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second.self_us > b.second.self_us; });
  std::printf("profile: %s, %d calls, %.2f ms of ATen ops per call (profiler overhead included)\n", name, calls,
              1e-3 * total_us / calls);
  std::printf("  %-44s %10s %8s %9s\n", "op", "ms/call", "calls", "us each");
  for (size_t i = 0; i < std::min<size_t>(sorted.size(), 18); ++i) {
    const OpTime& t = sorted[i].second;
    std::printf("  %-44s %10.3f %8.0f %9.1f\n", sorted[i].first.c_str(), 1e-3 * t.self_us / calls,
                static_cast<double>(t.count) / calls, t.self_us / static_cast<double>(t.count));
  }
}

// The optimizer steps of one VILD-SAC Humanoid env step: six Adams (policy, twin Q, alpha; reward net, q_psi,
// omega) on parameters of the nets' shapes with fixed gradients, torch::optim::Adam against nn::FusedAdam.
void BenchAdamSteps(const BenchVildArgs& args) {
  torch::manual_seed(static_cast<int64_t>(args.seed));
  const int64_t sa = 376 + 17;
  auto shapes = [&] {
    std::vector<std::vector<torch::Tensor>> sets;
    auto mlp = [](int64_t in, int64_t out) {
      nn::Mlp net(nn::MlpOptions{in, out, {100, 100}, nn::Activation::kRelu, 0.1});
      std::vector<torch::Tensor> p;
      for (auto& t : net->parameters()) p.push_back(t.detach().clone().requires_grad_());
      return p;
    };
    sets.push_back(mlp(376, 2 * 17));  // squashed policy: mean and log-std heads
    auto q = mlp(sa, 1), q2 = mlp(sa, 1);
    q.insert(q.end(), q2.begin(), q2.end());
    sets.push_back(q);                        // twin Q
    sets.push_back({torch::zeros({1}).requires_grad_()});  // log alpha
    sets.push_back(mlp(sa, 1));               // r_phi
    sets.push_back(mlp(sa, 2 * 10 * 17));     // q_psi: K mean and log-std heads
    sets.push_back({torch::zeros({10, 17}).requires_grad_()});  // omega: log c
    for (auto& set : sets) {
      for (auto& t : set) t.mutable_grad() = torch::randn_like(t);
    }
    return sets;
  };
  auto make = [&](bool fused) {
    std::vector<std::unique_ptr<torch::optim::Adam>> opts;
    for (auto& set : shapes()) {
      if (fused) {
        opts.push_back(std::make_unique<nn::FusedAdam>(set, torch::optim::AdamOptions(3e-4)));
      } else {
        opts.push_back(std::make_unique<torch::optim::Adam>(set, torch::optim::AdamOptions(3e-4)));
      }
    }
    return opts;
  };
  auto torch_opts = make(false), fused_opts = make(true);
  int64_t numel = 0;
  for (auto& o : fused_opts) {
    for (auto& t : o->param_groups()[0].params()) numel += t.numel();
  }
  std::vector<double> torch_ms, fused_ms;
  for (int round = 0; round < args.rounds * 40 + 1; ++round) {  // interleaved; round 0 warms up
    for (const bool fused : {false, true}) {
      auto& opts = fused ? fused_opts : torch_opts;
      const auto t0 = Clock::now();
      for (auto& o : opts) o->step();
      if (round > 0) (fused ? fused_ms : torch_ms).push_back(Ms(t0, Clock::now()));
    }
  }
  std::printf("Humanoid VILD-SAC, the six Adam steps of one env step (%lld parameters): torch::optim::Adam %.3f ms, "
              "nn::FusedAdam %.3f ms\n",
              static_cast<long long>(numel), Median(torch_ms), Median(fused_ms));
}

// One env step of VILD-SAC's learning as training runs it: a replay batch, one discriminator call on it, its VILD
// reward, then the SAC update, for update_threads 1 and 2, interleaved.
void BenchVildSacStep(const BenchVildArgs& args) {
  const data::Dataset demos = SyntheticDemos(376, 17, 10, 1000, args.seed);
  struct Runner {
    std::unique_ptr<il::Vild> vild;
    std::unique_ptr<rl::Sac> sac;
    std::vector<double> ms;
  };
  std::vector<Runner> runners;
  auto env = MakeEnv("Humanoid-v2");
  for (const int threads : {1, 2}) {
    Runner r;
    il::VildConfig vild_cfg;
    vild_cfg.disc.update_threads = threads;
    r.vild = std::make_unique<il::Vild>(demos, vild_cfg, "sac", 1000000, args.seed);
    rl::SacConfig cfg;
    cfg.update_threads = threads;
    r.sac = std::make_unique<rl::Sac>(env->spec(), cfg, args.seed);
    runners.push_back(std::move(r));
  }
  FillReplaysWithRandomTransitions(*env, args.seed, 2000, {runners[0].sac.get(), runners[1].sac.get()});
  auto step = [](Runner& run) {
    rl::ReplayBatch batch = run.sac->SampleBatch();
    run.vild->DiscriminatorCall(batch.obs, batch.action, run.sac->num_steps(), run.sac->alpha());
    batch.reward = run.vild->Reward(batch.obs, batch.action);
    run.sac->Update(batch);
  };
  for (Runner& run : runners) step(run);  // warm-up
  for (int round = 0; round < args.rounds * 4; ++round) {  // interleaved blocks of 25 steps
    for (Runner& run : runners) {
      for (int i = 0; i < 25; ++i) {
        const auto t0 = Clock::now();
        step(run);
        run.ms.push_back(Ms(t0, Clock::now()));
      }
    }
  }
  for (size_t i = 0; i < runners.size(); ++i) {
    const double ms = Median(runners[i].ms);
    std::printf("Humanoid VILD-SAC, one env step of updates (discriminator call + SAC update), update_threads %zu: "
                "%6.2f ms  (reference PyTorch 43.9 ms: %.1fx)\n",
                i + 1, ms, 43.9 / ms);
  }
}

void RunBenchVild(const BenchVildArgs& args) {
  torch::set_num_threads(args.threads);
  std::printf("vild bench vild: %d LibTorch thread(s), medians of %d rounds, %s\n", args.threads, args.rounds,
              RuntimeLabel().c_str());
  {
    // HalfCheetah-v2 + TRPO: 17-d states, 6-d actions, K = 10 x 1000 demos, 1000-row agent batch, 5 calls.
    const data::Dataset demos = SyntheticDemos(17, 6, 10, 1000, args.seed);
    il::Vild v(demos, il::VildConfig{}, "trpo", 5000000, args.seed);
    const torch::Tensor obs = torch::randn({1000, 17}), act = torch::randn({1000, 6});
    Split early, late;
    TimeCall(v, obs, act, 10, early);  // warm-up
    early = Split{};
    for (int r = 0; r < args.rounds; ++r) {  // interleaved: the machine's speed drifts
      for (int i = 0; i < 5; ++i) TimeCall(v, obs, act, 10, early);
      for (int i = 0; i < 5; ++i) TimeCall(v, obs, act, 1, late);
    }
    Report("HalfCheetah TRPO, 10 q steps/call", early, 5, 532.0);
    Report("HalfCheetah TRPO, 1 q step/call", late, 5, 265.0);
    if (args.profile > 0) ProfileCalls("HalfCheetah TRPO, 10 q steps/call", v, obs, act, 10, args.profile);
  }
  {
    // Humanoid-v2 + SAC: 376-d states, 17-d actions, 256-row replay batch, one call per env step.
    const data::Dataset demos = SyntheticDemos(376, 17, 10, 1000, args.seed);
    il::Vild v(demos, il::VildConfig{}, "sac", 1000000, args.seed);  // update_threads 2: the halves on two threads
    const torch::Tensor obs = torch::randn({256, 376}), act = torch::randn({256, 17});
    Split s;
    TimeCall(v, obs, act, 1, s);
    s = Split{};
    for (int r = 0; r < args.rounds * 20; ++r) TimeCall(v, obs, act, 1, s);
    Report("Humanoid SAC, per env step", s, 1, 0.0);
    if (args.profile > 0) ProfileCalls("Humanoid SAC, per env step", v, obs, act, 1, args.profile);
  }
  BenchAdamSteps(args);
  BenchVildSacStep(args);
}

// `vild bench methods`: each online method's reward-learner work per TRPO iteration on HalfCheetah's shapes (a
// 1000-row agent batch, K = 10 x 1000 demonstrations): Update (disc.updates = 5 calls; VILD early with 10
// (q_psi, omega) steps per call, late with 1) plus the reward of the batch. The methods interleaved, medians.
void RunBenchMethods(const BenchVildArgs& args) {
  torch::set_num_threads(args.threads);
  std::printf("vild bench methods: %d LibTorch thread(s), medians of %d rounds, %s\n", args.threads, args.rounds,
              RuntimeLabel().c_str());
  const data::Dataset demos = SyntheticDemos(17, 6, 10, 1000, args.seed);
  struct Entry {
    std::string label;
    int64_t env_steps;
    config::RlRunConfig config;
    std::unique_ptr<rl::RewardLearner> learner;
    torch::Tensor obs;
    std::vector<double> ms;
  };
  std::vector<Entry> entries;
  const torch::Tensor obs = torch::randn({1000, 17}), act = torch::randn({1000, 6});
  for (const std::string& name : il::MethodNames()) {
    const il::Method& m = il::FindMethod(name);
    if (m.offline) continue;
    const std::string yaml = std::string(VILD_CONFIG_DIR) + "/" + name + ".yaml";
    for (const int64_t steps : name == "vild" ? std::vector<int64_t>{0, 5000000} : std::vector<int64_t>{0}) {
      Entry e;
      e.label = name == "vild" ? (steps == 0 ? "vild (10 q steps/call)" : "vild (1 q step/call)") : name;
      e.env_steps = steps;
      e.config = config::LoadMethodConfig(name, yaml, VILD_CONFIG_DIR, "HalfCheetah-v2", "trpo");
      e.config.seed = args.seed;
      if (e.config.disc.activation == "auto") e.config.disc.activation = "tanh";
      const int k = m.contexts ? m.contexts(e.config) : 0;
      e.obs = k > 0 ? torch::cat({obs, torch::one_hot(torch::randint(0, k, {1000}, torch::kLong), k).to(torch::kFloat32)}, 1)
                    : obs;
      entries.push_back(std::move(e));
    }
  }
  for (Entry& e : entries) {  // after the moves: the learners keep references to their entry's config
    e.learner = il::FindMethod(e.config.il).learner(il::MethodSetup{e.config, demos, GetEnvSpec("HalfCheetah-v2"), ""});
  }
  // AIRL asks the policy for log pi: a fresh TRPO agent's.
  auto agent = rl::MakeAgent("trpo", MakeEnv("HalfCheetah-v2"), rl::AgentConfigs{}, args.seed);
  for (int round = 0; round < args.rounds + 1; ++round) {  // round 0 warms up
    for (Entry& e : entries) {
      const rl::Experience batch{e.obs, act, e.obs, torch::zeros({1000}), false};
      const auto t0 = Clock::now();
      e.learner->Update(batch, rl::LearnerContext{e.env_steps, 1e-4, agent.get()});
      e.learner->Reward(batch);
      if (round > 0) e.ms.push_back(Ms(t0, Clock::now()));
    }
  }
  for (const Entry& e : entries) {
    std::printf("  %-24s %8.2f ms per TRPO iteration (Update with %d calls + Reward)\n", e.label.c_str(), Median(e.ms),
                e.config.disc.updates);
  }
}

}  // namespace

void AddBenchMethodsCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("methods", "Each online imitation method's update time per TRPO iteration on "
                                              "HalfCheetah's shapes (VILD, GAIL, AIRL, ...)");
  auto args = std::make_shared<BenchVildArgs>();
  cmd->add_option("--rounds", args->rounds, "Interleaved rounds (medians reported)")->capture_default_str()->check(CountCheck());
  cmd->add_option("--threads", args->threads, "LibTorch intra-op threads")->capture_default_str()->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str()->check(SeedCheck());
  cmd->callback([args] { RunBenchMethods(*args); });
}

void AddBenchVildCommand(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "vild", "VILD update timing (q_psi, omega, IS, reward; a whole VILD-SAC step) on the paper's shapes");
  auto args = std::make_shared<BenchVildArgs>();
  cmd->add_option("--rounds", args->rounds, "Interleaved rounds (medians reported)")->capture_default_str()->check(CountCheck());
  cmd->add_option("--threads", args->threads, "LibTorch intra-op threads")->capture_default_str()->check(CLI::Range(1, 1024));
  cmd->add_option("--seed", args->seed, "Seed")->capture_default_str()->check(SeedCheck());
  cmd->add_option("--profile", args->profile, "Also profile this many calls per shape: self time per ATen op")
      ->capture_default_str();
  cmd->callback([args] { RunBenchVild(*args); });
}

}  // namespace vild::cli
