// The report's numbers and markup on synthetic run directories: the learning curve is the mean ± SE over seeds of
// each run's smoothed evaluations, wall-time curves use time/time_elapsed, Figure 11 averages c_k per noise level,
// and the SVG and HTML helpers count, escape and convert what they draw.
#include "vild/exp/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../data/h5_writer.h"
#include "../testing/errors.h"

namespace vild::exp {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;
using testing_util::TempDir;

class ReportTest : public ::testing::Test {
 protected:
  ReportTest() : dir_(::testing::UnitTest::GetInstance()->current_test_info()->name()) {}
  // A finished run of `evals` evaluations all returning `value`, one every 1000 steps and 60 s.
  std::string Run(const std::string& name, const std::string& method, uint64_t seed, int evals, double value,
                  const std::vector<double>& c = {}) const {
    const std::string d = dir_.File(name);
    fs::create_directories(d);
    std::ofstream(d + "/config.yaml") << "algo: trpo\nenv: Walker2d-v2\nseed: " << seed << "\nil: " << method
                                      << "\nsteps: 5000000\ndemos: /x/Walker2d-v2_gaussian.h5\n";
    std::ofstream p(d + "/progress.csv");
    p << "time/total_timesteps,time/time_elapsed,eval/mean_reward\n";
    for (int i = 0; i < evals; ++i) p << i * 1000 << "," << i * 60 << "," << value << "\n";
    if (!c.empty()) {
      std::ofstream q(d + "/demonstrator_quality.json");
      q << "{\"spearman_noise\": 1.0, \"demonstrators\": [";
      for (size_t k = 0; k < c.size(); ++k) {
        q << (k ? "," : "") << "{\"k\": " << k << ", \"noise_level\": " << 0.1 * (k + 1) << ", \"c_mean\": " << c[k] << "}";
      }
      q << "]}";
    }
    std::ofstream(d + "/report.json") << "{}";
    return d;
  }
  const ReportFigure& Find(const std::vector<ReportFigure>& figures, const std::string& name) const {
    for (const ReportFigure& f : figures) {
      if (f.name == name) return f;
    }
    ADD_FAILURE() << "no figure " << name;
    return figures.front();
  }
  TempDir dir_;
};

TEST_F(ReportTest, CurveIsTheMeanOfSeedsWithStandardErrorBand1To3GivesMean2Se1) {
  Run("a", "vild", 1, 20, 1.0);
  Run("b", "vild", 2, 20, 3.0);
  ReportOptions options;
  options.smooth = 1;
  const std::vector<ReportFigure> figures = ReportFigures(CollectRuns({dir_.path().string()}), options);
  const PlotSeries& s = Find(figures, "curves_steps_Walker2d-v2_gaussian").spec.series.at(0);
  EXPECT_EQ(s.label, "VILD (IS) (2)");
  ASSERT_EQ(s.x.size(), 20u);
  EXPECT_DOUBLE_EQ(s.x.back(), 19000.0);
  for (size_t i = 0; i < s.y.size(); ++i) {
    EXPECT_DOUBLE_EQ(s.y[i], 2.0);
    EXPECT_DOUBLE_EQ(s.lo[i], 1.0);  // SE of {1, 3} = 1
    EXPECT_DOUBLE_EQ(s.hi[i], 3.0);
  }
}

TEST_F(ReportTest, WallTimeCurveIsInMinutesUnderTwoHours19EvaluationsEndAt18Minutes) {
  Run("a", "gail", 1, 19, 5.0);
  const ReportOptions options;
  const std::vector<ReportFigure> figures = ReportFigures(CollectRuns({dir_.path().string()}), options);
  const ReportFigure& wall = Find(figures, "curves_wall_Walker2d-v2_gaussian");
  EXPECT_EQ(wall.spec.x_label, "wall time (minutes)");
  EXPECT_DOUBLE_EQ(wall.spec.series.at(0).x.back(), 18.0);
}

TEST_F(ReportTest, SmoothingIsATrailingMeanOfTheLastNEvaluations) {
  const std::string d = Run("a", "gail", 1, 1, 0.0);
  std::ofstream p(d + "/progress.csv");
  p << "time/total_timesteps,eval/mean_reward\n0,0\n1000,2\n2000,4\n3000,6\n";
  p.close();
  ReportOptions options;
  options.smooth = 2;
  const std::vector<ReportFigure> figures = ReportFigures(CollectRuns({d}), options);
  const PlotSeries& s = Find(figures, "curves_steps_Walker2d-v2_gaussian").spec.series[0];
  EXPECT_THAT(s.y, ::testing::ElementsAre(0.0, 1.0, 3.0, 5.0));
}

TEST_F(ReportTest, Figure11AveragesEachDemonstratorsCOverSeedsAndSkipsMethodsWithoutANoiseModel) {
  Run("a", "vild", 1, 5, 0.0, {0.1, 0.5});
  Run("b", "vild", 2, 5, 0.0, {0.3, 0.7});
  Run("c", "gail", 1, 5, 0.0);
  const ReportOptions options;
  const std::vector<ReportFigure> figures = ReportFigures(CollectRuns({dir_.path().string()}), options);
  const ReportFigure& f = Find(figures, "noise_Walker2d-v2_gaussian");
  ASSERT_EQ(f.spec.series.size(), 1u);  // GAIL has no c_k
  EXPECT_THAT(f.spec.series[0].x, ::testing::ElementsAre(0.1, 0.2));
  EXPECT_DOUBLE_EQ(f.spec.series[0].y[0], 0.2);
  EXPECT_DOUBLE_EQ(f.spec.series[0].y[1], 0.6);
  EXPECT_NEAR(f.spec.series[0].hi[0], 0.3, 1e-12);  // SE of {0.1, 0.3} = 0.1
  EXPECT_THAT(f.caption, HasSubstr("Spearman(c_k, noise) 1.000 over 2 run(s)"));
}

TEST_F(ReportTest, PageHasEveryFigureTheConfigsAndNoScript) {
  Run("a", "vild", 1, 5, 0.0, {0.1, 0.5});
  ReportOptions options;
  options.commit = "abc123";
  const std::string html = ReportHtml(CollectRuns({dir_.path().string()}), {dir_.path().string()}, options);
  for (const char* want : {"id=\"curves_steps_Walker2d-v2_gaussian\"", "id=\"curves_wall_Walker2d-v2_gaussian\"",
                           "id=\"noise_Walker2d-v2_gaussian\"", "<code>abc123</code>", "env: Walker2d-v2",
                           "<h2 id=\"jobs\">", "0:04:00"}) {  // 5 evaluations 60 s apart: 4 min
    EXPECT_THAT(html, HasSubstr(want));
  }
  EXPECT_THAT(html, Not(HasSubstr("<script")));
}

TEST(SvgPlotTest, NonFinitePointsAreSkippedAndCounted2Of3) {
  PlotSpec spec;
  spec.series.push_back({"a <b>", {0, 1, 2}, {1, NAN, 3}, {}, {}});
  const std::string svg = RenderSvg(spec);
  EXPECT_THAT(svg, HasSubstr("data-label=\"a &lt;b&gt;\" data-points=\"2\""));
  const std::smatch m = [&] {
    std::smatch r;
    std::regex_search(svg, r, std::regex("class=\"line\"[^>]*points=\"([^\"]*)\""));
    return r;
  }();
  ASSERT_FALSE(m.empty());
  const std::string pts = m[1];
  EXPECT_EQ(std::count(pts.begin(), pts.end(), ','), 2);
}

TEST(SvgPlotTest, NiceTicksOf0To1AreSixAtSteps02) {
  const std::vector<double> t = NiceTicks(0.0, 1.0, 5);
  ASSERT_EQ(t.size(), 6u);
  EXPECT_DOUBLE_EQ(t[1], 0.2);
  EXPECT_NEAR(t[5], 1.0, 1e-12);
  EXPECT_THAT(NiceTicks(-1300.0, -150.0, 5), ::testing::ElementsAre(-1200, -1000, -800, -600, -400, -200));
}

TEST(MarkdownTablesToHtmlTest, PipeTableBoldAndEscapingBecomeOneTableAndAParagraph) {
  const std::string html = MarkdownTablesToHtml("| a | b<c |\n|---|---|\n| **1 (2)** [3] | x & y |\n\nA note.\n");
  EXPECT_EQ(html, "<table>\n<tr><th>a</th><th>b&lt;c</th></tr>\n<tr><td><b>1 (2)</b> [3]</td><td>x &amp; y</td></tr>\n"
                  "</table>\n<p>A note.</p>\n");
}

}  // namespace
}  // namespace vild::exp
