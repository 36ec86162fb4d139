// robomimic: data/demo_i/{obs/<key>, next_obs/<key>, actions, rewards, dones}, mask/<filter_key> (ecosystem.md §4).
#include <algorithm>
#include <cstdlib>
#include <map>

#include "hdf5_isolation.h"
#include "import_common.h"

namespace vild::data {

using import::Fail;

namespace {

// demo_2 before demo_10; names without a number after the numbered ones, by name.
bool DemoOrder(const std::string& a, const std::string& b) {
  auto number = [](const std::string& s) -> long long {
    const size_t u = s.rfind('_');
    if (u == std::string::npos || u + 1 >= s.size()) return -1;
    char* end = nullptr;
    const long long v = std::strtoll(s.c_str() + u + 1, &end, 10);
    return *end == '\0' ? v : -1;
  };
  const long long na = number(a), nb = number(b);
  if ((na < 0) != (nb < 0)) return na >= 0;
  if (na != nb) return na < nb;
  return a < b;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + v[i];
  return s.empty() ? "none" : s;
}

// The float datasets of one step-vector each (shape (T, d) or (T,)) in `group`, by name.
std::vector<std::string> DefaultObsKeys(const h5::File& f, const std::string& group) {
  std::vector<std::string> keys;
  for (const std::string& key : f.List(group)) {
    const std::string name = group + "/" + key;
    if (!f.IsDataset(name) || f.Class(name) != h5::TypeClass::kFloat) continue;
    const size_t rank = f.Dims(name).size();
    if (rank == 1 || rank == 2) keys.push_back(key);
  }
  return keys;
}

// Concatenates the keys of `group` row by row: (T, sum of dims). Sets `widths` (per key).
std::vector<float> ConcatObs(const h5::File& f, const std::string& group, const std::vector<std::string>& keys,
                             int64_t rows, std::vector<int64_t>& widths) {
  std::vector<std::vector<float>> parts;
  widths.clear();
  int64_t total = 0;
  for (const std::string& key : keys) {
    const std::string name = group + "/" + key;
    if (!f.Exists(name)) Fail(f.path(), name + ": missing (obs key '" + key + "')");
    std::vector<hsize_t> dims;
    parts.push_back(f.ReadFloat(name, &dims));
    if (dims.empty() || dims.size() > 2 || static_cast<int64_t>(dims[0]) != rows) {
      Fail(f.path(), name + ": shape " + import::ShapeString(dims) + ", expected (" + std::to_string(rows) +
                         ", d) (one vector per step, as many rows as actions)");
    }
    widths.push_back(dims.size() == 2 ? static_cast<int64_t>(dims[1]) : 1);
    import::CheckFinite(f.path(), name, parts.back(), widths.back(), dims.size() == 2);
    total += widths.back();
  }
  std::vector<float> out(static_cast<size_t>(rows * total));
  int64_t offset = 0;
  for (size_t p = 0; p < parts.size(); ++p) {
    const int64_t w = widths[p];
    for (int64_t t = 0; t < rows; ++t) {
      std::copy_n(parts[p].begin() + static_cast<std::ptrdiff_t>(t * w), w,
                  out.begin() + static_cast<std::ptrdiff_t>(t * total + offset));
    }
    offset += w;
  }
  return out;
}

}  // namespace

namespace {

ImportResult ImportInProcess(const std::string& file, const EnvTarget& env, const RobomimicOptions& options) {
  const h5::File f = h5::File::Open(file);
  if (!f.IsGroup("data")) Fail(file, "data: missing group (not a robomimic file)");
  std::vector<std::string> demos;
  for (const std::string& name : f.List("data")) {
    if (f.IsGroup("data/" + name)) demos.push_back(name);
  }
  std::sort(demos.begin(), demos.end(), DemoOrder);
  if (demos.empty()) Fail(file, "data: no demos (groups data/demo_i)");

  std::vector<std::string> keys = options.obs_keys;
  if (keys.empty()) {
    const std::string group = "data/" + demos[0] + "/obs";
    if (!f.IsGroup(group)) Fail(file, group + ": missing group");
    keys = DefaultObsKeys(f, group);
    if (keys.empty()) {
      Fail(file, group + ": no float keys with one vector per step (" + Join(f.List(group)) + "); name them as obs keys");
    }
  }

  // Demonstrators: one per filter key (demos in none are dropped), or one per demo.
  ImportResult result;
  std::map<std::string, int32_t> k_of_demo;
  std::vector<DemonstratorInfo> infos;
  if (!options.group_by.empty()) {
    std::map<std::string, std::string> group_of_demo;
    for (size_t g = 0; g < options.group_by.size(); ++g) {
      const std::string& key = options.group_by[g];
      if (std::find(options.group_by.begin(), options.group_by.begin() + static_cast<std::ptrdiff_t>(g), key) !=
          options.group_by.begin() + static_cast<std::ptrdiff_t>(g)) {
        Fail(file, "filter key '" + key + "' is given twice");
      }
      const std::string mask = "mask/" + key;
      if (!f.IsDataset(mask)) {
        Fail(file, mask + ": missing (filter keys in the file: " + Join(f.IsGroup("mask") ? f.List("mask") : std::vector<std::string>()) + ")");
      }
      for (const std::string& demo : f.ReadStrings(mask)) {
        if (!std::binary_search(demos.begin(), demos.end(), demo, DemoOrder)) {
          Fail(file, mask + " lists '" + demo + "', which is not a group under data/");
        }
        const auto [it, inserted] = group_of_demo.emplace(demo, mask);
        if (!inserted && it->second != mask) Fail(file, demo + " is in both " + it->second + " and " + mask);
        k_of_demo[demo] = static_cast<int32_t>(g);
      }
      infos.push_back(DemonstratorInfo{key, "", std::nullopt, std::nullopt});
    }
  } else {
    for (size_t i = 0; i < demos.size(); ++i) {
      k_of_demo[demos[i]] = static_cast<int32_t>(i);
      infos.push_back(DemonstratorInfo{demos[i], "", std::nullopt, std::nullopt});
    }
  }

  // next_obs and rewards only when every imported demo has them.
  bool has_next = true, has_rewards = true;
  for (const std::string& demo : demos) {
    if (!k_of_demo.count(demo)) continue;
    const std::string g = "data/" + demo;
    has_rewards = has_rewards && f.Exists(g + "/rewards");
    bool next = f.IsGroup(g + "/next_obs");
    for (const std::string& key : keys) next = next && f.Exists(g + "/next_obs/" + key);
    has_next = has_next && next;
  }
  if (!has_rewards) result.warnings.push_back(file + ": some demos have no rewards, so the dataset has none");

  import::DatasetBuilder builder(env, has_next, has_rewards);
  std::vector<double> returns(infos.size(), 0.0);
  std::vector<int64_t> counts(infos.size(), 0);
  int64_t ungrouped = 0, ungrouped_rows = 0;
  for (const std::string& demo : demos) {
    const std::string g = "data/" + demo;
    int64_t rows = -1;
    const std::vector<float> act = import::ReadMatrix(f, g + "/actions", env.act_dim, "act_dim", env, rows);
    const auto it = k_of_demo.find(demo);
    if (it == k_of_demo.end()) {
      ++ungrouped;
      ungrouped_rows += rows;
      continue;
    }
    if (rows == 0) {
      result.warnings.push_back(file + ": " + g + " has no steps; skipped");
      ++result.dropped_episodes;
      continue;
    }
    std::vector<int64_t> widths;
    const std::vector<float> obs = ConcatObs(f, g + "/obs", keys, rows, widths);
    int64_t width = 0;
    std::string parts;
    for (size_t i = 0; i < keys.size(); ++i) {
      width += widths[i];
      parts += (i ? " + " : "") + keys[i] + " (" + std::to_string(widths[i]) + ")";
    }
    if (width != env.obs_dim) {
      Fail(file, g + "/obs: the keys " + parts + " give " + std::to_string(width) + " values per step; " + env.env_id +
                     " has obs_dim " + std::to_string(env.obs_dim));
    }
    std::vector<float> next;
    if (has_next) next = ConcatObs(f, g + "/next_obs", keys, rows, widths);
    const std::vector<uint8_t> dones = import::ReadFlags(f, g + "/dones", rows);
    std::vector<double> rewards;
    if (has_rewards) rewards = import::ReadPerRow(f, g + "/rewards", rows);
    const bool terminated = dones.back() != 0;
    const int32_t k = it->second;
    for (double r : rewards) returns[static_cast<size_t>(k)] += r;
    ++counts[static_cast<size_t>(k)];
    builder.AddEpisode(k, obs.data(), act.data(), has_next ? next.data() : nullptr,
                       has_rewards ? rewards.data() : nullptr, rows, terminated, !terminated);
  }
  if (ungrouped > 0) {
    result.warnings.push_back(file + ": " + std::to_string(ungrouped) + " demos (" + std::to_string(ungrouped_rows) +
                              " steps) are in none of the filter keys " + Join(options.group_by) + "; dropped");
    result.dropped_episodes += ungrouped;
    result.dropped_rows += ungrouped_rows;
  }
  if (has_rewards) {
    for (size_t k = 0; k < infos.size(); ++k) {
      if (counts[k] > 0) infos[k].true_mean_return = returns[k] / static_cast<double>(counts[k]);
    }
  }
  result.dataset = builder.Finish(std::move(infos), "robomimic:" + file, file);
  return result;
}

}  // namespace

ImportResult ImportRobomimic(const std::string& file, const EnvTarget& env, const RobomimicOptions& options) {
  return h5::ReadIsolated(file, [&] { return ImportInProcess(file, env, options); });
}

}  // namespace vild::data
