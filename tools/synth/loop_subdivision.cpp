#include "tools/synth/loop_subdivision.h"

#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <vector>

#include <glm/glm.hpp>

namespace handrig::synth {

io::Mesh LoopSubdivide(const io::Mesh& mesh) {
  const size_t nv = mesh.vertex_count(), nt = mesh.triangle_count();
  auto P = [&](uint32_t i) { return glm::dvec3(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]); };
  struct Edge {
    uint32_t a, b;
    uint32_t opposite[2];
    int faces = 0;
    uint32_t vertex = 0;  // the new edge vertex
  };
  std::vector<Edge> edges;
  std::unordered_map<uint64_t, uint32_t> edge_of;
  edge_of.reserve(nt * 2);
  std::vector<uint32_t> face_edges(3 * nt);
  for (size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      const uint32_t a = mesh.indices[3 * t + k], b = mesh.indices[3 * t + (k + 1) % 3], c = mesh.indices[3 * t + (k + 2) % 3];
      const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto [it, fresh] = edge_of.try_emplace(key, static_cast<uint32_t>(edges.size()));
      if (fresh) edges.push_back({std::min(a, b), std::max(a, b), {c, c}, 0, 0});
      Edge& e = edges[it->second];
      if (e.faces == 2) throw std::runtime_error("Loop subdivision: an edge has more than two triangles (non-manifold)");
      e.opposite[e.faces++] = c;
      face_edges[3 * t + k] = it->second;
    }
  }
  // Neighbours per vertex: all (interior rule) and boundary ones.
  std::vector<std::vector<uint32_t>> ring(nv), boundary(nv);
  for (const Edge& e : edges) {
    ring[e.a].push_back(e.b);
    ring[e.b].push_back(e.a);
    if (e.faces == 1) {
      boundary[e.a].push_back(e.b);
      boundary[e.b].push_back(e.a);
    }
  }
  io::Mesh out;
  out.positions.reserve(3 * (nv + edges.size()));
  auto push = [&](const glm::dvec3& p) {
    out.positions.insert(out.positions.end(), {static_cast<float>(p.x), static_cast<float>(p.y), static_cast<float>(p.z)});
  };
  for (uint32_t v = 0; v < nv; ++v) {
    const glm::dvec3 p = P(v);
    if (boundary[v].size() == 2) {
      push(0.75 * p + 0.125 * (P(boundary[v][0]) + P(boundary[v][1])));
    } else if (!boundary[v].empty() || ring[v].empty()) {
      push(p);  // a corner of the boundary (or an isolated vertex) stays
    } else {
      const double n = static_cast<double>(ring[v].size());
      const double c = 0.375 + 0.25 * std::cos(6.283185307179586 / n);
      const double beta = (0.625 - c * c) / n;
      glm::dvec3 s(0.0);
      for (uint32_t w : ring[v]) s += P(w);
      push((1.0 - n * beta) * p + beta * s);
    }
  }
  for (Edge& e : edges) {
    e.vertex = static_cast<uint32_t>(out.positions.size() / 3);
    if (e.faces == 1) {
      push(0.5 * (P(e.a) + P(e.b)));
    } else {
      push(0.375 * (P(e.a) + P(e.b)) + 0.125 * (P(e.opposite[0]) + P(e.opposite[1])));
    }
  }
  out.indices.reserve(12 * nt);
  for (size_t t = 0; t < nt; ++t) {
    const uint32_t a = mesh.indices[3 * t], b = mesh.indices[3 * t + 1], c = mesh.indices[3 * t + 2];
    const uint32_t ab = edges[face_edges[3 * t]].vertex, bc = edges[face_edges[3 * t + 1]].vertex,
                   ca = edges[face_edges[3 * t + 2]].vertex;
    out.indices.insert(out.indices.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
  }
  return out;
}

}  // namespace handrig::synth
