#include "compute/rig/vertex_graph.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "compute/rig/rig_error.h"
#include "core/parallel_for.h"

namespace handrig {

VertexGraph BuildVertexGraph(std::span<const float> positions, std::span<const uint32_t> indices, float unit,
                             unsigned threads) {
  const size_t n = positions.size() / 3;
  if (indices.size() % 3 != 0) throw RigError("vertex graph: index count " + std::to_string(indices.size()) + " is not a multiple of 3");
  if (n >= UINT32_MAX || indices.size() >= UINT32_MAX / 2) throw RigError("vertex graph: mesh too large");
  if (!(unit > 0.0f)) throw RigError("vertex graph: distance unit must be positive");
  threads = ResolveThreads(threads);
  // Triangles around each vertex, in increasing order (a counting sort by corner, each range of
  // triangles counted and placed by its own thread after the ranges before it), then per vertex
  // the distinct other corners of those triangles: no edge list with duplicates is ever
  // materialised (large fresh allocations fault in slowly).
  const size_t tris = indices.size() / 3;
  const unsigned ranges = ParallelRangeCount(tris, threads, 65536);
  std::vector<std::vector<uint32_t>> counts(ranges);
  std::vector<size_t> bad(ranges, SIZE_MAX);  // each range's first index out of range
  ParallelFor(
      tris, ranges,
      [&](size_t b, size_t e, unsigned r) {
        std::vector<uint32_t>& c = counts[r];
        c.assign(n, 0);
        for (size_t i = 3 * b; i < 3 * e; ++i) {
          if (indices[i] >= n) {
            bad[r] = i;
            return;
          }
          ++c[indices[i]];
        }
      },
      65536);
  for (const size_t i : bad) {
    if (i != SIZE_MAX) {
      throw RigError("vertex graph: triangle " + std::to_string(i / 3) + " uses vertex " + std::to_string(indices[i]) +
                     " of " + std::to_string(n));
    }
  }
  // start[v]: v's first slot; counts[r][v] becomes range r's first slot for v.
  std::vector<uint32_t> start(n + 1, 0);
  for (size_t v = 0; v < n; ++v) {
    uint32_t at = start[v];
    for (unsigned r = 0; r < ranges; ++r) {
      const uint32_t c = counts[r][v];
      counts[r][v] = at;
      at += c;
    }
    start[v + 1] = at;
  }
  std::vector<uint32_t> around(indices.size());
  ParallelFor(
      tris, ranges,
      [&](size_t b, size_t e, unsigned r) {
        std::vector<uint32_t>& fill = counts[r];
        for (size_t i = 3 * b; i < 3 * e; ++i) around[fill[indices[i]]++] = static_cast<uint32_t>(i / 3);
        std::vector<uint32_t>().swap(fill);
      },
      65536);
  // Each range of vertices keeps its rows (distinct neighbours, sorted) until the offsets are known.
  VertexGraph g;
  g.offsets.assign(n + 1, 0);
  const unsigned vertex_ranges = ParallelRangeCount(n, threads);
  std::vector<std::vector<uint32_t>> rows(vertex_ranges);
  ParallelFor(n, vertex_ranges, [&](size_t b, size_t e, unsigned r) {
    std::vector<uint32_t>& out = rows[r];
    out.reserve(7 * (e - b));
    for (size_t v = b; v < e; ++v) {
      const size_t first = out.size();
      for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
        const uint32_t* t = &indices[3 * size_t{around[k]}];
        for (int c = 0; c < 3; ++c) {
          if (t[c] != v) out.push_back(t[c]);
        }
      }
      std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
      out.erase(std::unique(out.begin() + static_cast<std::ptrdiff_t>(first), out.end()), out.end());
      g.offsets[v + 1] = static_cast<uint32_t>(out.size() - first);
    }
  });
  std::vector<uint32_t>().swap(around);
  for (size_t v = 0; v < n; ++v) g.offsets[v + 1] += g.offsets[v];
  g.neighbours.resize(2 * size_t{g.offsets[n]});
  const double inv_unit = 1.0 / static_cast<double>(unit);
  ParallelFor(n, vertex_ranges, [&](size_t b, size_t e, unsigned r) {
    const uint32_t* u = rows[r].data();
    for (size_t v = b; v < e; ++v) {
      const float* pv = &positions[3 * v];
      for (uint32_t out = g.offsets[v]; out < g.offsets[v + 1]; ++out, ++u) {
        const float* pu = &positions[3 * size_t{*u}];
        const double dx = pu[0] - pv[0], dy = pu[1] - pv[1], dz = pu[2] - pv[2];
        const double len = std::round(std::sqrt(dx * dx + dy * dy + dz * dz) * inv_unit);
        g.neighbours[2 * size_t{out}] = *u;
        g.neighbours[2 * size_t{out} + 1] = static_cast<uint32_t>(std::clamp(len, 1.0, 4.0e9));
      }
    }
    std::vector<uint32_t>().swap(rows[r]);
  });
  return g;
}

}  // namespace handrig
