// The PLY the benchmarks hand to Debian's draco_encoder: float x, y, z, nx, ny, nz per vertex and
// "list uchar uint vertex_indices" triangles, written atomically. (io::WritePly writes positions
// only: no product output needs normals in a PLY.)
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <string>

#include "core/atomic_file.h"

namespace handrig::bench {

inline void WritePlyWithNormals(const std::string& path, std::span<const float> positions, std::span<const float> normals,
                                std::span<const uint32_t> indices) {
  const size_t n = positions.size() / 3, f = indices.size() / 3;
  std::string bytes = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                      "\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\n"
                      "property float nz\nelement face " + std::to_string(f) +
                      "\nproperty list uchar uint vertex_indices\nend_header\n";
  const size_t header = bytes.size();
  bytes.resize(header + n * 24 + f * 13);
  char* w = bytes.data() + header;
  for (size_t v = 0; v < n; ++v, w += 24) {
    std::memcpy(w, &positions[3 * v], 12);
    std::memcpy(w + 12, &normals[3 * v], 12);
  }
  for (size_t t = 0; t < f; ++t, w += 13) {
    *w = 3;
    std::memcpy(w + 1, &indices[3 * t], 12);
  }
  util::WriteFileAtomically(path, bytes);
}

}  // namespace handrig::bench
