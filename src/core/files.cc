#include "vild/core/files.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace vild {

namespace {

std::string Errno() { return std::strerror(errno); }

}  // namespace

std::string FirstLine(const std::string& message) {
  const size_t nl = message.find('\n');
  return nl == std::string::npos ? message : message.substr(0, nl);
}

void WriteTextAtomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + path + ": cannot create " + tmp + ": " + Errno());
  std::string error;
  for (size_t done = 0; done < bytes.size() && error.empty();) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) error = Errno();
    else done += static_cast<size_t>(n);
  }
  if (::close(fd) != 0 && error.empty()) error = Errno();  // NFS and some full disks report here
  if (error.empty() && std::rename(tmp.c_str(), path.c_str()) != 0) error = "cannot rename " + tmp + ": " + Errno();
  if (!error.empty()) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + error + " (the previous file, if any, is unchanged)");
  }
}

void ReplaceAtomically(const std::string& path, const std::function<void(const std::string& tmp)>& write) {
  const std::string tmp = path + ".tmp";
  std::string error;
  try {
    write(tmp);
  } catch (const std::exception& e) {
    error = FirstLine(e.what());
  }
  if (error.empty() && std::rename(tmp.c_str(), path.c_str()) != 0) error = "cannot rename " + tmp + ": " + Errno();
  if (!error.empty()) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + error + " (the previous file, if any, is unchanged)");
  }
}

FileSink::FileSink(const std::string& path) : path_(path) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot create " + path + ": " + Errno());
}

FileSink::~FileSink() {
  if (fd_ >= 0) ::close(fd_);
}

void FileSink::Write(const void* data, size_t n) noexcept {
  const char* p = static_cast<const char*>(data);
  while (n > 0 && error_ == 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      error_ = errno;
      break;
    }
    p += w;
    n -= static_cast<size_t>(w);
  }
}

void FileSink::Close() {
  if (fd_ >= 0 && ::close(fd_) != 0 && error_ == 0) error_ = errno;
  fd_ = -1;
  if (error_ != 0) throw std::runtime_error(std::strerror(error_));
}

DirLock::DirLock(const std::string& dir) {
  const std::string path = dir + "/.vild.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot lock run directory " + dir + ": cannot open " + path + ": " + Errno());
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char holder[32] = {0};
    const ssize_t n = ::pread(fd_, holder, sizeof(holder) - 1, 0);
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK) {
      std::string pid = n > 0 ? std::string(holder, static_cast<size_t>(n)) : "";
      while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
      throw std::runtime_error("run directory " + dir + " is in use by another vild process" +
                               (pid.empty() ? "" : " (pid " + pid + ")") +
                               "; wait for it to finish or choose another directory");
    }
    throw std::runtime_error("cannot lock run directory " + dir + ": " + std::strerror(err));
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    [[maybe_unused]] const ssize_t n = ::pwrite(fd_, pid.data(), pid.size(), 0);  // only for the message above
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the flock
}

}  // namespace vild
