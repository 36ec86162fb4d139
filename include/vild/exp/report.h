#pragma once
// `vild report`: one self-contained HTML page (inline SVG, no scripts, nothing from the network) from run
// directories or sweeps: learning curves (mean ± SE over seeds per method and task, against env steps and
// against wall time), Figure 11 (each demonstrator's learned ||c_k||_1 / d_a against its true noise level), Table 3,
// the demonstrators' returns (Tables 1-2), the wall time of every job, each run's resolved config and the commit.
// The figures alone are also available as standalone SVG files (for papers).

#include <string>
#include <vector>

#include "vild/exp/svg_plot.h"
#include "vild/exp/table.h"

namespace vild::exp {

struct ReportOptions {
  TableOptions table;               // Table 3's statistics (paper scores, t-test, normalisation, partial runs)
  int last = 100;                   // evaluations per run score
  int smooth = 10;                  // evaluations in each run's trailing moving average before seeds are averaged
  int max_points = 200;             // per curve (evenly thinned)
  std::string demonstrators_paper;  // Tables 1-2's paper column (CSV env,noise,k,return); "" for none
  std::string title = "vild report";
  std::string commit;               // the vild build that made the report ("" unknown)
  std::string generated;            // a timestamp for the header ("" none)
};

struct ReportFigure {
  std::string name;  // file stem: curves_steps_<env>_<noise>, curves_wall_<env>_<noise>, noise_<env>_<noise>
  std::string caption;
  PlotSpec spec;
};

// One learning-curve figure per (env, noise) against env steps and one against wall time, then Figure 11 for
// every task with a learned noise model (demonstrator_quality.json: VILD, BC-D). Runs without evaluations are
// left out of the curves.
std::vector<ReportFigure> ReportFigures(const std::vector<RunRecord>& runs, const ReportOptions& options);

// The whole page. Throws std::invalid_argument naming a file it cannot read.
std::string ReportHtml(const std::vector<RunRecord>& runs, const std::vector<std::string>& inputs,
                       const ReportOptions& options);

// The subset of Markdown that vild's tables are written in (pipe tables with a header rule, **bold**, blank-line
// separated paragraphs) as HTML.
std::string MarkdownTablesToHtml(const std::string& markdown);

}  // namespace vild::exp
