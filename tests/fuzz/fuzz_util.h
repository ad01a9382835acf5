// Shared by the libFuzzer targets: the input as bytes, and checks that abort (so libFuzzer
// records a crash) when a parser's promise is broken.
#pragma once

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string_view>

#include "core/mesh.h"

namespace handrig::fuzz {

inline std::string_view Bytes(const uint8_t* data, size_t size) { return {reinterpret_cast<const char*>(data), size}; }

// Aborts with a message: the fuzzer saves the input as a crash artifact.
[[noreturn]] inline void Broken(const char* what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what);
  std::abort();
}

inline void Check(bool ok, const char* what) {
  if (!ok) Broken(what);
}

// Same positions bit for bit (so -0 and +0 differ) and same indices.
inline bool SameMesh(const io::Mesh& a, const io::Mesh& b) {
  return a.positions.size() == b.positions.size() && a.indices == b.indices &&
         (a.positions.empty() || std::memcmp(a.positions.data(), b.positions.data(), a.positions.size() * sizeof(float)) == 0);
}

}  // namespace handrig::fuzz
