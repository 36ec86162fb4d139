#pragma once
// libhdf5 1.10 trusts a file's metadata: some damaged files crash it (SIGSEGV, SIGABRT) or make it loop, which
// no error check in vild can catch (docs/reliability.md, "Damaged HDF5 metadata"). So every HDF5 read runs
// first in a forked child: a crash, a hang or an exhausted memory there becomes a DatasetError naming the
// file, and only a read that finished in the child is repeated in this process. Internal to vild_data.

#include <functional>
#include <string>
#include <utility>

namespace vild::data::h5 {

// Runs `read` in a forked child. Returns when it finished there (this process then reads for real); throws
// the child's DatasetError / std::invalid_argument with its message, or a DatasetError naming `path` when the
// child died by a signal, ran out of memory or did not finish within the timeout (30 s + 1 s per 20 MB of the
// file, or VILD_HDF5_TIMEOUT seconds). A no-op when isolation is off (SetHdf5Isolation(false), or
// VILD_HDF5_IN_PROCESS=1) or when fork fails.
void ProbeInChild(const std::string& path, const std::function<void()>& read);

// `read()` in this process after it has finished in a child.
template <class Read>
auto ReadIsolated(const std::string& path, Read&& read) -> decltype(read()) {
  ProbeInChild(path, [&read] { (void)read(); });
  return std::forward<Read>(read)();
}

}  // namespace vild::data::h5
