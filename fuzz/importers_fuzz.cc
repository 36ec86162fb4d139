// libFuzzer target: every importer (vild-h5, d4rl, robomimic, minari, csv) on arbitrary bytes; the first byte picks
// the importer, the rest is the file. Rejections are exceptions; a crash, a sanitizer report or a hang is a finding.
#include <cstdint>
#include <exception>

#include "fuzz_input.h"
#include "vild/data/dataset.h"
#include "vild/data/importers.h"

// In-process reads: a libhdf5 crash must reach the fuzzer, not a forked child (hdf5_isolation.h).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vild::data::SetHdf5Isolation(false);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  using namespace vild::data;
  const int which = data[0] % 5;
  try {
    const EnvTarget env = EnvTargetFor(which == 4 ? "Pendulum-v0" : "HalfCheetah-v2");
    const std::string suffix = which == 4 ? ".csv" : "_Pendulum-v0_TRAJ-N1000_normal0.25.h5";
    const std::string path = vild::fuzz::WriteInput(data + 1, size - 1, suffix);
    switch (which) {
      case 0: ImportVildH5({path}, env); break;
      case 1: ImportD4rl(path, env); break;
      case 2: ImportRobomimic(path, env); break;
      case 3: ImportMinari(path, env); break;
      default: ImportCsv(path, env); break;
    }
  } catch (const std::exception&) {
  }
  return 0;
}
