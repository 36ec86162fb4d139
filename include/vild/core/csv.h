#pragma once
// The CSV logs the trainer writes (progress.csv, monitor.csv): plain comma-separated cells, no quoting.

#include <sstream>
#include <string>
#include <vector>

namespace vild {

// The cells of one line; a trailing comma gives a trailing empty cell (an empty column of the last key).
inline std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

}  // namespace vild
