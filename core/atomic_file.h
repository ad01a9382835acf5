// Files that appear whole or not at all: every writer of the project goes through here.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace handrig::util {

// What failed, as "<path>: <what>: <system's reason>". Callers with their own error type
// rethrow the message as theirs.
class AtomicWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file written piece by piece that replaces `path` only on Commit(): the bytes go to a
// temporary ".<name>.XXXXXX.tmp" in the same folder (so the rename stays on one filesystem),
// Commit() flushes, fsyncs and closes it, renames it over `path` and fsyncs the folder, so after
// a crash readers see the old file or the whole new one. Destroyed without Commit() (an
// exception on the way), the temporary file is removed and `path` is left as it was. The file
// gets mode 0644.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // throws AtomicWriteError (e.g. no such folder)
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void Write(const void* data, size_t size);  // buffered; throws AtomicWriteError
  void Write(std::string_view text) { Write(text.data(), text.size()); }
  void Commit();  // throws AtomicWriteError; the temporary file is gone either way
  const std::string& path() const { return path_; }

 private:
  void Flush();
  void Discard();
  [[noreturn]] void Fail(const char* what, int err);

  std::string path_;
  std::string temp_;
  int fd_ = -1;
  std::vector<char> buffer_;
  size_t used_ = 0;
};

// The whole file at once: AtomicFile, Write, Commit.
void WriteFileAtomically(const std::string& path, std::span<const uint8_t> bytes);
void WriteFileAtomically(const std::string& path, std::string_view text);

}  // namespace handrig::util
