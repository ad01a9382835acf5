#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace handrig::util {

namespace {
constexpr size_t kBufferBytes = size_t{1} << 20;

// Writes all of [p, p + size) to fd; returns 0 or the errno of the failure.
int WriteAll(int fd, const char* p, size_t size) {
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return n < 0 ? errno : EIO;
    p += n;
    size -= static_cast<size_t>(n);
  }
  return 0;
}
}  // namespace

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  const size_t slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path_.substr(0, slash + 1);
  const std::string name = slash == std::string::npos ? path_ : path_.substr(slash + 1);
  if (name.empty() || name == "." || name == "..")
    throw AtomicWriteError(path_ + ": names a folder, not a file");
  temp_ = dir + "." + name + ".XXXXXX.tmp";
  fd_ = ::mkostemps(temp_.data(), 4, O_CLOEXEC);
  if (fd_ < 0) {
    const int err = errno;
    temp_.clear();
    throw AtomicWriteError(path_ + ": cannot create a temporary file in " + (dir.empty() ? "." : dir) + ": " +
                           std::strerror(err));
  }
  // mkstemp makes 0600; what we write are ordinary readable files.
  if (::fchmod(fd_, 0644) != 0) Fail("cannot set the temporary file's mode", errno);
  buffer_.resize(kBufferBytes);
}

AtomicFile::~AtomicFile() { Discard(); }

void AtomicFile::Discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

void AtomicFile::Fail(const char* what, int err) {
  Discard();
  throw AtomicWriteError(path_ + ": " + what + ": " + std::strerror(err));
}

void AtomicFile::Write(const void* data, size_t size) {
  if (fd_ < 0) throw AtomicWriteError(path_ + ": written after Commit() or a failure");
  const char* p = static_cast<const char*>(data);
  if (buffer_.size() - used_ < size) Flush();
  if (size >= buffer_.size()) {  // big blocks go straight to the file
    if (const int err = WriteAll(fd_, p, size)) Fail("cannot write", err);
    return;
  }
  std::memcpy(buffer_.data() + used_, p, size);
  used_ += size;
}

void AtomicFile::Flush() {
  if (used_ == 0) return;
  if (const int err = WriteAll(fd_, buffer_.data(), used_)) Fail("cannot write", err);
  used_ = 0;
}

void AtomicFile::Commit() {
  if (fd_ < 0) throw AtomicWriteError(path_ + ": committed twice or after a failure");
  Flush();
  if (::fsync(fd_) != 0) Fail("cannot flush to disk (fsync)", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) Fail("cannot close", errno);
  if (::rename(temp_.c_str(), path_.c_str()) != 0) Fail("cannot rename the temporary file onto it", errno);
  temp_.clear();
  // The rename itself is durable once the folder is: best effort, since a folder we may write
  // but not read cannot be opened, and some filesystems refuse fsync on folders (EINVAL).
  const size_t slash = path_.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path_.substr(0, slash);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    const bool failed = ::fsync(dfd) != 0 && errno == EIO;
    ::close(dfd);
    if (failed) throw AtomicWriteError(path_ + ": written, but its folder could not be flushed to disk: I/O error");
  }
}

void WriteFileAtomically(const std::string& path, std::span<const uint8_t> bytes) {
  AtomicFile file(path);
  file.Write(bytes.data(), bytes.size());
  file.Commit();
}

void WriteFileAtomically(const std::string& path, std::string_view text) {
  AtomicFile file(path);
  file.Write(text);
  file.Commit();
}

}  // namespace handrig::util
