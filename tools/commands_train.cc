// `vild train --algo METHOD`: imitation learning from diverse-quality demonstrations (il/method.h's registry).
#include <cctype>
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

struct TrainArgs : RunArgs {
  std::string algo = "vild";
  std::string rl;  // "": the config's
  std::string demos;
  bool quiet_ranking = false;
};

void RunTrain(const TrainArgs& args) {
  torch::set_num_threads(args.threads);
  il::RunRequest req = ToRunRequest(args);
  req.method = args.resume.empty() ? args.algo : "";
  req.rl = args.rl;
  req.demos = args.demos;
  if (req.resume.empty() && req.method.empty()) throw std::invalid_argument("--algo is required");
  std::unique_ptr<il::Run> run = il::SetUpRun(req);
  const config::RlRunConfig& cfg = run->config();
  const il::Method& method = il::FindMethod(cfg.il);
  const std::string out = cfg.trainer.out_dir;
  if (!run->resumed() && !cfg.init_policy.empty()) std::printf("policy warm-started from %s\n", cfg.init_policy.c_str());
  rl::Trainer& trainer = run->trainer();
  trainer.set_progress_callback(MakeReporter());
  auto* vild = dynamic_cast<il::VildLearner*>(run->learner());
  // A method that ranks the demonstrators (VILD, BC-D): its learner or, offline, its agent.
  const il::DemonstratorRanking* ranking = vild != nullptr ? vild : dynamic_cast<il::DemonstratorRanking*>(&trainer.agent());
  const bool quiet = args.quiet_ranking;
  if (vild != nullptr) {
    vild->set_report_callback([quiet](const il::QualityReport& r) {
      if (quiet) return;
      std::vector<int64_t> order(r.quality.size());
      for (const auto& q : r.quality) order[static_cast<size_t>(q.rank - 1)] = q.k;
      std::string order_text;
      for (int64_t k : order) order_text += " " + std::to_string(k);
      char sp[64] = "";
      if (!std::isnan(r.spearman_noise)) std::snprintf(sp, sizeof(sp), "  Spearman vs noise %.2f", r.spearman_noise);
      std::printf("  demonstrators best->worst:%s%s\n", order_text.c_str(), sp);
    });
  }
  const data::Dataset& demos = run->demos();
  std::string upper = cfg.il;
  for (char& ch : upper) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  const std::string inner = method.offline ? std::string("offline") : cfg.algo;
  std::printf("vild train: %s + %s on %s from %s (K = %lld, %lld pairs), %lld %s, seed %llu -> %s%s%s\n",
              upper.c_str(), inner.c_str(), cfg.env.c_str(), cfg.demos.c_str(),
              static_cast<long long>(demos.num_demonstrators()), static_cast<long long>(demos.size()),
              static_cast<long long>(cfg.trainer.total_steps), method.offline ? "gradient steps" : "steps",
              static_cast<unsigned long long>(cfg.seed), out.c_str(), run->resumed() ? " (resumed)" : "",
              DataParallelLabel(req.comm).c_str());
  const double pre = run->Pretrain();
  if (!std::isnan(pre) && vild != nullptr) {
    std::printf("q_psi mean pre-trained toward u (%lld steps): final loss %.5f\n",
                static_cast<long long>(cfg.vild.bc_steps), pre);
  }
  trainer.Run(run->resumed());
  if (req.comm != nullptr && req.comm->rank() != 0) {  // rank 0 writes the run's report
    EndDataParallel(req.comm);
    return;
  }

  const il::RunOutcome o = il::FinishRun(*run);
  if (!o.quality_table.empty()) {
    std::printf("\nEstimated demonstrator quality (smaller c_k = better):\n%s", o.quality_table.c_str());
  }
  std::printf("Learned policy: final eval return %.2f, mean of the last %zu evaluations %.2f, best %.2f\n",
              o.final_eval, o.last_count, o.last100, o.best_eval);
  if (o.known_demonstrators > 0) {
    std::printf("Demonstrators: best mean return %.2f, average over demonstrators %.2f\n", o.best_demonstrator,
                o.mean_demonstrator);
  }
  std::printf("wrote %s/{config.yaml, progress.csv, monitor.csv,%s report.json, checkpoint.pt, policy.pt, "
              "best_model.pt}\n",
              out.c_str(), ranking != nullptr ? " demonstrator_quality.{csv,json}," : "");
  EndDataParallel(req.comm);
}

}  // namespace

void AddTrainCommand(CLI::App& app) {
  auto* train = app.add_subcommand("train", "Imitation learning from diverse-quality demonstrations (VILD and the "
                                               "paper's baselines)");
  auto a = std::make_shared<TrainArgs>();
  std::string methods;
  for (const std::string& m : il::MethodNames()) methods += (methods.empty() ? "" : " | ") + m;
  train->add_option("--algo", a->algo, "Imitation method: " + methods)->capture_default_str();
  train->add_option("--rl", a->rl, "RL inner loop: trpo | ppo | sac (default: configs/<algo>.yaml for the env)");
  train->add_option("--demos", a->demos, "Dataset file (native HDF5; `vild data import` converts others)");
  AddRunOptions(*train, *a, "Method YAML file (default: configs/<algo>.yaml)",
                "Warm-start the RL policy from this policy file (a `vild rl` or `vild train` policy.pt of the same RL "
                "algo and architecture)");
  train->add_flag("--quiet-ranking", a->quiet_ranking, "Do not print the ranking at each evaluation");
  train->callback([a, train] {
    RejectWithResume(*train, *a, {"--algo", "--rl", "--demos", "--env", "--seed", "--out", "--config", "--set"});
    RunTrain(*a);
  });
}

}  // namespace vild::cli
