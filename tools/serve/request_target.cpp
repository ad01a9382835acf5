#include "tools/serve/request_target.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <limits>

namespace handrig::serve {
namespace {
int HexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool ParseU64(std::string_view s, uint64_t* out) {
  if (s.empty() || s.size() > 19) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), *out);
  return ec == std::errc() && p == s.data() + s.size();
}
}  // namespace

std::optional<std::string> PercentDecode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '%') {
      if (i + 2 >= text.size()) return std::nullopt;
      const int hi = HexValue(text[i + 1]), lo = HexValue(text[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      c = static_cast<unsigned char>(hi * 16 + lo);
      i += 2;
    }
    if (c < 0x20 || c == 0x7f) return std::nullopt;
    out.push_back(static_cast<char>(c));
  }
  return out;
}

std::string ModelNameProblem(std::string_view name) {
  if (name.empty()) return "empty model name";
  if (name.size() > 255) return "model name longer than 255 bytes";
  int components = 0;
  size_t start = 0;
  while (start <= name.size()) {
    const size_t end = std::min(name.find('/', start), name.size());
    const std::string_view part = name.substr(start, end - start);
    if (++components > 8) return "model name deeper than 8 folders";
    if (part.empty()) return "empty path component in the model name";
    const char first = part.front();
    const bool first_ok = (first >= 'a' && first <= 'z') || (first >= 'A' && first <= 'Z') ||
                          (first >= '0' && first <= '9') || first == '_';
    if (!first_ok) return "a model name component must start with a letter, digit or '_'";
    for (char c : part) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '-' || c == '.';
      if (!ok) return "model names may only contain letters, digits, '_', '-', '.' and '/'";
    }
    start = end + 1;
  }
  return "";
}

std::optional<std::string> QueryValue(std::string_view query, std::string_view key) {
  size_t start = 0;
  while (start <= query.size()) {
    const size_t end = std::min(query.find('&', start), query.size());
    const std::string_view pair = query.substr(start, end - start);
    const size_t eq = pair.find('=');
    const std::string_view k = pair.substr(0, eq);
    if (k == key) {
      if (eq == std::string_view::npos) return std::string();
      std::string value(pair.substr(eq + 1));
      for (char& c : value)
        if (c == '+') c = ' ';
      return PercentDecode(value);
    }
    start = end + 1;
  }
  return std::nullopt;
}

RangeResult ParseRange(std::string_view header, uint64_t size, ByteRange* range) {
  header = Trim(header);
  constexpr std::string_view kUnit = "bytes=";
  if (header.size() < kUnit.size()) return RangeResult::None;
  for (size_t i = 0; i < kUnit.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(header[i])) != kUnit[i]) return RangeResult::None;
  const std::string_view spec = Trim(header.substr(kUnit.size()));
  if (spec.find(',') != std::string_view::npos) return RangeResult::None;  // multi-range: whole body
  const size_t dash = spec.find('-');
  if (dash == std::string_view::npos) return RangeResult::None;
  const std::string_view a = Trim(spec.substr(0, dash)), b = Trim(spec.substr(dash + 1));
  uint64_t first = 0, last = 0;
  if (a.empty()) {  // suffix: the last b bytes
    uint64_t n = 0;
    if (!ParseU64(b, &n)) return RangeResult::None;
    if (n == 0 || size == 0) return RangeResult::Unsatisfiable;
    range->first = n >= size ? 0 : size - n;
    range->last = size - 1;
    return RangeResult::Satisfiable;
  }
  if (!ParseU64(a, &first)) return RangeResult::None;
  if (b.empty()) {
    last = std::numeric_limits<uint64_t>::max();
  } else if (!ParseU64(b, &last) || last < first) {
    return RangeResult::None;  // invalid syntax: ignored
  }
  if (first >= size) return RangeResult::Unsatisfiable;
  range->first = first;
  range->last = std::min(last, size - 1);
  return RangeResult::Satisfiable;
}

bool IfNoneMatchMatches(std::string_view header, std::string_view etag) {
  auto opaque = [](std::string_view tag) {
    tag = Trim(tag);
    if (tag.size() >= 2 && tag[0] == 'W' && tag[1] == '/') tag.remove_prefix(2);
    return tag;
  };
  const std::string_view mine = opaque(etag);
  size_t start = 0;
  while (start <= header.size()) {
    const size_t end = std::min(header.find(',', start), header.size());
    const std::string_view tag = Trim(header.substr(start, end - start));
    if (tag == "*") return true;
    if (!tag.empty() && opaque(tag) == mine) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace handrig::serve
