// `vild data info` (what a demonstration file holds, per demonstrator) and `vild data import` (other
// projects' layouts to the native file). docs/datasets.md describes the formats.
#include <glob.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "vild/core/text.h"
#include "vild/data/dataset.h"
#include "vild/data/importers.h"
#include "vild/env/registry.h"

namespace vild::cli {

namespace {

using data::Dataset;
using data::DemonstratorStats;

std::string Fixed(double v, int digits = 1) {
  if (std::isnan(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

std::string Noise(const data::DemonstratorInfo& d) {
  if (d.noise_type.empty()) return "-";
  if (!d.noise_level) return d.noise_type;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s %.2f", d.noise_type.c_str(), *d.noise_level);
  return buf;
}

std::string Return(const DemonstratorStats& s) {
  if (std::isnan(s.mean_return)) return "-";
  return Fixed(s.mean_return) + " ± " + Fixed(s.std_return) + " (" + Fixed(s.min_return) + ", " +
         Fixed(s.max_return) + ")";
}

std::string ActionRange(const DemonstratorStats& s) {
  if (s.action_min.empty()) return "-";
  const double lo = *std::min_element(s.action_min.begin(), s.action_min.end());
  const double hi = *std::max_element(s.action_max.begin(), s.action_max.end());
  return "[" + Fixed(lo, 2) + ", " + Fixed(hi, 2) + "]";
}

int64_t Episodes(const Dataset& d) { return d.size() == 0 ? 0 : d.episode.back() + 1; }

void PrintInfo(const std::string& file, const Dataset& d) {
  std::printf("%s\n", file.c_str());
  std::printf("  env           %s (obs %lld, act %lld)\n", PrintableName(d.meta.env_id).c_str(), static_cast<long long>(d.meta.obs_dim),
              static_cast<long long>(d.meta.act_dim));
  std::printf("  source        %s\n", d.meta.source.empty() ? "-" : PrintableName(d.meta.source).c_str());
  if (!d.meta.generator_version.empty() || d.meta.seed) {
    const std::string generator = d.meta.generator_version.empty() ? "-" : PrintableName(d.meta.generator_version);
    std::printf("  generator     %s, seed %s\n", generator.c_str(),
                d.meta.seed ? std::to_string(*d.meta.seed).c_str() : "-");
  }
  std::printf("  transitions   %lld in %lld episodes; next_observations %s, rewards %s\n",
              static_cast<long long>(d.size()), static_cast<long long>(Episodes(d)),
              d.has_next_observations() ? "yes" : "no", d.has_rewards() ? "yes" : "no");
  std::printf("  demonstrators %lld\n\n", static_cast<long long>(d.num_demonstrators()));

  const std::vector<DemonstratorStats> stats = d.ComputeStats();
  size_t name_width = 4, noise_width = 5, return_width = 28;
  for (size_t k = 0; k < stats.size(); ++k) {
    name_width = std::max(name_width, PrintableName(d.demonstrators[k].name).size());
    noise_width = std::max(noise_width, Noise(d.demonstrators[k]).size());
    return_width = std::max(return_width, Return(stats[k]).size());
  }
  const auto nw = static_cast<int>(name_width), zw = static_cast<int>(noise_width);
  const auto rw = static_cast<int>(return_width) + 1;  // "±" is two bytes in UTF-8
  std::printf("  %3s  %-*s  %-*s  %8s  %8s  %-*s  %s\n", "k", nw, "name", zw, "noise", "pairs", "episodes", rw,
              "return mean ± std (min, max)", "action range");
  for (size_t k = 0; k < stats.size(); ++k) {
    const std::string ret = Return(stats[k]);
    const int pad = ret == "-" ? rw - 1 : rw;
    std::printf("  %3zu  %-*s  %-*s  %8lld  %8lld  %-*s  %s\n", k, nw, PrintableName(d.demonstrators[k].name).c_str(), zw,
                Noise(d.demonstrators[k]).c_str(), static_cast<long long>(stats[k].pairs),
                static_cast<long long>(stats[k].episodes), pad, ret.c_str(), ActionRange(stats[k]).c_str());
  }
}

nlohmann::json NumberOrNull(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

template <typename T>
nlohmann::json OptionalJson(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

nlohmann::json InfoJson(const std::string& file, const Dataset& d) {
  nlohmann::json j;
  j["file"] = file;
  j["env_id"] = d.meta.env_id;
  j["obs_dim"] = d.meta.obs_dim;
  j["act_dim"] = d.meta.act_dim;
  j["source"] = d.meta.source;
  j["generator_version"] = d.meta.generator_version;
  j["seed"] = OptionalJson(d.meta.seed);
  j["transitions"] = d.size();
  j["episodes"] = Episodes(d);
  j["num_demonstrators"] = d.num_demonstrators();
  j["has_next_observations"] = d.has_next_observations();
  j["has_rewards"] = d.has_rewards();
  nlohmann::json list = nlohmann::json::array();
  const std::vector<DemonstratorStats> stats = d.ComputeStats();
  for (size_t k = 0; k < stats.size(); ++k) {
    const data::DemonstratorInfo& info = d.demonstrators[k];
    const DemonstratorStats& s = stats[k];
    nlohmann::json e;
    e["k"] = k;
    e["name"] = info.name;
    e["noise_type"] = info.noise_type;
    e["noise_level"] = OptionalJson(info.noise_level);
    e["true_mean_return"] = OptionalJson(info.true_mean_return);
    e["pairs"] = s.pairs;
    e["episodes"] = s.episodes;
    e["return"] = std::isnan(s.mean_return)
                      ? nlohmann::json(nullptr)
                      : nlohmann::json{{"mean", s.mean_return}, {"std", s.std_return}, {"min", s.min_return},
                                       {"max", s.max_return}};
    nlohmann::json lo = nlohmann::json::array(), hi = nlohmann::json::array();
    for (double v : s.action_min) lo.push_back(NumberOrNull(v));
    for (double v : s.action_max) hi.push_back(NumberOrNull(v));
    e["action_min"] = lo;
    e["action_max"] = hi;
    list.push_back(std::move(e));
  }
  j["demonstrators"] = std::move(list);
  return j;
}

struct InfoArgs {
  std::string file;
  bool json = false;
};

void RunInfo(const InfoArgs& args) {
  const Dataset d = data::LoadDataset(args.file);
  if (args.json) {
    std::cout << InfoJson(args.file, d).dump(2) << "\n";
  } else {
    PrintInfo(args.file, d);
  }
}

struct ImportArgs {
  std::string format;
  std::string env;
  std::vector<std::string> inputs;
  std::string out;
  bool realign = false;
  bool keep_order = false;
  std::string id_key;
  bool strict = false;
  std::string group_by_list, obs_keys_list;  // "a,b,c"
  std::vector<std::string> group_by, obs_keys;
  bool single_demonstrator = false;
  int64_t obs_dim = 0, act_dim = 0, max_episode_steps = -1;
};

// Inputs with wildcards are expanded here (quoted patterns reach us unexpanded).
std::vector<std::string> ExpandInputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> out;
  for (const std::string& in : inputs) {
    if (in.find_first_of("*?[") == std::string::npos) {
      out.push_back(in);
      continue;
    }
    glob_t g{};
    const int rc = glob(in.c_str(), 0, nullptr, &g);
    if (rc == GLOB_NOMATCH) {
      globfree(&g);
      throw std::invalid_argument("no files match '" + in + "'");
    }
    if (rc != 0) {
      globfree(&g);
      throw std::invalid_argument("cannot expand '" + in + "'");
    }
    for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
    globfree(&g);
  }
  return out;
}

data::EnvTarget Target(const ImportArgs& a) {
  if (IsRegisteredEnv(a.env)) {
    data::EnvTarget t = data::EnvTargetFor(a.env);
    if (a.obs_dim > 0 && a.obs_dim != t.obs_dim) {
      throw std::invalid_argument("--obs-dim " + std::to_string(a.obs_dim) + " contradicts " + a.env + " (obs_dim " +
                                  std::to_string(t.obs_dim) + ")");
    }
    if (a.act_dim > 0 && a.act_dim != t.act_dim) {
      throw std::invalid_argument("--act-dim " + std::to_string(a.act_dim) + " contradicts " + a.env + " (act_dim " +
                                  std::to_string(t.act_dim) + ")");
    }
    if (a.max_episode_steps >= 0) t.max_episode_steps = a.max_episode_steps;
    return t;
  }
  if (a.obs_dim <= 0 || a.act_dim <= 0) {
    throw std::invalid_argument("--env " + a.env +
                                " is not a registered env (see `vild envs`); for data of other envs give --obs-dim and "
                                "--act-dim");
  }
  return data::EnvTarget{a.env, a.obs_dim, a.act_dim, std::max<int64_t>(a.max_episode_steps, 0)};
}

void RequireFormat(const ImportArgs& a, bool given, const char* option, const char* format) {
  if (given && a.format != format) {
    throw std::invalid_argument(std::string(option) + " applies to --format " + format + " only");
  }
}

std::vector<std::string> SplitList(const std::string& list, const char* option) {
  std::vector<std::string> out;
  if (list.empty()) return out;
  size_t start = 0;
  while (true) {
    const size_t comma = list.find(',', start);
    out.push_back(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (out.back().empty()) throw std::invalid_argument(std::string(option) + " '" + list + "': an empty name");
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

void RunImport(ImportArgs a) {
  a.group_by = SplitList(a.group_by_list, "--group-by");
  a.obs_keys = SplitList(a.obs_keys_list, "--obs-keys");
  RequireFormat(a, a.realign, "--realign", "vild-h5");
  RequireFormat(a, a.keep_order, "--keep-order", "vild-h5");
  RequireFormat(a, !a.id_key.empty(), "--id-key", "d4rl");
  RequireFormat(a, a.strict, "--strict", "d4rl");
  RequireFormat(a, !a.group_by.empty(), "--group-by", "robomimic");
  RequireFormat(a, !a.obs_keys.empty(), "--obs-keys", "robomimic");
  RequireFormat(a, a.single_demonstrator, "--single-demonstrator", "minari");
  const data::EnvTarget env = Target(a);
  std::vector<std::string> inputs = a.format == "vild-h5" ? ExpandInputs(a.inputs) : a.inputs;
  if (a.format != "vild-h5" && inputs.size() != 1) {
    throw std::invalid_argument("--format " + a.format + " takes one input, got " + std::to_string(inputs.size()));
  }

  data::ImportResult r;
  if (a.format == "vild-h5") {
    if (!a.keep_order) inputs = data::SortVildFiles(inputs);
    r = data::ImportVildH5(inputs, env, data::VildH5Options{a.realign});
  } else if (a.format == "d4rl") {
    r = data::ImportD4rl(inputs[0], env, data::D4rlOptions{a.id_key, a.strict});
  } else if (a.format == "robomimic") {
    r = data::ImportRobomimic(inputs[0], env, data::RobomimicOptions{a.obs_keys, a.group_by});
  } else if (a.format == "minari") {
    r = data::ImportMinari(inputs[0], env, data::MinariOptions{a.single_demonstrator});
  } else {
    r = data::ImportCsv(inputs[0], env, data::CsvOptions{});
  }
  for (const std::string& w : r.warnings) std::cerr << "vild: warning: " << w << "\n";
  data::SaveDataset(r.dataset, a.out);
  std::printf("imported %lld transitions (%lld episodes, %lld demonstrators) from %s into %s",
              static_cast<long long>(r.dataset.size()), static_cast<long long>(Episodes(r.dataset)),
              static_cast<long long>(r.dataset.num_demonstrators()), a.format.c_str(), a.out.c_str());
  if (r.dropped_rows > 0 || r.dropped_episodes > 0) {
    std::printf("; dropped %lld rows, %lld whole episodes", static_cast<long long>(r.dropped_rows),
                static_cast<long long>(r.dropped_episodes));
  }
  std::printf("\n\n");
  PrintInfo(a.out, r.dataset);
}

}  // namespace

CLI::App* DataCommand(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands([](CLI::App* s) { return s->get_name() == "data"; })) return sub;
  CLI::App* data = app.add_subcommand("data", "Demonstration files: inspect them (info), convert other layouts (import)");
  data->require_subcommand(1);
  return data;
}

void AddDataCommands(CLI::App& app) {
  CLI::App* data = DataCommand(app);

  auto info_args = std::make_shared<InfoArgs>();
  auto* info = data->add_subcommand("info", "What a demonstration file holds: env, source and a table per demonstrator");
  info->add_option("FILE", info_args->file, "A native demonstration file (.h5)")->required();
  info->add_flag("--json", info_args->json, "Print the same as JSON");
  info->callback([info_args] { RunInfo(*info_args); });

  auto a = std::make_shared<ImportArgs>();
  auto* imp = data->add_subcommand("import", "Convert demonstrations from another layout into a native file");
  imp->add_option("--format", a->format, "Source layout")
      ->required()
      ->check(CLI::IsMember({"vild-h5", "d4rl", "robomimic", "minari", "csv"}));
  imp->add_option("--env", a->env, "Env id the data belong to (dims and time limit from the registry)")->required();
  imp->add_option("INPUT", a->inputs,
                  "Input file(s): vild-h5 takes one file per demonstrator or a quoted glob; the others one file "
                  "(minari: the dataset directory or main_data.hdf5)")
      ->required();
  imp->add_option("--out", a->out, "The native file to write (through <out>.tmp and a rename)")->required();
  imp->add_flag("--realign", a->realign,
                "vild-h5: pair each action with the state it was taken in (the Pendulum/LunarLander files store "
                "(s_{t+1}, a_t)); drops each episode's first action");
  imp->add_flag("--keep-order", a->keep_order,
                "vild-h5: k = the inputs' order as given (default: sorted by the noise level in the file names)");
  imp->add_option("--id-key", a->id_key, "d4rl: dataset with a demonstrator id per row (default: one per episode)");
  imp->add_flag("--strict", a->strict, "d4rl: a trailing episode without an end is an error (default: dropped)");
  // Comma-separated strings, split here: a vector option would also swallow the INPUTs that follow it.
  imp->add_option("--group-by", a->group_by_list, "robomimic: filter keys a,b,c (mask/<key>), one demonstrator each");
  imp->add_option("--obs-keys", a->obs_keys_list,
                  "robomimic: obs keys a,b to concatenate (default: every float key, by name)");
  imp->add_flag("--single-demonstrator", a->single_demonstrator,
                "minari: all episodes one demonstrator (default: one per episode)");
  imp->add_option("--obs-dim", a->obs_dim, "For an env not in the registry: its observation size");
  imp->add_option("--act-dim", a->act_dim, "For an env not in the registry: its action size");
  imp->add_option("--max-episode-steps", a->max_episode_steps,
                  "Time limit (episodes this long count as truncated; vild-h5); default: the registry's");
  imp->callback([a] { RunImport(*a); });
}

}  // namespace vild::cli
