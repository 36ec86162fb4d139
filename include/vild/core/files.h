#pragma once
// Small files (configs, reports, policy snapshots) written so that a crash never leaves a partial file.

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace vild {

// Writes `text` (any bytes) to `<path>.tmp`, then renames it onto `path`.
inline void WriteTextAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << text;
    if (!out.flush()) throw std::runtime_error("cannot write " + tmp);
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace vild
