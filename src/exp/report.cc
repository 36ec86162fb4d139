// The experiment report (vild/exp/report.h).
#include "vild/exp/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "vild/core/stats.h"
#include "vild/exp/progress.h"

namespace vild::exp {

namespace fs = std::filesystem;

namespace {

using Task = std::pair<std::string, std::string>;  // env, noise

// A run's curve: x (env steps or seconds) and the trailing moving average of its evaluation returns.
struct Curve {
  std::vector<double> x, y;
};

Curve Smoothed(const std::vector<double>& x, const std::vector<double>& y, int window) {
  Curve c;
  double sum = 0.0;
  const size_t w = static_cast<size_t>(std::max(window, 1));
  for (size_t i = 0; i < y.size(); ++i) {
    sum += y[i];
    if (i >= w) sum -= y[i - w];
    if (!std::isfinite(x[i])) continue;
    c.x.push_back(x[i]);
    c.y.push_back(sum / static_cast<double>(std::min(i + 1, w)));
  }
  return c;
}

// Linear interpolation of a curve at t (NaN outside its range).
double At(const Curve& c, double t) {
  if (c.x.empty() || t < c.x.front() || t > c.x.back()) return NAN;
  const auto it = std::lower_bound(c.x.begin(), c.x.end(), t);
  const size_t i = static_cast<size_t>(it - c.x.begin());
  if (c.x[i] == t || i == 0) return c.y[i];
  const double f = (t - c.x[i - 1]) / (c.x[i] - c.x[i - 1]);
  return c.y[i - 1] + f * (c.y[i] - c.y[i - 1]);
}

// A point at x: the mean of `values` with a band of ± one standard error (none for one value).
void AppendMeanSe(double x, const std::vector<double>& values, PlotSeries* s) {
  const MeanSe m = MeanAndStandardError(values);
  const double se = std::isfinite(m.se) ? m.se : 0.0;
  s->x.push_back(x);
  s->y.push_back(m.mean);
  s->lo.push_back(m.mean - se);
  s->hi.push_back(m.mean + se);
}

// Mean ± SE over the curves at up to `max_points` x values from the union of theirs: each point averages the runs
// whose range covers it.
PlotSeries MeanSeries(const std::string& label, const std::vector<Curve>& curves, int max_points) {
  std::vector<double> grid;
  for (const Curve& c : curves) grid.insert(grid.end(), c.x.begin(), c.x.end());
  std::sort(grid.begin(), grid.end());
  grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
  if (static_cast<int>(grid.size()) > max_points && max_points > 1) {
    std::vector<double> thin;
    for (int i = 0; i < max_points; ++i) {
      thin.push_back(grid[static_cast<size_t>(std::llround(static_cast<double>(i) * (grid.size() - 1) / (max_points - 1)))]);
    }
    grid = thin;
  }
  PlotSeries s;
  s.label = label + " (" + std::to_string(curves.size()) + ")";
  for (double t : grid) {
    std::vector<double> v;
    for (const Curve& c : curves) {
      const double y = At(c, t);
      if (std::isfinite(y)) v.push_back(y);
    }
    if (!v.empty()) AppendMeanSe(t, v, &s);
  }
  return s;
}

std::string Slug(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return out;
}

// The methods in Table 3's row order (as BuildTable orders them), then any others.
std::vector<std::string> MethodOrder(const std::vector<RunRecord>& runs) {
  Table t = BuildTable(runs, TableOptions{});
  std::vector<std::string> order;
  for (const std::string& m : t.methods) {
    if (m != "infogail-best") order.push_back(m);
  }
  return order;
}

std::vector<Task> TaskOrder(const std::vector<RunRecord>& runs) {
  std::vector<Task> tasks;
  for (const RunRecord& r : runs) {
    const Task t{r.env, r.noise};
    if (std::find(tasks.begin(), tasks.end(), t) == tasks.end()) tasks.push_back(t);
  }
  return tasks;
}

std::string TaskTitle(const Task& t) { return t.first + ", " + NoiseTitle(t.second); }

// Figure 11 for one task: per method with a noise model, each demonstrator's final c_mean (||c_k||_1 / d_a)
// against its noise level, mean ± SE over seeds.
std::vector<PlotSeries> NoiseSeries(const std::vector<const RunRecord*>& runs, const std::vector<std::string>& methods,
                                    std::vector<std::string>* spearman) {
  std::vector<PlotSeries> out;
  for (const std::string& m : methods) {
    std::map<double, std::vector<double>> c_by_level;
    std::vector<double> rho;
    int with_model = 0;
    for (const RunRecord* r : runs) {
      if (r->method != m) continue;
      const fs::path file = fs::path(r->dir) / "demonstrator_quality.json";
      if (!fs::exists(file)) continue;
      ++with_model;
      nlohmann::json j;
      try {
        std::ifstream in(file);
        j = nlohmann::json::parse(in);
        for (const auto& d : j.at("demonstrators")) {
          if (!d.contains("noise_level") || !d["noise_level"].is_number()) continue;
          c_by_level[d["noise_level"].get<double>()].push_back(d.at("c_mean").get<double>());
        }
      } catch (const std::exception& e) {
        throw std::invalid_argument(file.string() + ": cannot read the demonstrator table: " + e.what());
      }
      if (j.contains("spearman_noise") && j["spearman_noise"].is_number()) rho.push_back(j["spearman_noise"].get<double>());
    }
    if (c_by_level.empty()) continue;
    PlotSeries s;
    s.label = MethodDisplayName(m) + " (" + std::to_string(with_model) + ")";
    for (const auto& [level, cs] : c_by_level) AppendMeanSe(level, cs, &s);
    if (!rho.empty()) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%s: Spearman(c_k, noise) %.3f over %zu run(s)", MethodDisplayName(m).c_str(),
                    MeanAndStandardError(rho).mean, rho.size());
      spearman->push_back(buf);
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Hms(double seconds) {
  if (!std::isfinite(seconds)) return "–";
  const long long s = std::llround(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", s / 3600, s / 60 % 60, s % 60);
  return buf;
}

std::string StateName(JobState s) {
  switch (s) {
    case JobState::kDone: return "done";
    case JobState::kRunning: return "running";
    case JobState::kInterrupted: return "interrupted";
    case JobState::kFailed: return "failed";
    case JobState::kPending: return "missing";
  }
  return "?";
}

// Inline bold (**x**) in an already escaped cell.
std::string InlineBold(const std::string& escaped) {
  std::string out;
  bool open = false;
  for (size_t i = 0; i < escaped.size(); ++i) {
    if (escaped.compare(i, 2, "**") == 0) {
      out += open ? "</b>" : "<b>";
      open = !open;
      ++i;
    } else {
      out += escaped[i];
    }
  }
  if (open) out += "</b>";
  return out;
}

std::vector<std::string> PipeCells(const std::string& line) {
  std::vector<std::string> cells;
  std::string s = line;
  if (!s.empty() && s.front() == '|') s.erase(0, 1);
  if (!s.empty() && s.back() == '|') s.pop_back();
  std::string cur;
  for (char c : s) {
    if (c == '|') {
      cells.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  cells.push_back(cur);
  for (std::string& c : cells) {
    const size_t a = c.find_first_not_of(' '), b = c.find_last_not_of(' ');
    c = a == std::string::npos ? std::string() : c.substr(a, b - a + 1);
  }
  return cells;
}

const char* kStyle = R"(body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}
h1{font-size:1.5em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.85em}th,td{border:1px solid #ccc;padding:.2em .5em;text-align:right}
th:first-child,td:first-child{text-align:left}th{background:#f3f3f3}
.figures{display:flex;flex-wrap:wrap;gap:12px}.figures figure{margin:0}figcaption{font-size:.8em;color:#555;max-width:560px}
pre{background:#f7f7f7;padding:.5em;font-size:.8em;overflow-x:auto}summary{cursor:pointer;font-family:monospace}
.meta{color:#555;font-size:.9em}
)";

}  // namespace

std::string MarkdownTablesToHtml(const std::string& markdown) {
  std::istringstream in(markdown);
  std::ostringstream out;
  std::vector<std::string> block;
  auto flush = [&] {
    if (block.empty()) return;
    const bool table = block.size() >= 2 && block[0].rfind('|', 0) == 0 && block[1].rfind("|---", 0) == 0;
    if (table) {
      out << "<table>\n<tr>";
      for (const std::string& c : PipeCells(block[0])) out << "<th>" << InlineBold(EscapeXml(c)) << "</th>";
      out << "</tr>\n";
      for (size_t i = 2; i < block.size(); ++i) {
        out << "<tr>";
        for (const std::string& c : PipeCells(block[i])) out << "<td>" << InlineBold(EscapeXml(c)) << "</td>";
        out << "</tr>\n";
      }
      out << "</table>\n";
    } else {
      out << "<p>";
      for (size_t i = 0; i < block.size(); ++i) out << (i ? " " : "") << InlineBold(EscapeXml(block[i]));
      out << "</p>\n";
    }
    block.clear();
  };
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) {
      flush();
    } else {
      block.push_back(line);
    }
  }
  flush();
  return out.str();
}

std::vector<ReportFigure> ReportFigures(const std::vector<RunRecord>& runs, const ReportOptions& options) {
  const std::vector<std::string> methods = MethodOrder(runs);
  std::vector<ReportFigure> curves_steps, curves_wall, noise;
  for (const Task& task : TaskOrder(runs)) {
    std::vector<const RunRecord*> of_task;
    for (const RunRecord& r : runs) {
      if (r.env == task.first && r.noise == task.second) of_task.push_back(&r);
    }
    const std::string slug = Slug(task.first) + "_" + Slug(task.second.empty() ? "unknown" : task.second);
    PlotSpec by_steps, by_wall;
    by_steps.title = by_wall.title = TaskTitle(task);
    by_steps.x_label = "environment steps";
    by_steps.y_label = by_wall.y_label = "evaluation return";
    by_steps.id = "steps-" + slug;
    by_wall.id = "wall-" + slug;
    double max_seconds = 0.0;
    std::vector<std::pair<std::string, std::vector<Curve>>> wall_curves;
    for (const std::string& m : methods) {
      std::vector<Curve> steps, wall;
      for (const RunRecord* r : of_task) {
        if (r->method != m) continue;
        const fs::path progress = fs::path(r->dir) / "progress.csv";
        if (!fs::exists(progress)) continue;
        const ProgressLog log = ReadProgressLog(progress.string());
        if (log.evals.empty()) continue;
        std::vector<double> x, y;
        for (const auto& [s, v] : log.evals) {
          x.push_back(static_cast<double>(s));
          y.push_back(v);
        }
        steps.push_back(Smoothed(x, y, options.smooth));
        wall.push_back(Smoothed(log.eval_seconds, y, options.smooth));
        if (!wall.back().x.empty()) max_seconds = std::max(max_seconds, wall.back().x.back());
      }
      if (steps.empty()) continue;
      by_steps.series.push_back(MeanSeries(MethodDisplayName(m), steps, options.max_points));
      wall_curves.emplace_back(m, std::move(wall));
    }
    if (by_steps.series.empty()) continue;
    // Wall time in hours when the longest run took over 2 h, else minutes.
    const double unit = max_seconds > 7200 ? 3600.0 : 60.0;
    by_wall.x_label = unit == 3600.0 ? "wall time (hours)" : "wall time (minutes)";
    for (auto& [m, cs] : wall_curves) {
      for (Curve& c : cs) {
        for (double& x : c.x) x /= unit;
      }
      by_wall.series.push_back(MeanSeries(MethodDisplayName(m), cs, options.max_points));
    }
    const std::string smoothing = "each run's trailing mean of " + std::to_string(options.smooth) +
                                  " evaluations, then mean ± standard error over seeds (runs per method in brackets)";
    curves_steps.push_back({"curves_steps_" + slug, TaskTitle(task) + ": evaluation return against env steps; " + smoothing,
                            by_steps});
    curves_wall.push_back({"curves_wall_" + slug,
                           TaskTitle(task) + ": evaluation return against the run's own wall time; " + smoothing, by_wall});

    std::vector<std::string> spearman;
    PlotSpec fig11;
    fig11.title = TaskTitle(task);
    fig11.style = PlotStyle::kMarkers;
    fig11.x_label = "true noise level of demonstrator k (σ_k)";
    fig11.y_label = "learned ‖c_k‖₁ / d_a";
    fig11.id = "noise-" + slug;
    fig11.series = NoiseSeries(of_task, methods, &spearman);
    if (!fig11.series.empty()) {
      std::string caption = TaskTitle(task) + " (Figure 11): each demonstrator's learned noise, mean ± SE over seeds.";
      for (const std::string& s : spearman) caption += " " + s + ".";
      noise.push_back({"noise_" + slug, caption, fig11});
    }
  }
  std::vector<ReportFigure> all = curves_steps;
  all.insert(all.end(), curves_wall.begin(), curves_wall.end());
  all.insert(all.end(), noise.begin(), noise.end());
  return all;
}

std::string ReportHtml(const std::vector<RunRecord>& runs, const std::vector<std::string>& inputs,
                       const ReportOptions& options) {
  const std::vector<ReportFigure> figures = ReportFigures(runs, options);
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" << EscapeXml(options.title)
    << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  o << "<h1>" << EscapeXml(options.title) << "</h1>\n<p class=\"meta\">" << runs.size() << " runs from";
  for (const std::string& in : inputs) o << " <code>" << EscapeXml(in) << "</code>";
  o << ". vild commit <code>" << EscapeXml(options.commit.empty() ? "unknown" : options.commit) << "</code>";
  if (!options.generated.empty()) o << ", made " << EscapeXml(options.generated);
  o << ".</p>\n<p class=\"meta\">Contents: <a href=\"#table3\">Table 3</a> · <a href=\"#curves\">learning curves</a> · "
       "<a href=\"#walltime-curves\">against wall time</a> · <a href=\"#noise\">Figure 11</a> · "
       "<a href=\"#demonstrators\">demonstrators</a> · <a href=\"#jobs\">jobs and wall time</a> · "
       "<a href=\"#configs\">configs</a></p>\n";

  o << "<h2 id=\"table3\">Table 3: the paper's score</h2>\n"
    << MarkdownTablesToHtml(TableMarkdown(BuildTable(runs, options.table)));

  auto section = [&](const char* id, const char* title, const std::string& prefix, const char* none) {
    o << "<h2 id=\"" << id << "\">" << title << "</h2>\n<div class=\"figures\">\n";
    int n = 0;
    for (const ReportFigure& f : figures) {
      if (f.name.rfind(prefix, 0) != 0) continue;
      o << "<figure id=\"" << EscapeXml(f.name) << "\">\n" << RenderSvg(f.spec) << "<figcaption>" << EscapeXml(f.caption)
        << "</figcaption>\n</figure>\n";
      ++n;
    }
    o << "</div>\n";
    if (n == 0) o << "<p>" << none << "</p>\n";
  };
  section("curves", "Learning curves", "curves_steps_", "No run has evaluations yet.");
  section("walltime-curves", "Learning curves against wall time", "curves_wall_", "No run has evaluations yet.");
  section("noise", "Figure 11: learned noise against the true noise", "noise_",
          "No run has a learned noise model (demonstrator_quality.json: VILD, BC-D).");

  // Tables 1-2 from the datasets the runs read (those that can be found from here).
  o << "<h2 id=\"demonstrators\">Demonstrators (Tables 1–2)</h2>\n";
  std::vector<std::string> datasets, unreadable;
  for (const RunRecord& r : runs) {
    if (r.demos.empty() || std::find(datasets.begin(), datasets.end(), r.demos) != datasets.end() ||
        std::find(unreadable.begin(), unreadable.end(), r.demos) != unreadable.end()) {
      continue;
    }
    (fs::exists(r.demos) ? datasets : unreadable).push_back(r.demos);
  }
  if (!datasets.empty()) {
    try {
      o << MarkdownTablesToHtml(DemonstratorTableMarkdown(datasets, options.demonstrators_paper));
    } catch (const std::exception& e) {
      o << "<p>Cannot read the datasets: " << EscapeXml(e.what()) << "</p>\n";
    }
  }
  if (!unreadable.empty()) {
    o << "<p>Not found from the working directory:";
    for (const std::string& d : unreadable) o << " <code>" << EscapeXml(d) << "</code>";
    o << "</p>\n";
  }

  // Jobs: wall time per run and in all.
  o << "<h2 id=\"jobs\">Jobs and wall time</h2>\n<table>\n<tr><th>run</th><th>task</th><th>method</th><th>seed</th>"
       "<th>state</th><th>steps</th><th>planned</th><th>wall time</th><th>steps/s</th><th>score</th></tr>\n";
  double total = 0.0, longest = 0.0;
  for (const RunRecord& r : runs) {
    const double seconds = r.seconds;  // read once, by CollectRuns
    if (std::isfinite(seconds)) {
      total += seconds;
      longest = std::max(longest, seconds);
    }
    char rate[32] = "–", score[32] = "–";
    if (std::isfinite(seconds) && seconds > 0) std::snprintf(rate, sizeof rate, "%.0f", static_cast<double>(r.steps) / seconds);
    if (std::isfinite(r.score)) std::snprintf(score, sizeof score, "%.1f", r.score);
    o << "<tr><td>" << EscapeXml(r.dir) << "</td><td>" << EscapeXml(r.env + " " + r.noise) << "</td><td>"
      << EscapeXml(MethodDisplayName(r.method)) << "</td><td>" << r.seed << "</td><td>" << StateName(r.state)
      << "</td><td>" << r.steps << "</td><td>" << r.planned_steps << "</td><td>" << Hms(seconds) << "</td><td>" << rate
      << "</td><td>" << score << "</td></tr>\n";
  }
  o << "</table>\n<p>In all: " << Hms(total) << " of job time (the sum over runs; " << Hms(longest)
    << " the longest run). On N job slots the grid needs at least the larger of the longest run and the sum / N.</p>\n";

  o << "<h2 id=\"configs\">Resolved configs</h2>\n";
  for (const RunRecord& r : runs) {
    const fs::path config = fs::path(r.dir) / "config.yaml";
    if (!fs::exists(config)) continue;
    o << "<details><summary>" << EscapeXml(r.dir) << "</summary><pre>" << EscapeXml(ReadText(config))
      << "</pre></details>\n";
  }
  o << "</body>\n</html>\n";
  return o.str();
}

}  // namespace vild::exp
