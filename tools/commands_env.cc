// `vild envs` and `vild demo`.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "vild/env/registry.h"
#include "vild/envs/box2d/lunar_lander.h"

namespace vild::cli {

namespace {

std::string Bounds(const Box& box) {
  double lo = box.low[0], hi = box.high[0];
  for (int i = 0; i < box.dim(); ++i) {
    if (box.low[i] != lo || box.high[i] != hi) return "mixed";
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "[%g, %g]", lo, hi);
  return buf;
}

void RunEnvs(const std::string& inertia) {
  EnvOptions options;
  options.inertia = ParseInertiaMode(inertia);
  std::printf("%-26s %5s %5s %-12s %8s %6s  %s\n", "id", "obs", "act", "action", "dt", "limit", "physics");
  for (const std::string& id : RegisteredEnvIds()) {
    const EnvSpec s = GetEnvSpec(id, options);
    std::printf("%-26s %5d %5d %-12s %8.4g %6d  %s\n", s.id.c_str(), s.obs_dim(), s.act_dim(),
                Bounds(s.action_space).c_str(), s.dt, s.max_episode_steps, s.physics.c_str());
  }
}

const char* EndingName(LunarLander::Ending e) {
  switch (e) {
    case LunarLander::Ending::kCrash: return "crash";
    case LunarLander::Ending::kOutOfScreen: return "out_of_screen";
    case LunarLander::Ending::kLanded: return "landed";
    case LunarLander::Ending::kNone: break;
  }
  return "time_limit";
}

struct DemoArgs {
  int episodes = 10;
  uint64_t seed = 0;
  std::string report;
};

// The LunarLander heuristic PD controller (gym's demonstrator) playing seeded episodes.
void RunDemo(const DemoArgs& args) {
  if (args.episodes < 1) throw std::invalid_argument("--episodes must be >= 1, got " + std::to_string(args.episodes));
  LunarLander env;
  std::vector<double> obs(env.obs_dim());
  std::vector<double> returns;
  std::map<std::string, int> endings;
  nlohmann::json episodes = nlohmann::json::array();
  std::printf("LunarLanderContinuous-v2, gym's heuristic controller, %d episodes from seed %llu\n", args.episodes,
              static_cast<unsigned long long>(args.seed));
  for (int e = 0; e < args.episodes; ++e) {
    const uint64_t seed = args.seed + static_cast<uint64_t>(e);
    env.Reset(Span<double>(obs), seed);
    double ret = 0.0;
    StepResult r;
    do {
      const std::array<double, 2> a = LunarLanderHeuristic(obs.data());
      r = env.Step(Span<const double>(a.data(), 2), Span<double>(obs));
      ret += r.reward;
    } while (!r.terminated && !r.truncated);
    const std::string ending = EndingName(env.ending());
    endings[ending]++;
    returns.push_back(ret);
    std::printf("  episode %3d  seed %4llu  return %8.2f  length %4lld  %s\n", e,
                static_cast<unsigned long long>(seed), ret, static_cast<long long>(env.elapsed_steps()),
                ending.c_str());
    episodes.push_back({{"seed", seed}, {"return", ret}, {"length", env.elapsed_steps()}, {"ending", ending}});
  }
  double mean = 0.0;
  for (double r : returns) mean += r;
  mean /= returns.size();
  double var = 0.0;
  for (double r : returns) var += (r - mean) * (r - mean);
  const double stderr_ = returns.size() > 1 ? std::sqrt(var / (returns.size() - 1) / returns.size()) : 0.0;
  std::printf("mean return %.2f ± %.2f (standard error), gym 0.10.5 reference ~221\n", mean, stderr_);
  if (!args.report.empty()) {
    const nlohmann::json report = {{"env", "LunarLanderContinuous-v2"}, {"controller", "heuristic"},
                                   {"mean_return", mean},           {"stderr", stderr_},
                                   {"endings", endings},            {"episodes", episodes}};
    const std::string tmp = args.report + ".tmp";
    {
      std::ofstream out(tmp);
      if (!out) throw std::runtime_error("cannot write report " + tmp);
      out << report.dump(2) << "\n";
    }
    if (std::rename(tmp.c_str(), args.report.c_str()) != 0) {
      throw std::runtime_error("cannot move " + tmp + " to " + args.report);
    }
    std::printf("report written to %s\n", args.report.c_str());
  }
}

}  // namespace

void AddEnvsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("envs", "List the registered environments with obs/act dims, dt and time limit");
  auto inertia = std::make_shared<std::string>("legacy");
  cmd->add_option("--inertia", *inertia, "MuJoCo inertia: legacy (MuJoCo 1.50, the -v2 default) or modern")
      ->capture_default_str();
  cmd->callback([inertia] { RunEnvs(*inertia); });
}

void AddDemoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo", "Environment demo: gym's heuristic LunarLander controller, with returns");
  auto args = std::make_shared<DemoArgs>();
  cmd->add_option("--episodes", args->episodes, "Number of episodes")->capture_default_str()->check(CountCheck());
  cmd->add_option("--seed", args->seed, "Seed of the first episode (episode e uses seed + e)")->capture_default_str()->check(SeedCheck());
  cmd->add_option("--report", args->report, "Write a JSON report to this file");
  cmd->callback([args] { RunDemo(*args); });
}

}  // namespace vild::cli
