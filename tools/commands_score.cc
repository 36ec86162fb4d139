// `vild score RUN_DIR...`: the paper's score over seeds. Per run the mean of its last 100 evaluations
// (progress.csv `eval/mean_reward`), then the mean and standard error over the runs (vild_method.md §1.11),
// with the demonstrator ranking's Spearman correlations when the run wrote demonstrator_quality.json.
// Works on finished runs and on runs still in progress.
#include <cmath>
#include <cstdio>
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

namespace vild::cli {

namespace {

struct ScoreArgs {
  std::vector<std::string> runs;
  int last = 100;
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
};

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

RunScore ScoreRun(const std::string& dir, int last) {
  const std::string path = dir + "/progress.csv";
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open (is " + dir + " a `vild rl` / `vild train` run directory?)");
  std::string line;
  if (!std::getline(in, line)) throw std::invalid_argument(path + ": empty file");
  const std::vector<std::string> header = SplitCsvLine(line);
  int steps_col = -1, eval_col = -1;
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == "time/total_timesteps") steps_col = static_cast<int>(i);
    if (header[i] == "eval/mean_reward") eval_col = static_cast<int>(i);
  }
  if (steps_col < 0 || eval_col < 0) {
    throw std::invalid_argument(path + ": header lacks time/total_timesteps or eval/mean_reward");
  }
  std::vector<std::pair<int64_t, double>> evals;
  RunScore r;
  r.dir = dir;
  int64_t row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    try {
      if (static_cast<int>(f.size()) > steps_col) r.steps = std::stoll(f[static_cast<size_t>(steps_col)]);
      if (static_cast<int>(f.size()) > eval_col && !f[static_cast<size_t>(eval_col)].empty()) {
        evals.emplace_back(r.steps, std::stod(f[static_cast<size_t>(eval_col)]));
      }
    } catch (const std::exception&) {
      throw std::invalid_argument(path + ": line " + std::to_string(row) + ": not a number in time/total_timesteps "
                                  "or eval/mean_reward");
    }
  }
  r.evals = evals.size();
  r.last_mean = MeanOfLast(evals, static_cast<size_t>(last), &r.last_count);
  if (!evals.empty()) {
    r.final_eval = evals.back().second;
    r.best_eval = evals.front().second;
    for (const auto& e : evals) r.best_eval = std::max(r.best_eval, e.second);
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

void RunScoreCommand(const ScoreArgs& args) {
  if (args.last < 1) throw std::invalid_argument("--last must be >= 1, got " + std::to_string(args.last));
  std::vector<RunScore> scores;
  for (const std::string& dir : args.runs) scores.push_back(ScoreRun(dir, args.last));
  double sum = 0.0, sq = 0.0;
  size_t n = 0;
  for (const RunScore& s : scores) {
    if (std::isnan(s.last_mean)) continue;
    sum += s.last_mean;
    ++n;
  }
  const double mean = n ? sum / static_cast<double>(n) : NAN;
  for (const RunScore& s : scores) {
    if (!std::isnan(s.last_mean)) sq += (s.last_mean - mean) * (s.last_mean - mean);
  }
  // Standard error with the sample standard deviation (n - 1): NaN for a single run.
  const double se = n > 1 ? std::sqrt(sq / static_cast<double>(n - 1)) / std::sqrt(static_cast<double>(n)) : NAN;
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
      j["runs"].push_back(r);
    }
    j["score_mean"] = Nullable(mean);
    j["score_standard_error"] = Nullable(se);
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("%-40s %9s %6s %11s %9s %9s %10s %10s\n", "run", "steps", "evals", "last-N mean", "final", "best",
              "rho(noise)", "rho(return)");
  for (const RunScore& s : scores) {
    std::printf("%-40s %9lld %6zu %11s %9s %9s %10s %10s\n", s.dir.c_str(), static_cast<long long>(s.steps), s.evals,
                Fmt(s.last_mean).c_str(), Fmt(s.final_eval).c_str(), Fmt(s.best_eval).c_str(),
                Fmt(s.spearman_noise).c_str(), Fmt(s.spearman_return).c_str());
  }
  std::printf("score (mean of each run's last %d evaluations; mean ± standard error over %zu runs): %s ± %s\n",
              args.last, n, Fmt(mean).c_str(), Fmt(se).c_str());
}

}  // namespace

void AddScoreCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("score", "The paper's score over runs: mean of each run's last 100 evaluations, "
                                          "then mean ± standard error over the runs");
  auto args = std::make_shared<ScoreArgs>();
  cmd->add_option("runs", args->runs, "Run directories (of `vild rl` or `vild train`)")->required();
  cmd->add_option("--last", args->last, "Evaluations per run in its score")->capture_default_str();
  cmd->add_flag("--json", args->json, "JSON instead of a table");
  cmd->callback([args] { RunScoreCommand(*args); });
}

}  // namespace vild::cli
