#include "vild/il/run.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "vild/core/files.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"

namespace vild::il {

namespace {

namespace fs = std::filesystem;

const std::string& ActivationOf(const config::RlRunConfig& c) {
  if (c.algo == "trpo") return c.agent.trpo.activation;
  if (c.algo == "ppo") return c.agent.ppo.activation;
  return c.agent.sac.activation;
}

config::RlRunConfig ReadRunConfig(const std::string& run_dir) {
  const std::string path = run_dir + "/config.yaml";
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("--resume " + run_dir + ": no config.yaml in that run directory");
  std::stringstream text;
  text << in.rdbuf();
  return config::FromYaml(text.str(), path);
}

class VildRun final : public Run {
 public:
  explicit VildRun(const RunRequest& req) {
    std::string out = req.out;
    resumed_ = !req.resume.empty();
    if (resumed_) {
      out = req.resume;
      cfg_ = ReadRunConfig(out);
    } else {
      const std::string yaml = req.config.empty() ? req.config_dir + "/vild.yaml" : req.config;
      cfg_ = config::LoadVildConfig(yaml, req.config_dir, req.env, req.rl);
      cfg_.seed = req.seed;
      cfg_.demos = req.demos;
      if (!req.init_policy.empty()) cfg_.init_policy = req.init_policy;
    }
    for (const std::string& o : req.overrides) config::ApplyOverride(cfg_, o);
    if (cfg_.vild.activation == "auto") cfg_.vild.activation = ActivationOf(cfg_);
    cfg_.trainer.out_dir = out;
    demos_ = data::LoadDataset(cfg_.demos);
    if (cfg_.vild.demo_pairing == "next-state") demos_ = data::PairWithNextState(demos_, cfg_.demos);
    if (cfg_.vild.split_by_episode) demos_ = data::SplitByEpisode(demos_);
    EnvOptions options;
    options.inertia = ParseInertiaMode(cfg_.inertia);
    auto env = MakeEnv(cfg_.env, options);
    demos_.ValidateFor(cfg_.env, env->obs_dim(), env->act_dim(), cfg_.demos);
    if (!out.empty()) {
      fs::create_directories(out);
      WriteTextAtomically(out + "/config.yaml", config::ToYaml(cfg_));
    }
    auto agent = rl::MakeAgent(cfg_.algo, std::move(env), cfg_.agent, cfg_.seed);
    if (!resumed_ && !cfg_.init_policy.empty()) agent->InitPolicy(cfg_.init_policy);
    vild_ = std::make_unique<Vild>(demos_, cfg_.vild, cfg_.algo, cfg_.trainer.total_steps, cfg_.seed);
    hooks_ = std::make_unique<VildHooks>(*vild_, *agent, demos_, out);
    trainer_ = std::make_unique<rl::Trainer>(cfg_.trainer, std::move(agent), MakeEnv(cfg_.env, options), cfg_.seed);
    trainer_->set_hooks(hooks_.get());
  }
  const config::RlRunConfig& config() const override { return cfg_; }
  rl::Trainer& trainer() override { return *trainer_; }
  bool resumed() const override { return resumed_; }
  double Pretrain() override { return resumed_ ? NAN : vild_->PretrainPosterior(); }
  Vild& vild() override { return *vild_; }
  VildHooks& hooks() override { return *hooks_; }
  const data::Dataset& demos() const override { return demos_; }

 private:
  config::RlRunConfig cfg_;
  bool resumed_ = false;
  data::Dataset demos_;
  std::unique_ptr<Vild> vild_;
  std::unique_ptr<VildHooks> hooks_;
  std::unique_ptr<rl::Trainer> trainer_;
};

}  // namespace

std::unique_ptr<Run> SetUpRun(const RunRequest& request) { return std::make_unique<VildRun>(request); }

}  // namespace vild::il
