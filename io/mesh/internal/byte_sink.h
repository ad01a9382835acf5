// Where writers put their bytes: a string, or a file replaced atomically on Commit().
#pragma once

#include <cstddef>
#include <cstring>
#include <optional>
#include <string_view>
#include <string>
#include <vector>

#include "core/atomic_file.h"

namespace handrig::io::internal {

class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void Write(const void* data, size_t size) = 0;
};

class StringSink final : public ByteSink {
 public:
  void Write(const void* data, size_t size) override { bytes.append(static_cast<const char*>(data), size); }
  std::string bytes;
};

// util::AtomicFile as a sink (temp file beside path, fsync, rename on Commit(); without Commit(),
// an exception on the way, the temp file is removed), its failures as WriteError.
class AtomicFileSink final : public ByteSink {
 public:
  explicit AtomicFileSink(const std::string& path);  // throws WriteError
  void Write(const void* data, size_t size) override;  // throws WriteError
  void Commit();                                       // throws WriteError

 private:
  std::optional<util::AtomicFile> file_;
};

// Buffers small text/binary pieces before handing them to a sink in big blocks.
class BufferedWriter {
 public:
  explicit BufferedWriter(ByteSink& sink) : sink_(sink), buffer_(1 << 16) {}
  ~BufferedWriter() = default;
  // Space for at least n bytes at the returned pointer; Advance(k) keeps the first k of them.
  char* Reserve(size_t n) {
    if (buffer_.size() - used_ < n) {
      Flush();
      if (buffer_.size() < n) buffer_.resize(n);
    }
    return buffer_.data() + used_;
  }
  void Advance(size_t n) { used_ += n; }
  void Append(const void* data, size_t n) {
    std::memcpy(Reserve(n), data, n);
    used_ += n;
  }
  void Append(std::string_view s) { Append(s.data(), s.size()); }
  void Flush() {
    if (used_) sink_.Write(buffer_.data(), used_);
    used_ = 0;
  }

 private:
  ByteSink& sink_;
  std::vector<char> buffer_;
  size_t used_ = 0;
};

// Appends the shortest text that reads back as exactly v (std::to_chars), to at most 24 chars.
char* FormatFloat(char* out, float v);

}  // namespace handrig::io::internal
