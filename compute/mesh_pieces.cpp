#include "compute/mesh_pieces.h"

#include <algorithm>
#include <atomic>
#include <numeric>
#include <string>

#include "core/parallel_for.h"

namespace handrig {

JobCheck MeshPiecesJob::Validate() const {
  if (!keep) return {"keep: no output"};
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + " is not a multiple of 3"};
  if (vertex_count >= UINT32_MAX) return {"vertex_count: " + std::to_string(vertex_count) + " does not fit 32-bit indices"};
  if (!(keep_fraction >= 0.0 && keep_fraction <= 1.0)) return {"keep_fraction: outside 0..1"};
  for (size_t i = 0; i < indices.size(); ++i) {
    if (indices[i] >= vertex_count) {
      return {"indices: triangle " + std::to_string(i / 3) + " uses vertex " + std::to_string(indices[i]) + " of " +
              std::to_string(vertex_count)};
    }
  }
  return {};
}

namespace {

// A concurrent union-find over vertex ids (Anderson and Woll's scheme): a root is linked under
// the smaller of the two roots by a compare-and-swap, so every parent id is at most its child's,
// and a path is halved by plain stores of an ancestor (still one after any concurrent link).
// The pieces come out the same whatever the threads' interleaving.
uint32_t Root(uint32_t* parent, uint32_t v) {
  for (;;) {
    const uint32_t p = std::atomic_ref<uint32_t>(parent[v]).load(std::memory_order_relaxed);
    if (p == v) return v;
    const uint32_t g = std::atomic_ref<uint32_t>(parent[p]).load(std::memory_order_relaxed);
    if (g != p) std::atomic_ref<uint32_t>(parent[v]).store(g, std::memory_order_relaxed);
    v = g;
  }
}

void Join(uint32_t* parent, uint32_t a, uint32_t b) {
  for (;;) {
    a = Root(parent, a);
    b = Root(parent, b);
    if (a == b) return;
    if (a > b) std::swap(a, b);
    uint32_t expected = b;  // b is a root unless the other thread linked it meanwhile
    if (std::atomic_ref<uint32_t>(parent[b]).compare_exchange_strong(expected, a, std::memory_order_relaxed)) return;
  }
}

}  // namespace

void MeshPiecesJob::Run(unsigned threads) const {
  const size_t n = vertex_count;
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  const size_t triangles = indices.size() / 3;
  ParallelFor(triangles, threads, [&](size_t begin, size_t end, unsigned) {
    uint32_t* p = parent.data();
    for (size_t t = begin; t < end; ++t) {
      const uint32_t* tri = indices.data() + 3 * t;
      Join(p, tri[0], tri[1]);
      Join(p, tri[0], tri[2]);
    }
  }, 1u << 16);
  // Every parent id is at most its child's (the smaller root wins, halving only lowers it), so
  // one pass in increasing order replaces each id by its piece's label: a root takes the next
  // label, any other vertex its parent's, which the pass has already relabelled.
  std::vector<uint32_t> size;
  for (size_t v = 0; v < n; ++v) {
    if (parent[v] == v) {
      parent[v] = static_cast<uint32_t>(size.size());
      size.push_back(0);
    } else {
      parent[v] = parent[parent[v]];
    }
    ++size[parent[v]];
  }
  // A piece of one vertex is a vertex in no triangle (or in degenerate ones alone).
  const uint32_t largest = size.empty() ? 0 : *std::max_element(size.begin(), size.end());
  const double floor = std::max(2.0, keep_fraction * largest);
  size_t count = 0, dropped = 0, loose = 0;
  for (const uint32_t s : size) {
    if (s == 1) {
      ++loose;
      continue;
    }
    ++count;
    if (s < floor) ++dropped;
  }
  keep->resize(n);
  size_t dropped_v = 0;
  for (size_t v = 0; v < n; ++v) {
    const bool k = size[parent[v]] >= floor;
    (*keep)[v] = k;
    dropped_v += !k;
  }
  if (pieces) *pieces = count;
  if (dropped_pieces) *dropped_pieces = dropped;
  if (dropped_vertices) *dropped_vertices = dropped_v;
  if (loose_vertices) *loose_vertices = loose;
}

}  // namespace handrig
