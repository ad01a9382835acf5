// A text output file that appears whole or not at all (util::AtomicFile: a temp file in the same
// folder, fsynced and renamed into place by Commit(); dropped, temp removed, if never committed).
#pragma once

#include <string>
#include <string_view>

#include "core/atomic_file.h"

namespace handrig::io {

class OutputFile {
 public:
  explicit OutputFile(std::string path) : file_(std::move(path)) {}  // throws std::runtime_error if the folder is not writable
  void Write(std::string_view text) { file_.Write(text); }            // throws on I/O errors
  void Commit() {                                                     // flush, fsync, rename; throws on failure
    if (!committed_) file_.Commit();
    committed_ = true;
  }
  const std::string& path() const { return file_.path(); }

 private:
  util::AtomicFile file_;
  bool committed_ = false;
};

}  // namespace handrig::io
