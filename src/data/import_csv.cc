// csv: one row per transition with a header naming the columns (docs/datasets.md).
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>

#include "import_common.h"

namespace vild::data {

using import::Fail;

namespace {

enum class Role { kDemonstrator, kEpisode, kObs, kAct, kReward, kTerminated, kTruncated, kNextObs };

struct Column {
  Role role;
  int64_t index = 0;  // for obs_i, act_i, next_obs_i
  std::string name;
};

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

std::vector<std::string> Split(const std::string& line, char delimiter) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t pos = line.find(delimiter, start);
    out.push_back(Trim(line.substr(start, pos == std::string::npos ? std::string::npos : pos - start)));
    if (pos == std::string::npos) break;
    start = pos + 1;
  }
  return out;
}

// "obs_12" with prefix "obs_" -> 12; -1 when the name is not prefix + digits.
int64_t Indexed(const std::string& name, const std::string& prefix) {
  if (name.compare(0, prefix.size(), prefix) != 0 || name.size() == prefix.size()) return -1;
  for (size_t i = prefix.size(); i < name.size(); ++i) {
    if (name[i] < '0' || name[i] > '9') return -1;
  }
  if (name.size() - prefix.size() > 9) return -1;
  return std::stoll(name.substr(prefix.size()));
}

class CsvReader {
 public:
  CsvReader(std::string file, const EnvTarget& env) : file_(std::move(file)), env_(env) {}

  [[noreturn]] void FailAt(int64_t line, size_t col, const std::string& message) const {
    std::string where = "line " + std::to_string(line);
    if (col < columns_.size()) where += ", column " + std::to_string(col + 1) + " (" + columns_[col].name + ")";
    Fail(file_, where + ": " + message);
  }

  void ParseHeader(const std::vector<std::string>& names) {
    std::map<std::string, size_t> seen;
    for (size_t c = 0; c < names.size(); ++c) {
      const std::string& name = names[c];
      const std::string where = "line 1, column " + std::to_string(c + 1) + ": ";
      if (name.empty()) Fail(file_, where + "empty column name");
      if (seen.count(name)) {
        Fail(file_, where + "column '" + name + "' appears twice (also column " + std::to_string(seen[name] + 1) + ")");
      }
      seen[name] = c;
      Column col{Role::kObs, 0, name};
      if (name == "demonstrator") {
        col.role = Role::kDemonstrator;
      } else if (name == "episode") {
        col.role = Role::kEpisode;
      } else if (name == "reward") {
        col.role = Role::kReward;
      } else if (name == "terminated") {
        col.role = Role::kTerminated;
      } else if (name == "truncated") {
        col.role = Role::kTruncated;
      } else if ((col.index = Indexed(name, "obs_")) >= 0) {
        col.role = Role::kObs;
      } else if ((col.index = Indexed(name, "act_")) >= 0) {
        col.role = Role::kAct;
      } else if ((col.index = Indexed(name, "next_obs_")) >= 0) {
        col.role = Role::kNextObs;
      } else {
        Fail(file_, where + "unknown column '" + name +
                        "' (known: demonstrator, episode, obs_<i>, act_<i>, reward, terminated, truncated, next_obs_<i>)");
      }
      const int64_t limit = col.role == Role::kAct ? env_.act_dim : env_.obs_dim;
      if ((col.role == Role::kObs || col.role == Role::kAct || col.role == Role::kNextObs) && col.index >= limit) {
        Fail(file_, where + name + " is beyond " + env_.env_id + "'s " + (col.role == Role::kAct ? "act_dim " : "obs_dim ") +
                        std::to_string(limit));
      }
      columns_.push_back(col);
    }
    auto require = [&](const std::string& name) {
      if (!seen.count(name)) Fail(file_, "line 1: missing column '" + name + "'");
    };
    require("demonstrator");
    require("episode");
    for (int64_t i = 0; i < env_.obs_dim; ++i) require("obs_" + std::to_string(i));
    for (int64_t i = 0; i < env_.act_dim; ++i) require("act_" + std::to_string(i));
    has_next_ = seen.count("next_obs_0") > 0;
    if (has_next_) {
      for (int64_t i = 0; i < env_.obs_dim; ++i) {
        if (!seen.count("next_obs_" + std::to_string(i))) {
          Fail(file_, "line 1: missing column 'next_obs_" + std::to_string(i) +
                          "' (next_obs_<i> columns cover 0..obs_dim-1 or are absent)");
        }
      }
    } else {
      for (const Column& c : columns_) {
        if (c.role == Role::kNextObs) Fail(file_, "line 1: missing column 'next_obs_0' (next_obs_<i> columns cover 0..obs_dim-1 or are absent)");
      }
    }
    has_reward_ = seen.count("reward") > 0;
  }

  double Number(const std::string& field, int64_t line, size_t col) const {
    if (field.empty()) FailAt(line, col, "empty");
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(field.c_str(), &end);
    if (end == field.c_str() || *end != '\0') FailAt(line, col, "'" + field + "' is not a number");
    if (std::isnan(v)) FailAt(line, col, "NaN");
    if (!std::isfinite(v)) FailAt(line, col, v > 0 ? "inf" : "-inf");
    return v;
  }

  float Float(const std::string& field, int64_t line, size_t col) const {
    const double v = Number(field, line, col);
    if (std::abs(v) > 3.4028234663852886e38) FailAt(line, col, "'" + field + "' is out of float32 range");
    return static_cast<float>(v);
  }

  int64_t Integer(const std::string& field, int64_t line, size_t col) const {
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(field.c_str(), &end, 10);
    if (field.empty() || end == field.c_str() || *end != '\0' || errno != 0 || v < 0 || v > 2147483647LL) {
      FailAt(line, col, "'" + field + "' is not an integer id >= 0");
    }
    return v;
  }

  bool Flag(const std::string& field, int64_t line, size_t col) const {
    if (field == "1" || field == "true" || field == "True") return true;
    if (field == "0" || field == "false" || field == "False" || field.empty()) return false;
    FailAt(line, col, "'" + field + "' is not a flag (0 or 1)");
  }

  struct Episode {
    int64_t demonstrator = 0, label = 0;
    std::vector<float> obs, act, next;
    std::vector<double> rewards;
    std::vector<int64_t> lines;
    std::vector<uint8_t> terminated, truncated;
  };

  std::vector<Episode> Read(std::istream& in, char delimiter) {
    std::string text;
    int64_t line = 0;
    if (!std::getline(in, text)) Fail(file_, "empty file (expected a header row)");
    ++line;
    if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // UTF-8 BOM
    if (!text.empty() && text.back() == '\r') text.pop_back();
    ParseHeader(Split(text, delimiter));

    std::vector<Episode> episodes;
    std::set<std::pair<int64_t, int64_t>> finished;
    const auto od = static_cast<size_t>(env_.obs_dim), ad = static_cast<size_t>(env_.act_dim);
    std::vector<float> obs(od), act(ad), next(od);
    while (std::getline(in, text)) {
      ++line;
      if (!text.empty() && text.back() == '\r') text.pop_back();
      if (Trim(text).empty()) continue;
      const std::vector<std::string> fields = Split(text, delimiter);
      if (fields.size() != columns_.size()) {
        Fail(file_, "line " + std::to_string(line) + ": " + std::to_string(fields.size()) + " fields, the header has " +
                        std::to_string(columns_.size()));
      }
      int64_t dem = 0, label = 0;
      double reward = 0.0;
      bool term = false, trunc = false;
      for (size_t c = 0; c < columns_.size(); ++c) {
        const Column& col = columns_[c];
        const auto i = static_cast<size_t>(col.index);
        switch (col.role) {
          case Role::kDemonstrator: dem = Integer(fields[c], line, c); break;
          case Role::kEpisode: label = Integer(fields[c], line, c); break;
          case Role::kObs: obs[i] = Float(fields[c], line, c); break;
          case Role::kAct: act[i] = Float(fields[c], line, c); break;
          case Role::kNextObs: next[i] = Float(fields[c], line, c); break;
          case Role::kReward: reward = Number(fields[c], line, c); break;
          case Role::kTerminated: term = Flag(fields[c], line, c); break;
          case Role::kTruncated: trunc = Flag(fields[c], line, c); break;
        }
      }
      if (episodes.empty() || episodes.back().demonstrator != dem || episodes.back().label != label) {
        if (!episodes.empty()) finished.emplace(episodes.back().demonstrator, episodes.back().label);
        if (finished.count({dem, label})) {
          Fail(file_, "line " + std::to_string(line) + ": episode " + std::to_string(label) + " of demonstrator " +
                          std::to_string(dem) + " continues after other rows (an episode's rows must be consecutive)");
        }
        episodes.emplace_back();
        episodes.back().demonstrator = dem;
        episodes.back().label = label;
      }
      Episode& e = episodes.back();
      e.obs.insert(e.obs.end(), obs.begin(), obs.end());
      e.act.insert(e.act.end(), act.begin(), act.end());
      if (has_next_) e.next.insert(e.next.end(), next.begin(), next.end());
      e.rewards.push_back(reward);
      e.lines.push_back(line);
      e.terminated.push_back(term ? 1 : 0);
      e.truncated.push_back(trunc ? 1 : 0);
    }
    if (episodes.empty()) Fail(file_, "no data rows after the header");
    return episodes;
  }

  // A flag may only be set on an episode's last row.
  void CheckFlags(const Episode& e) const {
    for (size_t r = 0; r + 1 < e.lines.size(); ++r) {
      if (!e.terminated[r] && !e.truncated[r]) continue;
      const char* name = e.terminated[r] ? "terminated" : "truncated";
      size_t col = 0;
      while (columns_[col].name != name) ++col;
      FailAt(e.lines[r], col, std::string("set, but the row is not the last of episode ") + std::to_string(e.label) +
                                  " of demonstrator " + std::to_string(e.demonstrator) + " (which ends on line " +
                                  std::to_string(e.lines.back()) + ")");
    }
  }

  bool has_next() const { return has_next_; }
  bool has_reward() const { return has_reward_; }

 private:
  std::string file_;
  EnvTarget env_;
  std::vector<Column> columns_;
  bool has_next_ = false, has_reward_ = false;
};

}  // namespace

ImportResult ImportCsv(const std::string& file, const EnvTarget& env, const CsvOptions& options) {
  std::ifstream in(file);
  if (!in) throw DatasetError(file + ": cannot open");
  CsvReader reader(file, env);
  const std::vector<CsvReader::Episode> episodes = reader.Read(in, options.delimiter);

  // Demonstrators: the distinct ids in ascending order.
  std::map<int64_t, int32_t> k_of_id;
  for (const auto& e : episodes) k_of_id.emplace(e.demonstrator, 0);
  std::vector<DemonstratorInfo> infos;
  int32_t next_k = 0;
  for (auto& [id, k] : k_of_id) {
    k = next_k++;
    infos.push_back(DemonstratorInfo{"demonstrator_" + std::to_string(id), "", std::nullopt, std::nullopt});
  }
  std::vector<double> returns(infos.size(), 0.0);
  std::vector<int64_t> counts(infos.size(), 0);

  import::DatasetBuilder builder(env, reader.has_next(), reader.has_reward());
  for (const auto& e : episodes) {
    reader.CheckFlags(e);
    const bool truncated = e.truncated.back() != 0;
    const bool terminated = e.terminated.back() != 0 || !truncated;
    const int32_t k = k_of_id.at(e.demonstrator);
    for (double r : e.rewards) returns[static_cast<size_t>(k)] += r;
    ++counts[static_cast<size_t>(k)];
    builder.AddEpisode(k, e.obs.data(), e.act.data(), reader.has_next() ? e.next.data() : nullptr, e.rewards.data(),
                       static_cast<int64_t>(e.lines.size()), terminated, truncated);
  }
  if (reader.has_reward()) {
    for (size_t k = 0; k < infos.size(); ++k) infos[k].true_mean_return = returns[k] / static_cast<double>(counts[k]);
  }
  ImportResult result;
  result.dataset = builder.Finish(std::move(infos), "csv:" + file, file);
  return result;
}

}  // namespace vild::data
