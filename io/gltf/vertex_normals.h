// Vertex normals for models that arrive without them: util::ComputeVertexNormals with +Z for a
// vertex in no non-degenerate triangle (glTF's NORMAL must be unit length).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "core/vertex_normals.h"

namespace handrig::io {

// Indices must be < vertex_count (checked by the caller); normals: 3 floats per vertex.
inline void ComputeVertexNormals(std::span<const float> positions, size_t vertex_count, std::span<const uint32_t> indices,
                                 std::span<float> normals) {
  handrig::ComputeVertexNormals(positions.first(3 * vertex_count), indices, normals, {0.0f, 0.0f, 1.0f});
}

}  // namespace handrig::io
