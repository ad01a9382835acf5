#include "compute/rig/surface_deviation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/parallel_for.h"

namespace handrig {

namespace {

// Empty where the mesh is whole (xyz per vertex, three indices per triangle, all in range).
std::string MeshProblem(std::span<const float> p, std::span<const uint32_t> idx, const char* name) {
  if (p.empty() || p.size() % 3 != 0) return std::string(name) + " positions: empty or not xyz per vertex";
  if (idx.empty() || idx.size() % 3 != 0) return std::string(name) + " indices: empty or not three per triangle";
  const size_t n = p.size() / 3;
  if (!std::all_of(idx.begin(), idx.end(), [n](uint32_t i) { return i < n; })) return std::string(name) + " indices: one past the vertex count";
  return {};
}

glm::dvec3 Vertex(std::span<const float> p, uint32_t i) { return {p[3 * size_t{i}], p[3 * size_t{i} + 1], p[3 * size_t{i} + 2]}; }

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection 5.1.5).
glm::dvec3 ClosestOnTriangle(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
  const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const glm::dvec3 bp = p - b;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const glm::dvec3 cp = p - c;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// Triangles bucketed in a uniform grid by their bounding boxes; nearest-triangle queries search
// rings of cells outwards until no closer triangle can be left.
class TriangleGrid {
 public:
  TriangleGrid(std::span<const float> p, std::span<const uint32_t> idx) : p_(p), idx_(idx) {
    const size_t t = idx.size() / 3;
    lo_ = hi_ = Vertex(p, idx[0]);
    double edge = 0;
    for (size_t i = 0; i < t; ++i) {
      const glm::dvec3 a = Vertex(p, idx[3 * i]), b = Vertex(p, idx[3 * i + 1]);
      edge += glm::length(b - a);
    }
    for (uint32_t i : idx) {
      lo_ = glm::min(lo_, Vertex(p, i));
      hi_ = glm::max(hi_, Vertex(p, i));
    }
    const glm::dvec3 ext = glm::max(hi_ - lo_, glm::dvec3(1e-12));
    // Cells about two edges wide, but no more cells than 4 per triangle.
    h_ = std::max(2.0 * edge / static_cast<double>(t), std::cbrt(ext.x * ext.y * ext.z / (4.0 * static_cast<double>(t))));
    for (int k = 0; k < 3; ++k) dims_[k] = std::max(1, static_cast<int>(std::ceil(ext[k] / h_)));
    const size_t cells = size_t(dims_[0]) * dims_[1] * dims_[2];
    start_.assign(cells + 1, 0);
    auto each_cell = [&](size_t tri, auto&& fn) {
      glm::dvec3 a = Vertex(p, idx[3 * tri]), b = Vertex(p, idx[3 * tri + 1]), c = Vertex(p, idx[3 * tri + 2]);
      const glm::ivec3 c0 = Cell(glm::min(a, glm::min(b, c))), c1 = Cell(glm::max(a, glm::max(b, c)));
      for (int z = c0.z; z <= c1.z; ++z)
        for (int y = c0.y; y <= c1.y; ++y)
          for (int x = c0.x; x <= c1.x; ++x) fn(Index(x, y, z));
    };
    for (size_t i = 0; i < t; ++i) each_cell(i, [&](size_t c) { ++start_[c + 1]; });
    for (size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
    items_.resize(start_[cells]);
    std::vector<size_t> fill(start_.begin(), start_.end() - 1);
    for (size_t i = 0; i < t; ++i) each_cell(i, [&](size_t c) { items_[fill[c]++] = static_cast<uint32_t>(i); });
  }

  // The nearest triangle to q and its squared distance.
  std::pair<uint32_t, double> Nearest(const glm::dvec3& q) const {
    const glm::ivec3 c = Cell(q);
    double best = INFINITY;
    uint32_t best_t = 0;
    const int max_ring = std::max(dims_[0], std::max(dims_[1], dims_[2]));
    for (int r = 0; r <= max_ring; ++r) {
      for (int z = c.z - r; z <= c.z + r; ++z) {
        if (z < 0 || z >= dims_[2]) continue;
        for (int y = c.y - r; y <= c.y + r; ++y) {
          if (y < 0 || y >= dims_[1]) continue;
          const bool shell_yz = std::abs(z - c.z) == r || std::abs(y - c.y) == r;
          for (int x = c.x - r; x <= c.x + r; x += (shell_yz || r == 0) ? 1 : 2 * r) {
            if (x < 0 || x >= dims_[0]) continue;
            const size_t cell = Index(x, y, z);
            for (size_t k = start_[cell]; k < start_[cell + 1]; ++k) {
              const uint32_t t = items_[k];
              const Corners tri = CornersOf(t);
              const glm::dvec3 d = ClosestOnTriangle(q, tri.a, tri.b, tri.c) - q;
              const double d2 = glm::dot(d, d);
              if (d2 < best) best = d2, best_t = t;
            }
          }
        }
      }
      // Anything in the next ring is at least r cells away.
      if (best <= (r * h_) * (r * h_)) break;
    }
    return {best_t, best};
  }

  // The full surface's facing at the copy triangle's scale: the area-weighted normal of the
  // triangles within `radius` of q (a scan's own triangles are noisy at a tenth of the copy's
  // edge; a triangle spanning cells counts once per cell, a small bias).
  glm::dvec3 NormalNear(const glm::dvec3& q, double radius) const {
    const glm::ivec3 c0 = Cell(q - glm::dvec3(radius)), c1 = Cell(q + glm::dvec3(radius));
    glm::dvec3 sum(0.0);
    for (int z = c0.z; z <= c1.z; ++z)
      for (int y = c0.y; y <= c1.y; ++y)
        for (int x = c0.x; x <= c1.x; ++x) {
          const size_t cell = Index(x, y, z);
          for (size_t k = start_[cell]; k < start_[cell + 1]; ++k) {
            const uint32_t t = items_[k];
            const Corners tri = CornersOf(t);
            const glm::dvec3 d = ClosestOnTriangle(q, tri.a, tri.b, tri.c) - q;
            if (glm::dot(d, d) <= radius * radius) sum += glm::cross(tri.b - tri.a, tri.c - tri.a);
          }
        }
    return sum;
  }

  glm::dvec3 Normal(uint32_t t) const {
    const Corners k = CornersOf(t);
    return glm::cross(k.b - k.a, k.c - k.a);
  }

 private:
  struct Corners {
    glm::dvec3 a, b, c;
  };
  Corners CornersOf(uint32_t t) const {
    return {Vertex(p_, idx_[3 * size_t{t}]), Vertex(p_, idx_[3 * size_t{t} + 1]), Vertex(p_, idx_[3 * size_t{t} + 2])};
  }
  glm::ivec3 Cell(const glm::dvec3& q) const {
    glm::ivec3 c;
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>(std::floor((q[k] - lo_[k]) / h_)), 0, dims_[k] - 1);
    return c;
  }
  size_t Index(int x, int y, int z) const { return (size_t(z) * dims_[1] + y) * dims_[0] + x; }

  std::span<const float> p_;
  std::span<const uint32_t> idx_;
  glm::dvec3 lo_{}, hi_{};
  double h_ = 1;
  int dims_[3] = {1, 1, 1};
  std::vector<size_t> start_;
  std::vector<uint32_t> items_;
};

struct Stats {
  double max = 0, mean = 0, p99 = 0;
};
Stats Summarise(std::vector<double> d) {
  Stats s;
  if (d.empty()) return s;
  double sum = 0;
  for (double v : d) sum += v, s.max = std::max(s.max, v);
  s.mean = sum / static_cast<double>(d.size());
  const size_t k = std::min(d.size() - 1, d.size() * 99 / 100);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  s.p99 = d[k];
  return s;
}

}  // namespace

JobCheck SurfaceDeviationJob::Validate() const {
  if (!result) return {"result: not set"};
  if (std::string why = MeshProblem(full_positions, full_indices, "full"); !why.empty()) return {why};
  return {MeshProblem(copy_positions, copy_indices, "copy")};
}

void SurfaceDeviationJob::Run(unsigned threads) const {
  if (const JobCheck check = Validate(); !check) throw std::invalid_argument("SurfaceDeviationJob: " + check.why);
  SurfaceDeviation r;
  const size_t ct = copy_indices.size() / 3;
  r.copy_triangles = ct;

  // Copy -> full, and each copy triangle's facing against the full surface nearest its centroid.
  {
    const TriangleGrid full(full_positions, full_indices);
    double area_sum = 0;
    std::vector<double> areas(ct);
    for (size_t t = 0; t < ct; ++t) {
      const glm::dvec3 a = Vertex(copy_positions, copy_indices[3 * t]), b = Vertex(copy_positions, copy_indices[3 * t + 1]),
                       c = Vertex(copy_positions, copy_indices[3 * t + 2]);
      areas[t] = 0.5 * glm::length(glm::cross(b - a, c - a));
      area_sum += areas[t];
    }
    const double tiny = 1e-6 * area_sum / static_cast<double>(ct);
    std::vector<double> d(4 * ct);
    std::vector<uint8_t> flipped(ct), degenerate(ct);
    ParallelFor(
        ct, threads,
        [&](size_t b, size_t e, unsigned) {
          for (size_t t = b; t < e; ++t) {
            const uint32_t i0 = copy_indices[3 * t], i1 = copy_indices[3 * t + 1], i2 = copy_indices[3 * t + 2];
            const glm::dvec3 a = Vertex(copy_positions, i0), bb = Vertex(copy_positions, i1), c = Vertex(copy_positions, i2);
            const glm::dvec3 samples[4] = {(a + bb + c) / 3.0, 0.5 * (a + bb), 0.5 * (bb + c), 0.5 * (c + a)};
            for (int s = 0; s < 4; ++s) {
              const auto [nearest, d2] = full.Nearest(samples[s]);
              d[4 * t + s] = std::sqrt(d2);
              if (s != 0) continue;
              const double radius = std::max({glm::length(a - samples[0]), glm::length(bb - samples[0]), glm::length(c - samples[0])});
              glm::dvec3 facing = full.NormalNear(samples[0], radius);
              if (glm::dot(facing, facing) == 0.0) facing = full.Normal(nearest);
              flipped[t] = glm::dot(glm::cross(bb - a, c - a), facing) < 0.0;
            }
            degenerate[t] = i0 == i1 || i1 == i2 || i0 == i2 || areas[t] < tiny;
          }
        },
        256);
    const Stats s = Summarise(std::move(d));
    r.copy_to_full_max = s.max, r.copy_to_full_mean = s.mean, r.copy_to_full_p99 = s.p99;
    for (size_t t = 0; t < ct; ++t) r.flipped += flipped[t], r.degenerate += degenerate[t];
  }
  // Full -> copy, from every full vertex that a triangle uses.
  {
    const TriangleGrid copy(copy_positions, copy_indices);
    const size_t n = full_positions.size() / 3;
    std::vector<uint8_t> used(n, 0);
    for (uint32_t i : full_indices) used[i] = 1;
    std::vector<double> d(n, -1.0);
    ParallelFor(
        n, threads,
        [&](size_t b, size_t e, unsigned) {
          for (size_t v = b; v < e; ++v) {
            if (used[v]) d[v] = std::sqrt(copy.Nearest(Vertex(full_positions, static_cast<uint32_t>(v))).second);
          }
        },
        1024);
    d.erase(std::remove(d.begin(), d.end(), -1.0), d.end());
    const Stats s = Summarise(std::move(d));
    r.full_to_copy_max = s.max, r.full_to_copy_mean = s.mean, r.full_to_copy_p99 = s.p99;
  }
  *result = r;
}

}  // namespace handrig
