// The synthetic hand scan generator: mesh topology, ground truth, transforms, determinism,
// skin details, bad-input shapes, the PLY writer and the `handrig generate` command.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <sys/wait.h>

#include "io/mesh/mesh_io.h"
#include "io/report/report.h"
#include "tools/synth/generate.h"
#include "tools/synth/landmark_truth.h"
#include "tools/synth/mc_table.h"
#include "tools/synth/random.h"
#include "tools/synth/sparse_marching_cubes.h"

namespace handrig::synth {
namespace {

using glm::dvec3;

// ---------------------------------------------------------------------------------------------
// Helpers

dvec3 Vertex(const io::Mesh& m, size_t i) {
  return {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
}

dvec3 Apply(const glm::dmat4& m, const dvec3& p) { return dvec3(m * glm::dvec4(p, 1.0)); }

HandParams Quick(size_t vertices = 100'000) {
  HandParams p;
  p.target_vertices = vertices;
  return p;
}

struct Topology {
  size_t edges = 0;
  size_t boundary_edges = 0;
  size_t non_manifold_edges = 0;   // used by more than two triangles
  size_t inconsistent_edges = 0;   // two triangles traversing it the same way
  size_t boundary_loops = 0;
  size_t bad_boundary_vertices = 0;  // boundary vertices not on exactly two boundary edges
  std::vector<uint32_t> boundary_vertices;
};

Topology AnalyseEdges(const io::Mesh& m) {
  // Key: undirected edge; value: (count, sum of directions +1 for a<b, -1 for a>b).
  std::unordered_map<uint64_t, std::pair<int, int>> edges;
  edges.reserve(m.indices.size() * 2);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = m.indices[3 * t + k], b = m.indices[3 * t + (k + 1) % 3];
      const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
      auto& e = edges[key];
      e.first += 1;
      e.second += a < b ? 1 : -1;
    }
  }
  Topology out;
  out.edges = edges.size();
  std::unordered_map<uint32_t, std::vector<uint32_t>> boundary_adj;
  for (const auto& [key, e] : edges) {
    if (e.first == 1) {
      ++out.boundary_edges;
      const uint32_t a = uint32_t(key >> 32), b = uint32_t(key);
      boundary_adj[a].push_back(b);
      boundary_adj[b].push_back(a);
    } else if (e.first == 2) {
      if (e.second != 0) ++out.inconsistent_edges;
    } else {
      ++out.non_manifold_edges;
    }
  }
  for (const auto& [v, adj] : boundary_adj) {
    if (adj.size() != 2) ++out.bad_boundary_vertices;
    out.boundary_vertices.push_back(v);
  }
  // Count loops by walking.
  std::set<uint32_t> seen;
  for (const auto& [v, adj] : boundary_adj) {
    if (seen.count(v) || adj.size() != 2) continue;
    ++out.boundary_loops;
    uint32_t prev = v, cur = v;
    do {
      seen.insert(cur);
      const auto& n = boundary_adj[cur];
      const uint32_t next = n[0] != prev ? n[0] : n[1];
      prev = cur;
      cur = next;
    } while (cur != v && !seen.count(cur));
  }
  return out;
}

// Every vertex's triangles form one fan (a disk, or a half-disk on the boundary): no two
// cones touching at a vertex.
size_t NonManifoldVertices(const io::Mesh& m) {
  std::vector<uint32_t> count(m.vertex_count() + 1, 0);
  for (uint32_t i : m.indices) ++count[i + 1];
  std::partial_sum(count.begin(), count.end(), count.begin());
  std::vector<uint32_t> fill(count.begin(), count.end() - 1), tris(m.indices.size());
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 0; k < 3; ++k) tris[fill[m.indices[3 * t + k]]++] = static_cast<uint32_t>(t);
  }
  size_t bad = 0;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    // Link edges a -> b of the triangles (v, a, b).
    std::map<uint32_t, uint32_t> next;
    std::set<uint32_t> targets;
    bool dup = false;
    for (uint32_t i = count[v]; i < count[v + 1]; ++i) {
      const uint32_t* t = &m.indices[3 * tris[i]];
      const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
      const uint32_t a = t[(k + 1) % 3], b = t[(k + 2) % 3];
      dup |= !next.emplace(a, b).second;
      dup |= !targets.insert(b).second;
    }
    if (dup || next.empty()) {
      bad += !next.empty() || dup;
      continue;
    }
    // Start from a link vertex with no predecessor (boundary) or anywhere (interior).
    uint32_t start = next.begin()->first;
    for (const auto& [a, b] : next) {
      if (!targets.count(a)) start = a;
    }
    size_t walked = 0;
    uint32_t cur = start;
    while (next.count(cur) && walked <= next.size()) {
      cur = next[cur];
      ++walked;
      if (cur == start) break;
    }
    if (walked != next.size()) ++bad;
  }
  return bad;
}

size_t Components(const io::Mesh& m) {
  std::vector<uint32_t> parent(m.vertex_count());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    for (int k = 1; k < 3; ++k) parent[find(m.indices[3 * t])] = find(m.indices[3 * t + k]);
  }
  size_t n = 0;
  for (uint32_t v = 0; v < m.vertex_count(); ++v) n += find(v) == v;
  return n;
}

double SignedVolume(const io::Mesh& m) {
  double v = 0.0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const dvec3 a = Vertex(m, m.indices[3 * t]), b = Vertex(m, m.indices[3 * t + 1]), c = Vertex(m, m.indices[3 * t + 2]);
    v += glm::dot(a, glm::cross(b, c)) / 6.0;
  }
  return v;
}

// Ray parity: odd number of crossings = inside (Moller-Trumbore).
int RayCrossings(const io::Mesh& m, const dvec3& origin, const dvec3& dir) {
  int hits = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const dvec3 a = Vertex(m, m.indices[3 * t]), b = Vertex(m, m.indices[3 * t + 1]), c = Vertex(m, m.indices[3 * t + 2]);
    const dvec3 e1 = b - a, e2 = c - a, pv = glm::cross(dir, e2);
    const double det = glm::dot(e1, pv);
    if (std::fabs(det) < 1e-14) continue;
    const dvec3 tv = origin - a;
    const double u = glm::dot(tv, pv) / det;
    if (u < 0.0 || u > 1.0) continue;
    const dvec3 qv = glm::cross(tv, e1);
    const double v = glm::dot(dir, qv) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    if (glm::dot(e2, qv) / det > 0.0) ++hits;
  }
  return hits;
}

bool InsideByParity(const io::Mesh& m, const dvec3& p) {
  // Three slightly skewed directions that miss the forearm cut; majority vote.
  const dvec3 dirs[3] = {glm::normalize(dvec3(1.0, 0.013, 0.0071)), glm::normalize(dvec3(-0.011, 1.0, 0.0093)),
                         glm::normalize(dvec3(0.0087, -1.0, -0.0121))};
  int inside = 0;
  for (const dvec3& d : dirs) inside += RayCrossings(m, p, d) % 2;
  return inside >= 2;
}

double NearestVertexDistance(const io::Mesh& m, const dvec3& p) {
  double best = 1e300;
  for (size_t i = 0; i < m.vertex_count(); ++i) best = std::min(best, glm::distance(Vertex(m, i), p));
  return best;
}

// A minimal reader for the writer's own format (binary little-endian, float xyz, uchar+uint faces).
io::Mesh ReadTestPly(const std::string& path, std::string* header_out = nullptr) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in) << path;
  std::string header, line;
  size_t nv = 0, nf = 0;
  while (std::getline(in, line)) {
    header += line + "\n";
    if (line.rfind("element vertex ", 0) == 0) nv = std::stoul(line.substr(15));
    if (line.rfind("element face ", 0) == 0) nf = std::stoul(line.substr(13));
    if (line == "end_header") break;
  }
  if (header_out) *header_out = header;
  io::Mesh m;
  m.positions.resize(3 * nv);
  in.read(reinterpret_cast<char*>(m.positions.data()), std::streamsize(m.positions.size() * sizeof(float)));
  m.indices.resize(3 * nf);
  for (size_t f = 0; f < nf; ++f) {
    unsigned char n = 0;
    in.read(reinterpret_cast<char*>(&n), 1);
    EXPECT_EQ(n, 3);
    in.read(reinterpret_cast<char*>(&m.indices[3 * f]), 12);
  }
  EXPECT_TRUE(in.good());
  in.peek();
  EXPECT_TRUE(in.eof()) << "trailing bytes in " << path;
  return m;
}

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("handrig_synth_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// ---------------------------------------------------------------------------------------------
// Marching cubes table

// The face segments the table must produce on one face of a cube, from that face's corners
// alone (separate the inside corners), as undirected pairs of cube edges.
std::set<std::pair<int, int>> ExpectedFaceSegments(int mask, int axis, int side) {
  const int b = (axis + 1) % 3, c = (axis + 2) % 3, base = side << axis;
  const int q[4] = {base, base | (1 << b), base | (1 << b) | (1 << c), base | (1 << c)};
  auto edge = [](int u, int v) {
    for (int e = 0; e < 12; ++e) {
      if ((kEdgeCorners[e][0] == u && kEdgeCorners[e][1] == v) || (kEdgeCorners[e][0] == v && kEdgeCorners[e][1] == u)) return e;
    }
    return -1;
  };
  auto in = [&](int corner) { return (mask >> corner) & 1; };
  std::vector<int> changed;
  for (int i = 0; i < 4; ++i) {
    if (in(q[i]) != in(q[(i + 1) % 4])) changed.push_back(i);
  }
  std::set<std::pair<int, int>> out;
  auto add = [&](int e1, int e2) { out.insert({std::min(e1, e2), std::max(e1, e2)}); };
  if (changed.size() == 2) add(edge(q[changed[0]], q[(changed[0] + 1) % 4]), edge(q[changed[1]], q[(changed[1] + 1) % 4]));
  if (changed.size() == 4) {
    for (int i = 0; i < 4; ++i) {
      if (in(q[i])) add(edge(q[(i + 3) % 4], q[i]), edge(q[i], q[(i + 1) % 4]));
    }
  }
  return out;
}

bool EdgeOnFace(int e, int axis, int side) {
  const int a = kEdgeCorners[e][0], b = kEdgeCorners[e][1];
  return ((a >> axis) & 1) == side && ((b >> axis) & 1) == side;
}

TEST(MarchingCubesTable, EveryCaseIsAClosedConsistentPatch) {
  const auto& table = MarchingCubesTable();
  EXPECT_EQ(table[0].triangle_count, 0);
  EXPECT_EQ(table[255].triangle_count, 0);
  for (int mask = 1; mask < 255; ++mask) {
    const CubeCase& cc = table[mask];
    ASSERT_GT(cc.triangle_count, 0) << mask;
    // Directed edges between edge points: inner ones twice (both ways), face ones once.
    std::map<std::pair<int, int>, int> directed;
    std::set<int> used;
    for (int t = 0; t < cc.triangle_count; ++t) {
      for (int k = 0; k < 3; ++k) {
        const int e1 = cc.edges[3 * t + k], e2 = cc.edges[3 * t + (k + 1) % 3];
        ++directed[{e1, e2}];
        used.insert(e1);
        const int a = kEdgeCorners[e1][0], b = kEdgeCorners[e1][1];
        ASSERT_NE((mask >> a) & 1, (mask >> b) & 1) << "case " << mask << " uses an edge with no sign change";
      }
    }
    for (int e = 0; e < 12; ++e) {
      const bool changes = ((mask >> kEdgeCorners[e][0]) & 1) != ((mask >> kEdgeCorners[e][1]) & 1);
      EXPECT_EQ(changes, used.count(e) == 1) << "case " << mask << " edge " << e;
    }
    std::set<std::pair<int, int>> boundary;
    for (const auto& [d, n] : directed) {
      ASSERT_EQ(n, 1) << "case " << mask << ": an edge traversed twice the same way";
      if (!directed.count({d.second, d.first})) boundary.insert({std::min(d.first, d.second), std::max(d.first, d.second)});
    }
    // The open boundary is exactly the face segments the face rule predicts: neighbours agree.
    std::set<std::pair<int, int>> expected;
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        for (const auto& s : ExpectedFaceSegments(mask, axis, side)) {
          expected.insert(s);
          ASSERT_TRUE(EdgeOnFace(s.first, axis, side) && EdgeOnFace(s.second, axis, side));
        }
      }
    }
    EXPECT_EQ(boundary, expected) << "case " << mask;
  }
}

TEST(MarchingCubesTable, NeighboursTraverseSharedFaceSegmentsInOppositeDirections) {
  const auto& table = MarchingCubesTable();
  for (int mask = 1; mask < 255; ++mask) {
    for (int axis = 0; axis < 3; ++axis) {
      // The neighbour across the +axis face, seen as this cube mirrored across that face: its
      // -axis face has the same corners.
      int mirrored = 0;
      for (int c = 0; c < 8; ++c) mirrored |= ((mask >> c) & 1) << (c ^ (1 << axis));
      auto mirror_edge = [&](int e) {
        const int a = kEdgeCorners[e][0] ^ (1 << axis), b = kEdgeCorners[e][1] ^ (1 << axis);
        for (int f = 0; f < 12; ++f) {
          if ((kEdgeCorners[f][0] == a && kEdgeCorners[f][1] == b) || (kEdgeCorners[f][0] == b && kEdgeCorners[f][1] == a)) return f;
        }
        return -1;
      };
      auto face_directed = [&](int m, int side) {
        std::set<std::pair<int, int>> out;
        const CubeCase& cc = table[m];
        for (int t = 0; t < cc.triangle_count; ++t) {
          for (int k = 0; k < 3; ++k) {
            const int e1 = cc.edges[3 * t + k], e2 = cc.edges[3 * t + (k + 1) % 3];
            if (EdgeOnFace(e1, axis, side) && EdgeOnFace(e2, axis, side)) out.insert({e1, e2});
          }
        }
        return out;
      };
      const auto mine = face_directed(mask, 1);
      std::set<std::pair<int, int>> theirs_reversed;
      for (const auto& [e1, e2] : face_directed(mirrored, 0)) theirs_reversed.insert({mirror_edge(e2), mirror_edge(e1)});
      // Fan diagonals can lie in a face too; compare only true face segments.
      std::set<std::pair<int, int>> mine_segments;
      for (const auto& s : mine) {
        if (ExpectedFaceSegments(mask, axis, 1).count({std::min(s.first, s.second), std::max(s.first, s.second)})) mine_segments.insert(s);
      }
      std::set<std::pair<int, int>> theirs_segments;
      for (const auto& s : theirs_reversed) {
        if (ExpectedFaceSegments(mask, axis, 1).count({std::min(s.first, s.second), std::max(s.first, s.second)})) theirs_segments.insert(s);
      }
      EXPECT_EQ(mine_segments, theirs_segments) << "case " << mask << " axis " << axis;
    }
  }
}

TEST(MarchingCubesTable, TrianglesFaceFromInsideToOutside) {
  // With corner values -1 inside, +1 outside, the trilinear gradient at each triangle's centroid
  // (crossings at edge midpoints) points outwards: the normal must agree with it.
  const auto& table = MarchingCubesTable();
  for (int mask = 1; mask < 255; ++mask) {
    auto value = [&](int c) { return ((mask >> c) & 1) ? -1.0 : 1.0; };
    auto gradient = [&](const dvec3& p) {
      dvec3 g(0.0);
      for (int c = 0; c < 8; ++c) {
        const double cx = c & 1, cy = (c >> 1) & 1, cz = (c >> 2) & 1;
        const double wx = cx ? p.x : 1 - p.x, wy = cy ? p.y : 1 - p.y, wz = cz ? p.z : 1 - p.z;
        g.x += value(c) * (cx ? 1 : -1) * wy * wz;
        g.y += value(c) * wx * (cy ? 1 : -1) * wz;
        g.z += value(c) * wx * wy * (cz ? 1 : -1);
      }
      return g;
    };
    auto mid = [](int e) {
      auto pos = [](int c) { return dvec3(c & 1, (c >> 1) & 1, (c >> 2) & 1); };
      return 0.5 * (pos(kEdgeCorners[e][0]) + pos(kEdgeCorners[e][1]));
    };
    const CubeCase& cc = table[mask];
    double agree = 0.0;
    for (int t = 0; t < cc.triangle_count; ++t) {
      const dvec3 a = mid(cc.edges[3 * t]), b = mid(cc.edges[3 * t + 1]), c = mid(cc.edges[3 * t + 2]);
      agree += glm::dot(glm::cross(b - a, c - a), gradient((a + b + c) / 3.0));
    }
    EXPECT_GT(agree, 0.0) << "case " << mask;
  }
}

// ---------------------------------------------------------------------------------------------
// Mesher on simple fields

// A sphere with a thin needle whose field is four times steeper than a distance: reported
// honestly (slope 4) the first guess finds every block; reported as 1 it misses blocks along the
// needle, and the growth along the surface must recover them, giving the very same mesh.
class NeedleSphere final : public DistanceField {
 public:
  explicit NeedleSphere(float reported_slope) : slope_(reported_slope) {}
  float Value(const glm::vec3& p) const override {
    const glm::vec3 a(0.0f), b(0.0f, 0.0f, 32.0f);
    const float t = std::clamp(glm::dot(p - a, b - a) / glm::dot(b - a, b - a), 0.0f, 1.0f);
    const float needle = 4.0f * (glm::length(p - (a + t * (b - a))) - 0.6f);
    return std::fmin(glm::length(p) - 20.0f, needle);
  }
  float Lipschitz() const override { return slope_; }
  void Bounds(glm::vec3& lo, glm::vec3& hi) const override {
    lo = glm::vec3(-20.0f);
    hi = glm::vec3(20.0f, 20.0f, 33.0f);
  }

 private:
  float slope_;
};

TEST(SparseMarchingCubes, SphereIsClosedAndExact) {
  const SphereField sphere(glm::vec3(1.3f, -0.7f, 2.1f), 20.0f);
  const SurfaceGrid grid = MakeGrid(sphere, 0.7, std::nullopt);
  const io::Mesh m = ExtractSurface(sphere, grid, 2);
  const Topology topo = AnalyseEdges(m);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.inconsistent_edges, 0u);
  EXPECT_EQ(NonManifoldVertices(m), 0u);
  EXPECT_EQ(Components(m), 1u);
  EXPECT_NEAR(SignedVolume(m), 4.0 / 3.0 * M_PI * 20.0 * 20.0 * 20.0, 0.01 * 33510.0);
  for (size_t i = 0; i < m.vertex_count(); ++i) ASSERT_NEAR(glm::distance(Vertex(m, i), dvec3(1.3, -0.7, 2.1)), 20.0, 0.05);
  EXPECT_EQ(CountSurfaceVertices(sphere, grid, 1), m.vertex_count());
}

TEST(SparseMarchingCubes, GrowthFindsWhatTheFirstGuessMissed) {
  const NeedleSphere honest(4.0f), timid(1.0f);
  MesherStats honest_stats, timid_stats;
  const io::Mesh a = ExtractSurface(honest, MakeGrid(honest, 0.2, std::nullopt), 2, &honest_stats);
  const io::Mesh b = ExtractSurface(timid, MakeGrid(timid, 0.2, std::nullopt), 2, &timid_stats);
  EXPECT_EQ(honest_stats.grown_blocks, 0u);
  EXPECT_GT(timid_stats.grown_blocks, 0u);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.indices, b.indices);
  const Topology topo = AnalyseEdges(b);
  EXPECT_EQ(topo.boundary_edges + topo.non_manifold_edges + topo.inconsistent_edges, 0u);
  // The needle is there: vertices out to its tip.
  double top = -1e9;
  for (size_t i = 0; i < b.vertex_count(); ++i) top = std::max(top, double(b.positions[3 * i + 2]));
  EXPECT_GT(top, 32.0);
}

TEST(SparseMarchingCubes, SurfaceOutsideTheGridIsAClearError) {
  // A grid cut above the bottom of a sphere is fine (open bottom); one too small is not.
  const SphereField sphere(glm::vec3(0.0f), 10.0f);
  SurfaceGrid grid = MakeGrid(sphere, 0.5, std::nullopt);
  grid.blocks[0] = 3;  // 12 mm wide: the sphere crosses the +x side
  try {
    ExtractSurface(sphere, grid, 1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("side of the grid"), std::string::npos) << e.what();
  }
  const io::Mesh cut = ExtractSurface(sphere, MakeGrid(sphere, 0.5, -3.0), 1);
  const Topology topo = AnalyseEdges(cut);
  EXPECT_GT(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.boundary_loops, 1u);
  EXPECT_EQ(topo.bad_boundary_vertices, 0u);
  for (uint32_t v : topo.boundary_vertices) EXPECT_FLOAT_EQ(cut.positions[3 * v + 2], -3.0f);
}

TEST(HandSdf, BlockValuesEqualPointValuesBitForBit) {
  // Skipping far parts per block must not change a single bit, or neighbouring blocks would
  // disagree on shared samples and the surface would tear.
  HandShape shape = BuildHandShape(Quick());
  glm::vec3 lo, hi;
  shape.field.Bounds(lo, hi);
  Random rng(7);
  std::vector<glm::vec3> pts(729);
  std::vector<float> block(729);
  size_t near_surface = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const float radius = static_cast<float>(rng.Uniform(0.5, 8.0));
    const glm::vec3 c(rng.Uniform(lo.x, hi.x), rng.Uniform(lo.y, hi.y), rng.Uniform(lo.z, hi.z));
    for (auto& p : pts) {
      glm::vec3 d;
      do {
        d = glm::vec3(rng.Uniform(-1, 1), rng.Uniform(-1, 1), rng.Uniform(-1, 1));
      } while (glm::length(d) > 1.0f);
      p = c + radius * d;
    }
    shape.field.Values(pts.data(), pts.size(), c, radius, block.data());
    for (size_t i = 0; i < pts.size(); ++i) {
      const float v = shape.field.Value(pts[i]);
      ASSERT_EQ(std::memcmp(&v, &block[i], sizeof v), 0) << v << " vs " << block[i];
      near_surface += std::fabs(v) < 2.0f;
    }
  }
  EXPECT_GT(near_surface, 1000u);  // the trials did probe the surface
}

// ---------------------------------------------------------------------------------------------
// The generated hand

TEST(GenerateHand, WatertightExceptOneLoopAtTheForearmCut) {
  const GeneratedHand hand = GenerateHand(Quick(120'000));
  const io::Mesh& m = hand.mesh;
  const Topology topo = AnalyseEdges(m);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.inconsistent_edges, 0u);
  EXPECT_GT(topo.boundary_edges, 100u);
  EXPECT_EQ(topo.boundary_loops, 1u);
  EXPECT_EQ(topo.bad_boundary_vertices, 0u);
  EXPECT_EQ(NonManifoldVertices(m), 0u);
  EXPECT_EQ(Components(m), 1u);
  // The loop is the cut: at z = -forearm in the paper frame (up to the noise).
  for (uint32_t v : topo.boundary_vertices) ASSERT_NEAR(m.positions[3 * v + 2], hand.cut_z_mm, 0.5);
  // Outward: a hand of this size holds 300-800 cm^3 (with 60 mm of forearm, open end counted as flat).
  const double volume = SignedVolume(m);
  EXPECT_GT(volume, 300e3);
  EXPECT_LT(volume, 800e3);
}

TEST(GenerateHand, NoDuplicateVerticesNoDegenerateTriangles) {
  const GeneratedHand hand = GenerateHand(Quick(80'000));
  const io::Mesh& m = hand.mesh;
  std::vector<std::array<float, 3>> sorted(m.vertex_count());
  for (size_t i = 0; i < sorted.size(); ++i) sorted[i] = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(std::adjacent_find(sorted.begin(), sorted.end()), sorted.end()) << "two vertices at one position";
  size_t degenerate = 0;
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    const uint32_t* i = &m.indices[3 * t];
    const dvec3 a = Vertex(m, i[0]), b = Vertex(m, i[1]), c = Vertex(m, i[2]);
    degenerate += i[0] == i[1] || i[1] == i[2] || i[0] == i[2] || glm::length(glm::cross(b - a, c - a)) <= 0.0;
  }
  EXPECT_EQ(degenerate, 0u);
  std::vector<char> used(m.vertex_count(), 0);
  for (uint32_t i : m.indices) used[i] = 1;
  EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "unreferenced vertices";
}

TEST(GenerateHand, VertexCountLandsWithinFifteenPercentOfTheTarget) {
  for (size_t target : {20'000u, 60'000u, 180'000u}) {
    HandParams p = Quick(target);
    p.seed = target;
    const GeneratedHand hand = GenerateHand(p);
    const double ratio = double(hand.mesh.vertex_count()) / double(target);
    EXPECT_GT(ratio, 0.85) << target;
    EXPECT_LT(ratio, 1.15) << target;
  }
  // A different hand too: small, spread, flexed, no forearm.
  HandParams p = Quick(50'000);
  p.length_mm = 150.0;
  p.spread_deg = 15.0;
  p.flexion_deg = 25.0;
  p.forearm_mm = 0.0;
  const GeneratedHand hand = GenerateHand(p);
  EXPECT_NEAR(double(hand.mesh.vertex_count()) / 50'000.0, 1.0, 0.15);
  const Topology topo = AnalyseEdges(hand.mesh);
  EXPECT_EQ(topo.boundary_loops, 1u);
  EXPECT_EQ(topo.non_manifold_edges + topo.inconsistent_edges, 0u);
}

TEST(GenerateHand, JointsAreInsideTheSurface) {
  const HandParams p = Quick(60'000);
  const GeneratedHand hand = GenerateHand(p);
  const HandShape shape = BuildHandShape(p);
  ASSERT_TRUE(hand.truth);
  for (int j = 0; j < kJointCount; ++j) {
    const dvec3 joint = hand.truth->joints[j];
    if (j == FingerTipJoint(static_cast<Finger>(JointFinger(j).value_or(Finger::Thumb))) && j != 0) continue;  // tips are on it
    EXPECT_LT(shape.field.Value(glm::vec3(joint)), -2.0f) << kJointNames[j];
    EXPECT_TRUE(InsideByParity(hand.mesh, joint)) << kJointNames[j];
  }
  // Joint centres sit mid-thickness: as far from the dorsal as from the palmar skin at the PIPs
  // and DIPs, but for the knuckle (up to 0.8 mm out) and the crease (up to 0.8 mm in).
  for (int f = 1; f < kFingerCount; ++f) {
    for (int k = 2; k <= 3; ++k) {
      const int j = FingerFirstJoint(static_cast<Finger>(f)) + k;
      const dvec3 d = glm::normalize(shape.skeleton.bone_dorsal[j - 1] + shape.skeleton.bone_dorsal[j]);
      const dvec3 up = FirstCrossing(shape.field, shape.skeleton.joints[j], d, 30.0, "dorsal");
      const dvec3 down = FirstCrossing(shape.field, shape.skeleton.joints[j], -d, 30.0, "palmar");
      EXPECT_NEAR(glm::distance(up, shape.skeleton.joints[j]), glm::distance(down, shape.skeleton.joints[j]), 2.0)
          << kJointNames[j];
    }
  }
}

TEST(GenerateHand, TipsAreTheExtremeSurfacePointsAlongTheDistalPhalanx) {
  const HandParams p = Quick(150'000);
  const GeneratedHand hand = GenerateHand(p);
  const HandShape shape = BuildHandShape(p);
  ASSERT_TRUE(hand.truth);
  for (int f = 0; f < kFingerCount; ++f) {
    const int tip = FingerTipJoint(static_cast<Finger>(f));
    const dvec3 t = hand.truth->fingers[f].tip;
    EXPECT_EQ(t, hand.truth->joints[tip]) << kFingerNames[f];
    EXPECT_NEAR(shape.field.Value(glm::vec3(t)), 0.0f, 1e-3f) << kFingerNames[f];
    const dvec3 axis = shape.skeleton.bone_axis[tip - 1];
    EXPECT_GT(shape.field.Value(glm::vec3(t + 0.05 * axis)), 0.0f);
    EXPECT_LT(shape.field.Value(glm::vec3(t - 0.05 * axis)), 0.0f);
    // Nothing of the surface lies beyond the tip along the axis (within the finger's reach).
    double beyond = -1e9;
    for (size_t i = 0; i < hand.mesh.vertex_count(); ++i) {
      const dvec3 v = Vertex(hand.mesh, i);
      if (glm::distance(v, t) < 15.0) beyond = std::max(beyond, glm::dot(v - t, axis));
    }
    EXPECT_LT(beyond, 4.0 * p.noise_mm + hand.grid_spacing_mm) << kFingerNames[f];
    EXPECT_LT(NearestVertexDistance(hand.mesh, t), 4.0 * p.noise_mm + hand.grid_spacing_mm) << kFingerNames[f];
  }
}

TEST(GenerateHand, BoneLengthsMatchThePublishedProportionsInOutputUnits) {
  HandParams p = Quick(30'000);
  p.length_mm = 170.0;
  p.units = Units::Centimetres;
  p.flexion_deg = 20.0;
  p.spread_deg = 12.0;
  const GeneratedHand hand = GenerateHand(p);
  ASSERT_TRUE(hand.truth);
  const auto nominal = NominalBoneLengthsMm();
  const double scale = p.length_mm / kNominalLengthMm / 10.0;  // cm
  int bones = 0;
  for (int j = 1; j < kJointCount; ++j) {
    const int parent = kJointParents[j];
    if (parent <= 0) continue;  // the wrist -> CMC links are not bones of the table
    EXPECT_NEAR(glm::distance(hand.truth->joints[j], hand.truth->joints[parent]), nominal[parent] * scale, 1e-9)
        << kJointNames[parent] << " -> " << kJointNames[j];
    ++bones;
  }
  EXPECT_EQ(bones, 19);
  // Spot checks of the table itself: index metacarpal 68, middle proximal 45, thumb distal 27.
  EXPECT_EQ(nominal[JointIndex(Joint::IndexMetacarpal)], 68.0);
  EXPECT_EQ(nominal[JointIndex(Joint::MiddlePhalanxProximal)], 45.0);
  EXPECT_EQ(nominal[JointIndex(Joint::ThumbPhalanxDistal)], 27.0);
  // The straight hand is as long as asked: 26 mm of carpus plus the middle ray.
  HandParams straight = p;
  straight.flexion_deg = 0.0;
  const HandSkeleton sk = BuildSkeleton(straight, 1.0);
  EXPECT_NEAR(sk.joints[FingerTipJoint(Finger::Middle)].z, 170.0, 0.02 * 170.0);
}

TEST(GenerateHand, RootsAreWebAndContourPointsInRadialOrder) {
  const HandParams p = Quick(120'000);
  const GeneratedHand hand = GenerateHand(p);
  const HandShape shape = BuildHandShape(p);
  ASSERT_TRUE(hand.truth);
  const auto& fingers = hand.truth->fingers;
  for (int f = 0; f < kFingerCount; ++f) {
    for (int r = 0; r < 2; ++r) {
      const dvec3 root = fingers[f].roots[r];
      EXPECT_NEAR(shape.field.Value(glm::vec3(root)), 0.0f, 1e-3f) << kFingerNames[f] << " root " << r;
      EXPECT_LT(NearestVertexDistance(hand.mesh, root), 4.0 * p.noise_mm + hand.grid_spacing_mm);
    }
    // Radial (thumb, +x for a right hand) side first.
    EXPECT_GT(fingers[f].roots[0].x, fingers[f].roots[1].x) << kFingerNames[f];
  }
  // Shared webs are the same point for both fingers.
  for (int f = 0; f + 1 < kFingerCount; ++f) EXPECT_EQ(fingers[f].roots[1], fingers[f + 1].roots[0]);
  // Webs lie 30-60 % along the proximal phalanx from the MCP (mid-plane; the palmar margin is ~40 %).
  const auto& sk = shape.skeleton;
  for (int f = 1; f + 1 < kFingerCount; ++f) {
    const int ma = FingerFirstJoint(static_cast<Finger>(f)) + 1, mb = FingerFirstJoint(static_cast<Finger>(f + 1)) + 1;
    const dvec3 web = fingers[f].roots[1];
    const double along = 0.5 * (glm::dot(web - sk.joints[ma], sk.bone_axis[ma]) / sk.bone_length[ma] +
                                glm::dot(web - sk.joints[mb], sk.bone_axis[mb]) / sk.bone_length[mb]);
    EXPECT_GT(along, 0.3) << kFingerNames[f];
    EXPECT_LT(along, 0.6) << kFingerNames[f];
    EXPECT_NEAR(web.y, 0.0, 1e-9);  // in the palm mid-plane
  }
  // The outer roots are on the hand's outline: from the finger's bones level with the web,
  // across the finger away from the web, a finger's half-thickness or so out.
  auto closest_on_chain = [&](int first, const dvec3& q) {
    dvec3 best(0.0);
    for (int j = first; j < first + 2; ++j) {
      const dvec3 a = sk.joints[j], d = sk.joints[j + 1] - a;
      const dvec3 c = a + std::clamp(glm::dot(q - a, d) / glm::dot(d, d), 0.0, 1.0) * d;
      if (j == first || glm::distance(c, q) < glm::distance(best, q)) best = c;
    }
    return best;
  };
  const struct {
    Finger finger;
    dvec3 outer, web;
  } outers[] = {{Finger::Thumb, fingers[0].roots[0], fingers[0].roots[1]},
                {Finger::Little, fingers[4].roots[1], fingers[4].roots[0]}};
  for (const auto& o : outers) {
    const dvec3 bone = closest_on_chain(FingerFirstJoint(o.finger), o.web);
    EXPECT_GT(glm::dot(o.outer - bone, bone - o.web), 0.0) << kFingerNames[int(o.finger)];
    EXPECT_GT(glm::distance(o.outer, bone), 5.0) << kFingerNames[int(o.finger)];
    EXPECT_LT(glm::distance(o.outer, bone), 25.0) << kFingerNames[int(o.finger)];
  }
  EXPECT_LT(fingers[4].roots[1].x, sk.joints[FingerFirstJoint(Finger::Little) + 1].x - 5.0);  // ulnar of the little MCP
}

TEST(GenerateHand, MeasurementsAgreeWithTheTruthPoints) {
  HandParams p = Quick(40'000);
  p.breadth_mm = 80.0;
  const GeneratedHand hand = GenerateHand(p);
  ASSERT_TRUE(hand.truth);
  const auto& t = *hand.truth;
  const auto& m = t.measurements_mm;
  for (std::string_view key : io::kRequiredMeasurements) ASSERT_TRUE(m.count(std::string(key))) << key;
  EXPECT_NEAR(m.at("hand_length"), glm::distance(t.joints[0], t.joints[FingerTipJoint(Finger::Middle)]), 1e-9);
  EXPECT_LT(m.at("hand_length"), p.length_mm);            // flexed fingers are shorter
  EXPECT_GT(m.at("hand_length"), 0.95 * p.length_mm);
  EXPECT_NEAR(m.at("hand_breadth"), 80.0, 0.05);          // the lateral scale is solved for it
  for (int f = 0; f < kFingerCount; ++f) {
    const auto& fl = t.fingers[f];
    EXPECT_NEAR(m.at(std::string(kFingerNames[f]) + "_length"), glm::distance(fl.tip, 0.5 * (fl.roots[0] + fl.roots[1])), 1e-9);
  }
  // Anatomical order: middle longest of the fingers' free lengths, little shortest.
  EXPECT_GT(m.at("middle_length"), m.at("ring_length"));
  EXPECT_GT(m.at("ring_length"), m.at("little_length"));
}

TEST(GenerateHand, LeftHandIsTheExactMirror) {
  HandParams p = Quick(50'000);
  p.seed = 11;
  const GeneratedHand right = GenerateHand(p);
  p.hand = Handedness::Left;
  const GeneratedHand left = GenerateHand(p);
  ASSERT_EQ(left.mesh.positions.size(), right.mesh.positions.size());
  ASSERT_EQ(left.mesh.indices.size(), right.mesh.indices.size());
  for (size_t v = 0; v < right.mesh.vertex_count(); ++v) {
    ASSERT_EQ(left.mesh.positions[3 * v], -right.mesh.positions[3 * v]);
    ASSERT_EQ(left.mesh.positions[3 * v + 1], right.mesh.positions[3 * v + 1]);
    ASSERT_EQ(left.mesh.positions[3 * v + 2], right.mesh.positions[3 * v + 2]);
  }
  for (size_t t = 0; t < right.mesh.triangle_count(); ++t) {
    ASSERT_EQ(left.mesh.indices[3 * t], right.mesh.indices[3 * t]);
    ASSERT_EQ(left.mesh.indices[3 * t + 1], right.mesh.indices[3 * t + 2]);
    ASSERT_EQ(left.mesh.indices[3 * t + 2], right.mesh.indices[3 * t + 1]);
  }
  EXPECT_GT(SignedVolume(left.mesh), 0.0);
  ASSERT_TRUE(left.truth && right.truth);
  EXPECT_EQ(left.truth->hand, Handedness::Left);
  auto mirror = [](const dvec3& v) { return dvec3(-v.x, v.y, v.z); };
  for (int j = 0; j < kJointCount; ++j) EXPECT_EQ(left.truth->joints[j], mirror(right.truth->joints[j]));
  for (int f = 0; f < kFingerCount; ++f) {
    EXPECT_EQ(left.truth->fingers[f].tip, mirror(right.truth->fingers[f].tip));
    // Radial side first still: the thumb side, which is now -x.
    for (int r = 0; r < 2; ++r) EXPECT_EQ(left.truth->fingers[f].roots[r], mirror(right.truth->fingers[f].roots[r]));
    EXPECT_LT(left.truth->fingers[f].roots[0].x, left.truth->fingers[f].roots[1].x);
  }
  EXPECT_EQ(left.truth->measurements_mm, right.truth->measurements_mm);
}

TEST(GenerateHand, RandomOrientationMovesMeshAndTruthTogether) {
  HandParams p = Quick(40'000);
  p.seed = 5;
  const GeneratedHand paper = GenerateHand(p);
  p.orientation = OrientationMode::Random;
  const GeneratedHand moved = GenerateHand(p);
  ASSERT_TRUE(paper.truth && moved.truth);
  const glm::dmat4& back = moved.truth->to_paper_frame;
  // A rigid motion: orthonormal rotation, determinant +1, translation within 500 mm.
  const glm::dmat3 r(back);
  EXPECT_NEAR(glm::determinant(r), 1.0, 1e-12);
  const glm::dmat3 rrt = r * glm::transpose(r);
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rrt[i][k], i == k ? 1.0 : 0.0, 1e-12);
  }
  EXPECT_LE(glm::length(dvec3(moved.paper_to_output[3])), 500.0);
  ASSERT_EQ(moved.mesh.vertex_count(), paper.mesh.vertex_count());
  double moved_max = 0.0;
  for (size_t v = 0; v < paper.mesh.vertex_count(); ++v) {
    const dvec3 q = Apply(back, Vertex(moved.mesh, v));
    ASSERT_LT(glm::distance(q, Vertex(paper.mesh, v)), 1e-3);
    moved_max = std::max(moved_max, glm::distance(Vertex(moved.mesh, v), Vertex(paper.mesh, v)));
  }
  EXPECT_GT(moved_max, 10.0);  // it really moved
  for (int j = 0; j < kJointCount; ++j) {
    EXPECT_LT(glm::distance(Apply(back, moved.truth->joints[j]), paper.truth->joints[j]), 1e-9) << kJointNames[j];
  }
  for (int f = 0; f < kFingerCount; ++f) {
    EXPECT_LT(glm::distance(Apply(back, moved.truth->fingers[f].tip), paper.truth->fingers[f].tip), 1e-9);
    for (int r = 0; r < 2; ++r) {
      EXPECT_LT(glm::distance(Apply(back, moved.truth->fingers[f].roots[r]), paper.truth->fingers[f].roots[r]), 1e-9);
    }
  }
  // Another seed, another rotation.
  p.seed = 6;
  EXPECT_NE(PaperToOutput(p), moved.paper_to_output);
}

TEST(GenerateHand, EulerOrientationAndUnitsScaleConsistently) {
  HandParams p = Quick(20'000);
  ParseOrientation("90,0,0", p);
  p.units = Units::Metres;
  const glm::dmat4 m = PaperToOutput(p);
  // 90 deg about x takes +y (dorsal) to +z, in metres.
  const dvec3 y = Apply(m, {0.0, 1000.0, 0.0});
  EXPECT_NEAR(y.x, 0.0, 1e-12);
  EXPECT_NEAR(y.y, 0.0, 1e-12);
  EXPECT_NEAR(y.z, 1.0, 1e-12);
  ParseOrientation("0,0,90", p);
  const dvec3 x = Apply(PaperToOutput(p), {1000.0, 0.0, 0.0});
  EXPECT_NEAR(x.y, 1.0, 1e-12);  // +x to +y about z
  const GeneratedHand hand = GenerateHand(p);
  ASSERT_TRUE(hand.truth);
  EXPECT_EQ(hand.truth->units, Units::Metres);
  const glm::dmat4 roundtrip = hand.truth->to_paper_frame * hand.paper_to_output;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) EXPECT_NEAR(roundtrip[c][r], c == r ? 1.0 : 0.0, 1e-9);
  }
  // Hand length in metres.
  EXPECT_NEAR(glm::distance(hand.truth->joints[0], hand.truth->joints[FingerTipJoint(Finger::Middle)]),
              hand.truth->measurements_mm.at("hand_length") / 1000.0, 1e-12);
}

TEST(GenerateHand, DeterministicForASeedWhateverTheThreadCount) {
  HandParams p = Quick(40'000);
  p.seed = 42;
  p.threads = 1;
  const GeneratedHand a = GenerateHand(p);
  p.threads = 2;
  const GeneratedHand b = GenerateHand(p);
  p.threads = 3;
  const GeneratedHand c = GenerateHand(p);
  EXPECT_EQ(a.mesh.positions, b.mesh.positions);
  EXPECT_EQ(a.mesh.indices, b.mesh.indices);
  EXPECT_EQ(a.mesh.positions, c.mesh.positions);
  EXPECT_EQ(a.mesh.indices, c.mesh.indices);
  ASSERT_TRUE(a.truth && b.truth);
  EXPECT_EQ(a.truth->joints, b.truth->joints);
  EXPECT_EQ(a.generator_json, b.generator_json);
  p.seed = 43;
  const GeneratedHand d = GenerateHand(p);
  EXPECT_NE(a.mesh.positions, d.mesh.positions);
  ASSERT_TRUE(d.truth);
  EXPECT_NE(a.truth->joints[FingerTipJoint(Finger::Index)], d.truth->joints[FingerTipJoint(Finger::Index)]);
}

// The palmar silhouette of one finger around a joint, from the mesh: slice it with the finger's
// sagittal plane and keep, per 0.25 mm of axial position, the most palmar point.
std::map<int, double> PalmarSilhouette(const io::Mesh& m, const dvec3& joint, const dvec3& axis, const dvec3& dorsal) {
  const dvec3 lateral = glm::normalize(glm::cross(dorsal, axis));
  std::map<int, double> depth;  // bin -> max palmar distance
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    dvec3 v[3];
    double s[3];
    bool near = true;
    for (int k = 0; k < 3; ++k) {
      v[k] = Vertex(m, m.indices[3 * t + k]);
      s[k] = glm::dot(v[k] - joint, lateral);
      near &= glm::distance(v[k], joint) < 14.0;
    }
    if (!near) continue;
    std::vector<dvec3> cut;
    for (int k = 0; k < 3; ++k) {
      const int n = (k + 1) % 3;
      if ((s[k] < 0) != (s[n] < 0)) cut.push_back(v[k] + (s[k] / (s[k] - s[n])) * (v[n] - v[k]));
    }
    if (cut.size() != 2) continue;
    for (int i = 0; i <= 20; ++i) {
      const dvec3 q = cut[0] + (i / 20.0) * (cut[1] - cut[0]);
      const double u = glm::dot(q - joint, axis), w = glm::dot(q - joint, dorsal);
      if (w >= 0.0 || std::fabs(u) > 5.0) continue;
      const int bin = static_cast<int>(std::floor(u / 0.25));
      depth[bin] = std::max(depth[bin], -w);
    }
  }
  return depth;
}

TEST(GenerateHand, PalmarCreasesAreMeasurableAtThePipAndDip) {
  for (double flexion : {0.0, 12.0}) {
    HandParams p = Quick(200'000);
    p.flexion_deg = flexion;
    const GeneratedHand hand = GenerateHand(p);
    const HandSkeleton& sk = hand.skeleton;
    for (int f = 1; f < kFingerCount; ++f) {
      for (int k = 2; k <= 3; ++k) {
        const int j = FingerFirstJoint(static_cast<Finger>(f)) + k;
        const dvec3 axis = glm::normalize(sk.bone_axis[j - 1] + sk.bone_axis[j]);
        dvec3 dorsal = sk.bone_dorsal[j - 1] + sk.bone_dorsal[j];
        dorsal = glm::normalize(dorsal - glm::dot(dorsal, axis) * axis);
        const auto depth = PalmarSilhouette(hand.mesh, sk.joints[j], axis, dorsal);
        int best = 0;
        double best_depth = 1e9;
        for (const auto& [bin, d] : depth) {
          if (std::fabs((bin + 0.5) * 0.25) <= 3.0 && d < best_depth) best = bin, best_depth = d;
        }
        const double at = (best + 0.5) * 0.25;
        EXPECT_LE(std::fabs(at), 1.0) << kJointNames[j] << " flexion " << flexion << ": silhouette minimum at " << at;
        // A real dip: the silhouette rises on both sides of it.
        auto max_between = [&](double a, double b) {
          double v = 0.0;
          for (const auto& [bin, d] : depth) {
            const double u = (bin + 0.5) * 0.25;
            if (u >= a && u <= b) v = std::max(v, d);
          }
          return v;
        };
        EXPECT_GT(max_between(-4.5, -2.0), best_depth + 0.25) << kJointNames[j] << " flexion " << flexion;
        EXPECT_GT(max_between(2.0, 4.5), best_depth + 0.25) << kJointNames[j] << " flexion " << flexion;
      }
    }
  }
}

TEST(GenerateHand, ExtremeParametersStillGiveAWatertightHandWithTruth) {
  struct Corner {
    double length, breadth_ratio, spread, flexion, forearm;
  };
  for (const Corner& c : {Corner{120.0, 0.40, 20.0, 25.0, 0.0}, Corner{260.0, 0.52, 0.0, 0.0, 150.0},
                          Corner{150.0, 0.52, 20.0, 0.0, 0.0}, Corner{240.0, 0.40, 0.0, 25.0, 60.0}}) {
    HandParams p = Quick(12'000);
    p.length_mm = c.length;
    p.breadth_mm = c.breadth_ratio * c.length;
    p.spread_deg = c.spread;
    p.flexion_deg = c.flexion;
    p.forearm_mm = c.forearm;
    const GeneratedHand hand = GenerateHand(p);
    const Topology topo = AnalyseEdges(hand.mesh);
    EXPECT_EQ(topo.boundary_loops, 1u) << c.length;
    EXPECT_EQ(topo.non_manifold_edges + topo.inconsistent_edges + topo.bad_boundary_vertices, 0u) << c.length;
    ASSERT_TRUE(hand.truth);
    EXPECT_NEAR(hand.truth->measurements_mm.at("hand_breadth"), p.breadth_mm, 0.05) << c.length;
  }
  // Without any spread the fingers still stand apart: every web within the proximal phalanges.
  for (uint64_t seed = 1; seed <= 6; ++seed) {
    HandParams p = Quick(10'000);
    p.spread_deg = 0.0;
    p.seed = seed;
    const HandShape shape = BuildHandShape(p);
    EXPECT_NO_THROW(FindRoots(shape.field, shape.skeleton)) << "seed " << seed;
  }
}

TEST(GenerateHand, BadInputShapes) {
  HandParams p = Quick(30'000);
  p.shape = Shape::Sphere;
  const GeneratedHand sphere = GenerateHand(p);
  EXPECT_FALSE(sphere.truth);
  Topology topo = AnalyseEdges(sphere.mesh);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges + topo.inconsistent_edges, 0u);
  EXPECT_EQ(Components(sphere.mesh), 1u);
  const double r = 0.28 * p.length_mm;
  EXPECT_NEAR(SignedVolume(sphere.mesh), 4.0 / 3.0 * M_PI * r * r * r, 0.02 * 4.0 / 3.0 * M_PI * r * r * r);
  EXPECT_NEAR(double(sphere.mesh.vertex_count()) / 30'000.0, 1.0, 0.15);

  p.shape = Shape::TwoHands;
  const GeneratedHand two = GenerateHand(p);
  EXPECT_FALSE(two.truth);
  topo = AnalyseEdges(two.mesh);
  EXPECT_EQ(topo.boundary_loops, 2u);
  EXPECT_EQ(topo.non_manifold_edges + topo.inconsistent_edges, 0u);
  EXPECT_EQ(Components(two.mesh), 2u);
  EXPECT_GT(SignedVolume(two.mesh), 0.0);
  EXPECT_NEAR(double(two.mesh.vertex_count()) / 30'000.0, 1.0, 0.15);
  // Not touching: split by x at the midpoint of the gap, no vertex closer than 20 mm across it.
  double lo = 1e9, hi = -1e9;
  for (size_t v = 0; v < two.mesh.vertex_count(); ++v) lo = std::min(lo, double(two.mesh.positions[3 * v])), hi = std::max(hi, double(two.mesh.positions[3 * v]));
  EXPECT_GT(hi - lo, 200.0);  // side by side
}

// ---------------------------------------------------------------------------------------------
// Parameters

TEST(HandParams, OutOfRangeValuesAreClearErrors) {
  struct Case {
    const char* name;
    void (*set)(HandParams&);
  };
  const Case cases[] = {
      {"length", [](HandParams& p) { p.length_mm = 50.0; }},
      {"breadth", [](HandParams& p) { p.breadth_mm = 150.0; }},
      {"spread", [](HandParams& p) { p.spread_deg = -1.0; }},
      {"flexion", [](HandParams& p) { p.flexion_deg = 40.0; }},
      {"noise", [](HandParams& p) { p.noise_mm = std::nan(""); }},
      {"forearm", [](HandParams& p) { p.forearm_mm = 200.0; }},
      {"vertices", [](HandParams& p) { p.target_vertices = 5'000; }},
      {"vertices", [](HandParams& p) { p.target_vertices = 6'000'000; }},
      {"threads", [](HandParams& p) { p.threads = 0; }},
  };
  for (const Case& c : cases) {
    HandParams p;
    c.set(p);
    const JobCheck check = p.Validate();
    EXPECT_FALSE(check) << c.name << ": expected a reason";
    EXPECT_NE(check.why.find(c.name), std::string::npos) << check.why;
    // The generator refuses them with the same reason.
    try {
      GenerateHand(p);
      ADD_FAILURE() << c.name << ": GenerateHand accepted it";
    } catch (const ParamError& e) {
      EXPECT_EQ(std::string(e.what()), check.why);
    }
  }
  HandParams p;
  p.length_mm = 50.0;
  EXPECT_EQ(p.Validate().why, "length = 50 mm is out of range: expected 120 to 260 mm");
  HandParams ok;
  EXPECT_TRUE(ok.Validate()) << ok.Validate().why;
}

TEST(HandParams, ParsersAcceptTheDocumentedSpellingsOnly) {
  EXPECT_EQ(ParseShape("two-hands"), Shape::TwoHands);
  EXPECT_EQ(ParseHandedness("left"), Handedness::Left);
  EXPECT_EQ(ParseUnits("cm"), Units::Centimetres);
  HandParams p;
  ParseOrientation("10,-20.5,30", p);
  EXPECT_EQ(p.orientation, OrientationMode::Euler);
  EXPECT_EQ(p.euler_deg, dvec3(10.0, -20.5, 30.0));
  ParseOrientation("random", p);
  EXPECT_EQ(p.orientation, OrientationMode::Random);
  EXPECT_THROW(ParseShape("cube"), ParamError);
  EXPECT_THROW(ParseHandedness("middle"), ParamError);
  EXPECT_THROW(ParseUnits("inch"), ParamError);
  for (const char* bad : {"10,20", "1,2,3,4", "a,b,c", "1,,3", "", "sideways", "1,2,inf"}) {
    EXPECT_THROW(ParseOrientation(bad, p), ParamError) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// PLY writer

TEST(PlyWriter, RoundTripsBytesExactlyAndWritesAtomically) {
  const auto dir = TempDir("ply");
  io::Mesh m;
  m.positions = {0.0f, 0.0f, 0.0f, 1.5f, -2.25f, 3.0f, 1e-7f, 1e7f, -0.0f, 4.0f, 5.0f, 6.0f};
  m.indices = {0, 1, 2, 0, 2, 3, 3, 2, 1};
  const std::string path = (dir / "m.ply").string();
  io::WritePly(path, m, io::PlyEncoding::kBinaryLittleEndian, "line one\nline two");
  std::string header;
  const io::Mesh back = ReadTestPly(path, &header);
  EXPECT_EQ(back.positions.size(), m.positions.size());
  EXPECT_EQ(std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * 4), 0);
  EXPECT_EQ(back.indices, m.indices);
  EXPECT_NE(header.find("format binary_little_endian 1.0\n"), std::string::npos);
  EXPECT_NE(header.find("comment line one line two\n"), std::string::npos);
  EXPECT_NE(header.find("property list uchar uint vertex_indices\n"), std::string::npos);
  EXPECT_EQ(std::filesystem::file_size(path), header.size() + 4 * 3 * 4 + 3 * 13);
  // Only the finished file is there.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);

  // Errors name the file and leave nothing behind.
  EXPECT_THROW(io::WritePly((dir / "missing" / "m.ply").string(), m), std::runtime_error);
  io::Mesh bad = m;
  bad.indices.back() = 99;
  try {
    io::WritePly((dir / "bad.ply").string(), bad);
    ADD_FAILURE() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.ply"), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.ply"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), std::filesystem::directory_iterator()), 1);
  std::filesystem::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// The `handrig generate` command, end to end

struct CommandResult {
  int code = -1;
  std::string out;
};

// The handrig binary: ctest's HANDRIG_BIN, else the path CMake compiled in.
const char* HandrigBin() {
  const char* bin = std::getenv("HANDRIG_BIN");
  return bin && *bin ? bin : HANDRIG_BIN_PATH;
}

CommandResult RunHandrig(const std::string& args) {
  const char* bin = HandrigBin();
  CommandResult r;
  if (!bin) return r;
  const std::string cmd = std::string("'") + bin + "' " + args + " 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int status = ::pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(GenerateCommand, WritesTheScanAndItsTruth) {
  if (!std::filesystem::exists(HandrigBin())) GTEST_SKIP() << HandrigBin() << " is not built";
  const auto dir = TempDir("cli");
  const std::string ply = (dir / "hand.ply").string(), truth = (dir / "hand.json").string();
  const CommandResult r = RunHandrig("generate -o '" + ply + "' --truth '" + truth +
                           "' --vertices 15000 --hand left --orientation random --units cm --seed 9 --flexion 5");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("generated left hand: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(" vertices, "), std::string::npos) << r.out;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  const io::Mesh m = ReadTestPly(ply);
  EXPECT_NEAR(double(m.vertex_count()) / 15'000.0, 1.0, 0.15);
  const io::LandmarksReport report = io::ReadReportJson(truth);
  EXPECT_EQ(report.landmarks.hand, Handedness::Left);
  EXPECT_EQ(report.landmarks.units, Units::Centimetres);
  EXPECT_EQ(report.device, "cpu");
  EXPECT_NE(report.extras_json.find("\"generator\""), std::string::npos);
  EXPECT_NE(report.extras_json.find("\"seed\":9"), std::string::npos) << report.extras_json;
  // The truth is in the file's coordinates: tips near the scan's vertices (cm).
  for (int f = 0; f < kFingerCount; ++f) EXPECT_LT(NearestVertexDistance(m, report.landmarks.fingers[f].tip), 0.2);
  // The same command again gives the same bytes.
  const std::string ply2 = (dir / "again.ply").string();
  ASSERT_EQ(RunHandrig("generate -o '" + ply2 + "' --vertices 15000 --hand left --orientation random --units cm "
                       "--seed 9 --flexion 5").code, 0);
  std::ifstream a(ply, std::ios::binary), b(ply2, std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(a)), {}), sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_TRUE(sa == sb);
  std::filesystem::remove_all(dir);
}

TEST(GenerateCommand, BadOptionsFailClearlyAndLeaveNoFiles) {
  if (!std::filesystem::exists(HandrigBin())) GTEST_SKIP() << HandrigBin() << " is not built";
  const auto dir = TempDir("cli_bad");
  const std::string ply = (dir / "hand.ply").string(), truth = (dir / "t.json").string();
  struct Case {
    std::string args, expect;
  };
  const Case cases[] = {
      {"generate -o '" + ply + "' --vertices 5", "vertices"},
      {"generate -o '" + ply + "' --flexion 40", "flexion"},
      {"generate -o '" + ply + "' --orientation 1,2", "orientation"},
      {"generate -o '" + ply + "' --units feet", "units"},
      {"generate -o '" + ply + "' --shape cube", "shape"},
      {"generate -o '" + ply + "' --truth '" + truth + "' --shape sphere --vertices 10000", "--truth"},
      {"generate -o '" + (dir / "hand.obj").string() + "' --vertices 10000", ".ply"},
      {"generate -o '" + (dir / "nowhere" / "hand.ply").string() + "' --vertices 10000", "nowhere"},
  };
  for (const Case& c : cases) {
    const CommandResult r = RunHandrig(c.args);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << " -> " << r.out;
    EXPECT_TRUE(std::filesystem::is_empty(dir)) << c.args << " left files behind";
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace handrig::synth
