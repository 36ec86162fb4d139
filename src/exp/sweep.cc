// Sweep grids, their jobs and the jobs' status (vild/exp/sweep.h).
#include "vild/exp/sweep.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "vild/core/files.h"
#include "vild/core/yaml_file.h"
#include "vild/exp/progress.h"

namespace vild::exp {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kNoiseTypes = {"gaussian", "tsd", "pd-gain"};

bool SafeName(const std::string& s) {
  return !s.empty() && s != "." && s != ".." &&
         s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-") == std::string::npos;
}

[[noreturn]] void Bad(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}

std::string Scalar(const YAML::Node& n, const std::string& source, const std::string& key) {
  if (!n.IsScalar()) Bad(source, key + ": expected a value, got a " + (n.IsSequence() ? "list" : "map"));
  return n.as<std::string>();
}

std::vector<std::string> StringList(const YAML::Node& n, const std::string& source, const std::string& key) {
  std::vector<std::string> out;
  if (n.IsScalar()) return {n.as<std::string>()};
  if (!n.IsSequence()) Bad(source, key + ": expected a list");
  for (size_t i = 0; i < n.size(); ++i) out.push_back(Scalar(n[i], source, key + "[" + std::to_string(i) + "]"));
  return out;
}

uint64_t ParseSeed(const std::string& text, const std::string& source, const std::string& key) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos || text.size() > 19) {
    Bad(source, key + ": '" + text + "' is not a seed (an integer >= 0)");
  }
  return std::stoull(text);
}

// "1-5", "1,2,3" or a YAML list of either.
std::vector<uint64_t> ParseSeeds(const std::vector<std::string>& items, const std::string& source) {
  std::vector<uint64_t> seeds;
  for (const std::string& item : items) {
    std::stringstream ss(item);
    for (std::string part; std::getline(ss, part, ',');) {
      const size_t dash = part.find('-');
      if (dash == std::string::npos) {
        seeds.push_back(ParseSeed(part, source, "seeds"));
        continue;
      }
      const uint64_t a = ParseSeed(part.substr(0, dash), source, "seeds");
      const uint64_t b = ParseSeed(part.substr(dash + 1), source, "seeds");
      if (b < a || b - a > 10000) Bad(source, "seeds: '" + part + "' is not a range a-b with a <= b");
      for (uint64_t s = a; s <= b; ++s) seeds.push_back(s);
    }
  }
  return seeds;
}

int64_t ParseSteps(const std::string& text, const std::string& source) {
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  const bool m = end != text.c_str() && (*end == 'M' || *end == 'm') && end[1] == '\0';
  const bool k = end != text.c_str() && (*end == 'k' || *end == 'K') && end[1] == '\0';
  const double v = d * (m ? 1e6 : k ? 1e3 : 1.0);
  if (end == text.c_str() || (!m && !k && *end != '\0') || !(v >= 1) || v > 9e15 || v != std::floor(v)) {
    Bad(source, "steps: '" + text + "' is not a positive number of steps (e.g. 1000000, 1e6 or 1M)");
  }
  return static_cast<int64_t>(v);
}

void CheckKeys(const YAML::Node& map, const std::set<std::string>& known, const std::string& source,
               const std::string& where) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      Bad(source, where + "unknown key '" + key + "' (known: " + list + ")");
    }
  }
}

// The last `vild: error:` line of a log ("" if none).
std::string LastError(const std::string& log) {
  std::ifstream in(log);
  std::string error;
  for (std::string line; std::getline(in, line);) {
    const size_t at = line.find("vild: error: ");
    if (at != std::string::npos) error = line.substr(at + 13);
  }
  return error;
}

bool LockedByAnother(const std::string& dir) {
  if (!fs::is_directory(dir) || !fs::exists(dir + "/.vild.lock")) return false;
  try {
    DirLock probe(dir);
    return false;
  } catch (const std::runtime_error&) {
    return true;
  }
}

}  // namespace

std::string LastErrorLine(const std::string& log) { return LastError(log); }

int64_t ParseStepCount(const std::string& text, const std::string& source) { return ParseSteps(text, source); }

std::vector<uint64_t> ParseSeedList(const std::string& spec, const std::string& source) {
  return ParseSeeds({spec}, source);
}

void SweepGrid::Validate(const std::string& source) const {
  if (tasks.empty()) Bad(source, "tasks: none (give at least one env)");
  if (methods.empty()) Bad(source, "methods: none");
  if (seeds.empty()) Bad(source, "seeds: none");
  std::set<std::string> names;
  for (const SweepMethod& m : methods) {
    if (!SafeName(m.name)) Bad(source, "methods: '" + m.name + "' is not a name (letters, digits, . _ -)");
    if (!names.insert(m.name).second) Bad(source, "methods: '" + m.name + "' appears twice (give each a name)");
    if (m.algo.empty()) Bad(source, "methods: '" + m.name + "' has no algo");
  }
  std::set<uint64_t> seen;
  for (uint64_t s : seeds) {
    if (!seen.insert(s).second) Bad(source, "seeds: " + std::to_string(s) + " appears twice");
  }
  std::set<std::string> envs;
  for (const SweepTask& t : tasks) {
    if (!SafeName(t.env)) Bad(source, "tasks: '" + t.env + "' is not an env id");
    if (t.noise.empty()) Bad(source, "tasks: " + t.env + " has no noise types");
    for (const std::string& n : t.noise) {
      if (std::find(kNoiseTypes.begin(), kNoiseTypes.end(), n) == kNoiseTypes.end()) {
        Bad(source, "tasks: " + t.env + ": unknown noise type '" + n + "' (known: gaussian, tsd, pd-gain)");
      }
      if (!envs.insert(t.env + "/" + n).second) Bad(source, "tasks: " + t.env + " " + n + " appears twice");
    }
  }
  if (out_dir.empty()) Bad(source, "out: no output directory");
  if (steps && *steps <= 0) Bad(source, "steps: must be > 0");
}

SweepGrid LoadSweepGrid(const std::string& path) {
  const YAML::Node root = LoadYamlMapping(path, "grid file", "tasks, methods, seeds, ...");
  CheckKeys(root, {"tasks", "methods", "seeds", "data", "out", "steps"}, path, "");
  const fs::path base = fs::path(path).parent_path();
  SweepGrid g;
  try {
    if (root["tasks"]) {
      if (!root["tasks"].IsSequence()) Bad(path, "tasks: expected a list of {env, noise}");
      for (size_t i = 0; i < root["tasks"].size(); ++i) {
        const YAML::Node t = root["tasks"][i];
        const std::string where = "tasks[" + std::to_string(i) + "]";
        if (!t.IsMap()) Bad(path, where + ": expected {env: ID, noise: [TYPES]}");
        CheckKeys(t, {"env", "noise"}, path, where + ": ");
        if (!t["env"]) Bad(path, where + ": no env");
        g.tasks.push_back({Scalar(t["env"], path, where + ".env"),
                           t["noise"] ? StringList(t["noise"], path, where + ".noise") : std::vector<std::string>{"gaussian"}});
      }
    }
    if (root["methods"]) {
      if (!root["methods"].IsSequence()) Bad(path, "methods: expected a list");
      for (size_t i = 0; i < root["methods"].size(); ++i) {
        const YAML::Node m = root["methods"][i];
        const std::string where = "methods[" + std::to_string(i) + "]";
        SweepMethod method;
        if (m.IsScalar()) {
          method.name = method.algo = m.as<std::string>();
        } else if (m.IsMap()) {
          CheckKeys(m, {"name", "algo", "set"}, path, where + ": ");
          if (!m["name"]) Bad(path, where + ": no name");
          method.name = Scalar(m["name"], path, where + ".name");
          method.algo = m["algo"] ? Scalar(m["algo"], path, where + ".algo") : method.name;
          if (m["set"]) method.overrides = StringList(m["set"], path, where + ".set");
        } else {
          Bad(path, where + ": expected a method name or {name, algo, set}");
        }
        g.methods.push_back(method);
      }
    }
    if (root["seeds"]) g.seeds = ParseSeeds(StringList(root["seeds"], path, "seeds"), path);
    if (root["data"]) {
      const fs::path data = Scalar(root["data"], path, "data");
      g.data_dir = fs::absolute(data.is_absolute() ? data : base / data).lexically_normal().string();
    } else {
      g.data_dir = fs::absolute(base / "datasets").lexically_normal().string();
    }
    g.out_dir = root["out"] ? Scalar(root["out"], path, "out") : "runs/" + fs::path(path).stem().string();
    if (root["steps"]) g.steps = ParseSteps(Scalar(root["steps"], path, "steps"), path);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  g.Validate(path);
  return g;
}

std::vector<SweepJob> ExpandJobs(const SweepGrid& grid) {
  std::vector<SweepJob> jobs;
  for (const SweepTask& t : grid.tasks) {
    for (const std::string& noise : t.noise) {
      for (const SweepMethod& m : grid.methods) {
        for (uint64_t seed : grid.seeds) {
          SweepJob j;
          j.env = t.env;
          j.noise = noise;
          j.method = m.name;
          j.algo = m.algo;
          j.overrides = m.overrides;
          j.seed = seed;
          j.id = t.env + "/" + noise + "/" + m.name + "/s" + std::to_string(seed);
          j.demos = (fs::path(grid.data_dir) / (t.env + "_" + noise + ".h5")).string();
          j.run_dir = (fs::path(grid.out_dir) / j.id).string();
          j.log = j.run_dir + ".log";
          jobs.push_back(std::move(j));
        }
      }
    }
  }
  return jobs;
}

std::vector<DataJob> ExpandData(const SweepGrid& grid) {
  std::vector<DataJob> data;
  for (const SweepTask& t : grid.tasks) {
    for (const std::string& noise : t.noise) {
      DataJob d{t.env, noise, (fs::path(grid.data_dir) / (t.env + "_" + noise + ".h5")).string(), {}};
      d.generate = {"data", "generate", "--env", t.env, "--noise", noise, "--seed", "1", "--out", d.path};
      data.push_back(std::move(d));
    }
  }
  return data;
}

const char* JobStateName(JobState s) {
  switch (s) {
    case JobState::kPending: return "pending";
    case JobState::kRunning: return "running";
    case JobState::kInterrupted: return "interrupted";
    case JobState::kDone: return "done";
    case JobState::kFailed: return "failed";
  }
  return "?";
}

JobStatus ReadJobStatus(const SweepJob& job, bool probe_lock) {
  JobStatus s;
  std::error_code ec;
  if (!fs::is_directory(job.run_dir, ec)) {
    s.error = LastError(job.log);
    if (!s.error.empty()) s.state = JobState::kFailed;
    return s;
  }
  try {  // a run that has just started may have neither file yet
    const ProgressLog log = ReadProgressLog(job.run_dir + "/progress.csv");
    s.steps = log.steps;
    if (!log.evals.empty()) s.last_eval = log.evals.back().second;
  } catch (const std::invalid_argument&) {
  }
  try {
    s.total_steps = ReadRunLabels(job.run_dir + "/config.yaml").steps;
  } catch (const std::invalid_argument&) {
  }
  const std::string checkpoint = job.run_dir + "/checkpoint.pt";
  if (fs::exists(job.run_dir + "/report.json", ec)) {
    s.state = JobState::kDone;
  } else if (probe_lock && LockedByAnother(job.run_dir)) {
    s.state = JobState::kRunning;
  } else {
    s.error = LastError(job.log);
    const bool has_checkpoint = fs::exists(checkpoint, ec);
    const bool log_newer = !s.error.empty() &&
                           (!has_checkpoint || fs::last_write_time(job.log, ec) >= fs::last_write_time(checkpoint, ec));
    s.state = log_newer ? JobState::kFailed : has_checkpoint ? JobState::kInterrupted : JobState::kPending;
    if (s.state != JobState::kFailed) s.error.clear();
  }
  return s;
}

std::vector<std::string> TrainArgs(const SweepJob& job, const SweepGrid& grid, int threads, bool resume) {
  std::vector<std::string> a = {"train"};
  if (resume) {
    a.insert(a.end(), {"--resume", job.run_dir});
  } else {
    a.insert(a.end(), {"--algo", job.algo, "--env", job.env, "--demos", job.demos, "--seed", std::to_string(job.seed),
                       "--out", job.run_dir, "--quiet-ranking"});
    for (const std::string& o : job.overrides) a.insert(a.end(), {"--set", o});
  }
  a.insert(a.end(), {"--threads", std::to_string(std::max(1, threads))});
  if (grid.steps) a.insert(a.end(), {"--steps", std::to_string(*grid.steps)});
  return a;
}

}  // namespace vild::exp
