#include "tools/synth/sparse_marching_cubes.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "tools/synth/mc_table.h"
#include "core/parallel_for.h"

namespace handrig::synth {
namespace {

constexpr int B = kBlockCells;
constexpr int S = B + 1;           // samples per block side (shared with the neighbours)
constexpr int kSamples = S * S * S;
constexpr int kStride[3] = {1, S, S * S};
// Interpolated crossings stay this far from the cell corners, so no two vertices coincide and
// no triangle has zero area (three points on three different cube edges, away from their ends,
// are never collinear).
constexpr double kMinEdgeFraction = 0.01;

struct BlockData {
  std::array<int, 3> coord{};
  std::vector<uint16_t> edges;   // crossed edges it owns (those starting at local [0,8)^3), ascending id
  std::vector<float> xyz;        // their vertices
  std::vector<uint16_t> cells;   // crossed cells, local id (k * 8 + j) * 8 + i
  std::vector<uint8_t> configs;  // their inside masks
  uint32_t needs = 0;            // neighbours (bit (dx+1) + 3 (dy+1) + 9 (dz+1)) whose cells the surface enters
};

inline int SampleIndex(int i, int j, int k) { return (k * S + j) * S + i; }
inline uint16_t EdgeId(int axis, int i, int j, int k) { return static_cast<uint16_t>(axis * 512 + (k * B + j) * B + i); }

uint64_t BlockKey(const SurfaceGrid& g, int x, int y, int z) {
  return (static_cast<uint64_t>(z) * g.blocks[1] + static_cast<uint64_t>(y)) * g.blocks[0] + static_cast<uint64_t>(x);
}

glm::vec3 SamplePosition(const SurfaceGrid& g, int gi, int gj, int gk) {
  // Computed from global integer coordinates alone, so both blocks sharing a sample get the same bits.
  return glm::vec3(g.origin + g.spacing * glm::dvec3(gi, gj, gk));
}

struct Scratch {
  std::array<glm::vec3, kSamples> points;
  std::array<float, kSamples> values;
  std::array<uint8_t, kSamples> inside;
};

void SampleBlock(const DistanceField& field, const SurfaceGrid& g, BlockData& block, Scratch& s, bool geometry) {
  const int x0 = block.coord[0] * B, y0 = block.coord[1] * B, z0 = block.coord[2] * B;
  for (int k = 0; k < S; ++k) {
    for (int j = 0; j < S; ++j) {
      for (int i = 0; i < S; ++i) s.points[SampleIndex(i, j, k)] = SamplePosition(g, x0 + i, y0 + j, z0 + k);
    }
  }
  const glm::vec3 centre = glm::vec3(g.origin + g.spacing * glm::dvec3(x0 + 0.5 * B, y0 + 0.5 * B, z0 + 0.5 * B));
  const float radius = static_cast<float>(0.5 * B * std::sqrt(3.0) * g.spacing * (1.0 + 1e-5));
  field.Values(s.points.data(), kSamples, centre, radius, s.values.data());
  for (int n = 0; n < kSamples; ++n) s.inside[n] = s.values[n] < 0.0f;

  // Crossed edges this block owns, with their vertices.
  for (int axis = 0; axis < 3; ++axis) {
    for (int k = 0; k < B; ++k) {
      for (int j = 0; j < B; ++j) {
        for (int i = 0; i < B; ++i) {
          const int a = SampleIndex(i, j, k), b = a + kStride[axis];
          if (s.inside[a] == s.inside[b]) continue;
          block.edges.push_back(EdgeId(axis, i, j, k));
          if (!geometry) continue;
          const double va = s.values[a], vb = s.values[b];
          const double t = std::clamp(va / (va - vb), kMinEdgeFraction, 1.0 - kMinEdgeFraction);
          glm::dvec3 local(x0 + i, y0 + j, z0 + k);
          local[axis] += t;
          const glm::dvec3 p = g.origin + g.spacing * local;
          block.xyz.insert(block.xyz.end(), {float(p.x), float(p.y), float(p.z)});
        }
      }
    }
  }
  // Crossed cells.
  if (geometry) {
    for (int k = 0; k < B; ++k) {
      for (int j = 0; j < B; ++j) {
        for (int i = 0; i < B; ++i) {
          const int base = SampleIndex(i, j, k);
          int mask = 0;
          for (int c = 0; c < 8; ++c) {
            const int n = base + (c & 1) * kStride[0] + ((c >> 1) & 1) * kStride[1] + ((c >> 2) & 1) * kStride[2];
            mask |= s.inside[n] << c;
          }
          if (mask == 0 || mask == 255) continue;
          block.cells.push_back(static_cast<uint16_t>((k * B + j) * B + i));
          block.configs.push_back(static_cast<uint8_t>(mask));
        }
      }
    }
  }
  // A crossed lattice edge on the block's boundary is shared with cells of the neighbours: they
  // hold surface too and must be sampled.
  for (int axis = 0; axis < 3; ++axis) {
    const int b = (axis + 1) % 3, c = (axis + 2) % 3;
    int n[3];
    for (n[c] = 0; n[c] < S; ++n[c]) {
      for (n[b] = 0; n[b] < S; ++n[b]) {
        const bool on_b = n[b] == 0 || n[b] == B, on_c = n[c] == 0 || n[c] == B;
        if (!on_b && !on_c) continue;
        for (n[axis] = 0; n[axis] < B; ++n[axis]) {
          const int a = SampleIndex(n[0], n[1], n[2]);
          if (s.inside[a] == s.inside[a + kStride[axis]]) continue;
          // The four cells around the edge: cell coordinates n[b] - 1 or n[b], n[c] - 1 or n[c].
          for (int db = -1; db <= 0; ++db) {
            for (int dc = -1; dc <= 0; ++dc) {
              const int cb = n[b] + db, cc = n[c] + dc;
              int off[3] = {0, 0, 0};
              off[b] = cb < 0 ? -1 : cb >= B ? 1 : 0;
              off[c] = cc < 0 ? -1 : cc >= B ? 1 : 0;
              if (off[b] == 0 && off[c] == 0) continue;
              block.needs |= 1u << ((off[0] + 1) + 3 * (off[1] + 1) + 9 * (off[2] + 1));
            }
          }
        }
      }
    }
  }
}

// Blocks whose box may hold surface: boxes are discarded while the field at their centre is
// farther from zero than its slope allows over the box.
std::vector<uint64_t> FirstGuess(const DistanceField& field, const SurfaceGrid& g, int threads) {
  struct Node {
    int lo[3], hi[3];
  };
  const double slope = field.Lipschitz();
  auto may_hold_surface = [&](const Node& n) {
    glm::dvec3 centre, half;
    for (int a = 0; a < 3; ++a) {
      centre[a] = g.origin[a] + g.spacing * B * 0.5 * (n.lo[a] + n.hi[a]);
      half[a] = g.spacing * B * 0.5 * (n.hi[a] - n.lo[a]);
    }
    const double v = field.Value(glm::vec3(centre));
    return std::fabs(v) <= slope * glm::length(half) + g.spacing;
  };
  auto split = [](const Node& n, Node& a, Node& b) {
    int axis = 0;
    for (int i = 1; i < 3; ++i) {
      if (n.hi[i] - n.lo[i] > n.hi[axis] - n.lo[axis]) axis = i;
    }
    a = n;
    b = n;
    a.hi[axis] = b.lo[axis] = (n.lo[axis] + n.hi[axis]) / 2;
  };
  auto is_leaf = [](const Node& n) { return n.hi[0] - n.lo[0] == 1 && n.hi[1] - n.lo[1] == 1 && n.hi[2] - n.lo[2] == 1; };

  // Breadth first until there is work for every thread, then depth first in parallel.
  std::vector<Node> frontier = {Node{{0, 0, 0}, {g.blocks[0], g.blocks[1], g.blocks[2]}}};
  std::vector<uint64_t> out;
  while (!frontier.empty() && frontier.size() < 256) {
    std::vector<Node> next;
    bool any_split = false;
    for (const Node& n : frontier) {
      if (!may_hold_surface(n)) continue;
      if (is_leaf(n)) {
        out.push_back(BlockKey(g, n.lo[0], n.lo[1], n.lo[2]));
        continue;
      }
      Node a, b;
      split(n, a, b);
      next.push_back(a);
      next.push_back(b);
      any_split = true;
    }
    frontier.swap(next);
    if (!any_split) break;
  }
  std::vector<std::vector<uint64_t>> found(frontier.size());
  ParallelForEach(frontier.size(), static_cast<unsigned>(std::max(threads, 1)), [&](size_t t, int) {
    std::vector<Node> stack = {frontier[t]};
    while (!stack.empty()) {
      const Node n = stack.back();
      stack.pop_back();
      if (!may_hold_surface(n)) continue;
      if (is_leaf(n)) {
        found[t].push_back(BlockKey(g, n.lo[0], n.lo[1], n.lo[2]));
        continue;
      }
      Node a, b;
      split(n, a, b);
      stack.push_back(a);
      stack.push_back(b);
    }
  });
  for (const auto& f : found) out.insert(out.end(), f.begin(), f.end());
  std::sort(out.begin(), out.end());
  return out;
}

std::array<int, 3> BlockCoord(const SurfaceGrid& g, uint64_t key) {
  const uint64_t nx = g.blocks[0], ny = g.blocks[1];
  return {static_cast<int>(key % nx), static_cast<int>((key / nx) % ny), static_cast<int>(key / (nx * ny))};
}

// Samples the first guess, then keeps adding the neighbours the surface runs into.
std::vector<BlockData> SampleSurfaceBlocks(const DistanceField& field, const SurfaceGrid& g, int threads,
                                           bool geometry, MesherStats* stats) {
  std::vector<BlockData> blocks;
  std::unordered_set<uint64_t> known;
  std::vector<uint64_t> pending = FirstGuess(field, g, threads);
  known.insert(pending.begin(), pending.end());
  std::vector<Scratch> scratch(static_cast<size_t>(std::max(threads, 1)));
  size_t grown = 0;
  bool first = true;
  while (!pending.empty()) {
    const size_t begin = blocks.size();
    blocks.resize(begin + pending.size());
    for (size_t i = 0; i < pending.size(); ++i) blocks[begin + i].coord = BlockCoord(g, pending[i]);
    ParallelForEach(pending.size(), static_cast<unsigned>(std::max(threads, 1)),
                [&](size_t i, int t) { SampleBlock(field, g, blocks[begin + i], scratch[t], geometry); });
    if (!first) grown += pending.size();
    first = false;
    std::vector<uint64_t> next;
    for (size_t i = begin; i < blocks.size(); ++i) {
      const BlockData& b = blocks[i];
      if (b.needs == 0) continue;
      for (int bit = 0; bit < 27; ++bit) {
        if (!((b.needs >> bit) & 1)) continue;
        const int off[3] = {bit % 3 - 1, (bit / 3) % 3 - 1, bit / 9 - 1};
        int c[3];
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
          c[a] = b.coord[a] + off[a];
          outside |= c[a] < 0 || c[a] >= g.blocks[a];
        }
        if (outside) {
          // Below the open bottom is the cut: the surface is meant to end there.
          if (g.open_bottom && c[2] < 0 && c[0] >= 0 && c[0] < g.blocks[0] && c[1] >= 0 && c[1] < g.blocks[1]) continue;
          throw std::runtime_error("marching cubes: the surface reaches the side of the grid near block (" +
                                   std::to_string(b.coord[0]) + ", " + std::to_string(b.coord[1]) + ", " +
                                   std::to_string(b.coord[2]) + "): the grid does not enclose the shape");
        }
        const uint64_t key = BlockKey(g, c[0], c[1], c[2]);
        if (known.insert(key).second) next.push_back(key);
      }
    }
    std::sort(next.begin(), next.end());
    pending.swap(next);
  }
  // The order blocks were found in does not depend on threads, but sort anyway: vertex order is
  // block order, and it should not depend on how the first guess was made either.
  std::sort(blocks.begin(), blocks.end(), [&](const BlockData& a, const BlockData& b) {
    return BlockKey(g, a.coord[0], a.coord[1], a.coord[2]) < BlockKey(g, b.coord[0], b.coord[1], b.coord[2]);
  });
  if (stats) {
    stats->blocks_sampled = blocks.size();
    stats->grown_blocks = grown;
    stats->blocks_with_surface = 0;
    for (const auto& b : blocks) stats->blocks_with_surface += !b.cells.empty();
  }
  return blocks;
}

}  // namespace

SurfaceGrid MakeGrid(const DistanceField& field, double spacing, std::optional<double> cut_z) {
  if (!(spacing > 0.0) || !std::isfinite(spacing)) throw std::invalid_argument("marching cubes: spacing must be positive");
  glm::vec3 lo, hi;
  field.Bounds(lo, hi);
  const double margin = 2.0 * spacing + 0.5;
  SurfaceGrid g;
  g.spacing = spacing;
  g.origin = glm::dvec3(lo) - glm::dvec3(margin);
  if (cut_z) {
    g.origin.z = *cut_z;
    g.open_bottom = true;
  }
  for (int a = 0; a < 3; ++a) {
    const double extent = double(hi[a]) + margin - g.origin[a];
    const double cells = std::ceil(std::max(extent, spacing) / spacing);
    const double blocks = std::ceil(cells / B);
    if (blocks > 200'000) throw std::invalid_argument("marching cubes: grid too large for the spacing");
    g.blocks[a] = static_cast<int>(blocks);
  }
  return g;
}

size_t CountSurfaceVertices(const DistanceField& field, const SurfaceGrid& grid, int threads) {
  const auto blocks = SampleSurfaceBlocks(field, grid, threads, false, nullptr);
  size_t n = 0;
  for (const auto& b : blocks) n += b.edges.size();
  return n;
}

io::Mesh ExtractSurface(const DistanceField& field, const SurfaceGrid& g, int threads, MesherStats* stats) {
  const std::vector<BlockData> blocks = SampleSurfaceBlocks(field, g, threads, true, stats);
  const auto& table = MarchingCubesTable();

  // Vertex and triangle ranges per block, in block order.
  std::vector<size_t> vertex_base(blocks.size() + 1, 0), triangle_base(blocks.size() + 1, 0);
  std::unordered_map<uint64_t, uint32_t> index_of;
  index_of.reserve(blocks.size() * 2);
  for (size_t i = 0; i < blocks.size(); ++i) {
    const BlockData& b = blocks[i];
    index_of.emplace(BlockKey(g, b.coord[0], b.coord[1], b.coord[2]), static_cast<uint32_t>(i));
    size_t tris = 0;
    for (uint8_t m : b.configs) tris += table[m].triangle_count;
    vertex_base[i + 1] = vertex_base[i] + b.edges.size();
    triangle_base[i + 1] = triangle_base[i] + tris;
  }
  if (vertex_base.back() > 0xFFFFFFFFull) throw std::runtime_error("marching cubes: more than 2^32 vertices");

  io::Mesh mesh;
  mesh.positions.resize(3 * vertex_base.back());
  mesh.indices.resize(3 * triangle_base.back());
  ParallelForEach(blocks.size(), static_cast<unsigned>(std::max(threads, 1)), [&](size_t bi, int) {
    const BlockData& b = blocks[bi];
    std::copy(b.xyz.begin(), b.xyz.end(), mesh.positions.begin() + 3 * vertex_base[bi]);
    if (b.cells.empty()) return;
    // Owners of the edges this block's cells use: itself and its +x/+y/+z neighbours.
    int owner[8];
    for (int o = 0; o < 8; ++o) {
      const int c[3] = {b.coord[0] + (o & 1), b.coord[1] + ((o >> 1) & 1), b.coord[2] + ((o >> 2) & 1)};
      owner[o] = -1;
      if (c[0] < g.blocks[0] && c[1] < g.blocks[1] && c[2] < g.blocks[2]) {
        const auto it = index_of.find(BlockKey(g, c[0], c[1], c[2]));
        if (it != index_of.end()) owner[o] = static_cast<int>(it->second);
      }
    }
    uint32_t* out = mesh.indices.data() + 3 * triangle_base[bi];
    for (size_t n = 0; n < b.cells.size(); ++n) {
      const int cell = b.cells[n];
      const int ci = cell % B, cj = (cell / B) % B, ck = cell / (B * B);
      const CubeCase& cc = table[b.configs[n]];
      for (int t = 0; t < 3 * cc.triangle_count; ++t) {
        const int e = cc.edges[t];
        const int corner = kEdgeCorners[e][0];
        int p[3] = {ci + (corner & 1), cj + ((corner >> 1) & 1), ck + ((corner >> 2) & 1)};
        int o = 0;
        for (int a = 0; a < 3; ++a) {
          if (p[a] == B) {
            p[a] = 0;
            o |= 1 << a;
          }
        }
        const int ob = owner[o];
        if (ob < 0) throw std::logic_error("marching cubes: an edge's owner block was not sampled");
        const auto& edges = blocks[ob].edges;
        const uint16_t id = EdgeId(EdgeAxis(e), p[0], p[1], p[2]);
        const auto it = std::lower_bound(edges.begin(), edges.end(), id);
        if (it == edges.end() || *it != id) throw std::logic_error("marching cubes: blocks disagree on a crossing");
        *out++ = static_cast<uint32_t>(vertex_base[ob] + static_cast<size_t>(it - edges.begin()));
      }
    }
  });
  return mesh;
}

}  // namespace handrig::synth
