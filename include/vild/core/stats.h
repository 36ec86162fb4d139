#pragma once
// Small statistics shared by the library and the CLI (no LibTorch).

#include <vector>

namespace vild {

// Spearman rank correlation (average ranks for ties); NaN with fewer than 2 points or a constant input.
double SpearmanCorrelation(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace vild
