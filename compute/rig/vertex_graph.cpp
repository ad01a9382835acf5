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
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= n) {
      throw RigError("vertex graph: triangle " + std::to_string(i / 3) + " uses vertex " + std::to_string(indices[i]) +
                     " of " + std::to_string(n));
    }
  }
  // Triangles around each vertex, then per vertex the distinct other corners of those triangles
  // (counted in one parallel pass, written in a second): no edge list with duplicates is ever
  // materialised (large fresh allocations fault in slowly).
  std::vector<uint32_t> start(n + 1, 0);
  for (uint32_t i : indices) ++start[i + 1];
  for (size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  std::vector<uint32_t> around(indices.size());
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (size_t i = 0; i < indices.size(); ++i) around[fill[indices[i]]++] = static_cast<uint32_t>(i / 3);
  }
  // The distinct neighbours of v, sorted, into `out` (reused scratch).
  auto ring = [&](size_t v, std::vector<uint32_t>& out) {
    out.clear();
    for (uint32_t k = start[v]; k < start[v + 1]; ++k) {
      const uint32_t* t = &indices[3 * size_t{around[k]}];
      for (int c = 0; c < 3; ++c) {
        if (t[c] != v) out.push_back(t[c]);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  };
  VertexGraph g;
  g.offsets.assign(n + 1, 0);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    std::vector<uint32_t> scratch;
    for (size_t v = b; v < e; ++v) {
      ring(v, scratch);
      g.offsets[v + 1] = static_cast<uint32_t>(scratch.size());
    }
  });
  for (size_t v = 0; v < n; ++v) g.offsets[v + 1] += g.offsets[v];
  g.neighbours.resize(2 * size_t{g.offsets[n]});
  const double inv_unit = 1.0 / static_cast<double>(unit);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    std::vector<uint32_t> scratch;
    for (size_t v = b; v < e; ++v) {
      ring(v, scratch);
      const float* pv = &positions[3 * v];
      uint32_t out = g.offsets[v];
      for (uint32_t u : scratch) {
        const float* pu = &positions[3 * size_t{u}];
        const double dx = pu[0] - pv[0], dy = pu[1] - pv[1], dz = pu[2] - pv[2];
        const double len = std::round(std::sqrt(dx * dx + dy * dy + dz * dz) * inv_unit);
        g.neighbours[2 * size_t{out}] = u;
        g.neighbours[2 * size_t{out} + 1] = static_cast<uint32_t>(std::clamp(len, 1.0, 4.0e9));
        ++out;
      }
    }
  });
  return g;
}

}  // namespace handrig
