// Building FormatError messages: "<source>: <what>", pieces streamed in (error path only).
#pragma once

#include <sstream>
#include <string>
#include <string_view>

#include "core/mesh.h"

namespace handrig::io::internal {

template <class... Parts>
std::string Message(const Parts&... parts) {
  std::ostringstream out;
  out.precision(9);
  (out << ... << parts);
  return out.str();
}

template <class... Parts>
[[noreturn]] void Fail(std::string_view source, const Parts&... parts) {
  throw FormatError(Message(source, ": ", parts...));
}

// A short, printable excerpt of untrusted text for messages ("abc..." with escapes).
std::string Quote(std::string_view text, size_t max_chars = 40);

}  // namespace handrig::io::internal
