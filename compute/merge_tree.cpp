#include "compute/merge_tree.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>

#include "compute/ordered_float.h"
#include "core/huge_pages.h"
#include "core/parallel_for.h"

namespace handrig {

JobCheck MergeTreeJob::Validate() const {
  if (!result) return {"result: none"};
  if (values.empty()) return {"values: none"};
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (!include.empty() && include.size() != values.size()) {
    return {"include: " + std::to_string(include.size()) + " flags for " + std::to_string(values.size()) + " values"};
  }
  return CheckTriangleIndices(indices, values.size());
}

namespace {

using Scratch = HugeBuffer<uint32_t>;  // written before read: not zeroed

// The sort's 64-bit elements (key << 32 | vertex) in uint32 storage, two words each, so that the
// same memory serves as uint32 arrays once the sort is done.
inline uint64_t Load64(const uint32_t* p, size_t i) {
  uint64_t x;
  std::memcpy(&x, p + 2 * i, 8);
  return x;
}
inline void Store64(uint32_t* p, size_t i, uint64_t x) { std::memcpy(p + 2 * i, &x, 8); }

constexpr size_t kMinPerRange = size_t{1} << 16;

}  // namespace

void MergeTreeJob::Run() const {
  const uint32_t n = static_cast<uint32_t>(values.size());
  auto in = [&](uint32_t v) { return values[v] >= min_value && (include.empty() || include[v]); };
  auto key_of = [&](uint32_t v) { return ~OrderedFromFloat(values[v]); };

  // The included vertices in index order, counted per range, with their keys' range.
  struct RangeInfo {
    uint32_t count = 0, key_min = UINT32_MAX, key_max = 0;
  };
  const unsigned vranges = ParallelRangeCount(n, threads, kMinPerRange);
  std::vector<RangeInfo> info(vranges);
  Scratch rank_store(n);
  uint32_t* const rank_of = rank_store.data();  // per vertex: its rank in the sweep, UINT32_MAX if left out
  ParallelFor(n, vranges, [&](size_t b, size_t e, unsigned r) {
    RangeInfo ri;
    for (size_t i = b; i < e; ++i) {
      const uint32_t v = static_cast<uint32_t>(i);
      if (!in(v)) {
        rank_of[v] = UINT32_MAX;
        continue;
      }
      rank_of[v] = 0;
      const uint32_t k = key_of(v);
      ++ri.count;
      ri.key_min = std::min(ri.key_min, k);
      ri.key_max = std::max(ri.key_max, k);
    }
    info[r] = ri;
  }, kMinPerRange);
  uint32_t m = 0, key_min = UINT32_MAX, key_max = 0;
  std::vector<uint32_t> first(vranges);
  for (unsigned r = 0; r < vranges; ++r) {
    first[r] = m;
    m += info[r].count;
    key_min = std::min(key_min, info[r].key_min);
    key_max = std::max(key_max, info[r].key_max);
  }

  // Sweep from the highest value down (ties: lower index first, a strict total order): a stable
  // LSD radix sort of (key, vertex) in index order by descending value. The keys less their
  // minimum need fewer bits than a float (a Hand norm from a quarter of the top to the top spans
  // about 25), sorted in as few passes of up to 11 bits; each pass counts and scatters over
  // ranges in parallel, each range's elements after the previous range's in every bucket
  // (stable, so the order is the same whatever the thread count).
  Scratch buf_a(2 * size_t{m} + 2), buf_b(2 * size_t{m} + 2);
  uint32_t* src = buf_a.data();
  uint32_t* dst = buf_b.data();
  ParallelFor(n, vranges, [&](size_t b, size_t e, unsigned r) {
    uint32_t at = first[r];
    for (size_t i = b; i < e; ++i) {
      const uint32_t v = static_cast<uint32_t>(i);
      if (rank_of[v] == UINT32_MAX) continue;
      Store64(src, at++, (uint64_t{key_of(v) - key_min} << 32) | v);
    }
  }, kMinPerRange);
  const int bits = m ? std::bit_width(key_max - key_min) : 0;
  const int passes = (bits + 10) / 11, width = passes ? (bits + passes - 1) / passes : 0;
  const uint32_t buckets = 1u << width, mask = buckets - 1;
  const unsigned sranges = ParallelRangeCount(m, threads, kMinPerRange);
  std::vector<uint32_t> hist(size_t{sranges} * buckets);
  for (int p = 0; p < passes; ++p) {
    const int shift = 32 + p * width;
    std::fill(hist.begin(), hist.end(), 0);
    ParallelFor(m, sranges, [&](size_t b, size_t e, unsigned r) {
      uint32_t* h = hist.data() + size_t{r} * buckets;
      for (size_t i = b; i < e; ++i) ++h[(Load64(src, i) >> shift) & mask];
    }, kMinPerRange);
    // Where each range's share of each bucket goes; a digit all keys share needs no pass.
    uint32_t at = 0;
    bool shared = false;
    for (uint32_t d = 0; d < buckets; ++d) {
      uint32_t total = 0;
      for (unsigned r = 0; r < sranges; ++r) {
        uint32_t& h = hist[size_t{r} * buckets + d];
        const uint32_t c = h;
        h = at;
        at += c;
        total += c;
      }
      shared = shared || total == m;
    }
    if (shared) continue;
    ParallelFor(m, sranges, [&](size_t b, size_t e, unsigned r) {
      uint32_t* slot = hist.data() + size_t{r} * buckets;
      for (size_t i = b; i < e; ++i) {
        const uint64_t x = Load64(src, i);
        Store64(dst, slot[(x >> shift) & mask]++, x);
      }
    }, kMinPerRange);
    std::swap(src, dst);
  }
  // From here on a vertex is its rank in the sweep. The sort's buffers are reused: `dst` holds
  // rank -> vertex and the union-find's parents, `src` the adjacency's first two ranges.
  uint32_t* const vertex_at = dst;  // [0, m)
  ParallelFor(m, sranges, [&](size_t b, size_t e, unsigned) {
    for (size_t r = b; r < e; ++r) {
      const uint32_t v = static_cast<uint32_t>(Load64(src, r));
      vertex_at[r] = v;
      rank_of[v] = static_cast<uint32_t>(r);
    }
  }, kMinPerRange);

  // Per rank, its neighbours swept before it (lower ranks): all the sweep looks at, half the
  // full adjacency. Built over ranges of triangles in parallel, one CSR per range (shared, the
  // ranges' threads would write the same cache lines: consecutive ranks lie anywhere on the
  // mesh); the sweep reads a rank's lists range after range, which is triangle order (the
  // sweep's events depend on it) whatever the thread count. At most four ranges: the sweep
  // reads each one's offsets per rank.
  const size_t tris = indices.size() / 3;
  const unsigned tranges = ParallelRangeCount(tris, std::min(ResolveThreads(threads), 4u), kMinPerRange);
  std::vector<uint32_t*> end(tranges);  // per range and rank: where its list ends (where the next begins)
  std::vector<std::unique_ptr<Scratch>> more;  // ranges beyond the two the sort buffer holds
  for (unsigned r = 0; r < tranges; ++r) {
    if (r < 2) {
      end[r] = src + size_t{r} * m;
    } else {
      more.push_back(std::make_unique<Scratch>(m));
      end[r] = more.back()->data();
    }
  }
  auto for_edges = [&](size_t b, size_t e, auto&& edge) {
    for (size_t t = b; t < e; ++t) {
      const uint32_t r[3] = {rank_of[indices[3 * t]], rank_of[indices[3 * t + 1]], rank_of[indices[3 * t + 2]]};
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = r[k], c = r[(k + 1) % 3];
        if (a != UINT32_MAX && c != UINT32_MAX && a != c) edge(std::max(a, c), std::min(a, c));
      }
    }
  };
  // Each range counts its entries per rank, then turns the counts into where each list starts.
  std::vector<uint32_t> entries(tranges);
  ParallelFor(tris, tranges, [&](size_t b, size_t e, unsigned ti) {
    uint32_t* count = end[ti];
    std::fill(count, count + m, 0u);
    for_edges(b, e, [&](uint32_t hi, uint32_t) { ++count[hi]; });
    uint32_t at = 0;
    for (uint32_t v = 0; v < m; ++v) {
      const uint32_t k = count[v];
      count[v] = at;
      at += k;
    }
    entries[ti] = at;
  }, kMinPerRange);
  std::vector<std::unique_ptr<Scratch>> lower_store(tranges);
  std::vector<uint32_t*> lower(tranges);
  for (unsigned r = 0; r < tranges; ++r) {
    lower_store[r] = std::make_unique<Scratch>(entries[r]);
    lower[r] = lower_store[r]->data();
  }
  // Filled, each list's start has moved to its end.
  ParallelFor(tris, tranges, [&](size_t b, size_t e, unsigned ti) {
    uint32_t* fill = end[ti];
    uint32_t* out = lower[ti];
    for_edges(b, e, [&](uint32_t hi, uint32_t lo) { out[fill[hi]++] = lo; });
  }, kMinPerRange);

  // Union-find over ranks. A component's root is always its maximum (the lowest rank in it: a
  // merge hangs the lower maximum's root under the higher's), and maxima are born in rank order,
  // so comparing roots compares maxima. Per root, its index in tree.maxima (written for maxima
  // only: most of its pages are never touched).
  uint32_t* const parent = dst + m;
  Scratch slot_store(m);
  uint32_t* const slot = slot_store.data();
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
    uint32_t root = UINT32_MAX;
    for (unsigned r = 0; r < tranges; ++r) {
      const uint32_t* list = lower[r];
      for (uint32_t k = v ? end[r][v - 1] : 0, k_end = end[r][v]; k < k_end; ++k) {
        const uint32_t ru = find(list[k]);
        if (root == UINT32_MAX) {
          root = ru;
          continue;
        }
        if (ru == root) continue;
        // Two components meet at v: the one with the lower maximum (higher rank) ends here.
        const uint32_t hi = std::min(root, ru), lo = std::max(root, ru);
        const uint32_t hi_max = tree.maxima[slot[hi]], lo_max = tree.maxima[slot[lo]];
        tree.events.push_back({vertex_at[v], hi_max, lo_max});
        tree.persistence[slot[lo]] = values[lo_max] - values[vertex_at[v]];
        parent[lo] = hi;
        root = hi;
      }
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
    uint32_t* const size = src;  // the adjacency is done with
    std::fill(size, size + m, 0u);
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
