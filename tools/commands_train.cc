// `vild train --algo METHOD`: imitation learning from diverse-quality demonstrations (il/method.h's registry).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/config/rl_config.h"
#include "vild/data/dataset.h"
#include "vild/env/registry.h"
#include "vild/il/method.h"
#include "vild/il/run.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"
#include "vild/rl/agent.h"
#include "vild/rl/trainer.h"

namespace vild::cli {

namespace {

namespace fs = std::filesystem;

struct TrainArgs {
  std::string algo = "vild";
  std::string rl;  // "": the config's
  std::string env;
  std::string demos;
  int64_t steps = 0;
  uint64_t seed = 0;
  std::string out;
  std::string config;
  std::vector<std::string> overrides;
  std::string resume;
  std::string init_policy;
  int threads = 1;
  bool quiet_ranking = false;
};

void RunTrain(const TrainArgs& args) {
  torch::set_num_threads(args.threads);
  il::RunRequest req;
  req.method = args.resume.empty() ? args.algo : "";
  req.rl = args.rl;
  req.env = args.env;
  req.demos = args.demos;
  req.seed = args.seed;
  req.out = args.out;
  req.config = args.config;
  req.config_dir = VILD_CONFIG_DIR;
  req.overrides = args.overrides;
  if (args.steps > 0) req.overrides.push_back("steps=" + std::to_string(args.steps));
  req.resume = args.resume;
  req.init_policy = InitPolicyArg(args.init_policy, args.resume);
  if (req.resume.empty() && req.method.empty()) throw std::invalid_argument("--algo is required");
  std::unique_ptr<il::Run> run = il::SetUpRun(req);
  const config::RlRunConfig& cfg = run->config();
  const il::Method& method = il::FindMethod(cfg.il);
  const std::string out = cfg.trainer.out_dir;
  if (!run->resumed() && !cfg.init_policy.empty()) std::printf("policy warm-started from %s\n", cfg.init_policy.c_str());
  rl::Trainer& trainer = run->trainer();
  trainer.set_progress_callback(MakeReporter());
  auto* vild = dynamic_cast<il::VildLearner*>(run->learner());
  const bool quiet = args.quiet_ranking;
  if (vild != nullptr) {
    vild->set_report_callback([quiet](const il::QualityReport& r) {
      if (quiet) return;
      std::vector<int64_t> order(r.quality.size());
      for (const auto& q : r.quality) order[static_cast<size_t>(q.rank - 1)] = q.k;
      std::string ranking;
      for (int64_t k : order) ranking += " " + std::to_string(k);
      char sp[64] = "";
      if (!std::isnan(r.spearman_noise)) std::snprintf(sp, sizeof(sp), "  Spearman vs noise %.2f", r.spearman_noise);
      std::printf("  demonstrators best->worst:%s%s\n", ranking.c_str(), sp);
    });
  }
  const data::Dataset& demos = run->demos();
  std::string upper = cfg.il;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::string inner = method.offline ? std::string("offline") : cfg.algo;
  std::printf("vild train: %s + %s on %s from %s (K = %lld, %lld pairs), %lld %s, seed %llu -> %s%s\n", upper.c_str(),
              inner.c_str(), cfg.env.c_str(), cfg.demos.c_str(), static_cast<long long>(demos.num_demonstrators()),
              static_cast<long long>(demos.size()), static_cast<long long>(cfg.trainer.total_steps),
              method.offline ? "gradient steps" : "steps", static_cast<unsigned long long>(cfg.seed), out.c_str(),
              run->resumed() ? " (resumed)" : "");
  const double pre = run->Pretrain();
  if (!std::isnan(pre) && vild != nullptr) {
    std::printf("q_psi mean pre-trained toward u (%lld steps): final loss %.5f\n",
                static_cast<long long>(cfg.vild.bc_steps), pre);
  }
  trainer.Run(run->resumed());

  nlohmann::json j;
  if (vild != nullptr) {
    const il::QualityReport report = il::MakeQualityReport(vild->vild(), demos, trainer.steps());
    WriteTextAtomically(out + "/demonstrator_quality.json", il::QualityJson(report, demos));
    std::printf("\nEstimated demonstrator quality (smaller c_k = better):\n%s",
                il::FormatQualityTable(report, demos).c_str());
    j["discriminator_seconds"] = vild->discriminator_seconds();
    j["demonstrator_quality"] = nlohmann::json::parse(il::QualityJson(report, demos));
  }
  const auto& evals = trainer.eval_history();
  size_t n = 0;
  const double last100 = MeanOfLast(evals, 100, &n);
  double best_demo = -INFINITY, mean_demo = 0.0;
  int known = 0;
  for (const auto& d : demos.demonstrators) {
    if (!d.true_mean_return) continue;
    best_demo = std::max(best_demo, *d.true_mean_return);
    mean_demo += *d.true_mean_return;
    ++known;
  }
  const double final_eval = evals.empty() ? NAN : evals.back().second;
  std::printf("Learned policy: final eval return %.2f, mean of the last %zu evaluations %.2f, best %.2f\n",
              final_eval, n, last100, trainer.best_eval_return());
  if (known > 0) {
    std::printf("Demonstrators: best mean return %.2f, average over demonstrators %.2f\n", best_demo,
                mean_demo / known);
  }
  j["method"] = cfg.il;
  j["env"] = cfg.env;
  j["rl"] = method.offline ? "offline" : cfg.algo;
  j["demos"] = cfg.demos;
  j["seed"] = cfg.seed;
  j["total_timesteps"] = trainer.steps();
  j["final_eval_return"] = final_eval;
  j["last100_eval_return"] = last100;
  j["best_eval_return"] = trainer.best_eval_return();
  if (known > 0) j["best_demonstrator_return"] = best_demo;
  WriteTextAtomically(out + "/report.json", j.dump(2) + "\n");
  std::printf("wrote %s/{config.yaml, progress.csv, monitor.csv,%s report.json, checkpoint.pt, policy.pt, "
              "best_model.pt}\n",
              out.c_str(), vild != nullptr ? " demonstrator_quality.{csv,json}," : "");
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto* train = app.add_subcommand("train", "Imitation learning from diverse-quality demonstrations (VILD and the "
                                               "paper's baselines)");
  auto a = std::make_shared<TrainArgs>();
  std::string methods;
  for (const std::string& m : il::MethodNames()) methods += (methods.empty() ? "" : " | ") + m;
  train->add_option("--algo", a->algo, "Imitation method: " + methods)->capture_default_str();
  train->add_option("--rl", a->rl, "RL inner loop: trpo | ppo | sac (default: configs/vild.yaml for the env)");
  train->add_option("--env", a->env, "Env id (see `vild envs`)");
  train->add_option("--demos", a->demos, "Dataset file (native HDF5; `vild data import` converts others)");
  train->add_option("--steps", a->steps, "Env steps (default: the config's)");
  train->add_option("--seed", a->seed, "Seed of everything")->capture_default_str();
  train->add_option("--out", a->out, "Run directory");
  train->add_option("--config", a->config, "VILD YAML file (default: configs/vild.yaml)");
  train->add_option("--set", a->overrides, "Override a key: --set vild.q_steps=5, --set max_kl=0.02 (repeatable)");
  train->add_option("--resume", a->resume, "Continue the run in this directory from its checkpoint");
  train->add_option("--init-policy", a->init_policy,
                    "Warm-start the RL policy from this policy file (a `vild rl` or `vild train` policy.pt of the "
                    "same RL algo and architecture)");
  train->add_option("--threads", a->threads, "LibTorch intra-op threads")->capture_default_str();
  train->add_flag("--quiet-ranking", a->quiet_ranking, "Do not print the ranking at each evaluation");
  train->callback([a] { RunTrain(*a); });
}

}  // namespace vild::cli
