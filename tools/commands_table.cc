// `vild table RUNS_OR_SWEEP...`: Table 3's layout from run directories (vild/exp/table.h); Markdown on stdout or
// --out, CSV with --csv. Thin: flags to TableOptions, the library builds and formats.
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli_util.h"
#include "commands.h"
#include "vild/exp/table.h"

namespace vild::cli {

namespace {

struct TableArgs {
  std::vector<std::string> paths;
  int last = 100;
  bool partial = false;
  exp::TTest test = exp::TTest::kStudent;
  double alpha = 0.01;
  std::string paper = std::string(VILD_CONFIG_DIR) + "/sweeps/table3_paper.csv";
  bool no_paper = false;
  bool normalise = false;
  bool demonstrators = false;
  bool by_task = false;
  std::vector<std::string> methods;
  std::string out, csv;
};

void RunTable(const TableArgs& a) {
  std::string md;
  exp::Table table;
  if (a.demonstrators) {  // Tables 1 and 2: the positional arguments are dataset files
    md = exp::DemonstratorTableMarkdown(
        a.paths, a.no_paper ? "" : std::string(VILD_CONFIG_DIR) + "/sweeps/demonstrators_paper.csv");
  } else {
    exp::TableOptions options;
    options.partial = a.partial;
    options.test = a.test;
    options.alpha = a.alpha;
    options.normalise = a.normalise;
    if (!a.no_paper) options.paper = exp::LoadPaperScores(a.paper);
    table = exp::BuildTable(exp::CollectRuns(a.paths, a.last), options);
    md = a.by_task ? exp::TableByTaskMarkdown(table, a.methods) : exp::TableMarkdown(table);
  }
  if (a.out.empty()) {
    std::fputs(md.c_str(), stdout);
  } else {
    WriteTextAtomically(a.out, md);
    std::printf("wrote %s\n", a.out.c_str());
  }
  if (!a.csv.empty() && !a.demonstrators) {
    WriteTextAtomically(a.csv, exp::TableCsv(table));
    std::printf("wrote %s\n", a.csv.c_str());
  }
}

}  // namespace

void AddTableCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("table", "Table 3 from runs: mean (SE) over seeds of the last-100 score, bold by "
                                          "the paper's t-test rule, the paper's numbers beside");
  auto a = std::make_shared<TableArgs>();
  cmd->add_option("runs", a->paths, "Sweep directories (with sweep.json), run directories, or folders of either")
      ->required();
  cmd->add_option("--last", a->last, "Evaluations per run score (the paper: 100)")->capture_default_str()
      ->check(CLI::Range(1, 1000000));
  cmd->add_flag("--partial", a->partial, "Also score runs that are still running or interrupted");
  const std::map<std::string, exp::TTest> tests = {{"student", exp::TTest::kStudent}, {"welch", exp::TTest::kWelch}};
  cmd->add_option("--test", a->test, "t-test for bold: student (pooled, scipy's default) | welch")
      ->transform(CLI::CheckedTransformer(tests, CLI::ignore_case));
  cmd->add_option("--alpha", a->alpha, "Significance level for bold")->capture_default_str()->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--paper", a->paper, "The paper's scores (CSV env,noise,method,mean,se)")->capture_default_str();
  cmd->add_flag("--no-paper", a->no_paper, "Leave out the paper's column values");
  cmd->add_flag("--normalise,--normalize", a->normalise,
                "Add the normalised score (random 0, best demonstrator 1): IQM and stratified-bootstrap 95 % CI per method");
  cmd->add_flag("--demonstrators", a->demonstrators,
                "Tables 1-2 instead: the arguments are dataset files; each demonstrator's stored mean return, the "
                "paper's beside");
  cmd->add_flag("--by-task", a->by_task, "One row per task, a column pair (ours, paper) per method, numbers only");
  cmd->add_option("--method", a->methods, "With --by-task: only these methods (e.g. vild)");
  cmd->add_option("--out", a->out, "Write the Markdown here instead of stdout");
  cmd->add_option("--csv", a->csv, "Also write one CSV row per cell");
  cmd->callback([a] { RunTable(*a); });
}

}  // namespace vild::cli
