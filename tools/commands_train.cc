// `vild train --algo vild`: imitation learning from diverse-quality demonstrations.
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

const std::string& ActivationOf(const config::RlRunConfig& c) {
  if (c.algo == "trpo") return c.agent.trpo.activation;
  if (c.algo == "ppo") return c.agent.ppo.activation;
  return c.agent.sac.activation;
}

void RunTrain(const TrainArgs& args) {
  if (args.algo != "vild") throw std::invalid_argument("--algo '" + args.algo + "' is unknown; expected vild");
  torch::set_num_threads(args.threads);
  config::RlRunConfig cfg;
  std::string out = args.out;
  const bool resume = !args.resume.empty();
  const std::string init_policy = InitPolicyArg(args.init_policy, args.resume);
  if (resume) {
    out = args.resume;
    cfg = ReadRunConfig(out);
  } else {
    if (args.env.empty()) throw std::invalid_argument("--env is required");
    if (args.out.empty()) throw std::invalid_argument("--out is required");
    if (args.demos.empty()) throw std::invalid_argument("--demos is required (a dataset file; see `vild data`)");
    MakeEnv(args.env);  // an unknown id fails here, listing the known ones
    const std::string vild_yaml = args.config.empty() ? std::string(VILD_CONFIG_DIR) + "/vild.yaml" : args.config;
    cfg = config::LoadVildConfig(vild_yaml, VILD_CONFIG_DIR, args.env, args.rl);
    cfg.seed = args.seed;
    cfg.demos = args.demos;
    if (!init_policy.empty()) cfg.init_policy = init_policy;
  }
  for (const std::string& o : args.overrides) config::ApplyOverride(cfg, o);
  if (args.steps > 0) config::ApplyOverride(cfg, "steps=" + std::to_string(args.steps));
  if (cfg.vild.activation == "auto") cfg.vild.activation = ActivationOf(cfg);  // the RL policy's
  cfg.trainer.out_dir = out;

  // The demonstrations must belong to this env (dims checked against its spec).
  data::Dataset demos = data::LoadDataset(cfg.demos);
  if (cfg.vild.demo_pairing == "next-state") demos = data::PairWithNextState(demos, cfg.demos);
  if (cfg.vild.split_by_episode) demos = data::SplitByEpisode(demos);  // K = N
  EnvOptions options;
  options.inertia = ParseInertiaMode(cfg.inertia);
  auto env = MakeEnv(cfg.env, options);
  demos.ValidateFor(cfg.env, env->obs_dim(), env->act_dim(), cfg.demos);

  fs::create_directories(out);
  WriteTextAtomically(out + "/config.yaml", config::ToYaml(cfg));
  auto agent = rl::MakeAgent(cfg.algo, std::move(env), cfg.agent, cfg.seed);
  WarmStart(*agent, cfg, resume);
  il::Vild vild(demos, cfg.vild, cfg.algo, cfg.trainer.total_steps, cfg.seed);
  il::VildHooks hooks(vild, *agent, demos, out);
  rl::Trainer trainer(cfg.trainer, std::move(agent), MakeEnv(cfg.env, options), cfg.seed);
  trainer.set_hooks(&hooks);
  trainer.set_progress_callback(MakeReporter());
  const bool quiet = args.quiet_ranking;
  hooks.set_report_callback([quiet](const il::QualityReport& r) {
    if (quiet) return;
    std::vector<int64_t> order(r.quality.size());
    for (const auto& q : r.quality) order[static_cast<size_t>(q.rank - 1)] = q.k;
    std::string ranking;
    for (int64_t k : order) ranking += " " + std::to_string(k);
    char sp[64] = "";
    if (!std::isnan(r.spearman_noise)) std::snprintf(sp, sizeof(sp), "  Spearman vs noise %.2f", r.spearman_noise);
    std::printf("  demonstrators best->worst:%s%s\n", ranking.c_str(), sp);
  });

  std::printf("vild train: VILD + %s on %s from %s (K = %lld, %lld pairs), %lld steps, seed %llu -> %s%s\n",
              cfg.algo.c_str(), cfg.env.c_str(), cfg.demos.c_str(), static_cast<long long>(demos.num_demonstrators()),
              static_cast<long long>(demos.size()), static_cast<long long>(cfg.trainer.total_steps),
              static_cast<unsigned long long>(cfg.seed), out.c_str(), resume ? " (resumed)" : "");
  if (!resume) {
    const double bc = vild.PretrainPosterior();
    std::printf("q_psi mean pre-trained toward u (%lld steps): final loss %.5f\n",
                static_cast<long long>(cfg.vild.bc_steps), bc);
  }
  trainer.Run(resume);

  const il::QualityReport report = il::MakeQualityReport(vild, demos, trainer.steps());
  WriteTextAtomically(out + "/demonstrator_quality.json", il::QualityJson(report, demos));
  std::printf("\nEstimated demonstrator quality (smaller c_k = better):\n%s",
              il::FormatQualityTable(report, demos).c_str());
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
  nlohmann::json j;
  j["env"] = cfg.env;
  j["rl"] = cfg.algo;
  j["demos"] = cfg.demos;
  j["seed"] = cfg.seed;
  j["total_timesteps"] = trainer.steps();
  j["final_eval_return"] = final_eval;
  j["last100_eval_return"] = last100;
  j["best_eval_return"] = trainer.best_eval_return();
  j["discriminator_seconds"] = hooks.discriminator_seconds();
  j["demonstrator_quality"] = nlohmann::json::parse(il::QualityJson(report, demos));
  if (known > 0) j["best_demonstrator_return"] = best_demo;
  WriteTextAtomically(out + "/report.json", j.dump(2) + "\n");
  std::printf("wrote %s/{config.yaml, progress.csv, monitor.csv, demonstrator_quality.{csv,json}, report.json, "
              "checkpoint.pt, policy.pt, best_model.pt}\n",
              out.c_str());
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto* train = app.add_subcommand("train", "Imitation learning from diverse-quality demonstrations (VILD)");
  auto a = std::make_shared<TrainArgs>();
  train->add_option("--algo", a->algo, "vild")->capture_default_str();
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
