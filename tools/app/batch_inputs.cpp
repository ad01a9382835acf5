#include "tools/app/batch_inputs.h"

#include <openssl/evp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <map>
#include <memory>

#include "io/text/utf8.h"

namespace handrig::app {

namespace fs = std::filesystem;

namespace {

bool IsScanFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".ply" || ext == ".obj" || ext == ".stl";
}

// Output name: the path below `base` without its extension, '/'-separated; a path outside
// `base` (a manifest entry "../x.ply" or an absolute one) keeps only its file name.
std::string OutputName(const fs::path& file, const fs::path& base) {
  const fs::path rel = file.lexically_relative(base);
  fs::path name = rel.empty() || *rel.begin() == ".." ? file.filename() : rel;
  name.replace_extension();
  return name.generic_string();
}

std::string Trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return {};
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

}  // namespace

std::vector<BatchScan> ListBatchScans(const fs::path& input) {
  std::error_code ec;
  std::vector<BatchScan> scans;
  if (fs::is_directory(input, ec)) {
    for (fs::recursive_directory_iterator it(input, fs::directory_options::skip_permission_denied, ec), end;
         !ec && it != end; it.increment(ec)) {
      if (!IsScanFile(it->path())) continue;
      std::error_code file_ec;
      if (it->is_regular_file(file_ec)) {
        scans.push_back({it->path(), OutputName(it->path(), input)});
      } else if (!it->is_directory(file_ec)) {
        // FIFOs (a read would block), devices and dangling links: left out, and said so.
        spdlog::warn("{}: not a regular file (a FIFO, device or dangling link): left out",
                     io::TerminalSafe(it->path().string()));
      }
    }
    if (ec) throw BatchError(input.string() + ": cannot list the folder: " + ec.message());
    if (scans.empty()) throw BatchError(input.string() + ": no scans (.ply, .obj, .stl) in the folder or below it");
  } else if (fs::is_regular_file(input, ec)) {
    std::ifstream manifest(input);
    if (!manifest) throw BatchError(input.string() + ": cannot read the manifest");
    const fs::path base = input.has_parent_path() ? input.parent_path() : fs::path(".");
    std::string line;
    for (int number = 1; std::getline(manifest, line); ++number) {
      line = Trim(line.substr(0, line.find('#')));
      if (line.empty()) continue;
      const fs::path file = fs::path(line).is_absolute() ? fs::path(line) : base / line;
      if (!fs::is_regular_file(file, ec)) {
        throw BatchError(input.string() + ":" + std::to_string(number) + ": " + file.string() + " is not a file");
      }
      scans.push_back({file, OutputName(file.lexically_normal(), base.lexically_normal())});
    }
    if (scans.empty()) throw BatchError(input.string() + ": the manifest lists no scans");
  } else {
    throw BatchError(input.string() + ": no such folder or manifest");
  }
  std::sort(scans.begin(), scans.end(), [](const BatchScan& a, const BatchScan& b) { return a.name < b.name; });
  for (size_t i = 1; i < scans.size(); ++i) {
    if (scans[i].name == scans[i - 1].name) {
      throw BatchError(scans[i - 1].path.string() + " and " + scans[i].path.string() + " would both write " +
                       scans[i].name + ".glb: rename one or list them in a manifest from different folders");
    }
  }
  return scans;
}

std::pair<uint32_t, uint32_t> ParseShard(const std::string& text) {
  const auto slash = text.find('/');
  try {
    if (slash != std::string::npos) {
      size_t used_i = 0, used_n = 0;
      const unsigned long i = std::stoul(text.substr(0, slash), &used_i);
      const unsigned long n = std::stoul(text.substr(slash + 1), &used_n);
      if (used_i == slash && used_n == text.size() - slash - 1 && n >= 1 && n <= 100000 && i < n) {
        return {uint32_t(i), uint32_t(n)};
      }
    }
  } catch (const std::exception&) {
  }
  throw BatchError("--shard " + text + ": expected I/N with 0 <= I < N (e.g. 0/4 ... 3/4)");
}

uint32_t ShardOf(const std::string& name, uint32_t shard_count) {
  // FNV-1a: fixed, portable, and spreads similar names ("subject01", "subject02") evenly.
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : name) h = (h ^ c) * 1099511628211ull;
  return uint32_t(h % shard_count);
}

std::string Sha256OfFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw BatchError(path.string() + ": cannot read the scan");
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), EVP_MD_CTX_free);
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1) throw BatchError("SHA-256 is not available");
  std::vector<char> buffer(1 << 20);
  while (in) {
    in.read(buffer.data(), std::streamsize(buffer.size()));
    if (in.gcount() > 0) EVP_DigestUpdate(ctx.get(), buffer.data(), size_t(in.gcount()));
  }
  if (in.bad()) throw BatchError(path.string() + ": read error while hashing");
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  EVP_DigestFinal_ex(ctx.get(), digest.data(), &length);
  static const char* hex = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 15];
  }
  return out;
}

size_t RemoveStaleTemporaries(const fs::path& dir) {
  std::error_code ec;
  size_t removed = 0;
  if (!fs::is_directory(dir, ec)) return 0;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    // util::AtomicFile: ".<name>.XXXXXX.tmp"; earlier versions' report and PNG writers: ".<name>.tmp-<pid>[-<n>]".
    const bool model_temp = name.size() > 11 && name.compare(name.size() - 4, 4, ".tmp") == 0 &&
                            name[name.size() - 11] == '.';
    const bool dot_temp = name.size() > 1 && name[0] == '.' && name.find(".tmp-") != std::string::npos;
    if ((model_temp || dot_temp) && fs::remove(it->path(), ec)) ++removed;
  }
  return removed;
}

}  // namespace handrig::app
