// Reading HDF5 files in a forked child first (hdf5_isolation.h).
#include "hdf5_isolation.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <new>
#include <stdexcept>

#include "vild/data/dataset.h"

namespace vild::data {

namespace {

std::atomic<int> g_isolation{-1};  // -1: not set, read VILD_HDF5_IN_PROCESS

}  // namespace

void SetHdf5Isolation(bool enabled) { g_isolation = enabled ? 1 : 0; }

bool Hdf5IsolationEnabled() {
  const int set = g_isolation.load();
  if (set >= 0) return set == 1;
  const char* env = std::getenv("VILD_HDF5_IN_PROCESS");
  return env == nullptr || std::string(env).empty() || std::string(env) == "0";
}

namespace h5 {

namespace {

// The child's answer on the pipe: one kind byte, then the message.
enum Kind : char { kOk = 'O', kDatasetError = 'D', kInvalidArgument = 'I', kOutOfMemory = 'M', kOther = 'X' };

double TimeoutSeconds(const std::string& path) {
  if (const char* env = std::getenv("VILD_HDF5_TIMEOUT")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && *end == '\0' && v > 0.0 && std::isfinite(v)) return v;
  }
  std::error_code ec;
  const auto bytes = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  return 30.0 + static_cast<double>(ec ? 0 : bytes) / 20e6;
}

// The child may use what it has mapped now plus the machine's physical memory: a size believed from damaged
// metadata then fails as std::bad_alloc instead of waking the OOM killer, which might pick this process.
void LimitChildMemory() {
  long pages = 0;
  std::ifstream statm("/proc/self/statm");
  if (!(statm >> pages)) return;
  const long page = sysconf(_SC_PAGESIZE);
  const long physical = sysconf(_SC_PHYS_PAGES);
  if (page <= 0 || physical <= 0) return;
  const rlim_t limit = static_cast<rlim_t>(pages + physical) * static_cast<rlim_t>(page);
  rlimit current{};
  if (getrlimit(RLIMIT_AS, &current) == 0 && current.rlim_cur != RLIM_INFINITY && current.rlim_cur < limit) return;
  rlimit wanted{limit, current.rlim_max};
  setrlimit(RLIMIT_AS, &wanted);
}

[[noreturn]] void RunChild(int fd, const std::function<void()>& read) {
  LimitChildMemory();
  char kind = kOk;
  std::string message;
  try {
    read();
  } catch (const DatasetError& e) {
    kind = kDatasetError;
    message = e.what();
  } catch (const std::invalid_argument& e) {
    kind = kInvalidArgument;
    message = e.what();
  } catch (const std::bad_alloc&) {
    kind = kOutOfMemory;
  } catch (const std::exception& e) {
    kind = kOther;
    message = e.what();
  } catch (...) {
    kind = kOther;
    message = "unknown exception";
  }
  const std::string out = std::string(1, kind) + message;
  size_t done = 0;
  while (done < out.size()) {
    const ssize_t n = ::write(fd, out.data() + done, out.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    done += static_cast<size_t>(n);
  }
  ::_exit(0);  // no atexit handlers (libhdf5's, LibTorch's) and no flush of the parent's stdio buffers
}

std::string SignalName(int sig) {
  const char* abbrev = sigabbrev_np(sig);
  const char* text = strsignal(sig);
  return (abbrev != nullptr ? "SIG" + std::string(abbrev) : "signal " + std::to_string(sig)) +
         (text != nullptr ? ", " + std::string(text) : "");
}

}  // namespace

void ProbeInChild(const std::string& path, const std::function<void()>& read) {
  if (!Hdf5IsolationEnabled()) return;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return;
  const pid_t pid = ::fork();
  if (pid < 0) {  // no process to spare: read in this process, unprotected, as without isolation
    ::close(fds[0]);
    ::close(fds[1]);
    return;
  }
  if (pid == 0) {
    ::close(fds[0]);
    RunChild(fds[1], read);
  }
  ::close(fds[1]);

  const double timeout = TimeoutSeconds(path);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout);
  std::string answer;
  bool timed_out = false;
  char buffer[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>(std::min<int64_t>(left.count(), 1000)));
    if (ready < 0 && errno != EINTR) break;
    if (ready <= 0) continue;
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // EOF: the child exited (or died)
    answer.append(buffer, static_cast<size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throw DatasetError(path + ": libhdf5 did not finish reading this file in " + std::to_string(std::lround(timeout)) +
                       " s; its metadata is probably damaged (set VILD_HDF5_TIMEOUT=SECONDS for a slow disk)");
  }
  if (WIFSIGNALED(status)) {
    throw DatasetError(path + ": libhdf5 crashed reading this file (" + SignalName(WTERMSIG(status)) +
                       ", in the child process vild reads HDF5 files in first); its metadata is damaged");
  }
  if (answer.empty()) {
    throw DatasetError(path + ": the process reading this file ended without an answer (exit status " +
                       std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "); the file may be damaged");
  }
  const std::string message = answer.substr(1);
  switch (answer[0]) {
    case kOk:
      return;
    case kDatasetError:
      throw DatasetError(message);
    case kInvalidArgument:
      throw std::invalid_argument(message);
    case kOutOfMemory:
      throw DatasetError(path + ": reading this file needs more memory than the machine has; a size in its "
                                "metadata is probably damaged");
    default:
      throw std::runtime_error(message);
  }
}

}  // namespace h5
}  // namespace vild::data
