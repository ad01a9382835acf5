// Request-target handling for `handrig serve`: strict percent-decoding, model names that can
// only ever name a file inside MODELS_DIR, query parameters and single byte ranges (RFC 9110).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace handrig::serve {

// Decodes %XX escapes. nullopt for a malformed escape, an encoded NUL or any control byte:
// such a target is refused, never "cleaned up".
std::optional<std::string> PercentDecode(std::string_view text);

// A model name ("alice", "lab/bob"): '/'-separated components of [A-Za-z0-9._-], each starting
// with a letter, digit or '_' (so no "", ".", ".." or hidden files), at most 8 components and
// 255 bytes in all. Empty reason = valid.
std::string ModelNameProblem(std::string_view name);

// The value of `key` in a query string ("a=1&b=2"), percent-decoded; nullopt if absent.
std::optional<std::string> QueryValue(std::string_view query, std::string_view key);

// One byte range of a representation of `size` bytes, resolved to [first, last].
struct ByteRange {
  uint64_t first = 0;
  uint64_t last = 0;  // inclusive
  uint64_t length() const { return last - first + 1; }
};

enum class RangeResult {
  None,           // no usable Range header: send the whole representation (200)
  Satisfiable,    // send `range` (206)
  Unsatisfiable,  // 416, Content-Range: bytes */size
};

// Parses a Range header value for a `size`-byte representation. Only single ranges are
// honoured; a multi-range request or a syntax this does not know gets the whole body (RFC
// 9110 lets a server ignore Range).
RangeResult ParseRange(std::string_view header, uint64_t size, ByteRange* range);

// True if an If-None-Match header value ("*", or a list of entity tags, weak or strong)
// matches `etag` under the weak comparison (RFC 9110 13.1.2).
bool IfNoneMatchMatches(std::string_view header, std::string_view etag);

}  // namespace handrig::serve
