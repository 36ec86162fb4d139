#include "vild/il/run.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vild/core/files.h"
#include "vild/core/rng.h"
#include "vild/env/registry.h"
#include "vild/env/wrappers.h"
#include "vild/il/method.h"
#include "vild/il/vild.h"
#include "vild/il/vild_run.h"
#include "vild/rl/agent.h"

namespace vild::il {

namespace {

namespace fs = std::filesystem;

const std::string& ActivationOf(const config::RlRunConfig& c) {
  if (c.algo == "trpo") return c.agent.trpo.activation;
  if (c.algo == "ppo") return c.agent.ppo.activation;
  return c.agent.sac.activation;
}

config::RlRunConfig ResolveConfig(const RunRequest& req, bool resume, std::string* out) {
  config::RlRunConfig cfg;
  *out = req.out;
  if (resume) {
    *out = req.resume;
    cfg = ReadRunConfig(*out);
  } else {
    if (req.env.empty()) throw std::invalid_argument("--env is required");
    if (req.out.empty()) throw std::invalid_argument("--out is required");
    MakeEnv(req.env);  // an unknown id fails here, listing the known ones
    if (req.method.empty()) {
      const std::string rl = req.rl.empty() ? "trpo" : req.rl;
      cfg = config::LoadRlConfig(req.config.empty() ? req.config_dir + "/" + rl + ".yaml" : req.config, rl, req.env);
    } else {
      FindMethod(req.method);  // an unknown method fails here, listing the known ones
      if (req.demos.empty()) throw std::invalid_argument("--demos is required (a dataset file; see `vild data`)");
      const std::string yaml = req.config.empty() ? req.config_dir + "/" + req.method + ".yaml" : req.config;
      cfg = config::LoadMethodConfig(req.method, yaml, req.config_dir, req.env, req.rl);
      cfg.demos = req.demos;
    }
    cfg.seed = req.seed;
    if (!req.init_policy.empty()) cfg.init_policy = req.init_policy;
  }
  if (resume) {  // the run goes on as it started (bit-identically); only its length may grow
    const int64_t planned = cfg.trainer.total_steps;
    for (const std::string& o : req.overrides) {
      if (config::OverrideKey(o) != "steps") {
        throw std::invalid_argument("--resume " + *out + " continues the run with its own config.yaml; only --steps " +
                                    "can change (to extend it), not '" + o + "'");
      }
      config::ApplyOverride(cfg, o);
    }
    if (cfg.trainer.total_steps < planned) {
      throw std::invalid_argument("--steps " + std::to_string(cfg.trainer.total_steps) + " is below the " +
                                  std::to_string(planned) + " steps of " + *out +
                                  "/config.yaml: a resume can extend a run, not shorten it");
    }
  } else {
    for (const std::string& o : req.overrides) config::ApplyOverride(cfg, o);
  }
  if (!cfg.il.empty() && cfg.disc.activation == "auto") cfg.disc.activation = ActivationOf(cfg);  // the policy's
  cfg.trainer.out_dir = *out;
  return cfg;
}

class RunImpl final : public Run {
 public:
  explicit RunImpl(const RunRequest& req) {
    resumed_ = !req.resume.empty();
    std::string out;
    cfg_ = ResolveConfig(req, resumed_, &out);
    const Method* method = cfg_.il.empty() ? nullptr : &FindMethod(cfg_.il);
    EnvOptions options;
    options.inertia = ParseInertiaMode(cfg_.inertia);
    options.physics = ParsePhysicsOptions(cfg_.physics);
    std::unique_ptr<Env> env = MakeEnv(cfg_.env, options);
    if (method != nullptr) {  // the demonstrations must belong to this env (dims checked against its spec)
      demos_ = data::LoadDataset(cfg_.demos);
      if (method->prepare_demos) demos_ = method->prepare_demos(cfg_, std::move(demos_));
      demos_.ValidateFor(cfg_.env, env->obs_dim(), env->act_dim(), cfg_.demos);
    }
    if (!resumed_ && !cfg_.init_policy.empty() && !fs::is_regular_file(cfg_.init_policy)) {
      throw std::invalid_argument("--init-policy " + cfg_.init_policy + " does not exist or is not a file");
    }
    comm_ = req.comm != nullptr && req.comm->size() > 1 ? req.comm : nullptr;
    if (comm_ != nullptr && method != nullptr && method->offline) {
      throw std::invalid_argument(cfg_.il + " is an offline method: it has no data-parallel training; run it on one "
                                  "rank, or spread its seeds over the ranks with `mpirun vild sweep`");
    }
    const bool writer = comm_ == nullptr || comm_->rank() == 0;
    if (!out.empty() && resumed_ && !fs::is_directory(out)) {
      throw std::invalid_argument("--resume " + out + ": no such run directory");
    }
    if (!out.empty() && writer) {
      created_ = fs::create_directories(out);
      lock_ = std::make_unique<DirLock>(out);  // before anything is written: one process per run directory
      WriteTextAtomically(out + "/config.yaml", config::ToYaml(cfg_));
    }
    try {
      Build(std::move(env), method, out, options);
    } catch (...) {  // a new run that cannot start leaves no directory behind
      if (created_) {
        lock_.reset();
        std::error_code ec;
        fs::remove_all(out, ec);
      }
      throw;
    }
  }

  const config::RlRunConfig& config() const override { return cfg_; }
  rl::Trainer& trainer() override { return *trainer_; }
  bool resumed() const override { return resumed_; }
  double Pretrain() override { return resumed_ || !learner_ ? NAN : learner_->Pretrain(); }
  rl::RewardLearner* learner() override { return learner_.get(); }
  const data::Dataset& demos() const override { return demos_; }

 private:
  void Build(std::unique_ptr<Env> env, const Method* method, const std::string& out, const EnvOptions& options) {
    const bool writer = comm_ == nullptr || comm_->rank() == 0;
    const MethodSetup setup{cfg_, demos_, env->spec(), writer ? out : std::string()};
    if (method != nullptr && !method->offline) learner_ = method->learner(setup);
    const int contexts = method != nullptr && method->contexts ? method->contexts(cfg_) : 0;
    if (learner_ && learner_->execution_noise() > 0) {  // the agent acts in [-1, 1]; the noise is added there
      env = std::make_unique<ActionNoise>(std::make_unique<RescaleAction>(std::move(env)), learner_->execution_noise());
    }
    std::unique_ptr<Env> eval_env = MakeEnv(cfg_.env, options);
    if (contexts > 0) {
      env = std::make_unique<EpisodeContext>(std::move(env), contexts);
      eval_env = std::make_unique<EpisodeContext>(std::move(eval_env), contexts);
    }
    // Data-parallel rank r > 0 draws its own episodes: its own agent seed (env resets, action noise); rank 0's
    // parameters are broadcast to all by set_collective.
    const uint64_t agent_seed = comm_ == nullptr || comm_->rank() == 0
                                    ? cfg_.seed
                                    : SeedFor(cfg_.seed, static_cast<uint64_t>(comm_->rank()));
    std::unique_ptr<rl::Agent> agent = method != nullptr && method->offline
                                           ? method->agent(setup)
                                           : rl::MakeAgent(cfg_.algo, std::move(env), cfg_.agent, agent_seed);
    if (!resumed_ && !cfg_.init_policy.empty()) agent->InitPolicy(cfg_.init_policy);
    if (comm_ != nullptr) agent->set_collective(comm_);  // throws for an algorithm without a data-parallel update
    trainer_ = std::make_unique<rl::Trainer>(cfg_.trainer, std::move(agent), std::move(eval_env), cfg_.seed);
    if (learner_) trainer_->set_reward_learner(learner_.get());
    if (comm_ != nullptr) trainer_->set_collective(comm_);
  }

  rl::Collective* comm_ = nullptr;  // data-parallel workers (null: one process)
  std::unique_ptr<DirLock> lock_;  // first in, last out: held until everything else is gone
  bool created_ = false;           // this process created the run directory
  config::RlRunConfig cfg_;
  bool resumed_ = false;
  data::Dataset demos_;  // before the learner, which refers to it
  std::unique_ptr<rl::RewardLearner> learner_;
  std::unique_ptr<rl::Trainer> trainer_;
};

}  // namespace

config::RlRunConfig ReadRunConfig(const std::string& run_dir) {
  const std::string path = run_dir + "/config.yaml";
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--resume " + run_dir + ": no config.yaml in that run directory");
  std::stringstream text;
  text << in.rdbuf();
  return config::FromYaml(text.str(), path);
}

std::unique_ptr<Run> SetUpRun(const RunRequest& request) { return std::make_unique<RunImpl>(request); }

RunOutcome FinishRun(Run& run) {
  const config::RlRunConfig& cfg = run.config();
  rl::Trainer& trainer = run.trainer();
  const Method& method = FindMethod(cfg.il);
  const data::Dataset& demos = run.demos();
  const std::string out = cfg.trainer.out_dir;
  auto* vild = dynamic_cast<VildLearner*>(run.learner());
  // A method that ranks the demonstrators (VILD, BC-D): its learner or, offline, its agent.
  const DemonstratorRanking* ranking = vild != nullptr ? vild : dynamic_cast<DemonstratorRanking*>(&trainer.agent());
  RunOutcome o;
  nlohmann::json j;
  if (ranking != nullptr) {
    const QualityReport report = MakeQualityReport(ranking->Quality(), demos, trainer.steps());
    const std::string quality = QualityJson(report, demos);
    WriteTextAtomically(out + "/demonstrator_quality.json", quality);
    o.quality_table = FormatQualityTable(report, demos);
    j["demonstrator_quality"] = nlohmann::json::parse(quality);
  }
  if (vild != nullptr) j["discriminator_seconds"] = vild->discriminator_seconds();
  const auto& evals = trainer.eval_history();
  o.last_count = std::min<size_t>(100, evals.size());
  if (o.last_count > 0) {
    double sum = 0.0;
    for (size_t i = evals.size() - o.last_count; i < evals.size(); ++i) sum += evals[i].second;
    o.last100 = sum / static_cast<double>(o.last_count);
    o.final_eval = evals.back().second;
  }
  o.best_eval = trainer.best_eval_return();
  double best = -INFINITY, total = 0.0;
  for (const auto& d : demos.demonstrators) {
    if (!d.true_mean_return) continue;
    best = std::max(best, *d.true_mean_return);
    total += *d.true_mean_return;
    ++o.known_demonstrators;
  }
  if (o.known_demonstrators > 0) {
    o.best_demonstrator = best;
    o.mean_demonstrator = total / o.known_demonstrators;
  }
  j["method"] = cfg.il;
  j["env"] = cfg.env;
  j["rl"] = method.offline ? "offline" : cfg.algo;
  j["demos"] = cfg.demos;
  j["seed"] = cfg.seed;
  j["total_timesteps"] = trainer.steps();
  j["final_eval_return"] = o.final_eval;
  j["last100_eval_return"] = o.last100;
  j["best_eval_return"] = o.best_eval;
  if (o.known_demonstrators > 0) j["best_demonstrator_return"] = o.best_demonstrator;
  o.report_json = j.dump(2) + "\n";
  WriteTextAtomically(out + "/report.json", o.report_json);
  return o;
}

}  // namespace vild::il
