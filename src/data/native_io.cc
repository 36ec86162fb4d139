// The native demonstration file (docs/datasets.md, "Native format"): one HDF5 file, root attributes for the
// metadata, one dataset per Dataset field.
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "h5.h"
#include "hdf5_isolation.h"
#include "vild/data/dataset.h"
#include "vild/env/registry.h"

namespace vild::data {

namespace {

constexpr const char* kFormat = "vild-demos";
constexpr int64_t kFormatVersion = 1;

[[noreturn]] void Fail(const std::string& path, const std::string& message) {
  throw DatasetError(path + ": " + message);
}

std::string DemonstratorsJson(const std::vector<DemonstratorInfo>& demonstrators) {
  nlohmann::json list = nlohmann::json::array();
  for (const DemonstratorInfo& d : demonstrators) {
    nlohmann::json j;
    j["name"] = d.name;
    j["noise_type"] = d.noise_type;
    j["noise_level"] = d.noise_level ? nlohmann::json(*d.noise_level) : nlohmann::json(nullptr);
    j["true_mean_return"] = d.true_mean_return ? nlohmann::json(*d.true_mean_return) : nlohmann::json(nullptr);
    list.push_back(std::move(j));
  }
  return list.dump();
}

std::optional<double> OptionalNumber(const nlohmann::json& entry, const char* key, const std::string& where,
                                     const std::string& path) {
  if (!entry.contains(key) || entry[key].is_null()) return std::nullopt;
  if (!entry[key].is_number()) Fail(path, where + ": '" + key + "' must be a number or null");
  return entry[key].get<double>();
}

std::vector<DemonstratorInfo> ParseDemonstrators(const std::string& text, int64_t expected, const std::string& path) {
  nlohmann::json list;
  try {
    list = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    Fail(path, std::string("attribute 'demonstrators': not valid JSON: ") + e.what());
  }
  if (!list.is_array()) Fail(path, "attribute 'demonstrators': expected a JSON list");
  if (static_cast<int64_t>(list.size()) != expected) {
    Fail(path, "attribute 'demonstrators' lists " + std::to_string(list.size()) + " demonstrators, but num_demonstrators is " +
                   std::to_string(expected));
  }
  std::vector<DemonstratorInfo> out;
  for (size_t k = 0; k < list.size(); ++k) {
    const nlohmann::json& e = list[k];
    const std::string where = "attribute 'demonstrators': entry " + std::to_string(k);
    if (!e.is_object()) Fail(path, where + ": expected an object");
    if (!e.contains("name") || !e["name"].is_string()) Fail(path, where + ": 'name' must be a string");
    DemonstratorInfo d;
    d.name = e["name"].get<std::string>();
    if (e.contains("noise_type") && !e["noise_type"].is_null()) {
      if (!e["noise_type"].is_string()) Fail(path, where + ": 'noise_type' must be a string");
      d.noise_type = e["noise_type"].get<std::string>();
    }
    d.noise_level = OptionalNumber(e, "noise_level", where, path);
    d.true_mean_return = OptionalNumber(e, "true_mean_return", where, path);
    out.push_back(std::move(d));
  }
  return out;
}

std::string ShapeString(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

// A (N, cols) dataset; N is fixed by the first one read (observations).
std::vector<float> ReadMatrix(const h5::File& f, const std::string& name, const char* cols_name, int64_t cols,
                              int64_t& n) {
  std::vector<hsize_t> dims;
  std::vector<float> v = f.ReadFloat(name, &dims);
  const bool rows_ok = n < 0 || (dims.size() == 2 && static_cast<int64_t>(dims[0]) == n);
  if (dims.size() != 2 || static_cast<int64_t>(dims[1]) != cols || !rows_ok) {
    Fail(f.path(), name + ": shape " + ShapeString(dims) + ", expected (" + (n < 0 ? "N" : std::to_string(n)) + ", " +
                       std::to_string(cols) + ") (N, " + cols_name + ")");
  }
  n = static_cast<int64_t>(dims[0]);
  return v;
}

void CheckRows(const h5::File& f, const std::string& name, const std::vector<hsize_t>& dims, int64_t n) {
  if (dims.size() != 1 || static_cast<int64_t>(dims[0]) != n) {
    Fail(f.path(), name + ": shape " + ShapeString(dims) + ", expected (" + std::to_string(n) + ",) (N)");
  }
}

std::vector<int32_t> ReadColumn(const h5::File& f, const std::string& name, int64_t n) {
  std::vector<hsize_t> dims;
  std::vector<int32_t> v = f.ReadInt32(name, &dims);
  CheckRows(f, name, dims, n);
  return v;
}

std::vector<uint8_t> ReadFlags(const h5::File& f, const std::string& name, int64_t n) {
  const std::vector<int32_t> v = ReadColumn(f, name, n);
  std::vector<uint8_t> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] != 0 && v[i] != 1) Fail(f.path(), name + "[" + std::to_string(i) + "]: " + std::to_string(v[i]) + " (must be 0 or 1)");
    out[i] = static_cast<uint8_t>(v[i]);
  }
  return out;
}

std::string RequiredString(const h5::File& f, const char* attr) {
  std::optional<std::string> v = f.ReadStringAttribute("/", attr);
  if (!v) Fail(f.path(), std::string("missing root attribute '") + attr + "'");
  return *v;
}

int64_t RequiredInt(const h5::File& f, const char* attr) {
  std::optional<int64_t> v = f.ReadIntAttribute("/", attr);
  if (!v) Fail(f.path(), std::string("missing root attribute '") + attr + "'");
  return *v;
}

}  // namespace

void SaveDataset(const Dataset& dataset, const std::string& path) {
  dataset.Validate("cannot save " + path);
  const std::string tmp = path + ".tmp";
  try {
    h5::File f = h5::File::Create(tmp);
    const Dataset& d = dataset;
    f.WriteStringAttribute("/", "format", kFormat);
    f.WriteIntAttribute("/", "format_version", kFormatVersion);
    f.WriteStringAttribute("/", "env_id", d.meta.env_id);
    f.WriteIntAttribute("/", "obs_dim", d.meta.obs_dim);
    f.WriteIntAttribute("/", "act_dim", d.meta.act_dim);
    f.WriteIntAttribute("/", "num_demonstrators", d.num_demonstrators());
    f.WriteStringAttribute("/", "source", d.meta.source);
    f.WriteStringAttribute("/", "generator_version", d.meta.generator_version);
    f.WriteStringAttribute("/", "seed", d.meta.seed ? std::to_string(*d.meta.seed) : "");
    f.WriteStringAttribute("/", "demonstrators", DemonstratorsJson(d.demonstrators));
    const auto n = static_cast<hsize_t>(d.size());
    const auto obs = static_cast<hsize_t>(d.meta.obs_dim), act = static_cast<hsize_t>(d.meta.act_dim);
    f.WriteFloat("observations", d.observations, {n, obs});
    f.WriteFloat("actions", d.actions, {n, act});
    if (d.has_next_observations()) f.WriteFloat("next_observations", d.next_observations, {n, obs});
    f.WriteInt32("demonstrator", d.demonstrator, {n});
    f.WriteInt32("episode", d.episode, {n});
    f.WriteInt32("step", d.step, {n});
    f.WriteUInt8("terminated", d.terminated, {n});
    f.WriteUInt8("truncated", d.truncated, {n});
    if (d.has_rewards()) f.WriteDouble("rewards", d.rewards, {n});
    f.Close();
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw DatasetError(path + ": cannot move " + tmp + " into place: " + ec.message());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
}

namespace {

Dataset LoadInProcess(const std::string& path) {
  const h5::File f = h5::File::Open(path);
  const std::optional<std::string> format = f.ReadStringAttribute("/", "format");
  if (!format) {
    Fail(path, "not a vild demonstration file (no root attribute 'format'); other layouts are read by "
               "`vild data import`");
  }
  if (*format != kFormat) Fail(path, "attribute 'format' is '" + *format + "', expected '" + kFormat + "'");
  const int64_t version = RequiredInt(f, "format_version");
  if (version != kFormatVersion) {
    Fail(path, "format_version " + std::to_string(version) + " is not supported (this vild reads " +
                   std::to_string(kFormatVersion) + ")");
  }

  Dataset d;
  d.meta.env_id = RequiredString(f, "env_id");
  d.meta.obs_dim = RequiredInt(f, "obs_dim");
  d.meta.act_dim = RequiredInt(f, "act_dim");
  if (d.meta.obs_dim <= 0) Fail(path, "attribute 'obs_dim': must be > 0, got " + std::to_string(d.meta.obs_dim));
  if (d.meta.act_dim <= 0) Fail(path, "attribute 'act_dim': must be > 0, got " + std::to_string(d.meta.act_dim));
  const int64_t k_count = RequiredInt(f, "num_demonstrators");
  d.meta.source = f.ReadStringAttribute("/", "source").value_or("");
  d.meta.generator_version = f.ReadStringAttribute("/", "generator_version").value_or("");
  const std::string seed = f.ReadStringAttribute("/", "seed").value_or("");
  if (!seed.empty()) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(seed.c_str(), &end, 10);
    if (errno != 0 || end == seed.c_str() || *end != '\0' || seed[0] == '-') {
      Fail(path, "attribute 'seed': '" + seed + "' is not an unsigned integer");
    }
    d.meta.seed = static_cast<uint64_t>(v);
  }
  d.demonstrators = ParseDemonstrators(RequiredString(f, "demonstrators"), k_count, path);

  int64_t n = -1;
  d.observations = ReadMatrix(f, "observations", "obs_dim", d.meta.obs_dim, n);
  d.actions = ReadMatrix(f, "actions", "act_dim", d.meta.act_dim, n);
  if (f.Exists("next_observations")) d.next_observations = ReadMatrix(f, "next_observations", "obs_dim", d.meta.obs_dim, n);
  d.demonstrator = ReadColumn(f, "demonstrator", n);
  d.episode = ReadColumn(f, "episode", n);
  d.step = ReadColumn(f, "step", n);
  d.terminated = ReadFlags(f, "terminated", n);
  d.truncated = ReadFlags(f, "truncated", n);
  if (f.Exists("rewards")) {
    std::vector<hsize_t> dims;
    d.rewards = f.ReadDouble("rewards", &dims);
    CheckRows(f, "rewards", dims, n);
  }

  d.Validate(path);
  if (IsRegisteredEnv(d.meta.env_id)) {
    const EnvSpec spec = GetEnvSpec(d.meta.env_id);
    d.ValidateFor(spec.id, spec.obs_dim(), spec.act_dim(), path);
  }
  return d;
}

}  // namespace

Dataset LoadDataset(const std::string& path) {
  return h5::ReadIsolated(path, [&] { return LoadInProcess(path); });
}

}  // namespace vild::data
