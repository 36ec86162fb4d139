#pragma once
// A run directory as the trainer leaves it, read back: progress.csv's evaluations and config.yaml's labels.
// One reader for `vild score`, `vild sweep`'s status and `vild table`.

#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace vild::exp {

using Evaluations = std::vector<std::pair<int64_t, double>>;  // (env steps, mean return) per evaluation

struct ProgressLog {
  int64_t steps = 0;                  // time/total_timesteps of the last row
  double seconds = NAN;               // time/time_elapsed of the last row (NaN: not logged)
  Evaluations evals;                  // eval/mean_reward of each evaluation row
  std::vector<double> eval_seconds;   // time/time_elapsed of each evaluation row (NaN: not logged)
  std::vector<Evaluations> contexts;  // InfoGAIL: eval/context_0, eval/context_1, ... on the evaluation rows
};

// progress.csv at `path`. Throws std::invalid_argument naming the file (and line): missing, empty, a header
// without time/total_timesteps and eval/mean_reward, a cell that is not a number. A line with another cell count
// than the header (cut short by a kill, or being written) is skipped.
ProgressLog ReadProgressLog(const std::string& path);

// Mean of the last (up to) `last` evaluation returns (100: the paper's score); `count` gets how many; NaN if none.
double MeanOfLast(const Evaluations& evals, size_t last, size_t* count = nullptr);

// config.yaml's labels of a run (the keys config::ToYaml writes). Throws std::invalid_argument naming the file.
struct RunLabels {
  std::string env, algo, il, demos, importance_sampling;
  uint64_t seed = 0;
  int64_t steps = 0;  // planned
};
RunLabels ReadRunLabels(const std::string& config_yaml);

}  // namespace vild::exp
