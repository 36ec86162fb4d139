#pragma once
// Small statistics shared by the library and the CLI (no LibTorch).

#include <cstdint>
#include <vector>

namespace vild {

// Mean and standard error (sample std / sqrt(n)); SE is NaN for fewer than 2 values, both NaN for none.
struct MeanSe {
  double mean = 0.0;
  double se = 0.0;
  int n = 0;
};
MeanSe MeanAndStandardError(const std::vector<double>& v);

// Two-sided p-value of Student's two-sample t-test with pooled variance (scipy.stats.ttest_ind's default, which
// the paper's bold rule used); NaN when either sample has fewer than 2 values; 1 for two constant equal samples.
double StudentTTestP(const std::vector<double>& a, const std::vector<double>& b);
// Welch's unequal-variance t-test (two-sided), the alternative `vild table --test welch` offers.
double WelchTTestP(const std::vector<double>& a, const std::vector<double>& b);
// P(T <= t) for Student's t with `dof` degrees of freedom.
double StudentTCdf(double t, double dof);

// Interquartile mean (rliable): the mean of the middle 50 % of the values, the quartile rows weighted by their
// fraction; NaN for none.
double InterquartileMean(std::vector<double> v);
// rliable's stratified bootstrap: `reps` resamples, each drawing with replacement inside every stratum (a task's
// runs), the statistic IQM of the pooled resample; the 2.5 % and 97.5 % percentiles. Deterministic in `seed`.
struct Interval {
  double lo = 0.0;
  double hi = 0.0;
};
Interval StratifiedBootstrapIqmCi(const std::vector<std::vector<double>>& strata, int reps, uint64_t seed);

// Spearman rank correlation (average ranks for ties); NaN with fewer than 2 points or a constant input.
double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace vild
