// Table 3 from run directories (vild/exp/table.h).
#include "vild/exp/table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vild/core/csv.h"
#include "vild/exp/progress.h"
#include "vild/core/rng.h"
#include "vild/data/dataset.h"
#include "vild/env/registry.h"

namespace vild::exp {

namespace fs = std::filesystem;

namespace {

// Each run's score from its progress.csv (none yet: NaN): the last-`last` mean of eval/mean_reward, and of each of
// InfoGAIL's per-context columns the best.
void ReadScores(const std::string& progress, int last, RunRecord* r) {
  r->score = NAN;
  if (!fs::exists(progress)) return;
  const ProgressLog log = ReadProgressLog(progress);
  r->steps = log.steps;
  r->seconds = log.seconds;
  r->evals = log.evals.size();
  r->score = MeanOfLast(log.evals, static_cast<size_t>(std::max(last, 1)));
  for (const Evaluations& c : log.contexts) {
    const double m = MeanOfLast(c, static_cast<size_t>(std::max(last, 1)));
    if (!std::isnan(m) && (!r->best_context || m > *r->best_context)) r->best_context = m;
  }
}

std::string NoiseFromPath(const std::string& demos) {
  const std::string stem = fs::path(demos).stem().string();
  for (const char* n : {"gaussian", "tsd", "pd-gain"}) {
    const std::string suffix = std::string("_") + n;
    if (stem.size() >= suffix.size() && stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) return n;
  }
  return "";
}

JobState StateOf(const std::string& dir) {
  SweepJob job;
  job.run_dir = dir;
  job.log = dir + ".log";
  return ReadJobStatus(job).state;
}

RunRecord ReadPlainRun(const std::string& dir, int last) {
  const RunLabels labels = ReadRunLabels(dir + "/config.yaml");
  RunRecord r;
  r.dir = dir;
  r.env = labels.env;
  r.method = labels.il.empty() ? labels.algo : labels.il;
  if (r.method == "vild" && labels.importance_sampling == "none") r.method = "vild-nois";
  r.seed = labels.seed;
  r.planned_steps = labels.steps;
  r.demos = labels.demos;
  r.noise = NoiseFromPath(r.demos);
  r.state = StateOf(dir);
  ReadScores(dir + "/progress.csv", last, &r);
  return r;
}

void CollectSweep(const fs::path& root, int last, std::vector<RunRecord>* out) {
  nlohmann::json j;
  try {
    std::ifstream in(root / "sweep.json");
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument((root / "sweep.json").string() + ": cannot read: " + e.what());
  }
  if (!j.contains("jobs") || !j["jobs"].is_array()) throw std::invalid_argument((root / "sweep.json").string() + ": no jobs");
  for (const auto& job : j["jobs"]) {
    const fs::path dir = root / job.value("id", std::string());
    RunRecord r;
    if (fs::exists(dir / "config.yaml")) {
      r = ReadPlainRun(dir.string(), last);
    } else {
      r.dir = dir.string();
      r.state = StateOf(dir.string());  // pending (missing) or failed before it wrote anything
      r.score = NAN;
    }
    r.env = job.value("env", r.env);  // the sweep's labels win: its method names tell apart variants of an algo
    r.noise = job.value("noise", r.noise);
    r.method = job.value("method", r.method);
    r.seed = job.value("seed", r.seed);
    if (r.demos.empty()) r.demos = job.value("demos", std::string());
    out->push_back(std::move(r));
  }
}

void Collect(const fs::path& path, int last, std::vector<RunRecord>* out) {
  if (fs::exists(path / "sweep.json")) return CollectSweep(path, last, out);
  if (fs::exists(path / "config.yaml")) {
    out->push_back(ReadPlainRun(path.string(), last));
    return;
  }
  std::vector<fs::path> children;
  for (const auto& e : fs::directory_iterator(path)) {
    if (e.is_directory() && e.path().filename().string()[0] != '.') children.push_back(e.path());
  }
  std::sort(children.begin(), children.end());
  for (const fs::path& c : children) Collect(c, last, out);
}

std::string Fixed(double v, int digits = 0) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  std::string s = buf;
  if (s == "-0") s = "0";
  if (!s.empty() && s[0] == '-') s = "−" + s.substr(1);  // a real minus sign, as the paper prints
  return s;
}

// Digits for a score: the paper prints whole numbers; Pendulum-scale rewards too; keep one decimal below 100.
int DigitsFor(double mean) { return std::isfinite(mean) && std::abs(mean) < 100 ? 1 : 0; }

// The paper's row order and names (Table 3); other methods follow in first-seen order under their own names.
const std::vector<std::pair<std::string, std::string>>& PaperRows() {
  static const std::vector<std::pair<std::string, std::string>> rows = {
      {"vild", "VILD (IS)"}, {"vild-nois", "VILD (w/o IS)"}, {"meirl", "MaxEnt-IRL"}, {"airl", "AIRL"},
      {"gail", "GAIL"}, {"vail", "VAIL"}, {"infogail", "InfoGAIL (mean ctx)"}, {"infogail-best", "InfoGAIL (best ctx)"},
      {"bc", "BC"}, {"bcd", "BC-D"}, {"coteaching", "Co-teaching"}};
  return rows;
}

// Whether a run's score counts: finished, or (partial) still going.
bool Scored(const RunRecord& r, bool partial) {
  return r.state == JobState::kDone || (partial && (r.state == JobState::kRunning || r.state == JobState::kInterrupted));
}

// Table::references and Table::normalised from the runs' scores (done runs; running ones with `partial`).
void Normalise(const std::vector<RunRecord>& runs, const TableOptions& options, Table* t) {
  std::map<std::string, double> best_of_file;
  for (const RunRecord& r : runs) {
    const std::pair<std::string, std::string> task{r.env, r.noise};
    if (t->references.count(task) || r.demos.empty()) continue;
    if (!best_of_file.count(r.demos)) {
      double best = NAN;
      for (const data::DemonstratorInfo& d : data::LoadDataset(r.demos).demonstrators) {
        if (d.true_mean_return && !(*d.true_mean_return <= best)) best = *d.true_mean_return;
      }
      best_of_file[r.demos] = best;
    }
    t->references[task] = {RandomPolicyReturn(r.env, options.random_episodes), best_of_file[r.demos]};
  }
  std::map<std::string, std::map<std::pair<std::string, std::string>, std::vector<double>>> by_method;
  for (const RunRecord& r : runs) {
    const auto ref = t->references.find({r.env, r.noise});
    if (ref == t->references.end() || !std::isfinite(ref->second.best_demonstrator)) continue;
    if (!Scored(r, options.partial)) continue;
    const double span = ref->second.best_demonstrator - ref->second.random_return;
    const auto add = [&](const std::string& m, double score) {
      if (std::isfinite(score) && span != 0.0) by_method[m][{r.env, r.noise}].push_back((score - ref->second.random_return) / span);
    };
    add(r.method, r.score);
    if (r.best_context) add(r.method + "-best", *r.best_context);
  }
  for (const std::string& m : t->methods) {
    const auto it = by_method.find(m);
    if (it == by_method.end()) continue;
    MethodAggregate agg;
    agg.method = m;
    std::vector<std::vector<double>> strata;
    std::vector<double> pooled;
    for (const auto& [task, v] : it->second) {
      strata.push_back(v);
      pooled.insert(pooled.end(), v.begin(), v.end());
    }
    agg.iqm = InterquartileMean(pooled);
    agg.ci = StratifiedBootstrapIqmCi(strata, options.bootstrap_reps, 0);
    agg.runs = static_cast<int>(pooled.size());
    agg.tasks = static_cast<int>(strata.size());
    t->normalised.push_back(agg);
  }
}

}  // namespace

std::string NoiseTitle(const std::string& noise) {
  if (noise == "gaussian") return "Gaussian noise";
  if (noise == "tsd") return "TSD noise";
  if (noise == "pd-gain") return "PD-gain noise";
  return noise.empty() ? "unknown noise" : noise + " noise";
}

std::string MethodDisplayName(const std::string& method) {
  for (const auto& [id, name] : PaperRows()) {
    if (id == method) return name;
  }
  return method;
}

std::vector<RunRecord> CollectRuns(const std::vector<std::string>& paths, int last) {
  std::vector<RunRecord> out;
  for (const std::string& p : paths) {
    if (!fs::is_directory(p)) throw std::invalid_argument(p + ": not a run or sweep directory");
    const size_t before = out.size();
    Collect(p, last, &out);
    if (out.size() == before) throw std::invalid_argument(p + ": holds no run (no config.yaml or sweep.json under it)");
  }
  return out;
}

double RandomPolicyReturn(const std::string& env_id, int episodes) {
  std::unique_ptr<Env> env = MakeEnv(env_id);
  const Box& a = env->spec().action_space;
  Rng rng(0);
  std::vector<double> obs(env->obs_dim()), action(env->act_dim());
  double total = 0.0;
  for (int e = 0; e < episodes; ++e) {
    env->Reset(Span<double>(obs.data(), obs.size()), static_cast<uint64_t>(e));
    for (;;) {
      for (int d = 0; d < env->act_dim(); ++d) action[d] = rng.Uniform(a.low[d], a.high[d]);
      const StepResult r = env->Step(Span<const double>(action.data(), action.size()), Span<double>(obs.data(), obs.size()));
      total += r.reward;
      if (r.terminated || r.truncated) break;
    }
  }
  return total / std::max(episodes, 1);
}

int64_t PaperBudget(const std::string& env, const std::string& method) {
  if (method == "bc" || method == "bcd" || method == "coteaching") return 1000000;
  if (env == "Humanoid-v2") return 1000000;
  return 5000000;
}

std::map<CellKey, PaperScore> LoadPaperScores(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the paper's scores");
  std::map<CellKey, PaperScore> out;
  std::string line;
  int row = 0;
  bool header = true;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    const std::vector<std::string> c = SplitCsvLine(line);
    if (c.size() != 5) throw std::invalid_argument(path + ": line " + std::to_string(row) + ": expected env,noise,method,mean,se");
    try {
      out[{c[0], c[1], c[2]}] = {std::stod(c[3]), std::stod(c[4])};
    } catch (const std::exception&) {
      throw std::invalid_argument(path + ": line " + std::to_string(row) + ": mean '" + c[3] + "' or se '" + c[4] +
                                  "' is not a number");
    }
  }
  return out;
}

Table BuildTable(const std::vector<RunRecord>& runs, const TableOptions& options) {
  Table t;
  t.test = options.test;
  t.alpha = options.alpha;
  std::set<std::pair<std::string, std::string>> seen_tasks;
  std::set<std::string> seen_methods;
  const auto cell = [&](const RunRecord& r, const std::string& method) -> Cell& {
    if (seen_tasks.insert({r.env, r.noise}).second) t.tasks.emplace_back(r.env, r.noise);
    if (seen_methods.insert(method).second) t.methods.push_back(method);
    Cell& c = t.cells[{r.env, r.noise, method}];
    c.env = r.env;
    c.noise = r.noise;
    c.method = method;
    return c;
  };
  for (const RunRecord& r : runs) {
    std::vector<std::pair<std::string, std::optional<double>>> entries = {{r.method, r.score}};
    if (r.best_context) entries.emplace_back(r.method + "-best", r.best_context);
    for (const auto& [method, score] : entries) {
      Cell& c = cell(r, method);
      if (std::isfinite(score.value_or(NAN)) && Scored(r, options.partial)) {
        c.scores.push_back(*score);
        ++c.done;
        if (r.state != JobState::kDone) ++c.running;  // partial: counted in both, labelled
      } else if (r.state == JobState::kFailed) {
        ++c.failed;
      } else if (r.state == JobState::kRunning || r.state == JobState::kInterrupted) {
        ++c.running;
      } else {
        ++c.missing;
      }
      c.planned_steps = std::max(c.planned_steps, r.planned_steps);
    }
  }
  std::vector<std::string> ordered;  // the paper's rows first, in its order
  for (const auto& [id, name] : PaperRows()) {
    if (seen_methods.count(id)) ordered.push_back(id);
  }
  for (const std::string& m : t.methods) {
    if (std::find(ordered.begin(), ordered.end(), m) == ordered.end()) ordered.push_back(m);
  }
  t.methods = ordered;
  for (auto& [key, c] : t.cells) {
    c.ours = MeanAndStandardError(c.scores);
    c.scaled = c.planned_steps > 0 && c.planned_steps < PaperBudget(c.env, c.method == "infogail-best" ? "infogail" : c.method);
    const auto p = options.paper.find(key);
    if (p != options.paper.end()) c.paper = p->second;
  }
  if (options.normalise) Normalise(runs, options, &t);
  // Bold: per task, the best mean, and every method whose seeds a t-test cannot tell from the best's at alpha.
  for (const auto& [env, noise] : t.tasks) {
    const Cell* best = nullptr;
    for (const std::string& m : t.methods) {
      const auto it = t.cells.find({env, noise, m});
      if (it == t.cells.end() || it->second.scores.empty()) continue;
      if (best == nullptr || it->second.ours.mean > best->ours.mean) best = &it->second;
    }
    for (const std::string& m : t.methods) {
      const auto it = t.cells.find({env, noise, m});
      if (it == t.cells.end() || it->second.scores.empty()) continue;
      Cell& c = it->second;
      if (&c == best) {
        c.bold = true;
        c.p_vs_best = NAN;
        continue;
      }
      c.p_vs_best = options.test == TTest::kWelch ? WelchTTestP(c.scores, best->scores) : StudentTTestP(c.scores, best->scores);
      c.bold = std::isfinite(c.p_vs_best) && c.p_vs_best > options.alpha;
    }
  }
  return t;
}

std::string TableMarkdown(const Table& t) {
  std::ostringstream out;
  std::vector<std::string> noises;
  for (const auto& [env, noise] : t.tasks) {
    if (std::find(noises.begin(), noises.end(), noise) == noises.end()) noises.push_back(noise);
  }
  bool any_scaled = false, any_partial = false, has_paper = false;
  for (const auto& [key, c] : t.cells) has_paper |= c.paper.has_value();
  for (const std::string& noise : noises) {
    std::vector<std::string> envs;
    for (const auto& [env, n] : t.tasks) {
      if (n == noise) envs.push_back(env);
    }
    out << "| " << NoiseTitle(noise) << " |";
    for (const std::string& e : envs) out << " " << e << (has_paper ? " | paper |" : " |");
    out << "\n|---|";
    for (size_t i = 0; i < envs.size(); ++i) out << (has_paper ? "---|---|" : "---|");
    out << "\n";
    for (const std::string& m : t.methods) {
      bool any = false;
      for (const std::string& e : envs) any |= t.cells.count({e, noise, m}) > 0;
      if (!any) continue;
      out << "| " << MethodDisplayName(m) << " |";
      for (const std::string& e : envs) {
        const auto it = t.cells.find({e, noise, m});
        std::string ours = " ";
        std::string paper = " ";
        if (it != t.cells.end()) {
          const Cell& c = it->second;
          const int d = DigitsFor(c.ours.mean);
          if (!c.scores.empty()) {
            ours = Fixed(c.ours.mean, d) + " (" + Fixed(c.ours.se, d) + ")";
            if (c.bold) ours = "**" + ours + "**";
          } else {
            ours = "–";
          }
          std::string counts = std::to_string(c.done);
          if (c.running) counts += ", " + std::to_string(c.running) + " running";
          if (c.failed) counts += ", " + std::to_string(c.failed) + " failed";
          if (c.missing) counts += ", " + std::to_string(c.missing) + " missing";
          ours += " [" + counts + "]";
          if (c.scaled) {
            ours += " †";
            any_scaled = true;
          }
          any_partial |= c.running > 0;
          if (c.paper) paper = Fixed(c.paper->mean, DigitsFor(c.paper->mean)) + " (" + Fixed(c.paper->se, DigitsFor(c.paper->mean)) + ")";
        }
        out << " " << ours << (has_paper ? " | " + paper : std::string()) << " |";
      }
      out << "\n";
    }
    out << "\n";
  }
  out << "Mean (standard error) over seeds of each run's mean of its last 100 evaluations; [n] runs scored. Bold: the "
         "best and every method a two-sample "
      << (t.test == TTest::kWelch ? "Welch" : "Student (pooled-variance)") << " t-test cannot tell from it at p > "
      << t.alpha << ".";
  if (any_scaled) out << " †: a scaled budget, below the paper's (5M steps; 1M for Humanoid's SAC and the offline methods).";
  if (any_partial) out << " Runs still running are counted as such.";
  out << "\n";
  if (!t.normalised.empty()) {
    out << "\n| normalised score | IQM | 95 % CI | runs | tasks |\n|---|---|---|---|---|\n";
    for (const MethodAggregate& a : t.normalised) {
      out << "| " << MethodDisplayName(a.method) << " | " << Fixed(a.iqm, 2) << " | [" << Fixed(a.ci.lo, 2) << ", "
          << Fixed(a.ci.hi, 2) << "] | " << a.runs << " | " << a.tasks << " |\n";
    }
    out << "\nNormalised: (score − random) / (best demonstrator − random) per task; interquartile mean over the runs "
           "of all tasks, stratified-bootstrap 95 % interval (rliable). References:";
    for (const auto& [task, ref] : t.references) {
      out << " " << task.first << " " << task.second << ": random " << Fixed(ref.random_return, DigitsFor(ref.random_return))
          << ", best demonstrator " << Fixed(ref.best_demonstrator, DigitsFor(ref.best_demonstrator)) << ";";
    }
    out << "\n";
  }
  return out.str();
}

std::string TableByTaskMarkdown(const Table& t, const std::vector<std::string>& methods) {
  std::vector<std::string> cols;
  for (const std::string& m : t.methods) {
    if (methods.empty() || std::find(methods.begin(), methods.end(), m) != methods.end()) cols.push_back(m);
  }
  std::ostringstream out;
  out << "| task |";
  for (const std::string& m : cols) out << " " << (cols.size() == 1 ? "ours" : MethodDisplayName(m)) << " | paper |";
  out << "\n|---|";
  for (size_t i = 0; i < cols.size(); ++i) out << "---|---|";
  out << "\n";
  bool any_scaled = false;
  for (const auto& [env, noise] : t.tasks) {
    std::string row = "| " + env + " (" + NoiseTitle(noise).substr(0, NoiseTitle(noise).find(" noise")) + ") |";
    bool any = false;
    for (const std::string& m : cols) {
      const auto it = t.cells.find({env, noise, m});
      std::string ours = " ", paper = " ";
      if (it != t.cells.end()) {
        const Cell& c = it->second;
        const int d = DigitsFor(c.ours.mean);
        if (!c.scores.empty()) {
          any = true;
          ours = Fixed(c.ours.mean, d) + (c.scores.size() > 1 ? " ± " + Fixed(c.ours.se, d) : std::string()) + " (" +
                 std::to_string(c.scores.size()) + ")";
          if (c.scaled) {
            ours += " †";
            any_scaled = true;
          }
        }
        if (c.paper) paper = Fixed(c.paper->mean, DigitsFor(c.paper->mean)) + " ± " + Fixed(c.paper->se, DigitsFor(c.paper->mean));
      }
      row += " " + ours + " | " + paper + " |";
    }
    if (any) out << row << "\n";
  }
  out << "\nMean ± standard error over seeds (seeds in brackets) of each run's mean of its last 100 evaluations.";
  if (any_scaled) out << " †: a scaled budget, below the paper's.";
  out << "\n";
  return out.str();
}

std::string TableCsv(const Table& t) {
  std::ostringstream out;
  out << "env,noise,method,runs,running,failed,missing,mean,se,bold,p_vs_best,steps,scaled,paper_mean,paper_se\n";
  const auto num = [](double v) {
    if (!std::isfinite(v)) return std::string();
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.10g", v);
    return std::string(buf);
  };
  for (const auto& [env, noise] : t.tasks) {
    for (const std::string& m : t.methods) {
      const auto it = t.cells.find({env, noise, m});
      if (it == t.cells.end()) continue;
      const Cell& c = it->second;
      out << env << "," << noise << "," << m << "," << c.done << "," << c.running << "," << c.failed << "," << c.missing
          << "," << num(c.ours.mean) << "," << num(c.ours.se) << "," << (c.bold ? 1 : 0) << "," << num(c.p_vs_best) << ","
          << c.planned_steps << "," << (c.scaled ? 1 : 0) << "," << (c.paper ? num(c.paper->mean) : "") << ","
          << (c.paper ? num(c.paper->se) : "") << "\n";
    }
  }
  return out.str();
}

std::string DemonstratorTableMarkdown(const std::vector<std::string>& datasets, const std::string& paper_csv) {
  std::map<std::tuple<std::string, std::string, int>, double> paper;  // (env, noise, k) -> return
  if (!paper_csv.empty()) {
    std::ifstream in(paper_csv);
    if (!in) throw std::invalid_argument(paper_csv + ": cannot read the paper's demonstrator returns");
    std::string line;
    bool header = true;
    for (int row = 1; std::getline(in, line); ++row) {
      if (line.empty() || line[0] == '#') continue;
      if (header) {
        header = false;
        continue;
      }
      const std::vector<std::string> c = SplitCsvLine(line);
      try {
        if (c.size() != 4) throw std::invalid_argument("cells");
        paper[{c[0], c[1], std::stoi(c[2])}] = std::stod(c[3]);
      } catch (const std::exception&) {
        throw std::invalid_argument(paper_csv + ": line " + std::to_string(row) + ": expected env,noise,k,return");
      }
    }
  }
  struct Column {
    std::string env, noise;
    std::vector<data::DemonstratorInfo> demonstrators;
  };
  std::vector<Column> columns;
  std::vector<std::string> noises;
  for (const std::string& path : datasets) {
    const data::Dataset d = data::LoadDataset(path);
    std::string noise = d.demonstrators.empty() ? "" : d.demonstrators[0].noise_type;
    if (noise.empty()) noise = NoiseFromPath(path);
    columns.push_back({d.meta.env_id, noise, d.demonstrators});
    if (std::find(noises.begin(), noises.end(), noise) == noises.end()) noises.push_back(noise);
  }
  std::ostringstream out;
  for (const std::string& noise : noises) {
    std::vector<const Column*> cols;
    size_t k_max = 0;
    for (const Column& c : columns) {
      if (c.noise != noise) continue;
      cols.push_back(&c);
      k_max = std::max(k_max, c.demonstrators.size());
    }
    out << "| " << NoiseTitle(noise) << ": k (σ_k) |";
    for (const Column* c : cols) out << " " << c->env << " | paper |";
    out << "\n|---|";
    for (size_t i = 0; i < cols.size(); ++i) out << "---|---|";
    out << "\n";
    for (size_t k = 0; k < k_max; ++k) {
      std::string level;
      for (const Column* c : cols) {
        if (k < c->demonstrators.size() && c->demonstrators[k].noise_level && level.empty()) {
          level = " (" + Fixed(*c->demonstrators[k].noise_level, 2) + ")";
        }
      }
      out << "| " << k << level << " |";
      for (const Column* c : cols) {
        const bool has = k < c->demonstrators.size() && c->demonstrators[k].true_mean_return.has_value();
        out << " " << (has ? Fixed(*c->demonstrators[k].true_mean_return) : "–") << " | ";
        const auto p = paper.find({c->env, noise, static_cast<int>(k)});
        out << (p != paper.end() ? Fixed(p->second) : " ") << " |";
      }
      out << "\n";
    }
    out << "\n";
  }
  out << "Each demonstrator's mean return as the dataset stores it (`vild data info FILE`); the paper's from its "
         "Tables 1 and 2 (Pendulum and LunarLander: vild_method.md §1.11).\n";
  return out.str();
}

}  // namespace vild::exp
