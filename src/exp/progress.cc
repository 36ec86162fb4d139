// Reading run directories back (vild/exp/progress.h).
#include "vild/exp/progress.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "vild/core/csv.h"
#include "vild/core/yaml_file.h"

namespace vild::exp {

ProgressLog ReadProgressLog(const std::string& path) {
  std::ifstream in(path);
  const std::string dir = std::filesystem::path(path).parent_path().string();
  if (!in) throw std::invalid_argument(path + ": cannot open (is " + dir + " a `vild rl` / `vild train` run directory?)");
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file");
  const std::vector<std::string> header = SplitCsvLine(line);
  int steps_col = -1, eval_col = -1, wall_col = -1;
  std::vector<size_t> context_cols;  // in context order
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "time/total_timesteps") steps_col = static_cast<int>(i);
    if (header[i] == "eval/mean_reward") eval_col = static_cast<int>(i);
    if (header[i] == "time/time_elapsed") wall_col = static_cast<int>(i);
    if (header[i] == "eval/context_" + std::to_string(context_cols.size())) context_cols.push_back(i);
  }
  if (steps_col < 0 || eval_col < 0) {
    throw std::invalid_argument(path + ": header lacks time/total_timesteps or eval/mean_reward");
  }
  ProgressLog log;
  log.contexts.resize(context_cols.size());
  for (int64_t row = 2; std::getline(in, line); ++row) {
    const std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != header.size()) continue;
    try {
      log.steps = std::stoll(f[static_cast<size_t>(steps_col)]);
      const std::string wall = wall_col >= 0 ? f[static_cast<size_t>(wall_col)] : std::string();
      log.seconds = wall.empty() ? NAN : std::stod(wall);
      if (f[static_cast<size_t>(eval_col)].empty()) continue;
      log.evals.emplace_back(log.steps, std::stod(f[static_cast<size_t>(eval_col)]));
      log.eval_seconds.push_back(log.seconds);
      for (size_t c = 0; c < context_cols.size(); ++c) {
        if (!f[context_cols[c]].empty()) log.contexts[c].emplace_back(log.steps, std::stod(f[context_cols[c]]));
      }
    } catch (const std::exception&) {
      throw std::invalid_argument(path + ": line " + std::to_string(row) + ": not a number in time/total_timesteps, "
                                  "time/time_elapsed, eval/mean_reward or eval/context_*");
    }
  }
  return log;
}

double MeanOfLast(const Evaluations& evals, size_t last, size_t* count) {
  const size_t n = std::min(last, evals.size());
  double sum = 0.0;
  for (size_t i = evals.size() - n; i < evals.size(); ++i) sum += evals[i].second;
  if (count != nullptr) *count = n;
  return n ? sum / static_cast<double>(n) : NAN;
}

RunLabels ReadRunLabels(const std::string& config_yaml) {
  const YAML::Node c = LoadYamlMapping(config_yaml, "run config", "algo, env, seed, ...");
  const auto get = [&](const char* key) { return c[key] && c[key].IsScalar() ? c[key].as<std::string>() : std::string(); };
  RunLabels r;
  r.env = get("env");
  r.algo = get("algo");
  r.il = get("il");
  r.demos = get("demos");
  r.importance_sampling = get("vild.importance_sampling");
  const auto integer = [&](const char* key) -> unsigned long long {  // absent: 0
    const std::string v = get(key);
    if (v.empty()) return 0;
    try {
      size_t used = 0;
      const unsigned long long x = std::stoull(v, &used);
      if (used == v.size() && v[0] != '-') return x;
    } catch (const std::exception&) {
    }
    throw std::invalid_argument(config_yaml + ": " + key + " '" + v + "' is not an integer >= 0");
  };
  r.seed = static_cast<uint64_t>(integer("seed"));
  r.steps = static_cast<int64_t>(integer("steps"));
  return r;
}

}  // namespace vild::exp
