// d4rl: one flat HDF5 file (ecosystem.md §4).
#include <cmath>
#include <cstdio>
#include <map>

#include "hdf5_isolation.h"
#include "import_common.h"

namespace vild::data {

using import::Fail;

namespace {

std::string IdName(double v) { return "id_" + import::Num(v); }

}  // namespace

namespace {

ImportResult ImportInProcess(const std::string& file, const EnvTarget& env, const D4rlOptions& options) {
  const h5::File f = h5::File::Open(file);
  int64_t n = -1;
  const std::vector<float> obs = import::ReadMatrix(f, "observations", env.obs_dim, "obs_dim", env, n);
  if (n == 0) Fail(file, "observations: no rows");
  const std::vector<float> act = import::ReadMatrix(f, "actions", env.act_dim, "act_dim", env, n);
  const std::vector<double> rewards = import::ReadPerRow(f, "rewards", n);
  const std::vector<uint8_t> terminals = import::ReadFlags(f, "terminals", n);
  const bool has_timeouts = f.Exists("timeouts");
  const std::vector<uint8_t> timeouts = has_timeouts ? import::ReadFlags(f, "timeouts", n) : std::vector<uint8_t>();
  const bool has_next = f.Exists("next_observations");
  const std::vector<float> next =
      has_next ? import::ReadMatrix(f, "next_observations", env.obs_dim, "obs_dim", env, n) : std::vector<float>();
  std::vector<double> ids;
  if (!options.id_key.empty()) {
    if (!f.Exists(options.id_key)) Fail(file, options.id_key + ": missing dataset (the demonstrator id key)");
    ids = import::ReadPerRow(f, options.id_key, n);
    for (size_t i = 0; i < ids.size(); ++i) {
      if (ids[i] != std::floor(ids[i]) || ids[i] < 0 || ids[i] > 2147483647.0) {
        Fail(file, options.id_key + "[" + std::to_string(i) + "]: " + import::Num(ids[i]) +
                       " is not a demonstrator id (an integer >= 0)");
      }
    }
  }

  // Episodes end on a row with terminals or timeouts set.
  struct Episode {
    int64_t begin, end;
    bool terminated, truncated;
  };
  std::vector<Episode> episodes;
  int64_t begin = 0;
  for (int64_t i = 0; i < n; ++i) {
    const auto u = static_cast<size_t>(i);
    const bool term = terminals[u] != 0, trunc = has_timeouts && timeouts[u] != 0;
    if (!term && !trunc) continue;
    episodes.push_back({begin, i + 1, term, trunc});
    begin = i + 1;
  }
  ImportResult result;
  if (begin < n) {
    const std::string what = "the last " + std::to_string(n - begin) + " rows (" + import::Rows(begin, n) +
                             ") have no terminals" + (has_timeouts ? "/timeouts" : "") + " flag: the final episode has no end";
    if (options.strict) Fail(file, what);
    result.warnings.push_back(file + ": " + what + "; dropped");
    result.dropped_rows = n - begin;
    result.dropped_episodes = 1;
  }
  if (episodes.empty()) Fail(file, "no episode ends (terminals/timeouts) at all, so no complete episode");

  // Demonstrators: the distinct ids in ascending order, or one per episode.
  std::map<double, int32_t> k_of_id;
  std::vector<DemonstratorInfo> infos;
  if (!ids.empty()) {
    for (const Episode& e : episodes) {
      const double id = ids[static_cast<size_t>(e.begin)];
      for (int64_t i = e.begin; i < e.end; ++i) {
        if (ids[static_cast<size_t>(i)] != id) {
          Fail(file, options.id_key + "[" + std::to_string(i) + "]: " + import::Num(ids[static_cast<size_t>(i)]) +
                         " inside an episode (" + import::Rows(e.begin, e.end) + ") whose first row has " +
                         import::Num(id) + ": an episode belongs to one demonstrator");
        }
      }
      k_of_id.emplace(id, 0);
    }
    int32_t k = 0;
    for (auto& [id, kk] : k_of_id) {
      kk = k++;
      infos.push_back(DemonstratorInfo{IdName(id), "", std::nullopt, std::nullopt});
    }
  }

  import::DatasetBuilder builder(env, has_next, true);
  const auto od = static_cast<size_t>(env.obs_dim), ad = static_cast<size_t>(env.act_dim);
  std::vector<double> returns(infos.size(), 0.0);
  std::vector<int64_t> counts(infos.size(), 0);
  for (size_t e = 0; e < episodes.size(); ++e) {
    const Episode& ep = episodes[e];
    const auto b = static_cast<size_t>(ep.begin);
    int32_t k = static_cast<int32_t>(e);
    if (!ids.empty()) {
      k = k_of_id.at(ids[b]);
    } else {
      infos.push_back(DemonstratorInfo{"episode_" + std::to_string(e), "", std::nullopt, std::nullopt});
      returns.push_back(0.0);
      counts.push_back(0);
    }
    for (int64_t i = ep.begin; i < ep.end; ++i) returns[static_cast<size_t>(k)] += rewards[static_cast<size_t>(i)];
    ++counts[static_cast<size_t>(k)];
    builder.AddEpisode(k, &obs[b * od], &act[b * ad], has_next ? &next[b * od] : nullptr, &rewards[b],
                       ep.end - ep.begin, ep.terminated, ep.truncated);
  }
  for (size_t k = 0; k < infos.size(); ++k) infos[k].true_mean_return = returns[k] / static_cast<double>(counts[k]);
  result.dataset = builder.Finish(std::move(infos), "d4rl:" + file, file);
  return result;
}

}  // namespace

ImportResult ImportD4rl(const std::string& file, const EnvTarget& env, const D4rlOptions& options) {
  return h5::ReadIsolated(file, [&] { return ImportInProcess(file, env, options); });
}

}  // namespace vild::data
