// minari: main_data.hdf5 with groups episode_i (ecosystem.md §4).
#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "hdf5_isolation.h"
#include "import_common.h"

namespace vild::data {

using import::Fail;

namespace {

std::string MainDataFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;
  for (const char* candidate : {"main_data.hdf5", "data/main_data.hdf5"}) {
    const fs::path p = fs::path(path) / candidate;
    if (fs::is_regular_file(p, ec)) return p.string();
  }
  throw DatasetError(path + ": a Minari dataset directory holds main_data.hdf5 or data/main_data.hdf5; found neither");
}

// The number i of "episode_i", or -1.
long long EpisodeNumber(const std::string& name) {
  const std::string prefix = "episode_";
  if (name.compare(0, prefix.size(), prefix) != 0 || name.size() == prefix.size()) return -1;
  char* end = nullptr;
  const long long v = std::strtoll(name.c_str() + prefix.size(), &end, 10);
  return *end == '\0' && v >= 0 ? v : -1;
}

}  // namespace

namespace {

ImportResult ImportInProcess(const std::string& path, const EnvTarget& env, const MinariOptions& options) {
  const std::string file = MainDataFile(path);
  const h5::File f = h5::File::Open(file);
  std::vector<std::pair<long long, std::string>> groups;
  for (const std::string& name : f.List("/")) {
    const long long i = EpisodeNumber(name);
    if (i >= 0 && f.IsGroup(name)) groups.emplace_back(i, name);
  }
  std::sort(groups.begin(), groups.end());
  if (groups.empty()) Fail(file, "no episode_i groups (not a Minari main_data.hdf5)");

  ImportResult result;
  import::DatasetBuilder builder(env, true, true);
  std::vector<DemonstratorInfo> infos;
  double total_return = 0.0;
  int64_t imported = 0, unended = 0;
  for (const auto& [number, g] : groups) {
    if (f.IsGroup(g + "/observations")) {
      Fail(file, g + "/observations: a group (a Dict observation space); only flat Box observations are supported");
    }
    int64_t steps = -1;
    const std::vector<float> act = import::ReadMatrix(f, g + "/actions", env.act_dim, "act_dim", env, steps);
    if (steps == 0) {
      result.warnings.push_back(file + ": " + g + " has no steps; skipped");
      ++result.dropped_episodes;
      continue;
    }
    int64_t obs_rows = -1;
    const std::vector<float> obs = import::ReadMatrix(f, g + "/observations", env.obs_dim, "obs_dim", env, obs_rows);
    if (obs_rows != steps + 1) {
      Fail(file, g + "/observations: " + std::to_string(obs_rows) + " rows, expected " + std::to_string(steps + 1) +
                     " (one more than actions: the initial observation)");
    }
    const std::vector<double> rewards = import::ReadPerRow(f, g + "/rewards", steps);
    const std::vector<uint8_t> term = import::ReadFlags(f, g + "/terminations", steps);
    const std::vector<uint8_t> trunc = import::ReadFlags(f, g + "/truncations", steps);
    for (int64_t t = 0; t + 1 < steps; ++t) {
      const auto u = static_cast<size_t>(t);
      if (term[u] || trunc[u]) {
        Fail(file, g + (term[u] ? "/terminations[" : "/truncations[") + std::to_string(t) +
                       "]: set before the episode's last step (" + std::to_string(steps - 1) + ")");
      }
    }
    bool terminated = term.back() != 0, truncated = trunc.back() != 0;
    if (!terminated && !truncated) {
      truncated = true;  // the recording stopped: the episode was cut
      ++unended;
    }
    const auto od = static_cast<size_t>(env.obs_dim);
    const int32_t k = options.single_demonstrator ? 0 : static_cast<int32_t>(imported);
    builder.AddEpisode(k, obs.data(), act.data(), obs.data() + od, rewards.data(), steps, terminated, truncated);
    double ret = 0.0;
    for (double r : rewards) ret += r;
    total_return += ret;
    if (!options.single_demonstrator) infos.push_back(DemonstratorInfo{g, "", std::nullopt, ret});
    ++imported;
  }
  if (unended > 0) {
    result.warnings.push_back(file + ": " + std::to_string(unended) +
                              " episodes end with neither terminations nor truncations set; taken as truncated");
  }
  if (options.single_demonstrator) {
    std::filesystem::path dir(path);
    if (!dir.has_filename()) dir = dir.parent_path();
    const std::string name = std::filesystem::is_directory(path) ? dir.filename().string() : import::Stem(file);
    infos.push_back(DemonstratorInfo{name, "", std::nullopt,
                                     imported > 0 ? std::optional<double>(total_return / static_cast<double>(imported))
                                                  : std::nullopt});
  }
  result.dataset = builder.Finish(std::move(infos), "minari:" + path, file);
  return result;
}

}  // namespace

ImportResult ImportMinari(const std::string& path, const EnvTarget& env, const MinariOptions& options) {
  return h5::ReadIsolated(path, [&] { return ImportInProcess(path, env, options); });
}

}  // namespace vild::data
