#pragma once
// What the importers share (internal to vild_data): shape-checked reads, value checks that name the
// source row, and a builder that assembles episodes into a sorted, validated Dataset.

#include <cstdint>
#include <string>
#include <vector>

#include "h5.h"
#include "vild/data/dataset.h"
#include "vild/data/importers.h"

namespace vild::data::import {

[[noreturn]] void Fail(const std::string& path, const std::string& message);

std::string ShapeString(const std::vector<hsize_t>& dims);
// File name without directory and extension.
std::string Stem(const std::string& path);
// "rows 10..19"
std::string Rows(int64_t begin, int64_t end);

// A (rows, cols) float dataset; (rows,) is accepted when cols == 1. `rows` < 0: any number of rows, set
// on return. `cols_name` ("obs_dim") and the env name the expectation in the error. Checks finiteness.
std::vector<float> ReadMatrix(const h5::File& f, const std::string& name, int64_t cols, const char* cols_name,
                              const EnvTarget& env, int64_t& rows);
// A per-row dataset, shape (rows,) or (rows, 1), any numeric dtype, as double. Checks finiteness.
std::vector<double> ReadPerRow(const h5::File& f, const std::string& name, int64_t rows);
// Per-row flags: 0/1 (or h5py bool), else a DatasetError naming the dataset and row.
std::vector<uint8_t> ReadFlags(const h5::File& f, const std::string& name, int64_t rows);

// Throws "<path>: <name>[row][col]: NaN" (a matrix) or "<path>: <name>[row]: NaN" for the first non-finite value.
void CheckFinite(const std::string& path, const std::string& name, const std::vector<float>& values, int64_t cols,
                 bool matrix);
void CheckFinite(const std::string& path, const std::string& name, const std::vector<double>& values, int64_t cols,
                 bool matrix);
// A number for messages: "4", "0.5", "1e+30".
std::string Num(double v);

class DatasetBuilder {
 public:
  DatasetBuilder(const EnvTarget& env, bool with_next_observations, bool with_rewards);

  // One episode of `rows` rows: obs and next_obs (rows x obs_dim), act (rows x act_dim), rewards (rows);
  // next_obs / rewards are ignored (may be null) when the builder has none.
  void AddEpisode(int32_t k, const float* obs, const float* act, const float* next_obs, const double* rewards,
                  int64_t rows, bool terminated, bool truncated);
  int64_t episodes() const { return episodes_; }

  // Sorts by demonstrator, fills the metadata and validates against the env (errors name `path`).
  Dataset Finish(std::vector<DemonstratorInfo> demonstrators, const std::string& source, const std::string& path);

 private:
  EnvTarget env_;
  Dataset d_;
  bool with_next_, with_rewards_;
  int32_t episodes_ = 0;
};

}  // namespace vild::data::import
