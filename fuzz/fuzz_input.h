#pragma once
// The fuzzers' input as a file: the loaders take paths (HDF5 opens files), so each input is written to a
// per-process file in /dev/shm (memory) and parsed from there.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

namespace vild::fuzz {

inline std::string WriteInput(const uint8_t* data, size_t size, const std::string& suffix) {
  const std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path = dir + "/vild_fuzz_" + std::to_string(getpid()) + suffix;
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    if (size > 0) std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  return path;
}

}  // namespace vild::fuzz
