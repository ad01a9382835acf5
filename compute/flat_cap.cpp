#include "compute/flat_cap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/parallel_for.h"

namespace handrig {
namespace {

using glm::dvec3;

constexpr double kPi = 3.14159265358979323846;
// Cube-map cell of a unit direction: face (0..5) x kRes x kRes.
constexpr int kRes = 32;
constexpr int kCells = 6 * kRes * kRes;

int CubeCell(const dvec3& n) {
  const dvec3 a = glm::abs(n);
  int face;
  double u, v, m;
  if (a.x >= a.y && a.x >= a.z) {
    face = n.x > 0 ? 0 : 1, u = n.y, v = n.z, m = a.x;
  } else if (a.y >= a.z) {
    face = n.y > 0 ? 2 : 3, u = n.x, v = n.z, m = a.y;
  } else {
    face = n.z > 0 ? 4 : 5, u = n.x, v = n.y, m = a.z;
  }
  const int iu = std::clamp(static_cast<int>((u / m + 1.0) * 0.5 * kRes), 0, kRes - 1);
  const int iv = std::clamp(static_cast<int>((v / m + 1.0) * 0.5 * kRes), 0, kRes - 1);
  return (face * kRes + iu) * kRes + iv;
}

dvec3 CellDirection(int c) {
  const int face = c / (kRes * kRes), iu = (c / kRes) % kRes, iv = c % kRes;
  const double a = (iu + 0.5) / kRes * 2.0 - 1.0, b = (iv + 0.5) / kRes * 2.0 - 1.0, sign = face % 2 ? -1.0 : 1.0;
  const dvec3 d = face < 2 ? dvec3(sign, a, b) : face < 4 ? dvec3(a, sign, b) : dvec3(a, b, sign);
  return glm::normalize(d);
}

dvec3 Pos(std::span<const float> p, uint32_t i) { return {p[3 * i], p[3 * i + 1], p[3 * i + 2]}; }

// Twice the area times the unit normal of triangle t.
dvec3 Cross(std::span<const float> p, std::span<const uint32_t> idx, size_t t) {
  const dvec3 p0 = Pos(p, idx[3 * t]), p1 = Pos(p, idx[3 * t + 1]), p2 = Pos(p, idx[3 * t + 2]);
  return glm::cross(p1 - p0, p2 - p0);
}

}  // namespace

JobCheck FlatCapJob::Validate() const {
  if (!out) return {"out: none"};
  if (positions.size() % 3 != 0) return {"positions: " + std::to_string(positions.size()) + " floats, not xyz triples"};
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (!(tolerance > 0)) return {"tolerance: " + std::to_string(tolerance) + ", not > 0"};
  if (!(max_angle_deg > 0 && max_angle_deg < 45)) return {"max_angle_deg: " + std::to_string(max_angle_deg) + ", not in (0, 45)"};
  if (max_candidates < 1) return {"max_candidates: " + std::to_string(max_candidates) + ", not >= 1"};
  return CheckTriangleIndices(indices, positions.size() / 3);
}

void FlatCapJob::Run(unsigned threads) const {
  out->clear();
  const size_t tris = indices.size() / 3, n = positions.size() / 3;
  if (!tris) return;
  threads = ResolveThreads(threads);
  // 1. Area per normal direction. Per-thread histograms summed in thread order: deterministic.
  // Each cell also sums its triangles' area vectors, so a cone's mean normal needs no pass.
  std::vector<std::vector<double>> hist(threads, std::vector<double>(kCells, 0.0));
  std::vector<std::vector<dvec3>> vec(threads, std::vector<dvec3>(kCells, dvec3(0.0)));
  ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned t) {
    auto& h = hist[t];
    auto& hv = vec[t];
    for (size_t i = b; i < e; ++i) {
      const dvec3 c = Cross(positions, indices, i);
      const double len = glm::length(c);
      if (!(len > 0)) continue;
      const int cell = CubeCell(c / len);
      h[cell] += 0.5 * len;
      hv[cell] += 0.5 * c;
    }
  });
  std::vector<double> area(kCells, 0.0);
  std::vector<dvec3> area_vec(kCells, dvec3(0.0));
  for (unsigned t = 0; t < threads; ++t) {
    for (int c = 0; c < kCells; ++c) area[c] += hist[t][c], area_vec[c] += vec[t][c];
  }
  // 2. Candidate directions: the strongest cells, apart from each other and from `exclude`.
  std::vector<int> order(kCells);
  for (int c = 0; c < kCells; ++c) order[c] = c;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return area[a] > area[b] || (area[a] == area[b] && a < b); });
  const bool has_exclude = glm::length(exclude) > 0;
  const dvec3 ex = has_exclude ? glm::normalize(exclude) : dvec3(0.0);
  std::vector<dvec3> candidates;
  for (int c : order) {
    if (!(area[c] > 0) || static_cast<int>(candidates.size()) >= max_candidates) break;
    const dvec3 d = CellDirection(c);
    if (has_exclude && std::abs(glm::dot(d, ex)) > std::cos(kPi / 4)) continue;
    bool apart = true;
    for (const dvec3& q : candidates) apart = apart && glm::dot(q, d) < std::cos(15.0 * kPi / 180.0);
    if (apart) candidates.push_back(d);
  }
  const double cos_max = std::cos(max_angle_deg * kPi / 180.0);
  struct Tri {
    double offset, area;
    dvec3 centre;
  };
  for (dvec3 axis : candidates) {
    // 3. The cone's mean normal, from the cells whose direction lies in it (twice: the cell's
    // centre is only near the plane's normal).
    for (int pass = 0; pass < 2; ++pass) {
      dvec3 sum(0.0);
      for (int c = 0; c < kCells; ++c) {
        if (area[c] > 0 && glm::dot(CellDirection(c), axis) >= cos_max) sum += area_vec[c];
      }
      if (!(glm::length(sum) > 0)) break;
      axis = glm::normalize(sum);
    }
    // 4. Plane offsets of the triangles in the cone; the patch is the strongest offset.
    std::vector<std::vector<Tri>> aligned(threads);
    ParallelFor(tris, threads, [&](size_t b, size_t e, unsigned t) {
      for (size_t i = b; i < e; ++i) {
        const dvec3 c = Cross(positions, indices, i);
        const double len = glm::length(c);
        if (!(len > 0) || glm::dot(c, axis) < cos_max * len) continue;
        const dvec3 centre = (Pos(positions, indices[3 * i]) + Pos(positions, indices[3 * i + 1]) +
                              Pos(positions, indices[3 * i + 2])) / 3.0;
        aligned[t].push_back({glm::dot(centre, axis), 0.5 * len, centre});
      }
    });
    std::vector<Tri> all;
    for (auto& a : aligned) all.insert(all.end(), a.begin(), a.end());
    if (all.empty()) continue;
    double lo = 1e300, hi = -1e300;
    for (const Tri& t : all) lo = std::min(lo, t.offset), hi = std::max(hi, t.offset);
    const size_t bins = std::min<size_t>(1'000'000, static_cast<size_t>((hi - lo) / tolerance) + 1);
    const double width = std::max(tolerance, (hi - lo) / static_cast<double>(bins) * 1.000001);
    std::vector<double> by_offset(bins + 1, 0.0);
    for (const Tri& t : all) by_offset[static_cast<size_t>((t.offset - lo) / width)] += t.area;
    size_t peak = 0;
    double peak_area = -1;
    for (size_t b = 0; b + 1 < by_offset.size(); ++b) {
      const double a = by_offset[b] + by_offset[b + 1];  // two bins: a plane on a bin edge counts whole
      if (a > peak_area) peak_area = a, peak = b;
    }
    double d = 0, w = 0;
    for (const Tri& t : all) {
      const size_t b = static_cast<size_t>((t.offset - lo) / width);
      if (b == peak || b == peak + 1) d += t.offset * t.area, w += t.area;
    }
    d /= w;
    // 5. The patch: area, centre, in-plane spread, and which side the mesh is on.
    double total = 0, s[6] = {};
    dvec3 centre(0.0);
    for (const Tri& t : all) {
      if (std::abs(t.offset - d) > tolerance) continue;
      total += t.area;
      centre += t.area * t.centre;
    }
    if (!(total > min_area)) continue;  // too small to be a cap: no need to know its side
    centre /= total;
    for (const Tri& t : all) {
      if (std::abs(t.offset - d) > tolerance) continue;
      const dvec3 r = t.centre - centre;
      s[0] += t.area * r.x * r.x, s[1] += t.area * r.x * r.y, s[2] += t.area * r.x * r.z;
      s[3] += t.area * r.y * r.y, s[4] += t.area * r.y * r.z, s[5] += t.area * r.z * r.z;
    }
    const dvec3 u = glm::normalize(std::abs(axis.x) < 0.9 ? glm::cross(axis, dvec3(1, 0, 0)) : glm::cross(axis, dvec3(0, 1, 0)));
    const dvec3 v = glm::cross(axis, u);
    auto quad = [&](const dvec3& a, const dvec3& b) {
      return (a.x * b.x * s[0] + (a.x * b.y + a.y * b.x) * s[1] + (a.x * b.z + a.z * b.x) * s[2] + a.y * b.y * s[3] +
              (a.y * b.z + a.z * b.y) * s[4] + a.z * b.z * s[5]) / total;
    };
    const double cuu = quad(u, u), cvv = quad(v, v), cuv = quad(u, v);
    const double mean = 0.5 * (cuu + cvv), diff = std::sqrt(0.25 * (cuu - cvv) * (cuu - cvv) + cuv * cuv);
    std::vector<size_t> above(threads, 0), below(threads, 0);
    ParallelFor(n, threads, [&](size_t b, size_t e, unsigned t) {
      for (size_t i = b; i < e; ++i) {
        const double o = glm::dot(Pos(positions, static_cast<uint32_t>(i)), axis) - d;
        above[t] += o > tolerance;
        below[t] += o < -tolerance;
      }
    });
    size_t up = 0, down = 0;
    for (unsigned t = 0; t < threads; ++t) up += above[t], down += below[t];
    FlatCap cap;
    cap.normal = up <= down ? axis : -axis;
    cap.centre = centre;
    cap.area = total;
    cap.extent[0] = std::sqrt(std::max(0.0, mean + diff));
    cap.extent[1] = std::sqrt(std::max(0.0, mean - diff));
    cap.beyond = static_cast<double>(std::min(up, down)) / static_cast<double>(n);
    out->push_back(cap);
  }
  std::sort(out->begin(), out->end(), [](const FlatCap& a, const FlatCap& b) { return a.area > b.area; });
}

}  // namespace handrig
