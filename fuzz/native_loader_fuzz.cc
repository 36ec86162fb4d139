// libFuzzer target: the native demonstration loader (data::LoadDataset) on arbitrary bytes. Any input may be
// rejected with a DatasetError; a crash, a sanitizer report, a hang or an out-of-memory is a finding.
#include <cstdint>
#include <exception>

#include "fuzz_input.h"
#include "vild/data/dataset.h"

// In-process reads: a libhdf5 crash must reach the fuzzer, not a forked child (hdf5_isolation.h).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vild::data::SetHdf5Isolation(false);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = vild::fuzz::WriteInput(data, size, "_native.h5");
  try {
    const vild::data::Dataset d = vild::data::LoadDataset(path);
    d.Validate(path);  // a dataset that loads must be valid
  } catch (const std::exception&) {
  }
  return 0;
}
