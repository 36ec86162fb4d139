// `vild report RUNS_OR_SWEEP... --out report.html`: the experiment report (vild/exp/report.h), one self-contained
// HTML page; `--format svg --out DIR` writes each figure as its own SVG file instead. Thin: flags to ReportOptions.
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vild/exp/report.h"
#include "vild_git_commit.h"

namespace vild::cli {

namespace {

enum class ReportFormat { kHtml, kSvg };

struct ReportArgs {
  std::vector<std::string> paths;
  std::string out = "report.html";
  ReportFormat format = ReportFormat::kHtml;
  std::string title = "vild report";
  int last = 100, smooth = 10;
  bool partial = false, normalise = false, no_paper = false;
};

std::string UtcNow() {
  const std::time_t now = std::time(nullptr);
  char buf[32];
  std::tm tm{};
  gmtime_r(&now, &tm);
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

void RunReport(const ReportArgs& a) {
  exp::ReportOptions options;
  options.title = a.title;
  options.last = a.last;
  options.smooth = a.smooth;
  options.commit = VILD_GIT_COMMIT;
  options.generated = UtcNow();
  options.table.partial = a.partial;
  options.table.normalise = a.normalise;
  if (!a.no_paper) {
    options.table.paper = exp::LoadPaperScores(std::string(VILD_CONFIG_DIR) + "/sweeps/table3_paper.csv");
    options.demonstrators_paper = std::string(VILD_CONFIG_DIR) + "/sweeps/demonstrators_paper.csv";
  }
  const std::vector<exp::RunRecord> runs = exp::CollectRuns(a.paths, a.last);
  if (runs.empty()) throw std::invalid_argument("no runs found under the given paths");
  if (a.format == ReportFormat::kHtml) {
    WriteTextAtomically(a.out, exp::ReportHtml(runs, a.paths, options));
    std::printf("wrote %s (%zu runs)\n", a.out.c_str(), runs.size());
    return;
  }
  std::filesystem::create_directories(a.out);
  const std::vector<exp::ReportFigure> figures = exp::ReportFigures(runs, options);
  for (const exp::ReportFigure& f : figures) {
    const std::string file = (std::filesystem::path(a.out) / (f.name + ".svg")).string();
    WriteTextAtomically(file, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n" + exp::RenderSvg(f.spec));
    std::printf("wrote %s\n", file.c_str());
  }
  if (figures.empty()) std::printf("no figures: no run has evaluations yet\n");
}

}  // namespace

void AddReportCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("report", "One self-contained HTML report from runs or sweeps: learning curves, "
                                           "Figure 11, Table 3, demonstrators, wall times, configs");
  auto a = std::make_shared<ReportArgs>();
  cmd->add_option("runs", a->paths, "Sweep directories (with sweep.json), run directories, or folders of either")
      ->required();
  cmd->add_option("--out", a->out, "The HTML file (--format svg: a directory for the SVG files)")->capture_default_str();
  const std::map<std::string, ReportFormat> formats = {{"html", ReportFormat::kHtml}, {"svg", ReportFormat::kSvg}};
  cmd->add_option("--format", a->format, "html (one page) | svg (each figure as its own file)")
      ->transform(CLI::CheckedTransformer(formats, CLI::ignore_case));
  cmd->add_option("--title", a->title, "The page's title")->capture_default_str();
  cmd->add_option("--last", a->last, "Evaluations per run score (the paper: 100)")->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--smooth", a->smooth, "Evaluations in each run's trailing mean before averaging seeds")
      ->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_flag("--partial", a->partial, "Also score runs that are still running or interrupted");
  cmd->add_flag("--normalise,--normalize", a->normalise, "Add the normalised-score IQM to Table 3");
  cmd->add_flag("--no-paper", a->no_paper, "Leave out the paper's numbers");
  cmd->callback([a] { RunReport(*a); });
}

}  // namespace vild::cli
