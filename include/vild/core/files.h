#pragma once
// Files written so that a crash, a kill or a full disk never leaves a partial file or a stray temporary, and run
// directories that two processes cannot use at once.

#include <functional>
#include <cstddef>
#include <string>

namespace vild {

// Writes `bytes` to `<path>.tmp`, then renames it onto `path`. On any failure (e.g. ENOSPC) the temporary is removed,
// the previous `path` is left as it was, and a std::runtime_error names `path` and the reason.
void WriteTextAtomically(const std::string& path, const std::string& bytes);

// The same protocol for writers that need a file name (e.g. a LibTorch archive): `write(tmp)` writes `<path>.tmp`;
// any exception it throws (a c10::Error too) becomes a std::runtime_error naming `path` and the first line of the
// original message, with the temporary removed.
void ReplaceAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write);

// A file written by a producer that cannot handle write errors (LibTorch's archive writer calls std::terminate when
// its sink fails twice): Write never fails, it records the first error and drops the rest; Close reports it.
class FileSink {
 public:
  explicit FileSink(const std::string& path);  // throws std::runtime_error naming `path` when it cannot be created
  ~FileSink();
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  void Write(const void* data, size_t n) noexcept;
  void Close();  // throws std::runtime_error with the first error (e.g. "No space left on device")

 private:
  std::string path_;
  int fd_ = -1;
  int error_ = 0;
};

// The first line of an exception message (LibTorch appends a backtrace to its messages).
std::string FirstLine(const std::string& message);

// An advisory, exclusive flock(2) on `<dir>/.vild.lock`, held while the object lives. A second process (or a second
// lock in this one) on the same directory gets a std::runtime_error naming the directory and the holder's pid. The
// lock dies with its process, so a kill -9 never leaves a directory locked.
class DirLock {
 public:
  explicit DirLock(const std::string& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace vild
