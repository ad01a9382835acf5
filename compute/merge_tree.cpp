#include "compute/merge_tree.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "compute/ordered_float.h"
#include "core/huge_pages.h"
#include "core/parallel_for.h"

namespace handrig {

bool MergeTreeJob::Validate() const {
  if (!result || values.empty() || indices.size() % 3 != 0) return false;
  if (!include.empty() && include.size() != values.size()) return false;
  for (uint32_t i : indices) {
    if (i >= values.size()) return false;
  }
  return true;
}

void MergeTreeJob::Run() const {
  const uint32_t n = static_cast<uint32_t>(values.size());
  auto in = [&](uint32_t v) { return values[v] >= min_value && (include.empty() || include[v]); };

  // Compact ids for the included vertices.
  HugeVector<uint32_t> local(n, UINT32_MAX);
  HugeVector<uint32_t> global;
  global.reserve(n);
  for (uint32_t v = 0; v < n; ++v) {
    if (in(v)) {
      local[v] = static_cast<uint32_t>(global.size());
      global.push_back(v);
    }
  }
  const uint32_t m = static_cast<uint32_t>(global.size());

  // Sweep from the highest value down (ties: lower index first, a strict total order): a stable
  // LSD radix sort of the local ids (already in index order) by descending value, four byte
  // passes - several times faster than a comparison sort on a million vertices. The four byte
  // histograms come from one pass; a byte all keys share needs no pass.
  HugeVector<uint32_t> order(m), scratch(m), key(m), key_scratch(m);
  std::vector<std::array<uint32_t, 257>> counts(4, std::array<uint32_t, 257>{});
  for (uint32_t i = 0; i < m; ++i) {
    order[i] = i;
    const uint32_t k = ~OrderedFromFloat(values[global[i]]);
    key[i] = k;
    for (int d = 0; d < 4; ++d) ++counts[d][((k >> (8 * d)) & 0xff) + 1];
  }
  for (int shift = 0; shift < 32; shift += 8) {
    auto& count = counts[shift / 8];
    if (m == 0 || count[((key[0] >> shift) & 0xff) + 1] == m) continue;
    for (int b = 0; b < 256; ++b) count[b + 1] += count[b];
    for (uint32_t i = 0; i < m; ++i) {
      const uint32_t slot = count[(key[i] >> shift) & 0xff]++;
      scratch[slot] = order[i];
      key_scratch[slot] = key[i];
    }
    order.swap(scratch);
    key.swap(key_scratch);
  }
  // From here on a vertex is its rank in the sweep: each vertex's rank (or UINT32_MAX, left out).
  HugeVector<uint32_t>& rank_of = local;  // reused: local ids are not needed again
  HugeVector<uint32_t> vertex_at(m);      // rank -> vertex
  for (uint32_t r = 0; r < m; ++r) {
    vertex_at[r] = global[order[r]];
    rank_of[vertex_at[r]] = r;
  }
  global = {};
  order = {};
  scratch = {};
  key = {};
  key_scratch = {};

  // Per rank, its neighbours swept before it (lower ranks): all the sweep looks at, in a CSR
  // half the size of the full adjacency. Built over ranges of triangles in parallel, each range's
  // entries after the previous range's, so every list keeps triangle order (which the sweep's
  // events depend on) whatever the thread count.
  HugeVector<uint32_t> offsets(m + 1, 0);
  const size_t tris = indices.size() / 3;
  const unsigned threads = ParallelRangeCount(tris, 0, 1 << 16);
  std::vector<HugeVector<uint32_t>> cursor(threads);  // per range: its entries per rank, then where they go
  auto for_edges = [&](size_t b, size_t e, auto&& edge) {
    for (size_t t = b; t < e; ++t) {
      const uint32_t r[3] = {rank_of[indices[3 * t]], rank_of[indices[3 * t + 1]], rank_of[indices[3 * t + 2]]};
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = r[k], c = r[(k + 1) % 3];
        if (a != UINT32_MAX && c != UINT32_MAX && a != c) edge(std::max(a, c), std::min(a, c));
      }
    }
  };
  ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned ti) {
    HugeVector<uint32_t>& count = cursor[ti];
    count.assign(m, 0);
    for_edges(b, e, [&](uint32_t hi, uint32_t) { ++count[hi]; });
  }, 1 << 16);
  for (uint32_t v = 0; v < m; ++v) {
    uint32_t at = offsets[v];
    for (HugeVector<uint32_t>& c : cursor) {
      const uint32_t k = c[v];
      c[v] = at;
      at += k;
    }
    offsets[v + 1] = at;
  }
  HugeVector<uint32_t> lower(offsets[m]);
  ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned ti) {
    uint32_t* fill = cursor[ti].data();
    for_edges(b, e, [&](uint32_t hi, uint32_t lo) { lower[fill[hi]++] = lo; });
  }, 1 << 16);
  cursor = {};

  HugeVector<uint32_t> parent(m);  // union-find over ranks
  HugeVector<uint32_t> top(m);     // per root: its component's maximum (the lowest rank in it)
  HugeVector<uint32_t> slot(m);    // per maximum (rank): its index in tree.maxima
  auto find = [&](uint32_t x) {
    uint32_t r = x;
    while (parent[r] != r) r = parent[r];
    while (parent[x] != r) {
      const uint32_t next = parent[x];
      parent[x] = r;
      x = next;
    }
    return r;
  };

  MergeTree& tree = *result;
  tree = {};
  for (uint32_t v = 0; v < m; ++v) {
    parent[v] = v;
    top[v] = v;
    uint32_t root = UINT32_MAX;
    for (uint32_t k = offsets[v]; k < offsets[v + 1]; ++k) {
      const uint32_t ru = find(lower[k]);
      if (root == UINT32_MAX) {
        root = ru;
        continue;
      }
      if (ru == root) continue;
      // Two components meet at v: the one with the lower maximum (higher rank) ends here.
      uint32_t hi = root, lo = ru;
      if (top[lo] < top[hi]) std::swap(hi, lo);
      tree.events.push_back({vertex_at[v], vertex_at[top[hi]], vertex_at[top[lo]]});
      tree.persistence[slot[top[lo]]] = values[vertex_at[top[lo]]] - values[vertex_at[v]];
      parent[lo] = hi;
      root = hi;
    }
    if (root == UINT32_MAX) {
      // No swept neighbour: a new maximum (its persistence is fixed when it merges, or below).
      slot[v] = static_cast<uint32_t>(tree.maxima.size());
      tree.maxima.push_back(vertex_at[v]);
      tree.persistence.push_back(std::numeric_limits<float>::infinity());
    } else {
      parent[v] = root;
    }
  }
  // The size of each component left when the sweep ends, for the maxima that never merged: a
  // scan's debris (a fused-in bubble, a floating fragment) is such a component, and small.
  tree.swept = m;
  tree.final_size.assign(tree.maxima.size(), 0);
  {
    HugeVector<uint32_t> size(m, 0);
    for (uint32_t v = 0; v < m; ++v) ++size[find(v)];
    for (size_t k = 0; k < tree.maxima.size(); ++k) {
      if (!std::isinf(tree.persistence[k])) continue;
      tree.final_size[k] = size[find(rank_of[tree.maxima[k]])];
    }
  }
  // Components that never merged die where the sweep stops: only the highest keeps infinity.
  if (m > 0) {
    const float floor_value = values[vertex_at[m - 1]];
    for (size_t k = 1; k < tree.maxima.size(); ++k) {
      if (std::isinf(tree.persistence[k])) tree.persistence[k] = values[tree.maxima[k]] - floor_value;
    }
  }
}

std::vector<ChosenMerge> MergesBetween(const MergeTree& tree, std::span<const uint32_t> chosen) {
  std::unordered_map<uint32_t, uint32_t> mask;  // component maximum -> chosen maxima inside
  for (size_t i = 0; i < chosen.size() && i < 32; ++i) mask[chosen[i]] |= 1u << i;
  std::vector<ChosenMerge> out;
  for (const MergeEvent& e : tree.events) {
    const uint32_t a = mask.count(e.survivor) ? mask[e.survivor] : 0;
    const uint32_t b = mask.count(e.absorbed) ? mask[e.absorbed] : 0;
    if (a && b) out.push_back({e.saddle, a, b});
    if (b) mask[e.survivor] = a | b;
  }
  return out;
}

}  // namespace handrig
