#pragma once
// Importers: demonstrations stored in other projects' layouts (VILD's own per-demonstrator files, D4RL,
// robomimic, Minari, CSV) turned into a validated Dataset. Each maps the source's demonstrator ids and
// episode ends onto the Dataset's k / terminated / truncated as docs/datasets.md describes, and every
// error names the file, the dataset (or line and column) and the row.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "vild/data/dataset.h"

namespace vild::data {

// The env the data are for. The importers check the data's dims against it and use the time limit to tell
// truncated from terminated episodes where the source does not say.
struct EnvTarget {
  std::string env_id;
  int64_t obs_dim = 0;
  int64_t act_dim = 0;
  int64_t max_episode_steps = 0;  // 0: unknown (no episode is then taken to be time-limited)
};
// From the env registry; throws std::invalid_argument listing the known ids for an unknown one.
EnvTarget EnvTargetFor(const std::string& env_id);

struct ImportResult {
  Dataset dataset;                    // validated against the target env
  int64_t dropped_rows = 0;           // rows of the source not imported (see warnings)
  int64_t dropped_episodes = 0;       // episodes of the source not imported
  std::vector<std::string> warnings;  // what was dropped or left out, and why
};

// --- vild-h5: the VILD authors' files, one per demonstrator (vild_method.md §2.8) ---
struct VildH5Options {
  // Their Pendulum/LunarLander files store (s_{t+1}, a_t) in a row. Realigning pairs each action with the
  // state it was taken in: row j of an episode becomes (s = state[j-1], u = action[j], r = reward[j],
  // s' = state[j]); each episode's first action, whose state is not stored, is dropped.
  bool realign = false;
};
// k = index in `files` (the order is kept). Names, noise type and level come from the file names.
ImportResult ImportVildH5(const std::vector<std::string>& files, const EnvTarget& env,
                          const VildH5Options& options = {});

struct VildFileName {
  std::string name;                    // the file stem, e.g. "HalfCheetah-v2_TRAJ-N1000_normal0.25"
  std::string noise_type;              // "gaussian" (normal), "tsd" (SDNTN), "pd-gain" (heuristic) or ""
  std::optional<double> noise_level;   // 0.25
};
VildFileName ParseVildFileName(const std::string& path);
// By noise level when every name carries one (ties by path), else lexicographically by path.
std::vector<std::string> SortVildFiles(std::vector<std::string> files);

// --- d4rl: flat observations/actions/rewards/terminals[/timeouts][/next_observations] ---
struct D4rlOptions {
  std::string id_key;   // dataset holding a demonstrator id per row (e.g. "infos/demonstrator"); "": one per episode
  bool strict = false;  // a trailing episode without terminals/timeouts: error instead of dropping it
};
ImportResult ImportD4rl(const std::string& file, const EnvTarget& env, const D4rlOptions& options = {});

// --- robomimic: data/demo_i/{obs/<key>, actions, rewards, dones}, mask/<filter_key> ---
struct RobomimicOptions {
  std::vector<std::string> obs_keys;  // concatenated in this order; empty: every float key of obs, by name
  std::vector<std::string> group_by;  // filter keys, each one demonstrator; empty: one per demo
};
ImportResult ImportRobomimic(const std::string& file, const EnvTarget& env, const RobomimicOptions& options = {});

// --- minari: main_data.hdf5 with episode_i/{observations (T+1), actions, rewards, terminations, truncations} ---
struct MinariOptions {
  bool single_demonstrator = false;  // all episodes one demonstrator; default: one per episode
};
// `path`: the dataset directory (holding main_data.hdf5 or data/main_data.hdf5) or the file itself.
ImportResult ImportMinari(const std::string& path, const EnvTarget& env, const MinariOptions& options = {});

// --- csv: demonstrator, episode, obs_0.., act_0.., [reward], [terminated], [truncated], [next_obs_0..] ---
struct CsvOptions {
  char delimiter = ',';
};
ImportResult ImportCsv(const std::string& file, const EnvTarget& env, const CsvOptions& options = {});

}  // namespace vild::data
