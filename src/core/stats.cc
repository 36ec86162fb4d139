#include "vild/core/stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

namespace vild {

namespace {

std::vector<double> AverageRanks(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  std::vector<double> rank(v.size());
  for (size_t i = 0; i < order.size();) {
    size_t j = i;
    while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
    const double r = 0.5 * static_cast<double>(i + j) + 1.0;  // ties share their mean rank
    for (size_t t = i; t <= j; ++t) rank[order[t]] = r;
    i = j + 1;
  }
  return rank;
}

// The regularized incomplete beta function I_x(a, b) by its continued fraction (Lentz's method).
double BetaContinuedFraction(double a, double b, double x) {
  const double tiny = 1e-300;
  double c = 1.0, d = 1.0 - (a + b) * x / (a + 1.0);
  if (std::abs(d) < tiny) d = tiny;
  d = 1.0 / d;
  double h = d;
  for (int m = 1; m <= 300; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((a + m2 - 1.0) * (a + m2));
    d = 1.0 + aa * d;
    c = 1.0 + aa / c;
    if (std::abs(d) < tiny) d = tiny;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    h *= d * c;
    aa = -(a + m) * (a + b + m) * x / ((a + m2) * (a + m2 + 1.0));
    d = 1.0 + aa * d;
    c = 1.0 + aa / c;
    if (std::abs(d) < tiny) d = tiny;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-15) break;
  }
  return h;
}

double RegularizedBeta(double a, double b, double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) + a * std::log(x) +
                                b * std::log1p(-x));
  if (x < (a + 1.0) / (a + b + 2.0)) return front * BetaContinuedFraction(a, b, x) / a;
  return 1.0 - front * BetaContinuedFraction(b, a, 1.0 - x) / b;
}

}  // namespace

MeanSe MeanAndStandardError(const std::vector<double>& v) {
  MeanSe r;
  r.n = static_cast<int>(v.size());
  if (v.empty()) return {NAN, NAN, 0};
  r.mean = std::accumulate(v.begin(), v.end(), 0.0) / r.n;
  if (r.n < 2) {
    r.se = NAN;
    return r;
  }
  double ss = 0.0;
  for (double x : v) ss += (x - r.mean) * (x - r.mean);
  r.se = std::sqrt(ss / (r.n - 1)) / std::sqrt(static_cast<double>(r.n));
  return r;
}

double StudentTCdf(double t, double dof) {
  if (std::isinf(t)) return t > 0 ? 1.0 : 0.0;
  const double tail = 0.5 * RegularizedBeta(0.5 * dof, 0.5, dof / (dof + t * t));  // P(T > |t|)
  return t >= 0 ? 1.0 - tail : tail;
}

double StudentTTestP(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) return NAN;
  const MeanSe ma = MeanAndStandardError(a), mb = MeanAndStandardError(b);
  const double na = ma.n, nb = mb.n;
  const double va = ma.se * ma.se * na, vb = mb.se * mb.se * nb;  // sample variances
  const double dof = na + nb - 2.0;
  const double pooled = ((na - 1.0) * va + (nb - 1.0) * vb) / dof;
  const double denom = std::sqrt(pooled * (1.0 / na + 1.0 / nb));
  if (denom == 0.0) return ma.mean == mb.mean ? 1.0 : 0.0;
  const double t = (ma.mean - mb.mean) / denom;
  return 2.0 * (1.0 - StudentTCdf(std::abs(t), dof));
}

double WelchTTestP(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() < 2 || b.size() < 2) return NAN;
  const MeanSe ma = MeanAndStandardError(a), mb = MeanAndStandardError(b);
  const double qa = ma.se * ma.se, qb = mb.se * mb.se;  // var / n
  if (qa + qb == 0.0) return ma.mean == mb.mean ? 1.0 : 0.0;
  const double t = (ma.mean - mb.mean) / std::sqrt(qa + qb);
  const double dof = (qa + qb) * (qa + qb) / (qa * qa / (ma.n - 1) + qb * qb / (mb.n - 1));
  return 2.0 * (1.0 - StudentTCdf(std::abs(t), dof));
}

double InterquartileMean(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  // scipy.stats.trim_mean(v, 0.25) cuts int(0.25 n) values from each end (rliable's IQM).
  const size_t cut = v.size() / 4;
  double sum = 0.0;
  for (size_t i = cut; i < v.size() - cut; ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - 2 * cut);
}

Interval StratifiedBootstrapIqmCi(const std::vector<std::vector<double>>& strata, int reps, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<double> stats;
  stats.reserve(static_cast<size_t>(std::max(reps, 0)));
  std::vector<double> sample;
  for (int r = 0; r < reps; ++r) {
    sample.clear();
    for (const std::vector<double>& s : strata) {
      if (s.empty()) continue;
      std::uniform_int_distribution<size_t> pick(0, s.size() - 1);
      for (size_t i = 0; i < s.size(); ++i) sample.push_back(s[pick(rng)]);
    }
    if (!sample.empty()) stats.push_back(InterquartileMean(sample));
  }
  if (stats.empty()) return {NAN, NAN};
  std::sort(stats.begin(), stats.end());
  const auto at = [&](double q) {  // linear interpolation between order statistics (numpy's default percentile)
    const double pos = q * static_cast<double>(stats.size() - 1);
    const size_t i = static_cast<size_t>(pos);
    const double f = pos - static_cast<double>(i);
    return i + 1 < stats.size() ? stats[i] * (1.0 - f) + stats[i + 1] * f : stats[i];
  };
  return {at(0.025), at(0.975)};
}

double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) return NAN;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) return NAN;  // ranks of NaNs mean nothing
  }
  const std::vector<double> rx = AverageRanks(x), ry = AverageRanks(y);
  const double n = static_cast<double>(x.size());
  const double mx = std::accumulate(rx.begin(), rx.end(), 0.0) / n, my = std::accumulate(ry.begin(), ry.end(), 0.0) / n;
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t i = 0; i < rx.size(); ++i) {
    sxy += (rx[i] - mx) * (ry[i] - my);
    sxx += (rx[i] - mx) * (rx[i] - mx);
    syy += (ry[i] - my) * (ry[i] - my);
  }
  if (sxx == 0 || syy == 0) return NAN;
  return sxy / std::sqrt(sxx * syy);
}

}  // namespace vild
