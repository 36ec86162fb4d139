#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <vector>

#include "vild/data/dataset.h"

namespace vild::data {

namespace {

[[noreturn]] void Fail(const std::string& source, const std::string& message) {
  throw DatasetError(source + ": " + message);
}

std::string NonFiniteName(double v) {
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "inf" : "-inf";
}

std::string Rows(int64_t begin, int64_t end) {
  return "rows " + std::to_string(begin) + ".." + std::to_string(end - 1);
}

// `values` must hold rows x cols entries (or none, when `optional`).
void CheckSize(const std::string& source, const char* field, size_t actual, int64_t rows, int64_t cols,
               const char* cols_name, bool optional) {
  const auto expected = static_cast<size_t>(rows * cols);
  if (actual == expected || (optional && actual == 0)) return;
  std::string want = cols_name != nullptr ? "N x " + std::string(cols_name) + " = " + std::to_string(rows) + " x " +
                                                std::to_string(cols) + " = " + std::to_string(expected)
                                          : "N = " + std::to_string(rows);
  if (optional) want += " (or none)";
  Fail(source, std::string(field) + " has " + std::to_string(actual) + " values, expected " + want);
}

template <typename T>
void CheckFinite(const std::string& source, const char* field, const std::vector<T>& values, int64_t cols) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) continue;
    const auto row = static_cast<int64_t>(i) / cols, col = static_cast<int64_t>(i) % cols;
    std::string where = std::string(field) + "[" + std::to_string(row) + "]";
    if (cols > 1 || std::string(field) != "rewards") where += "[" + std::to_string(col) + "]";
    Fail(source, where + ": " + NonFiniteName(static_cast<double>(values[i])));
  }
}

void CheckFlag(const std::string& source, const char* field, const std::vector<uint8_t>& flags, int64_t row) {
  const uint8_t v = flags[static_cast<size_t>(row)];
  if (v > 1) Fail(source, std::string(field) + "[" + std::to_string(row) + "]: " + std::to_string(v) + " (must be 0 or 1)");
}

}  // namespace

void Dataset::Validate(const std::string& source) const {
  if (meta.obs_dim <= 0) Fail(source, "obs_dim must be > 0, got " + std::to_string(meta.obs_dim));
  if (meta.act_dim <= 0) Fail(source, "act_dim must be > 0, got " + std::to_string(meta.act_dim));
  const int64_t n = size();
  if (n == 0) Fail(source, "no transitions (N = 0)");
  const int64_t k_count = num_demonstrators();
  if (k_count == 0) Fail(source, "no demonstrators listed, but " + std::to_string(n) + " rows");

  CheckSize(source, "observations", observations.size(), n, meta.obs_dim, "obs_dim", false);
  CheckSize(source, "actions", actions.size(), n, meta.act_dim, "act_dim", false);
  CheckSize(source, "next_observations", next_observations.size(), n, meta.obs_dim, "obs_dim", true);
  CheckSize(source, "episode", episode.size(), n, 1, nullptr, false);
  CheckSize(source, "step", step.size(), n, 1, nullptr, false);
  CheckSize(source, "terminated", terminated.size(), n, 1, nullptr, false);
  CheckSize(source, "truncated", truncated.size(), n, 1, nullptr, false);
  CheckSize(source, "rewards", rewards.size(), n, 1, nullptr, true);

  CheckFinite(source, "observations", observations, meta.obs_dim);
  CheckFinite(source, "actions", actions, meta.act_dim);
  CheckFinite(source, "next_observations", next_observations, meta.obs_dim);
  CheckFinite(source, "rewards", rewards, 1);

  // Demonstrator ids: in range, grouped in ascending blocks, none without rows.
  std::vector<int64_t> rows_of(static_cast<size_t>(k_count), 0);
  for (int64_t i = 0; i < n; ++i) {
    const int32_t k = demonstrator[static_cast<size_t>(i)];
    const std::string where = "demonstrator[" + std::to_string(i) + "]: " + std::to_string(k);
    if (k < 0 || k >= k_count) Fail(source, where + " out of range [0, " + std::to_string(k_count) + ")");
    if (i > 0 && k < demonstrator[static_cast<size_t>(i - 1)]) {
      Fail(source, where + " after " + std::to_string(demonstrator[static_cast<size_t>(i - 1)]) +
                       ": rows must be grouped by demonstrator in ascending order (see SortByDemonstrator)");
    }
    ++rows_of[static_cast<size_t>(k)];
  }
  for (int64_t k = 0; k < k_count; ++k) {
    if (rows_of[static_cast<size_t>(k)] == 0) {
      Fail(source, "demonstrator " + std::to_string(k) + " ('" + demonstrators[static_cast<size_t>(k)].name +
                       "') has no rows");
    }
  }

  // Episodes: numbered 0, 1, ... in row order, each inside one demonstrator, steps 0, 1, ..., flags 0/1.
  std::vector<int64_t> starts;
  for (int64_t i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    CheckFlag(source, "terminated", terminated, i);
    CheckFlag(source, "truncated", truncated, i);
    const bool first = i == 0 || episode[u] != episode[u - 1];
    if (first) {
      const int32_t expected = i == 0 ? 0 : episode[u - 1] + 1;
      if (episode[u] != expected) {
        Fail(source, "episode[" + std::to_string(i) + "]: " + std::to_string(episode[u]) + ", expected " +
                         std::to_string(expected) + " (episodes are numbered 0, 1, ... in row order)");
      }
      starts.push_back(i);
      if (step[u] != 0) {
        Fail(source, "step[" + std::to_string(i) + "]: " + std::to_string(step[u]) + ", expected 0 (first row of episode " +
                         std::to_string(episode[u]) + ")");
      }
    } else {
      if (demonstrator[u] != demonstrator[u - 1]) {
        Fail(source, "episode " + std::to_string(episode[u]) + " spans demonstrators " +
                         std::to_string(demonstrator[u - 1]) + " and " + std::to_string(demonstrator[u]) + " (row " +
                         std::to_string(i) + ")");
      }
      if (step[u] != step[u - 1] + 1) {
        Fail(source, "step[" + std::to_string(i) + "]: " + std::to_string(step[u]) + ", expected " +
                         std::to_string(step[u - 1] + 1) + " (episode " + std::to_string(episode[u]) + ")");
      }
    }
  }
  starts.push_back(n);
  for (size_t e = 0; e + 1 < starts.size(); ++e) {
    const int64_t begin = starts[e], end = starts[e + 1];
    const std::string name = "episode " + std::to_string(e) + " (" + Rows(begin, end) + ")";
    for (int64_t i = begin; i + 1 < end; ++i) {
      const auto u = static_cast<size_t>(i);
      if (terminated[u] || truncated[u]) {
        Fail(source, std::string(terminated[u] ? "terminated" : "truncated") + "[" + std::to_string(i) +
                         "]: set inside " + name + ", not on its last row");
      }
    }
    const auto last = static_cast<size_t>(end - 1);
    if (!terminated[last] && !truncated[last]) {
      Fail(source, name + " has no end (neither terminated nor truncated on its last row)");
    }
  }
}

void Dataset::ValidateFor(const std::string& env_id, int64_t env_obs_dim, int64_t env_act_dim,
                          const std::string& source) const {
  Validate(source);
  if (!meta.env_id.empty() && meta.env_id != env_id) {
    Fail(source, "the data are for " + meta.env_id + ", not " + env_id);
  }
  if (meta.obs_dim != env_obs_dim) {
    Fail(source, "obs_dim " + std::to_string(meta.obs_dim) + " does not match " + env_id + " (" +
                     std::to_string(env_obs_dim) + ")");
  }
  if (meta.act_dim != env_act_dim) {
    Fail(source, "act_dim " + std::to_string(meta.act_dim) + " does not match " + env_id + " (" +
                     std::to_string(env_act_dim) + ")");
  }
}

std::vector<IndexRange> Dataset::DemonstratorRanges() const {
  const int64_t k_count = num_demonstrators();
  std::vector<IndexRange> ranges(static_cast<size_t>(k_count));
  std::vector<bool> seen(static_cast<size_t>(k_count), false);
  for (int64_t i = 0; i < size(); ++i) {
    const int32_t k = demonstrator[static_cast<size_t>(i)];
    if (k < 0 || k >= k_count) continue;
    auto& r = ranges[static_cast<size_t>(k)];
    if (!seen[static_cast<size_t>(k)]) {
      r.begin = i;
      seen[static_cast<size_t>(k)] = true;
    }
    r.end = i + 1;
  }
  // A demonstrator without rows gets an empty range where its block would start.
  int64_t next = 0;
  for (int64_t k = 0; k < k_count; ++k) {
    auto& r = ranges[static_cast<size_t>(k)];
    if (!seen[static_cast<size_t>(k)]) r.begin = r.end = next;
    next = r.end;
  }
  return ranges;
}

std::vector<DemonstratorStats> Dataset::ComputeStats() const {
  const std::vector<IndexRange> ranges = DemonstratorRanges();
  std::vector<DemonstratorStats> stats(ranges.size());
  const auto act_dim = static_cast<size_t>(meta.act_dim);
  for (size_t k = 0; k < ranges.size(); ++k) {
    DemonstratorStats& s = stats[k];
    const IndexRange r = ranges[k];
    s.pairs = r.size();
    s.action_min.assign(act_dim, INFINITY);
    s.action_max.assign(act_dim, -INFINITY);
    std::vector<double> returns;
    for (int64_t i = r.begin; i < r.end; ++i) {
      const auto u = static_cast<size_t>(i);
      const bool first = i == r.begin || episode[u] != episode[u - 1];
      if (first) {
        ++s.episodes;
        returns.push_back(0.0);
      }
      if (has_rewards()) returns.back() += rewards[u];
      for (size_t j = 0; j < act_dim; ++j) {
        const double a = actions[u * act_dim + j];
        s.action_min[j] = std::min(s.action_min[j], a);
        s.action_max[j] = std::max(s.action_max[j], a);
      }
    }
    if (r.size() == 0) {
      s.action_min.assign(act_dim, NAN);
      s.action_max.assign(act_dim, NAN);
    }
    if (has_rewards() && !returns.empty()) {
      const double mean = std::accumulate(returns.begin(), returns.end(), 0.0) / static_cast<double>(returns.size());
      double var = 0.0;
      for (double x : returns) var += (x - mean) * (x - mean);
      s.mean_return = mean;
      s.std_return = std::sqrt(var / static_cast<double>(returns.size()));
      s.min_return = *std::min_element(returns.begin(), returns.end());
      s.max_return = *std::max_element(returns.begin(), returns.end());
    }
  }
  return stats;
}

namespace {

template <typename T>
void PermuteRows(std::vector<T>& values, const std::vector<size_t>& order, size_t cols) {
  if (values.empty()) return;
  std::vector<T> out(values.size());
  for (size_t i = 0; i < order.size(); ++i) {
    std::copy_n(values.begin() + static_cast<std::ptrdiff_t>(order[i] * cols), cols,
                out.begin() + static_cast<std::ptrdiff_t>(i * cols));
  }
  values.swap(out);
}

}  // namespace

void SortByDemonstrator(Dataset& d) {
  const int64_t n = d.size();
  const std::string source = "SortByDemonstrator";
  if (d.meta.obs_dim <= 0 || d.meta.act_dim <= 0) Fail(source, "obs_dim and act_dim must be > 0");
  CheckSize(source, "observations", d.observations.size(), n, d.meta.obs_dim, "obs_dim", false);
  CheckSize(source, "actions", d.actions.size(), n, d.meta.act_dim, "act_dim", false);
  CheckSize(source, "next_observations", d.next_observations.size(), n, d.meta.obs_dim, "obs_dim", true);
  CheckSize(source, "episode", d.episode.size(), n, 1, nullptr, false);
  CheckSize(source, "step", d.step.size(), n, 1, nullptr, false);
  CheckSize(source, "terminated", d.terminated.size(), n, 1, nullptr, false);
  CheckSize(source, "truncated", d.truncated.size(), n, 1, nullptr, false);
  CheckSize(source, "rewards", d.rewards.size(), n, 1, nullptr, true);

  std::vector<size_t> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&d](size_t a, size_t b) {
    if (d.demonstrator[a] != d.demonstrator[b]) return d.demonstrator[a] < d.demonstrator[b];
    return d.episode[a] < d.episode[b];
  });
  const auto obs_dim = static_cast<size_t>(d.meta.obs_dim), act_dim = static_cast<size_t>(d.meta.act_dim);
  PermuteRows(d.observations, order, obs_dim);
  PermuteRows(d.actions, order, act_dim);
  PermuteRows(d.next_observations, order, obs_dim);
  PermuteRows(d.demonstrator, order, 1);
  PermuteRows(d.episode, order, 1);
  PermuteRows(d.step, order, 1);
  PermuteRows(d.terminated, order, 1);
  PermuteRows(d.truncated, order, 1);
  PermuteRows(d.rewards, order, 1);

  // Renumber: a new episode wherever (k, old episode) changes.
  int32_t next = -1;
  int32_t prev_k = 0, prev_e = 0;
  for (size_t i = 0; i < static_cast<size_t>(n); ++i) {
    const int32_t k = d.demonstrator[i], e = d.episode[i];
    if (i == 0 || k != prev_k || e != prev_e) ++next;
    prev_k = k;
    prev_e = e;
    d.episode[i] = next;
  }
}

Dataset SplitByEpisode(const Dataset& dataset) {
  dataset.Validate(dataset.meta.source.empty() ? "SplitByEpisode" : dataset.meta.source);
  Dataset d = dataset;
  d.demonstrators.clear();
  std::vector<double> returns;
  for (int64_t i = 0; i < d.size(); ++i) {
    const auto u = static_cast<size_t>(i);
    const int32_t e = d.episode[u];
    if (static_cast<size_t>(e) == d.demonstrators.size()) {  // first row of episode e
      DemonstratorInfo info = dataset.demonstrators[static_cast<size_t>(dataset.demonstrator[u])];
      info.name += "/ep" + std::to_string(e);
      d.demonstrators.push_back(info);
      returns.push_back(0.0);
    }
    if (d.has_rewards()) returns[static_cast<size_t>(e)] += d.rewards[u];
    d.demonstrator[u] = e;
  }
  if (d.has_rewards()) {
    for (size_t k = 0; k < d.demonstrators.size(); ++k) d.demonstrators[k].true_mean_return = returns[k];
  }
  return d;
}

Dataset PairWithNextState(const Dataset& dataset, const std::string& source) {
  dataset.Validate(source);
  if (!dataset.has_next_observations()) {
    Fail(source, "next_observations: missing, and pairing each action with the next state needs them");
  }
  Dataset d = dataset;
  d.observations = d.next_observations;
  return d;
}

}  // namespace vild::data
