#include "compute/mesh_boundary.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <type_traits>
#include <unordered_map>

#include "core/huge_pages.h"
#include "core/parallel_for.h"

namespace handrig {

JobCheck MeshBoundaryJob::Validate() const {
  if (!boundary) return {"boundary: none"};
  if (positions.size() % 3 != 0) return {"positions: " + std::to_string(positions.size()) + " floats, not xyz triples"};
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  return CheckTriangleIndices(indices, positions.size() / 3);
}

namespace {
// splitmix64: a well-mixed 64-bit hash of a vertex id.
inline uint64_t Mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
}  // namespace

void MeshBoundaryJob::Run(unsigned threads) const {
  const size_t n = positions.size() / 3, tris = indices.size() / 3;
  threads = ResolveThreads(threads);
  // No per-vertex "used" flags: a vertex no triangle references keeps a zero balance.
  // Per thread a balance per vertex (8 bytes each: tens of MB at 1M vertices), on huge pages and
  // zeroed by the thread that fills it.
  std::vector<HugeVector<uint64_t>> balance(threads);
  std::vector<double> lengths(threads, 0.0);
  auto pass = [&](auto with_lengths) {
    return ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned ti) {
      balance[ti].assign(n, 0);
      uint64_t* sum = balance[ti].data();
      double length = 0;
      for (size_t t = b; t < e; ++t) {
        const uint32_t v[3] = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
        const uint64_t h[3] = {Mix(v[0]), Mix(v[1]), Mix(v[2])};  // each corner's hash once
        for (int k = 0; k < 3; ++k) {
          const int to = (k + 1) % 3;
          sum[v[k]] += h[to];  // outgoing half-edge v[k] -> v[to]
          sum[v[to]] -= h[k];  // incoming at v[to], from v[k]
        }
        if constexpr (decltype(with_lengths)::value) length += TriangleEdgeLengths(positions, &indices[3 * t]);
      }
      lengths[ti] = length;
    });
  };
  const unsigned used = edge_length_sum ? pass(std::true_type{}) : pass(std::false_type{});
  if (edge_length_sum) {
    double total = 0;
    for (double l : lengths) total += l;
    *edge_length_sum = total;
  }
  boundary->assign(n, 0);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    for (size_t i = b; i < e; ++i) {
      uint64_t s = 0;
      for (unsigned t = 0; t < used; ++t) s += balance[t][i];
      (*boundary)[i] = s != 0;
    }
  });
}

std::vector<uint32_t> LargestCluster(std::span<const float> points, float cell) {
  const size_t n = points.size() / 3;
  if (n == 0) return {};
  auto key = [&](int x, int y, int z) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(x) & 0x1fffff) << 42) |
           (static_cast<uint64_t>(static_cast<uint32_t>(y) & 0x1fffff) << 21) |
           (static_cast<uint64_t>(static_cast<uint32_t>(z) & 0x1fffff));
  };
  std::unordered_map<uint64_t, int> cell_id;
  std::vector<std::array<int, 3>> cells;
  std::vector<int> point_cell(n);
  for (size_t i = 0; i < n; ++i) {
    const int x = static_cast<int>(std::floor(points[3 * i] / cell)), y = static_cast<int>(std::floor(points[3 * i + 1] / cell)),
              z = static_cast<int>(std::floor(points[3 * i + 2] / cell));
    auto [it, inserted] = cell_id.emplace(key(x, y, z), static_cast<int>(cells.size()));
    if (inserted) cells.push_back({x, y, z});
    point_cell[i] = it->second;
  }
  // Connected components of touching cells (26-neighbourhood), breadth first.
  std::vector<int> comp(cells.size(), -1);
  int comps = 0;
  for (size_t c = 0; c < cells.size(); ++c) {
    if (comp[c] >= 0) continue;
    std::vector<int> queue = {static_cast<int>(c)};
    comp[c] = comps;
    for (size_t q = 0; q < queue.size(); ++q) {
      const auto [x, y, z] = cells[queue[q]];
      for (int dx = -1; dx <= 1; ++dx) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = cell_id.find(key(x + dx, y + dy, z + dz));
            if (it != cell_id.end() && comp[it->second] < 0) {
              comp[it->second] = comps;
              queue.push_back(it->second);
            }
          }
        }
      }
    }
    ++comps;
  }
  std::vector<size_t> size(comps, 0);
  for (size_t i = 0; i < n; ++i) ++size[comp[point_cell[i]]];
  const int best = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<uint32_t> out;
  for (size_t i = 0; i < n; ++i) {
    if (comp[point_cell[i]] == best) out.push_back(static_cast<uint32_t>(i));
  }
  return out;
}

}  // namespace handrig
