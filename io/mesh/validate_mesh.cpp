#include "io/mesh/validate_mesh.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <vector>

#include "io/mesh/internal/errors.h"
#include "core/parallel_for.h"

namespace handrig::io {

using internal::Fail;

namespace {

bool IsFinite(float v) {
  uint32_t bits;
  std::memcpy(&bits, &v, sizeof(bits));
  return (bits & 0x7f800000u) != 0x7f800000u;
}

// First vertex in [begin, end) with a non-finite coordinate, or end. Scans blocks with a
// branch-free test first so the common (clean) case runs at memory speed.
size_t FirstNonFiniteVertex(const float* xyz, size_t begin, size_t end) {
  constexpr size_t kBlock = 1024;
  for (size_t block = begin; block < end; block += kBlock) {
    const size_t block_end = std::min(end, block + kBlock);
    uint32_t any_bad = 0;
    for (size_t i = 3 * block; i < 3 * block_end; ++i) {
      uint32_t bits;
      std::memcpy(&bits, &xyz[i], sizeof(bits));
      any_bad |= static_cast<uint32_t>((bits & 0x7f800000u) == 0x7f800000u);
    }
    if (!any_bad) continue;
    for (size_t v = block; v < block_end; ++v)
      if (!IsFinite(xyz[3 * v]) || !IsFinite(xyz[3 * v + 1]) || !IsFinite(xyz[3 * v + 2])) return v;
  }
  return end;
}

// First triangle in [begin, end) with an index >= vertex_count, or end.
size_t FirstBadTriangle(const uint32_t* indices, size_t begin, size_t end, uint32_t vertex_count) {
  constexpr size_t kBlock = 1024;
  for (size_t block = begin; block < end; block += kBlock) {
    const size_t block_end = std::min(end, block + kBlock);
    uint32_t max_index = 0;
    for (size_t i = 3 * block; i < 3 * block_end; ++i) max_index = std::max(max_index, indices[i]);
    if (max_index < vertex_count) continue;
    for (size_t t = block; t < block_end; ++t)
      if (indices[3 * t] >= vertex_count || indices[3 * t + 1] >= vertex_count || indices[3 * t + 2] >= vertex_count)
        return t;
  }
  return end;
}

}  // namespace

void ValidateMesh(const Mesh& mesh, std::string_view source) {
  if (mesh.positions.size() % 3 != 0)
    Fail(source, "the mesh has ", mesh.positions.size(), " coordinates, not a whole number of x, y, z triples");
  if (mesh.indices.size() % 3 != 0)
    Fail(source, "the mesh has ", mesh.indices.size(), " indices, not a whole number of triangles");
  const size_t vertex_count = mesh.vertex_count();
  if (vertex_count == 0) Fail(source, "the mesh is empty (0 vertices)");
  if (vertex_count > std::numeric_limits<uint32_t>::max())
    Fail(source, "the mesh has ", vertex_count, " vertices, more than 32-bit indices can address");

  // Each chunk finds its first problem; the lowest one is reported, as a serial scan would.
  constexpr size_t kMinPerChunk = 1 << 18;
  std::vector<size_t> first_bad(ResolveThreads(0), vertex_count);
  ParallelFor(vertex_count, 0, [&](size_t begin, size_t end, size_t chunk) {
    const size_t v = FirstNonFiniteVertex(mesh.positions.data(), begin, end);
    first_bad[chunk] = v < end ? v : vertex_count;
  }, kMinPerChunk);
  const size_t bad_vertex = *std::min_element(first_bad.begin(), first_bad.end());
  if (bad_vertex < vertex_count) {
    const float* p = &mesh.positions[3 * bad_vertex];
    Fail(source, "vertex ", bad_vertex, " has a non-finite coordinate (", p[0], ", ", p[1], ", ", p[2], ")");
  }

  const size_t triangle_count = mesh.triangle_count();
  std::fill(first_bad.begin(), first_bad.end(), triangle_count);
  ParallelFor(triangle_count, 0, [&](size_t begin, size_t end, size_t chunk) {
    const size_t t = FirstBadTriangle(mesh.indices.data(), begin, end, static_cast<uint32_t>(vertex_count));
    first_bad[chunk] = t < end ? t : triangle_count;
  }, kMinPerChunk);
  const size_t bad_triangle = *std::min_element(first_bad.begin(), first_bad.end());
  if (bad_triangle < triangle_count) {
    const uint32_t* t = &mesh.indices[3 * bad_triangle];
    Fail(source, "triangle ", bad_triangle, " (", t[0], ", ", t[1], ", ", t[2], ") refers to a vertex beyond the ",
         vertex_count, " vertices");
  }
}

size_t RemoveDegenerateTriangles(uint32_t* indices, size_t index_count) {
  size_t kept = 0;
  for (size_t i = 0; i + 3 <= index_count; i += 3) {
    const uint32_t a = indices[i], b = indices[i + 1], c = indices[i + 2];
    if (a == b || b == c || a == c) continue;
    indices[kept] = a;
    indices[kept + 1] = b;
    indices[kept + 2] = c;
    kept += 3;
  }
  return (index_count / 3) - kept / 3;
}

}  // namespace handrig::io
