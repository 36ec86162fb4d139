// `vild rl` (train an RL agent on the true reward) and `vild eval` (evaluate a saved policy).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/config/rl_config.h"
#include "vild/env/registry.h"
#include "vild/il/run.h"
#include "vild/rl/agent.h"
#include "vild/rl/trainer.h"

namespace vild::cli {

namespace {

namespace fs = std::filesystem;

struct RlArgs : RunArgs {
  std::string algo = "trpo";
};

void RunRl(const RlArgs& args) {
  torch::set_num_threads(args.threads);
  il::RunRequest req = ToRunRequest(args);
  req.rl = args.algo;
  std::unique_ptr<il::Run> run = il::SetUpRun(req);
  const config::RlRunConfig& cfg = run->config();
  if (!run->resumed() && !cfg.init_policy.empty()) std::printf("policy warm-started from %s\n", cfg.init_policy.c_str());
  rl::Trainer& trainer = run->trainer();
  trainer.set_progress_callback(MakeReporter());
  std::printf("vild rl: %s on %s, %lld steps, seed %llu -> %s%s%s\n", cfg.algo.c_str(), cfg.env.c_str(),
              static_cast<long long>(cfg.trainer.total_steps), static_cast<unsigned long long>(cfg.seed),
              cfg.trainer.out_dir.c_str(), run->resumed() ? " (resumed)" : "", DataParallelLabel(req.comm).c_str());
  trainer.Run(run->resumed());
  if (req.comm != nullptr && req.comm->rank() != 0) {
    EndDataParallel(req.comm);
    return;
  }
  const auto& evals = trainer.eval_history();
  size_t n = 0;
  const double last100 = MeanOfLast(evals, 100, &n);
  std::printf("final eval return %.2f, best %.2f, mean of the last %zu evaluations %.2f\n",
              evals.empty() ? NAN : evals.back().second, trainer.best_eval_return(), n, last100);
  std::printf("wrote %s/{config.yaml, progress.csv, monitor.csv, checkpoint.pt, policy.pt, best_model.pt}\n",
              cfg.trainer.out_dir.c_str());
  EndDataParallel(req.comm);
}

struct EvalArgs {
  std::string policy;
  std::string env;
  int episodes = 10;
  uint64_t seed = 0;
  std::string inertia = "legacy";
  std::string physics;
};

void RunEval(const EvalArgs& args) {
  if (args.episodes < 1) throw std::invalid_argument("--episodes must be >= 1, got " + std::to_string(args.episodes));
  torch::set_num_threads(1);
  EnvOptions options;
  options.inertia = ParseInertiaMode(args.inertia);
  options.physics = ParsePhysicsOptions(args.physics);
  auto env = MakeEnv(args.env, options);
  auto runner = rl::LoadPolicyFile(args.policy, env->spec());
  env->Seed(args.seed);
  const rl::EvalResult r =
      rl::EvaluateGreedy([&](const double* o, double* a) { runner->ActGreedy(o, a); }, *env, args.episodes);
  for (size_t i = 0; i < r.returns.size(); ++i) {
    std::printf("  episode %zu  return %.2f  length %lld%s\n", i, r.returns[i], static_cast<long long>(r.lengths[i]),
                r.truncated[i] ? "  (time limit)" : "");
  }
  std::printf("%s on %s: mean return %.2f ± %.2f (standard error, %d episodes, seed %llu), mean length %.1f\n",
              args.policy.c_str(), args.env.c_str(), r.mean_return, r.std_error, args.episodes,
              static_cast<unsigned long long>(args.seed), r.mean_length);
}

}  // namespace

void AddRlCommands(CLI::App& app) {
  auto* rl = app.add_subcommand("rl", "Train an RL agent (TRPO, PPO, SAC) on the true env reward");
  auto a = std::make_shared<RlArgs>();
  rl->add_option("--algo", a->algo, "trpo | ppo | sac")->capture_default_str();
  AddRunOptions(*rl, *a, "YAML hyper-parameter file (default: configs/<algo>.yaml)",
                "Warm-start the policy from this policy file (same algo family and architecture)");
  rl->callback([a, rl] {
    RejectWithResume(*rl, *a, {"--algo", "--env", "--seed", "--out", "--config", "--set"});
    RunRl(*a);
  });

  auto* ev = app.add_subcommand("eval", "Evaluate a saved policy with greedy actions");
  auto e = std::make_shared<EvalArgs>();
  ev->add_option("--policy", e->policy, "policy.pt or best_model.pt of a run")->required();
  ev->add_option("--env", e->env, "Env id")->required();
  ev->add_option("--episodes", e->episodes, "Episodes")->capture_default_str();
  ev->add_option("--seed", e->seed, "Seed of the evaluation env")->capture_default_str()->check(SeedCheck());
  ev->add_option("--inertia", e->inertia, "legacy or modern")->capture_default_str();
  ev->add_option("--physics", e->physics,
                 "MuJoCo variants as the run's physics key, e.g. solver=pgs,iterations=20 (default: the model's)");
  ev->callback([e] { RunEval(*e); });
}

}  // namespace vild::cli
