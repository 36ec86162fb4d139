// `vild score RUN...`: the paper's score over seeds. Per run the mean of its last 100 evaluations
// (progress.csv `eval/mean_reward`), then the mean and standard error over the runs (vild_method.md §1.11),
// with the demonstrator ranking's Spearman correlations when the run wrote demonstrator_quality.json.
// A RUN may also be a training log of the reference code (voot-t/vild_code `results_IL/.../*.txt`), so the
// paper's own runs are scored by the same rule; `--at` adds the learning curve at chosen steps.
// Works on finished runs and on runs still in progress.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "commands.h"
#include "vild/core/stats.h"
#include "vild/exp/progress.h"

namespace vild::cli {

namespace {

struct ScoreArgs {
  std::vector<std::string> runs;
  int last = 100;
  std::vector<double> at;  // steps at which to report the mean evaluation (learning curve)
  double window = 50000;   // ... over the evaluations within this many steps of each
  bool json = false;
};

struct RunScore {
  std::string dir;
  int64_t steps = 0;          // total steps of the last logged row
  size_t evals = 0;           // evaluations logged
  size_t last_count = 0;      // evaluations in the last-N mean
  double last_mean = NAN;     // mean of the last N evaluations
  double final_eval = NAN;
  double best_eval = NAN;
  std::optional<double> spearman_noise, spearman_return;
  // InfoGAIL (per-context evaluations, eval/context_<c>): the context with the best last-N mean, chosen per run.
  std::optional<double> best_context_mean;
  int best_context = -1;
  std::vector<double> at_means;  // mean evaluation near each --at point (NaN: none there)
};

// Mean evaluation within `window` steps of `at`; NaN when there is none.
double MeanNear(const std::vector<std::pair<int64_t, double>>& evals, double at, double window) {
  double sum = 0.0;
  int n = 0;
  for (const auto& [steps, ret] : evals) {
    if (std::abs(static_cast<double>(steps) - at) <= window) {
      sum += ret;
      ++n;
    }
  }
  return n ? sum / n : NAN;
}

void Summarise(const std::vector<std::pair<int64_t, double>>& evals, const ScoreArgs& args, RunScore* r) {
  r->evals = evals.size();
  r->last_mean = MeanOfLast(evals, static_cast<size_t>(args.last), &r->last_count);
  if (!evals.empty()) {
    r->final_eval = evals.back().second;
    r->best_eval = evals.front().second;
    for (const auto& e : evals) r->best_eval = std::max(r->best_eval, e.second);
  }
  for (double at : args.at) r->at_means.push_back(MeanNear(evals, at, args.window));
}

// The number after `key` in `line` (e.g. "Avg:"), or nullopt.
std::optional<double> NumberAfter(const std::string& line, const std::string& key) {
  const size_t at = line.find(key);
  if (at == std::string::npos) return std::nullopt;
  try {
    return std::stod(line.substr(at + key.size()));
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// A reference-code log: "Step N (..)s | [D] ... | [R_te] min: .. max: .. Avg: X (se) | w_noise: [c_0 ... c_K-1]",
// one line per evaluation of 10 greedy episodes. Its k is the noise-level order of the paper's files, so the
// last line's w_noise against k gives the ranking's Spearman correlation.
RunScore ScoreReferenceLog(const std::string& path, const ScoreArgs& args) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open");
  RunScore r;
  r.dir = path;
  std::vector<std::pair<int64_t, double>> evals;
  std::vector<double> c;
  std::string line;
  for (int64_t row = 1; std::getline(in, line); ++row) {
    if (line.rfind("Step", 0) != 0) continue;
    const std::optional<double> step = NumberAfter(line, "Step"), avg = NumberAfter(line, "Avg:");
    if (!step || !avg) throw std::invalid_argument(path + ": line " + std::to_string(row) + ": no step or `Avg:` value");
    r.steps = static_cast<int64_t>(*step);
    evals.emplace_back(r.steps, *avg);
    const size_t w = line.find("w_noise: [");
    if (w != std::string::npos) {
      c.clear();
      std::stringstream ss(line.substr(w + 10, line.find(']', w) - w - 10));
      for (double x; ss >> x;) c.push_back(x);
    }
  }
  if (evals.empty()) throw std::invalid_argument(path + ": no `Step ... Avg:` lines (not a reference-code log?)");
  Summarise(evals, args, &r);
  if (c.size() >= 2) {
    std::vector<double> k(c.size());
    for (size_t i = 0; i < k.size(); ++i) k[i] = static_cast<double>(i);
    r.spearman_noise = SpearmanCorrelation(c, k);
  }
  return r;
}

RunScore ScoreRun(const std::string& dir, const ScoreArgs& args) {
  const exp::ProgressLog log = exp::ReadProgressLog(dir + "/progress.csv");
  RunScore r;
  r.dir = dir;
  r.steps = log.steps;
  Summarise(log.evals, args, &r);
  for (size_t c = 0; c < log.contexts.size(); ++c) {
    const double m = MeanOfLast(log.contexts[c], static_cast<size_t>(args.last), nullptr);
    if (!std::isnan(m) && (!r.best_context_mean || m > *r.best_context_mean)) {
      r.best_context_mean = m;
      r.best_context = static_cast<int>(c);
    }
  }
  std::ifstream quality(dir + "/demonstrator_quality.json");
  if (quality) {
    const nlohmann::json j = nlohmann::json::parse(quality, nullptr, /*allow_exceptions=*/false);
    if (j.is_object()) {
      if (j.contains("spearman_noise") && j["spearman_noise"].is_number()) r.spearman_noise = j["spearman_noise"];
      if (j.contains("spearman_return") && j["spearman_return"].is_number()) r.spearman_return = j["spearman_return"];
    }
  }
  return r;
}

std::string Fmt(double x, const char* spec = "%.1f") {
  if (std::isnan(x)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof(buf), spec, x);
  return buf;
}

std::string Fmt(const std::optional<double>& x) { return x ? Fmt(*x, "%.2f") : "-"; }

// NaN (no evaluations) and absent values become JSON null.
nlohmann::json Nullable(double x) { return std::isnan(x) ? nlohmann::json(nullptr) : nlohmann::json(x); }
nlohmann::json Nullable(const std::optional<double>& x) { return x ? nlohmann::json(*x) : nlohmann::json(nullptr); }

// Mean and standard error (vild/core/stats.h) of the defined values: a run without evaluations is left out.
MeanSe MeanAndSe(const std::vector<double>& values) {
  std::vector<double> defined;
  for (double v : values) {
    if (!std::isnan(v)) defined.push_back(v);
  }
  return MeanAndStandardError(defined);
}

void RunScoreCommand(const ScoreArgs& args) {
  if (args.last < 1) throw std::invalid_argument("--last must be >= 1, got " + std::to_string(args.last));
  if (args.window < 0) throw std::invalid_argument("--window must be >= 0, got " + Fmt(args.window, "%g"));
  std::vector<RunScore> scores;
  for (const std::string& run : args.runs) {
    const bool log_file = std::filesystem::is_regular_file(run);
    scores.push_back(log_file ? ScoreReferenceLog(run, args) : ScoreRun(run, args));
  }
  std::vector<double> lasts, bests;
  for (const RunScore& s : scores) {
    lasts.push_back(s.last_mean);
    bests.push_back(s.best_context_mean.value_or(NAN));
  }
  const MeanSe overall = MeanAndSe(lasts), best_context = MeanAndSe(bests);
  const double mean = overall.mean, se = overall.se;
  const size_t n = static_cast<size_t>(overall.n);
  if (args.json) {
    nlohmann::json j;
    j["last"] = args.last;
    j["runs"] = nlohmann::json::array();
    for (const RunScore& s : scores) {
      nlohmann::json r;
      r["dir"] = s.dir;
      r["steps"] = s.steps;
      r["evaluations"] = s.evals;
      r["last_mean"] = Nullable(s.last_mean);
      r["final"] = Nullable(s.final_eval);
      r["best"] = Nullable(s.best_eval);
      r["spearman_noise"] = Nullable(s.spearman_noise);
      r["spearman_return"] = Nullable(s.spearman_return);
      if (s.best_context_mean) {
        r["best_context"] = s.best_context;
        r["best_context_last_mean"] = *s.best_context_mean;
      }
      if (!args.at.empty()) {
        r["at"] = nlohmann::json::array();
        for (size_t i = 0; i < args.at.size(); ++i) {
          r["at"].push_back({{"steps", args.at[i]}, {"mean", Nullable(s.at_means[i])}});
        }
      }
      j["runs"].push_back(r);
    }
    j["score_mean"] = Nullable(mean);
    j["score_standard_error"] = Nullable(se);
    if (best_context.n > 0) {
      j["best_context_score_mean"] = Nullable(best_context.mean);
      j["best_context_score_standard_error"] = Nullable(best_context.se);
    }
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%-40s %9s %6s %11s %9s %9s %10s %10s", "run", "steps", "evals", "last-N mean", "final", "best",
              "rho(noise)", "rho(return)");
  for (double a : args.at) std::printf(" %9s", ("@" + Fmt(a, "%g")).c_str());
  std::printf("\n");
  for (const RunScore& s : scores) {
    std::printf("%-40s %9lld %6zu %11s %9s %9s %10s %10s", s.dir.c_str(), static_cast<long long>(s.steps), s.evals,
                Fmt(s.last_mean).c_str(), Fmt(s.final_eval).c_str(), Fmt(s.best_eval).c_str(),
                Fmt(s.spearman_noise).c_str(), Fmt(s.spearman_return).c_str());
    for (double m : s.at_means) std::printf(" %9s", Fmt(m, "%.0f").c_str());
    std::printf("\n");
  }
  if (!args.at.empty()) {
    std::printf("@N: mean of the evaluations within %s steps of N\n", Fmt(args.window, "%g").c_str());
  }
  std::printf("score (mean of each run's last %d evaluations; mean ± standard error over %zu runs): %s ± %s\n",
              args.last, n, Fmt(mean).c_str(), Fmt(se).c_str());
  if (best_context.n > 0) {  // InfoGAIL: the line above is the mean over contexts
    std::printf("best context (per run the context with the best last-%d mean; over %d runs): %s ± %s\n", args.last,
                best_context.n, Fmt(best_context.mean).c_str(), Fmt(best_context.se).c_str());
  }
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "The paper's score over runs: mean of each run's last 100 evaluations, "
                                          "then mean ± standard error over the runs");
  auto args = std::make_shared<ScoreArgs>();
  cmd->add_option("runs", args->runs,
                  "Run directories (of `vild rl` or `vild train`), or training logs of the reference code (.txt)")
      ->required();
  cmd->add_option("--last", args->last, "Evaluations per run in its score")->capture_default_str();
  cmd->add_option("--at", args->at, "Steps at which to show the mean evaluation (the learning curve), e.g. 1e6 2e6");
  cmd->add_option("--window", args->window, "... over the evaluations within this many steps")->capture_default_str();
  cmd->add_flag("--json", args->json, "JSON instead of a table");
  cmd->callback([args] { RunScoreCommand(*args); });
}

}  // namespace vild::cli
