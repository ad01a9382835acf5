// Checks every reader runs on its result, for anyone else who builds or receives a Mesh.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/mesh.h"

namespace handrig::io {

// Throws FormatError("<source>: ...") unless the mesh has at least one vertex, whole xyz
// triples and index triples, finite coordinates (names the first bad vertex) and indices
// below the vertex count (names the first bad triangle). Degenerate triangles are allowed.
void ValidateMesh(const Mesh& mesh, std::string_view source);

// Removes triangles that repeat a vertex index, keeping the order of the others; returns how
// many were removed. indices holds index_count / 3 triangles; the kept ones move to the front.
size_t RemoveDegenerateTriangles(uint32_t* indices, size_t index_count);

}  // namespace handrig::io
