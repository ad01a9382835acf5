// `handrig batch` inputs: the scans of a folder or manifest, where their outputs go, which shard
// takes which, and whether a scan's outputs are already complete and current.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace handrig::app {

// Bad batch arguments or inputs (no scans, two scans with one output name, an unreadable
// manifest): a clear message, exit 1.
class BatchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BatchScan {
  std::filesystem::path path;  // the scan file
  std::string name;            // output name: its path relative to the input folder (or manifest), no extension
};

// Scans under a folder (recursively: .ply, .obj, .stl in any case) or listed in a manifest
// (a text file, one path per line, relative to the manifest's folder; '#' starts a comment),
// sorted by name. Throws BatchError for none, missing manifest entries, or output-name clashes.
std::vector<BatchScan> ListBatchScans(const std::filesystem::path& input);

// "I/N" (0 <= I < N) -> {I, N}; throws BatchError otherwise.
std::pair<uint32_t, uint32_t> ParseShard(const std::string& text);

// The shard that processes a scan: a hash of its output name, so a scan's shard does not change
// when other scans are added or removed.
uint32_t ShardOf(const std::string& name, uint32_t shard_count);

// SHA-256 of a file's bytes, lower-case hex; throws BatchError when it cannot be read.
std::string Sha256OfFile(const std::filesystem::path& path);

// Removes temporary files an interrupted run may have left under `dir` (util::AtomicFile's
// ".<name>.XXXXXX.tmp", and earlier versions' ".<name>.tmp-<pid>"); returns how many.
size_t RemoveStaleTemporaries(const std::filesystem::path& dir);

}  // namespace handrig::app
