#include "import_common.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "vild/env/registry.h"

namespace vild::data {

EnvTarget EnvTargetFor(const std::string& env_id) {
  const EnvSpec spec = GetEnvSpec(env_id);
  return EnvTarget{spec.id, spec.obs_dim(), spec.act_dim(), spec.max_episode_steps};
}

namespace import {

void Fail(const std::string& path, const std::string& message) { throw DatasetError(path + ": " + message); }

std::string ShapeString(const std::vector<hsize_t>& dims) {
  std::string s = "(";
  for (size_t i = 0; i < dims.size(); ++i) s += (i ? ", " : "") + std::to_string(dims[i]);
  return s + (dims.size() == 1 ? ",)" : ")");
}

std::string Stem(const std::string& path) {
  std::filesystem::path p(path);
  while (p.has_filename() == false && p.has_parent_path() && p != p.parent_path()) p = p.parent_path();
  return p.stem().string();
}

std::string Rows(int64_t begin, int64_t end) {
  return "rows " + std::to_string(begin) + ".." + std::to_string(end - 1);
}

namespace {

template <typename T>
void CheckFiniteImpl(const std::string& path, const std::string& name, const std::vector<T>& values, int64_t cols,
                     bool matrix) {
  for (size_t i = 0; i < values.size(); ++i) {
    if (std::isfinite(values[i])) continue;
    const auto row = static_cast<int64_t>(i) / cols, col = static_cast<int64_t>(i) % cols;
    const double v = static_cast<double>(values[i]);
    Fail(path, name + "[" + std::to_string(row) + "]" + (matrix ? "[" + std::to_string(col) + "]" : "") + ": " +
                   (std::isnan(v) ? "NaN" : (v > 0 ? "inf" : "-inf")));
  }
}

}  // namespace

void CheckFinite(const std::string& path, const std::string& name, const std::vector<float>& values, int64_t cols,
                 bool matrix) {
  CheckFiniteImpl(path, name, values, cols, matrix);
}
void CheckFinite(const std::string& path, const std::string& name, const std::vector<double>& values, int64_t cols,
                 bool matrix) {
  CheckFiniteImpl(path, name, values, cols, matrix);
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.10g", v);
  return buf;
}

std::vector<float> ReadMatrix(const h5::File& f, const std::string& name, int64_t cols, const char* cols_name,
                              const EnvTarget& env, int64_t& rows) {
  std::vector<hsize_t> dims;
  std::vector<float> v = f.ReadFloat(name, &dims);
  const bool shape_ok = (dims.size() == 2 && static_cast<int64_t>(dims[1]) == cols) || (dims.size() == 1 && cols == 1);
  if (!shape_ok) {
    std::string message = name + ": shape " + ShapeString(dims) + ", expected (N, " + std::to_string(cols) + ")";
    if (dims.size() == 2) message += ": " + env.env_id + " has " + cols_name + " " + std::to_string(cols);
    Fail(f.path(), message);
  }
  if (rows >= 0 && static_cast<int64_t>(dims[0]) != rows) {
    Fail(f.path(), name + ": " + std::to_string(dims[0]) + " rows, expected " + std::to_string(rows));
  }
  rows = static_cast<int64_t>(dims[0]);
  CheckFinite(f.path(), name, v, cols, true);
  return v;
}

std::vector<double> ReadPerRow(const h5::File& f, const std::string& name, int64_t rows) {
  std::vector<hsize_t> dims;
  std::vector<double> v = f.ReadDouble(name, &dims);
  const bool shape_ok = dims.size() == 1 || (dims.size() == 2 && dims[1] == 1);
  if (!shape_ok || static_cast<int64_t>(dims[0]) != rows) {
    Fail(f.path(), name + ": shape " + ShapeString(dims) + ", expected (" + std::to_string(rows) + ",)");
  }
  CheckFinite(f.path(), name, v, 1, false);
  return v;
}

std::vector<uint8_t> ReadFlags(const h5::File& f, const std::string& name, int64_t rows) {
  const std::vector<double> v = ReadPerRow(f, name, rows);
  std::vector<uint8_t> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (v[i] != 0.0 && v[i] != 1.0) {
      Fail(f.path(), name + "[" + std::to_string(i) + "]: " + Num(v[i]) + " (must be 0 or 1)");
    }
    out[i] = v[i] != 0.0 ? 1 : 0;
  }
  return out;
}

DatasetBuilder::DatasetBuilder(const EnvTarget& env, bool with_next_observations, bool with_rewards)
    : env_(env), with_next_(with_next_observations), with_rewards_(with_rewards) {
  if (env.obs_dim <= 0 || env.act_dim <= 0) {
    throw DatasetError("import: the target env '" + env.env_id + "' needs obs_dim and act_dim > 0");
  }
  d_.meta.env_id = env.env_id;
  d_.meta.obs_dim = env.obs_dim;
  d_.meta.act_dim = env.act_dim;
}

void DatasetBuilder::AddEpisode(int32_t k, const float* obs, const float* act, const float* next_obs,
                                const double* rewards, int64_t rows, bool terminated, bool truncated) {
  const auto n = static_cast<size_t>(rows);
  const auto od = static_cast<size_t>(env_.obs_dim), ad = static_cast<size_t>(env_.act_dim);
  d_.observations.insert(d_.observations.end(), obs, obs + n * od);
  d_.actions.insert(d_.actions.end(), act, act + n * ad);
  if (with_next_) d_.next_observations.insert(d_.next_observations.end(), next_obs, next_obs + n * od);
  if (with_rewards_) d_.rewards.insert(d_.rewards.end(), rewards, rewards + n);
  for (int64_t t = 0; t < rows; ++t) {
    d_.demonstrator.push_back(k);
    d_.episode.push_back(episodes_);
    d_.step.push_back(static_cast<int32_t>(t));
    const bool last = t + 1 == rows;
    d_.terminated.push_back(last && terminated ? 1 : 0);
    d_.truncated.push_back(last && truncated ? 1 : 0);
  }
  ++episodes_;
}

Dataset DatasetBuilder::Finish(std::vector<DemonstratorInfo> demonstrators, const std::string& source,
                               const std::string& path) {
  d_.meta.source = source;
  d_.demonstrators = std::move(demonstrators);
  if (d_.size() == 0) Fail(path, "no transitions to import");
  SortByDemonstrator(d_);
  d_.ValidateFor(env_.env_id, env_.obs_dim, env_.act_dim, path);
  return std::move(d_);
}

}  // namespace import
}  // namespace vild::data
