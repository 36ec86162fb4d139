// vild-h5: the VILD authors' per-demonstrator files (vild_method.md §2.8, environments.md §8).
#include <algorithm>
#include <cmath>
#include <regex>

#include "hdf5_isolation.h"
#include "import_common.h"

namespace vild::data {

using import::Fail;

VildFileName ParseVildFileName(const std::string& path) {
  VildFileName out;
  out.name = import::Stem(path);
  static const std::regex kPattern(R"(_TRAJ-N\d+_(normal|SDNTN|heuristic)(\d+(\.\d+)?)$)");
  std::smatch m;
  if (std::regex_search(out.name, m, kPattern)) {
    const std::string noise = m[1].str();
    out.noise_type = noise == "normal" ? "gaussian" : noise == "SDNTN" ? "tsd" : "pd-gain";
    out.noise_level = std::stod(m[2].str());
  }
  return out;
}

std::vector<std::string> SortVildFiles(std::vector<std::string> files) {
  const bool all_levels = std::all_of(files.begin(), files.end(),
                                      [](const std::string& f) { return ParseVildFileName(f).noise_level.has_value(); });
  if (all_levels) {
    std::stable_sort(files.begin(), files.end(), [](const std::string& a, const std::string& b) {
      const double la = *ParseVildFileName(a).noise_level, lb = *ParseVildFileName(b).noise_level;
      return la != lb ? la < lb : a < b;
    });
  } else {
    std::sort(files.begin(), files.end());
  }
  return files;
}

namespace {

struct VildFile {
  std::vector<float> states, actions;
  std::vector<double> rewards;  // empty when the file has none
  std::vector<uint8_t> masks;
  int64_t rows = 0;
};

VildFile ReadVildFile(const std::string& path, const EnvTarget& env) {
  const h5::File f = h5::File::Open(path);
  VildFile v;
  v.rows = -1;
  v.states = import::ReadMatrix(f, "expert_states", env.obs_dim, "obs_dim", env, v.rows);
  if (v.rows == 0) Fail(path, "expert_states: no rows");
  v.actions = import::ReadMatrix(f, "expert_actions", env.act_dim, "act_dim", env, v.rows);
  v.masks = import::ReadFlags(f, "expert_masks", v.rows);
  if (f.Exists("expert_rewards")) v.rewards = import::ReadPerRow(f, "expert_rewards", v.rows);
  if (v.masks.back() != 0) {
    Fail(path, "expert_masks[" + std::to_string(v.rows - 1) +
                   "]: 1 on the last row, so the last episode has no end (mask 0 marks an episode's last row)");
  }
  return v;
}

}  // namespace

ImportResult ImportVildH5(const std::vector<std::string>& files, const EnvTarget& env, const VildH5Options& options) {
  if (files.empty()) throw DatasetError("vild-h5 import: no input files");
  std::vector<VildFile> data;
  bool all_rewards = true;
  for (const std::string& path : files) {
    data.push_back(h5::ReadIsolated(path, [&] { return ReadVildFile(path, env); }));
    all_rewards = all_rewards && !data.back().rewards.empty();
  }
  ImportResult result;
  if (!all_rewards) {
    for (size_t k = 0; k < files.size(); ++k) {
      if (data[k].rewards.empty()) {
        result.warnings.push_back(files[k] + ": no expert_rewards, so the dataset has no rewards");
      }
    }
  }
  import::DatasetBuilder builder(env, options.realign, all_rewards);
  std::vector<DemonstratorInfo> infos;
  const auto od = static_cast<size_t>(env.obs_dim), ad = static_cast<size_t>(env.act_dim);
  for (size_t k = 0; k < files.size(); ++k) {
    const VildFile& v = data[k];
    const VildFileName name = ParseVildFileName(files[k]);
    DemonstratorInfo info{name.name, name.noise_type, name.noise_level, std::nullopt};
    int64_t episodes = 0, dropped_rows = 0, dropped_episodes = 0;
    double total_return = 0.0;
    int64_t begin = 0;
    for (int64_t i = 0; i < v.rows; ++i) {
      if (v.masks[static_cast<size_t>(i)] != 0) continue;
      const int64_t end = i + 1, length = end - begin;
      ++episodes;
      if (!v.rewards.empty()) {
        for (int64_t j = begin; j < end; ++j) total_return += v.rewards[static_cast<size_t>(j)];
      }
      // The time limit cut the episode when it lasted exactly max_episode_steps env steps.
      const bool truncated = env.max_episode_steps > 0 && length == env.max_episode_steps;
      const auto b = static_cast<size_t>(begin);
      const double* rewards = v.rewards.empty() ? nullptr : v.rewards.data();
      if (!options.realign) {
        builder.AddEpisode(static_cast<int32_t>(k), &v.states[b * od], &v.actions[b * ad], nullptr,
                           rewards ? rewards + b : nullptr, length, !truncated, truncated);
      } else if (length >= 2) {
        // Row j holds (s_{j+1}, a_j): pair a_j (j >= 1) with the stored state of row j-1, s' = row j's state.
        builder.AddEpisode(static_cast<int32_t>(k), &v.states[b * od], &v.actions[(b + 1) * ad],
                           &v.states[(b + 1) * od], rewards ? rewards + b + 1 : nullptr, length - 1, !truncated,
                           truncated);
        ++dropped_rows;
      } else {
        dropped_rows += length;
        ++dropped_episodes;
      }
      begin = end;
    }
    if (!v.rewards.empty()) info.true_mean_return = total_return / static_cast<double>(episodes);
    if (options.realign) {
      std::string w = files[k] + ": realigned: dropped the first action of each of " + std::to_string(episodes) +
                      " episodes";
      if (dropped_episodes > 0) w += " (" + std::to_string(dropped_episodes) + " one-row episodes dropped whole)";
      result.warnings.push_back(w);
    }
    result.dropped_rows += dropped_rows;
    result.dropped_episodes += dropped_episodes;
    infos.push_back(std::move(info));
  }
  std::string source = std::string("vild-h5") + (options.realign ? " (realigned)" : "") + ":";
  for (size_t k = 0; k < files.size(); ++k) source += (k ? "," : "") + files[k];
  result.dataset = builder.Finish(std::move(infos), source, files.size() == 1 ? files[0] : "vild-h5 import");
  return result;
}

}  // namespace vild::data
