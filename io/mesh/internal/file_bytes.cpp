#include "io/mesh/internal/file_bytes.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>

#include "io/mesh/internal/errors.h"
#include "core/huge_pages.h"

namespace handrig::io::internal {

namespace {
struct FileDescriptor {
  int fd;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};
}  // namespace

FileBytes::FileBytes(const std::string& path) {
  const FileDescriptor file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
  if (file.fd < 0) Fail(path, "cannot open: ", std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) Fail(path, "cannot stat: ", std::strerror(errno));
  if (S_ISDIR(st.st_mode)) Fail(path, "is a directory, not a mesh file");
  if (!S_ISREG(st.st_mode)) Fail(path, "is not a regular file");
  if (st.st_size == 0) Fail(path, "the file is empty");
  size_ = static_cast<size_t>(st.st_size);
  try {
    data_.reset(new char[size_]);  // uninitialised: read() fills it
  } catch (const std::bad_alloc&) {
    Fail(path, "the file (", size_, " bytes) does not fit in memory");
  }
  AdviseHugePages(data_.get(), size_);
  size_t done = 0;
  while (done < size_) {
    const ssize_t n = ::read(file.fd, data_.get() + done, size_ - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) Fail(path, "cannot read at byte offset ", done, ": ", std::strerror(errno));
    if (n == 0) break;  // shrank since fstat: parse what is there
    done += static_cast<size_t>(n);
  }
  size_ = done;
  if (size_ == 0) Fail(path, "the file is empty");
}

}  // namespace handrig::io::internal
