// The project's one vertex-normal function (rig, playback mesh, glTF reader and writer,
// figures, generator).
#pragma once

#include <array>
#include <cstdint>
#include <span>

namespace handrig {

// Area-weighted vertex normals: each vertex gets the sum of its triangles' cross products
// (twice their areas; corners counter-clockwise seen from outside, as scans and glTF have them),
// accumulated in double precision and scaled to unit length.
// A vertex in no non-degenerate triangle has no normal: it gets `fallback`, by default
// (0, 0, 0) so that callers can tell. Callers that must store unit vectors say which one: glTF
// files (NORMAL must be unit length) take +Z, the rig's model the back of the hand (+Y).
// positions: xyz per vertex; normals: out, positions.size() floats; indices: three per
// triangle, each < the vertex count (the caller checks).
void ComputeVertexNormals(std::span<const float> positions, std::span<const uint32_t> indices, std::span<float> normals,
                          std::array<float, 3> fallback = {0.0f, 0.0f, 0.0f});

}  // namespace handrig
