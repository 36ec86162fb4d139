#pragma once
// Demonstrations of K demonstrators of unknown quality: VILD's input (vild_method.md §2.8).
// Rows are transitions (s, u, k) grouped by demonstrator (k = 0 first, each block contiguous, episodes
// contiguous inside it), so VILD's importance sampling can draw inside one demonstrator's block.

#include <cmath>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace vild::data {

// Bad or inconsistent demonstration data. The message names the file, the dataset (field) and the index.
class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DemonstratorInfo {
  std::string name;                        // e.g. "gaussian_0.25", "demo_12", "better"
  std::string noise_type;                  // "gaussian" | "tsd" | "pd-gain" | "" (unknown)
  std::optional<double> noise_level;       // sigma_k when known
  std::optional<double> true_mean_return;  // mean true return of its episodes when known (reports only)
};

struct DatasetMeta {
  std::string env_id;               // registry id the data belong to
  int64_t obs_dim = 0;
  int64_t act_dim = 0;
  std::string source;               // where it came from: "vild generate ...", "d4rl:<file>", ...
  std::string generator_version;    // "" for imported data
  std::optional<uint64_t> seed;     // generator seed when generated
};

struct IndexRange {
  int64_t begin = 0;  // first row
  int64_t end = 0;    // one past the last row
  int64_t size() const { return end - begin; }
};

// Per-demonstrator summary, computed from the rows (the `vild data info` table, Table 1/2 of the paper).
struct DemonstratorStats {
  int64_t pairs = 0;
  int64_t episodes = 0;
  double mean_return = NAN;  // over complete episodes; NaN without rewards
  double std_return = NAN;   // population std
  double min_return = NAN;
  double max_return = NAN;
  std::vector<double> action_min;  // (act_dim)
  std::vector<double> action_max;  // (act_dim)
};

struct Dataset {
  DatasetMeta meta;
  std::vector<DemonstratorInfo> demonstrators;  // (K)

  // Per transition, row-major. N = demonstrator.size().
  std::vector<float> observations;       // (N, obs_dim) s_t
  std::vector<float> actions;            // (N, act_dim) u_t: the executed (noisy) action, unclipped
  std::vector<float> next_observations;  // (N, obs_dim) s_{t+1}, or empty when unknown
  std::vector<int32_t> demonstrator;     // (N) k in [0, K)
  std::vector<int32_t> episode;          // (N) global episode index, contiguous, increasing
  std::vector<int32_t> step;             // (N) t within the episode: 0, 1, ...
  std::vector<uint8_t> terminated;       // (N) 1 on an episode's last row if it ended by the MDP
  std::vector<uint8_t> truncated;        // (N) 1 on an episode's last row if it was cut (time limit)
  std::vector<double> rewards;           // (N) true rewards, or empty when unknown

  int64_t size() const { return static_cast<int64_t>(demonstrator.size()); }
  int64_t num_demonstrators() const { return static_cast<int64_t>(demonstrators.size()); }
  bool has_next_observations() const { return !next_observations.empty(); }
  bool has_rewards() const { return !rewards.empty(); }

  // Checks everything the loaders promise: shapes, finite values, ids in range and contiguous, no empty
  // demonstrator, every episode ends (terminated or truncated on its last row, nowhere else), steps count
  // 0, 1, ... Throws DatasetError "<source>: <field>[<row>]: <problem>".
  void Validate(const std::string& source) const;
  // Validate, plus the env's dims: "<source>: obs_dim 17 does not match Ant-v2 (111)".
  void ValidateFor(const std::string& env_id, int64_t env_obs_dim, int64_t env_act_dim,
                   const std::string& source) const;

  // The rows of each demonstrator (valid after Validate): (K).
  std::vector<IndexRange> DemonstratorRanges() const;
  std::vector<DemonstratorStats> ComputeStats() const;
};

// Builds a dataset from rows in any order: a stable sort by (k, episode) and renumbering of the episodes
// 0, 1, ... in that order. Used by the importers, whose sources may interleave demonstrators.
void SortByDemonstrator(Dataset& dataset);

// One demonstrator per episode (the paper's K = N when demonstrators are unknown, §1.7; the reference's
// --demo_split_k). Each keeps its original demonstrator's name (suffixed "/ep<e>") and noise metadata, and
// its own episode return as true_mean_return when rewards are known. Requires a valid dataset.
Dataset SplitByEpisode(const Dataset& dataset);

// Each action paired with the state after it, (s_{t+1}, u_t), as the reference code's Pendulum and LunarLander
// files are (its generators' off-by-one, vild_method.md §4.1): for reproducing results made from those files.
// observations become next_observations (which stay); requires them and a valid dataset, else throws DatasetError
// naming `source` (the file).
Dataset PairWithNextState(const Dataset& dataset, const std::string& source);

// Native format (HDF5, see docs/datasets.md). Save writes `<path>.tmp` and renames it into place.
void SaveDataset(const Dataset& dataset, const std::string& path);
// Loads and validates; every error names the file, the dataset and the index.
Dataset LoadDataset(const std::string& path);

// HDF5 files (LoadDataset and the importers) are read in a forked child first, so that a damaged file that
// crashes or hangs libhdf5 ends in a DatasetError naming it instead of taking this process down
// (docs/reliability.md). On by default; off also with VILD_HDF5_IN_PROCESS=1. The fuzz targets turn it off.
void SetHdf5Isolation(bool enabled);
bool Hdf5IsolationEnabled();

}  // namespace vild::data
