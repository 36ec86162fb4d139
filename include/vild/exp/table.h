#pragma once
// Table 3 from run directories: per task, noise type and method the paper's score (each run's mean of its last
// 100 evaluations, then mean and standard error over seeds), bold for the best and every method a two-sample
// t-test at 1 % cannot tell from it (the paper's rule, vild_method.md §1.11), the paper's numbers beside ours,
// and each cell's count of runs finished, running, failed and missing. Markdown and CSV.

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "vild/core/stats.h"
#include "vild/exp/sweep.h"

namespace vild::exp {

// One run directory, read from its config.yaml and progress.csv (and the sweep's job list when in a sweep).
struct RunRecord {
  std::string dir;
  std::string env, noise, method;  // noise from the sweep, else from the dataset's file name ("" when unknown)
  uint64_t seed = 0;
  JobState state = JobState::kPending;  // kDone: report.json written
  int64_t steps = 0;                    // logged so far
  double seconds = NAN;                 // time/time_elapsed of the last logged row (NaN: none)
  int64_t planned_steps = 0;            // config.yaml's
  size_t evals = 0;
  double score = 0.0;                      // mean of the last `last` evaluations (NaN: none)
  std::optional<double> best_context;      // InfoGAIL: the best context's last-`last` mean
  std::string demos;                       // the dataset file (for the best demonstrator's return)
};

// The runs under `paths`: a sweep directory (its sweep.json lists the jobs, missing ones included as kPending),
// a run directory (config.yaml), or any directory holding either (searched recursively). `last`: evaluations
// per score (100, the paper's).
std::vector<RunRecord> CollectRuns(const std::vector<std::string>& paths, int last = 100);

// The paper's names: "VILD (IS)", "MaxEnt-IRL", ... (a method it does not know: its own id); "Gaussian noise", ...
std::string MethodDisplayName(const std::string& method);
std::string NoiseTitle(const std::string& noise);

// The paper's budget for a task and method (vild_method.md §1.11): 1M steps for Humanoid's SAC and for the
// offline methods' gradient steps, 5M otherwise. A run planned for fewer is labelled scaled.
int64_t PaperBudget(const std::string& env, const std::string& method);

struct PaperScore {
  double mean = 0.0;
  double se = 0.0;
};
using CellKey = std::tuple<std::string, std::string, std::string>;  // env, noise, method
// configs/sweeps/table3_paper.csv: env,noise,method,mean,se ('#' comments).
std::map<CellKey, PaperScore> LoadPaperScores(const std::string& path);

enum class TTest { kStudent, kWelch };

struct TableOptions {
  bool partial = false;      // also score runs still running or interrupted (labelled)
  TTest test = TTest::kStudent;
  double alpha = 0.01;       // bold: p > alpha against the best
  std::map<CellKey, PaperScore> paper;
  // The normalised score per method: (score - random) / (best demonstrator - random), pooled over tasks, as
  // rliable's interquartile mean with a stratified-bootstrap 95 % interval (tasks the strata).
  bool normalise = false;
  int random_episodes = 10;   // uniform random actions, seeds 0.. (the "random policy" of the normalisation)
  int bootstrap_reps = 2000;
};

struct Cell {
  std::string env, noise, method;
  std::vector<double> scores;  // per seed, of the runs scored
  MeanSe ours;
  int done = 0, running = 0, failed = 0, missing = 0;
  bool bold = false;
  double p_vs_best = 0.0;  // NaN for the best itself or too few seeds
  int64_t planned_steps = 0;  // the largest planned budget of its runs
  bool scaled = false;        // planned below the paper's budget
  std::optional<PaperScore> paper;
};

// A task's normalisation: the random policy's mean return and the best demonstrator's (dataset metadata).
struct TaskReference {
  double random_return = 0.0;
  double best_demonstrator = 0.0;  // NaN when the dataset stores no returns
};

struct MethodAggregate {
  std::string method;
  double iqm = 0.0;
  Interval ci;
  int runs = 0, tasks = 0;
};

struct Table {
  std::vector<std::pair<std::string, std::string>> tasks;  // (env, noise) in first-seen order
  std::vector<std::string> methods;                        // first-seen order; InfoGAIL adds "infogail-best"
  std::map<CellKey, Cell> cells;
  TTest test = TTest::kStudent;
  double alpha = 0.01;
  std::map<std::pair<std::string, std::string>, TaskReference> references;  // (env, noise), when normalised
  std::vector<MethodAggregate> normalised;                                   // per method, when normalised
};

// The mean return of `episodes` episodes of uniform random actions in the action bounds (env seeds 0, 1, ...).
double RandomPolicyReturn(const std::string& env, int episodes);

Table BuildTable(const std::vector<RunRecord>& runs, const TableOptions& options);
// One Markdown table per noise type: methods as rows, per task our "mean (SE)" and the paper's.
std::string TableMarkdown(const Table& table);
// One row per task (env and noise), a column pair (ours, paper) per method of `methods` (empty: all); with one
// method the columns are "ours | paper". Numbers only: "4080 ± 63 (9)".
std::string TableByTaskMarkdown(const Table& table, const std::vector<std::string>& methods);
// One row per cell: env,noise,method,runs,running,failed,missing,mean,se,bold,p_vs_best,steps,scaled,paper_mean,paper_se
std::string TableCsv(const Table& table);

// Tables 1 and 2 of the paper from dataset metadata: one Markdown table per noise type, a row per demonstrator k
// (with its noise level), a column per dataset with the stored mean return and, from `paper_csv`
// (env,noise,k,return; "" for none), the paper's beside it. Throws DatasetError / std::invalid_argument naming
// the file.
std::string DemonstratorTableMarkdown(const std::vector<std::string>& datasets, const std::string& paper_csv);

}  // namespace vild::exp
