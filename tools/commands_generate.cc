// `vild data generate`: the paper's diverse-quality demonstrations from an expert (vild_method.md §2.8).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cli_util.h"
#include "commands.h"
#include "vild/data/dataset.h"
#include "vild/data/generator.h"
#include "vild/env/registry.h"
#include "vild/rl/agent.h"

namespace vild::cli {

namespace {

namespace fs = std::filesystem;

struct GenerateArgs {
  std::string env;
  std::string expert;  // policy file | "heuristic" | "" (the shipped expert for the env)
  std::string noise;   // "" = gaussian (pd-gain on LunarLander)
  std::vector<double> levels;
  int64_t pairs = 0;   // 0 = 1000 (LunarLander 2000)
  uint64_t seed = 1;
  bool deterministic = false;
  std::string out;
};

// A saved RL policy (`vild rl` / experts/) as a demonstrator's expert: its own sampled actions by default.
class PolicyExpert final : public data::Expert {
 public:
  PolicyExpert(const std::string& path, const EnvSpec& spec, bool deterministic)
      : path_(path), runner_(rl::LoadPolicyFile(path, spec)), deterministic_(deterministic),
        gen_(at::detail::createCPUGenerator(0)) {}
  void Seed(uint64_t seed) override { gen_.set_current_seed(seed); }
  void Act(const double* obs, double* unit_action) override { runner_->Act(obs, deterministic_, gen_, unit_action); }
  std::string name() const override { return path_ + (deterministic_ ? " (greedy)" : " (sampled)"); }

 private:
  std::string path_;
  std::unique_ptr<rl::PolicyRunner> runner_;
  bool deterministic_;
  at::Generator gen_;
};

// experts/<algo>_<env>_seed*.pt shipped with the repository.
std::string ShippedExpert(const std::string& env) {
  const fs::path dir(VILD_EXPERTS_DIR);
  if (fs::is_directory(dir)) {
    for (const auto& entry : fs::directory_iterator(dir)) {
      const std::string name = entry.path().filename().string();
      if (name.find("_" + env + "_") != std::string::npos && entry.path().extension() == ".pt") {
        return entry.path().string();
      }
    }
  }
  throw std::invalid_argument("no shipped expert for " + env + " in " + dir.string() +
                              "; pass --expert FILE (a policy.pt of `vild rl`)");
}

void RunGenerate(const GenerateArgs& args) {
  if (args.env.empty()) throw std::invalid_argument("--env is required");
  if (args.out.empty()) throw std::invalid_argument("--out is required");
  torch::set_num_threads(1);
  auto env = MakeEnv(args.env);
  const bool lander = args.env.rfind("LunarLander", 0) == 0;
  data::GeneratorConfig g;
  g.noise = !args.noise.empty() ? args.noise : (lander ? "pd-gain" : "gaussian");
  if (!args.levels.empty()) g.levels = args.levels;
  g.min_pairs = args.pairs > 0 ? args.pairs : (lander ? 2000 : 1000);
  g.seed = args.seed;
  std::unique_ptr<data::Expert> expert;
  std::string expert_name = args.expert;
  if (args.expert == "heuristic" || (args.expert.empty() && lander)) {
    if (!lander) throw std::invalid_argument("--expert heuristic exists only for LunarLanderContinuous-v2");
    expert = std::make_unique<data::LunarLanderHeuristicExpert>();
    expert_name = "heuristic";
  } else {
    if (expert_name.empty()) expert_name = ShippedExpert(args.env);
    expert = std::make_unique<PolicyExpert>(expert_name, env->spec(), args.deterministic);
  }
  if (g.noise == "pd-gain" && expert_name != "heuristic") {
    throw std::invalid_argument("--noise pd-gain perturbs the LunarLander heuristic's gains; use --expert heuristic");
  }
  g.source = "vild data generate --env " + args.env + " --expert " + expert_name + " --noise " + g.noise +
             " --seed " + std::to_string(args.seed) + (args.deterministic ? " --deterministic" : "");
  std::vector<data::GeneratedDemonstrator> table;
  const data::Dataset d = data::GenerateDemonstrations(g, *expert, *env, &table);
  data::SaveDataset(d, args.out);
  std::printf("%s: %s noise, expert %s, seed %llu\n", args.env.c_str(), g.noise.c_str(), expert->name().c_str(),
              static_cast<unsigned long long>(args.seed));
  std::printf("%4s %8s %7s %9s %12s %9s\n", "k", "sigma_k", "pairs", "episodes", "mean return", "std");
  for (size_t k = 0; k < table.size(); ++k) {
    const auto& t = table[k];
    std::printf("%4zu %8.2f %7lld %9lld %12.1f %9.1f\n", k, t.level, static_cast<long long>(t.pairs),
                static_cast<long long>(t.episodes), t.mean_return, t.std_return);
  }
  std::printf("wrote %s (%lld pairs, K = %lld)\n", args.out.c_str(), static_cast<long long>(d.size()),
              static_cast<long long>(d.num_demonstrators()));
}

}  // namespace

void AddDataGenerateCommand(CLI::App& app) {
  CLI::App* data = DataCommand(app);
  auto* gen = data->add_subcommand("generate", "Roll out an expert as K demonstrators of increasing noise");
  auto a = std::make_shared<GenerateArgs>();
  gen->add_option("--env", a->env, "Env id")->required();
  gen->add_option("--expert", a->expert, "Policy file, 'heuristic' (LunarLander), or omitted: the shipped expert");
  gen->add_option("--noise", a->noise, "gaussian | tsd | pd-gain (default: gaussian; LunarLander pd-gain)");
  gen->add_option("--levels", a->levels, "Noise levels sigma_k (default: the paper's 10)")->delimiter(',');
  gen->add_option("--pairs", a->pairs, "Pairs per demonstrator, episodes run to their end (default 1000; LunarLander 2000)")
      ->check(CountCheck());
  gen->add_option("--seed", a->seed, "Seed; every level starts from the same streams")
      ->capture_default_str()
      ->check(SeedCheck());
  gen->add_flag("--deterministic", a->deterministic, "Expert's greedy action instead of its samples");
  gen->add_option("--out", a->out, "Output dataset file")->required();
  gen->callback([a] { RunGenerate(*a); });
}

}  // namespace vild::cli
