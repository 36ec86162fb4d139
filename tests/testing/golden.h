#pragma once
// Golden fixtures: a digest (lines "<name> <number>") compared with a stored file. On the BLAS kernels the fixture
// was written with the digest must be bit-identical; on other kernels (which round differently) every number must
// agree to a relative 1e-3. VILD_WRITE_GOLDEN=1 rewrites the fixture (only after a change meant to move numbers).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "vild/core/runtime.h"

namespace vild::testing_util {

inline std::string Num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

// A tensor's digest lines: its sum, its sum of squares, a ramp-weighted sum and its first and last 3 values.
inline void DigestTensor(const std::string& name, const torch::Tensor& t, std::vector<std::string>& out) {
  const torch::Tensor x = t.detach().to(torch::kFloat64).flatten();
  const torch::Tensor ramp = torch::linspace(-1.0, 1.0, x.numel(), torch::kFloat64);
  out.push_back(name + " sum " + Num(x.sum().item<double>()));
  out.push_back(name + " sumsq " + Num((x * x).sum().item<double>()));
  out.push_back(name + " ramp " + Num((x * ramp).sum().item<double>()));
  const int64_t n = x.numel();
  for (int64_t i : {int64_t{0}, int64_t{1}, int64_t{2}, n - 3, n - 2, n - 1}) {
    if (i >= 0 && i < n) out.push_back(name + " [" + std::to_string(i) + "] " + Num(x[i].item<double>()));
  }
}

// A digest line's trailing number, if it has one.
inline bool TrailingNumber(const std::string& line, std::string* prefix, double* value) {
  const size_t sp = line.rfind(' ');
  if (sp == std::string::npos) return false;
  const std::string tail = line.substr(sp + 1);
  char* end = nullptr;
  *value = std::strtod(tail.c_str(), &end);
  if (tail.empty() || end != tail.c_str() + tail.size()) return false;
  *prefix = line.substr(0, sp);
  return true;
}

inline void ExpectMatchesFixture(const std::vector<std::string>& got, const std::string& path) {
  const std::string blas = "blas " + BlasCore();
  if (std::getenv("VILD_WRITE_GOLDEN") != nullptr) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    std::ofstream out(path, std::ios::trunc);
    out << blas << "\n";
    for (const auto& l : got) out << l << "\n";
    GTEST_SKIP() << "wrote " << path;
  }
  std::ifstream in(path);
  ASSERT_TRUE(in) << "missing fixture " << path << " (VILD_WRITE_GOLDEN=1 writes it)";
  std::string fixture_blas;
  std::getline(in, fixture_blas);
  std::vector<std::string> want;
  for (std::string l; std::getline(in, l);) want.push_back(l);
  ASSERT_EQ(got.size(), want.size());
  const bool exact = fixture_blas == blas;
  if (!exact) {
    std::printf("  fixture written with %s, this machine has %s: comparing to 1e-3\n", fixture_blas.c_str(),
                blas.c_str());
  }
  for (size_t i = 0; i < want.size(); ++i) {
    if (exact) {
      EXPECT_EQ(got[i], want[i]) << "digest line " << i;
      continue;
    }
    std::string pg, pw;
    double vg = 0, vw = 0;
    if (TrailingNumber(got[i], &pg, &vg) && TrailingNumber(want[i], &pw, &vw)) {
      EXPECT_EQ(pg, pw);
      EXPECT_NEAR(vg, vw, 1e-3 * std::max(1.0, std::abs(vw))) << got[i] << " vs " << want[i];
    } else {
      EXPECT_EQ(got[i], want[i]) << "digest line " << i;
    }
  }
}

}  // namespace vild::testing_util
