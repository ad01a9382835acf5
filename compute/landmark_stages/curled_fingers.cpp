#include "compute/landmark_stages/curled_fingers.h"

#include "compute/landmark_finder.h"
#include "core/parallel_for.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <queue>
#include <utility>

namespace handrig::stages {

namespace {
dvec3 At(std::span<const float> framed, uint32_t v) { return {framed[3 * size_t(v)], framed[3 * size_t(v) + 1], framed[3 * size_t(v) + 2]}; }
}  // namespace

FingerCut CutFinger(std::span<const float> framed, uint32_t tip, const std::array<uint32_t, 2>& roots) {
  FingerCut cut;
  const dvec3 a = At(framed, roots[0]), b = At(framed, roots[1]), t = At(framed, tip);
  cut.m = 0.5 * (a + b);
  cut.gap = glm::length(a - b);
  dvec3 normal = t - cut.m;
  if (cut.gap < 1e-6 || glm::length(normal) < 1e-6) return cut;
  const dvec3 across = (a - b) / cut.gap;
  normal -= glm::dot(normal, across) * across;
  if (glm::length(normal) < 1e-6 * glm::length(t - cut.m)) return cut;
  cut.normal = glm::normalize(normal);
  cut.side = glm::normalize(across - glm::dot(across, cut.normal) * cut.normal);
  cut.ball = 2.0 * glm::length(t - cut.m) + cut.gap;
  cut.valid = true;
  return cut;
}

FingerGeodesic ReadFingerGeodesic(std::span<const float> framed, std::span<const uint32_t> triangles,
                                  std::span<const uint8_t> open_mask, uint8_t bit, const FingerCut& cut,
                                  const std::array<uint32_t, 5>& tips, int finger, std::vector<uint32_t>& local) {
  FingerGeodesic out;
  const size_t n = framed.size() / 3;
  const uint32_t tip = tips[finger];
  if (!cut.valid) return out;
  const dvec3 m = cut.m, normal = cut.normal;
  auto open = [&](uint32_t v) { return (open_mask[v] & bit) != 0; };
  // The open vertices the triangles touch, numbered locally, their edges, and the cut ring: open
  // vertices in a triangle with a closed one.
  std::vector<uint32_t> global;
  std::vector<std::pair<uint32_t, uint32_t>> edges;
  std::vector<uint8_t> ring;
  for (size_t k = 0; k + 2 < triangles.size(); k += 3) {
    const uint32_t v[3] = {triangles[k], triangles[k + 1], triangles[k + 2]};
    const bool o[3] = {open(v[0]), open(v[1]), open(v[2])};
    if (!o[0] && !o[1] && !o[2]) continue;
    uint32_t l[3] = {UINT32_MAX, UINT32_MAX, UINT32_MAX};
    for (int j = 0; j < 3; ++j) {
      if (!o[j]) continue;
      if (local[v[j]] == UINT32_MAX) {
        local[v[j]] = static_cast<uint32_t>(global.size());
        global.push_back(v[j]);
        ring.push_back(0);
      }
      l[j] = local[v[j]];
      if (!o[0] || !o[1] || !o[2]) ring[l[j]] = 1;
    }
    for (int j = 0; j < 3; ++j) {
      const uint32_t p = l[j], q = l[(j + 1) % 3];
      if (p != UINT32_MAX && q != UINT32_MAX) edges.emplace_back(std::min(p, q), std::max(p, q));
    }
  }
  auto reset = [&] {
    for (uint32_t g : global) local[g] = UINT32_MAX;
  };
  if (local[tip] == UINT32_MAX) return reset(), out;
  // Each inner edge twice (once per triangle): the walks below do not mind, and no sort is needed.
  const size_t count = global.size();
  std::vector<uint32_t> start(count + 1, 0), adj(2 * edges.size());
  for (const auto& [u, v] : edges) ++start[u + 1], ++start[v + 1];
  for (size_t i = 0; i < count; ++i) start[i + 1] += start[i];
  {
    std::vector<uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& [u, v] : edges) adj[fill[u]++] = v, adj[fill[v]++] = u;
  }
  // What the tip reaches; it must reach no other tip (fingers that touch: not read).
  std::vector<uint8_t> in(count, 0);
  std::vector<uint32_t> stack{local[tip]};
  in[local[tip]] = 1;
  while (!stack.empty()) {
    const uint32_t u = stack.back();
    stack.pop_back();
    for (uint32_t k = start[u]; k < start[u + 1]; ++k) {
      if (!in[adj[k]]) in[adj[k]] = 1, stack.push_back(adj[k]);
    }
  }
  for (int g = 0; g < 5; ++g) {
    if (g != finger && tips[g] < n && local[tips[g]] != UINT32_MAX && in[local[tips[g]]]) return reset(), out;
  }
  // Dijkstra from the ring, each ring vertex starting at its height above the plane.
  std::vector<double> dist(count, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, uint32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  for (size_t i = 0; i < count; ++i) {
    if (in[i] && ring[i]) {
      dist[i] = glm::dot(At(framed, global[i]) - m, normal);
      queue.emplace(dist[i], static_cast<uint32_t>(i));
    }
  }
  if (queue.empty()) return reset(), out;
  while (!queue.empty()) {
    const auto [d, u] = queue.top();
    queue.pop();
    if (d > dist[u]) continue;
    const dvec3 pu = At(framed, global[u]);
    for (uint32_t k = start[u]; k < start[u + 1]; ++k) {
      const uint32_t w = adj[k];
      const double nd = d + glm::length(At(framed, global[w]) - pu);
      if (nd < dist[w]) dist[w] = nd, queue.emplace(nd, w);
    }
  }
  size_t far = local[tip];
  for (size_t i = 0; i < count; ++i) {
    if (in[i] && dist[i] > dist[far]) far = i;
  }
  out.read = std::isfinite(dist[local[tip]]);
  out.far_vertex = global[far];
  out.far_mm = dist[far];
  out.tip_mm = dist[local[tip]];
  reset();
  return out;
}

JobCheck CurledFingersJob::Validate() const {
  const size_t n = framed.size() / 3;
  if (framed.size() % 3 != 0 || n == 0) return {"framed: not xyz triples"};
  if (indices.size() % 3 != 0) return {"indices: not triangles"};
  for (int f = 0; f < 5; ++f) {
    if (tips[f] >= n || roots[f][0] >= n || roots[f][1] >= n) return {"tips, roots: a vertex beyond the mesh"};
  }
  if (!(hand_length_mm > 0)) return {"hand_length_mm: not positive"};
  // Every index is read: the check the other mesh jobs make.
  return CheckTriangleIndices(indices, n);
}

void CurledFingersJob::Run() const {
  if (indices.empty()) return;  // a point cloud has no surface to follow
  static constexpr const char* kNames[5] = {"thumb", "index finger", "middle finger", "ring finger", "little finger"};
  const size_t n = framed.size() / 3;
  // One pass over the vertices marks each finger's open side of its cut (bit f), one over the
  // triangles gathers those that touch one: the fingers are a few % of a scan.
  std::array<FingerCut, 5> cuts;
  for (int f = 1; f <= 3; ++f) cuts[f] = CutFinger(framed, tips[f], roots[f]);
  std::vector<uint8_t> open(n);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      const dvec3 p = At(framed, static_cast<uint32_t>(v));
      uint8_t bits = 0;
      for (int f = 1; f <= 3; ++f) {
        const FingerCut& c = cuts[f];
        if (!c.valid) continue;
        const dvec3 d = p - c.m;
        // Within 2 x the tip's reach of the roots (a curled finger stays within its length).
        bits |= static_cast<uint8_t>(glm::dot(d, c.normal) >= 0 && std::abs(glm::dot(d, c.side)) <= 0.6 * c.gap &&
                                     glm::dot(d, d) <= c.ball * c.ball)
                << f;
      }
      open[v] = bits;
    }
  }, 1 << 15);
  std::array<std::vector<uint32_t>, 5> triangles;
  for (size_t k = 0; k + 2 < indices.size(); k += 3) {
    const uint8_t any = open[indices[k]] | open[indices[k + 1]] | open[indices[k + 2]];
    if (!any) continue;
    for (int f = 1; f <= 3; ++f) {
      if (any & (1u << f)) triangles[f].insert(triangles[f].end(), {indices[k], indices[k + 1], indices[k + 2]});
    }
  }
  std::vector<uint32_t> local(n, UINT32_MAX);
  for (int f = 1; f <= 3; ++f) {
    const FingerGeodesic g = ReadFingerGeodesic(framed, triangles[f], open, static_cast<uint8_t>(1u << f), cuts[f], tips, f, local);
    if (output) (*output)[f] = g;
    // A finger shorter than a fifth of the hand along its surface is not one whose length the
    // rule can judge (a root found high up a neighbour's side).
    if (!g.read || g.far_mm < 0.2 * hand_length_mm) continue;
    const double beyond = g.far_mm - g.tip_mm;
    // Straight and flexed up to ~40 degrees a joint: 0-5.5 mm (the pad's far side, uneven roots).
    if (beyond > 0.06 * hand_length_mm) {
      char what[320];
      std::snprintf(what, sizeof what,
                    "the %s is curled: its surface runs %.0f mm beyond its point furthest from the palm (%.0f of %.0f mm "
                    "from its roots), so that point is a knuckle, not its tip; the finder reads fingers straight or "
                    "flexed up to about 40 degrees a joint: scan the hand open",
                    kNames[f], beyond, g.tip_mm, g.far_mm);
      throw HandError(what);
    }
  }
}

}  // namespace handrig::stages
