#include "compute/landmark_stages/soft_peak.h"

#include <algorithm>
#include <cmath>

#include "core/parallel_for.h"

namespace handrig::stages {

std::vector<std::vector<uint32_t>> VerticesNear(std::span<const float> framed, std::span<const glm::dvec3> centres,
                                                double radius) {
  const size_t n = framed.size() / 3;
  const double r2 = radius * radius;
  const unsigned threads = ResolveThreads(0);
  // Per thread over its own range of vertices, joined in thread order: index order, as one loop.
  std::vector<std::vector<std::vector<uint32_t>>> part(threads, std::vector<std::vector<uint32_t>>(centres.size()));
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned t) {
    for (size_t i = b; i < e; ++i) {
      const glm::dvec3 q(framed[3 * i], framed[3 * i + 1], framed[3 * i + 2]);
      for (size_t c = 0; c < centres.size(); ++c) {
        const glm::dvec3 d = q - centres[c];
        if (glm::dot(d, d) <= r2) part[t][c].push_back(static_cast<uint32_t>(i));
      }
    }
  });
  std::vector<std::vector<uint32_t>> out(centres.size());
  for (const auto& p : part) {
    for (size_t c = 0; c < centres.size(); ++c) out[c].insert(out[c].end(), p[c].begin(), p[c].end());
  }
  return out;
}

std::vector<uint32_t> TipCell(std::span<const float> framed, std::span<const glm::dvec3> tips, size_t f, double radius) {
  std::vector<uint32_t> cell;
  const auto in_sphere = VerticesNear(framed, tips.subspan(f, 1), radius);  // kept: [0] of a temporary would dangle
  for (uint32_t v : in_sphere[0]) {
    const glm::dvec3 q(framed[3 * v], framed[3 * v + 1], framed[3 * v + 2]);
    const double d = glm::length(q - tips[f]);
    bool nearest = true;
    for (size_t g = 0; g < tips.size() && nearest; ++g) {
      if (g != f && glm::length(q - tips[g]) < d) nearest = false;
    }
    if (nearest) cell.push_back(v);
  }
  return cell;
}

SoftPeak SoftPeakOf(std::span<const float> framed, std::span<const uint32_t> candidates, std::span<const double> values,
                    glm::dvec3 centre, double radius, double tau, int iterations, std::span<const double> extra) {
  SoftPeak out;
  out.mean = centre;
  const double r2 = radius * radius;
  for (int it = 0; it <= iterations; ++it) {
    // The peak within the window, then the weights relative to it (exp of values <= 0: no overflow).
    double peak = -1e300;
    for (size_t k = 0; k < candidates.size(); ++k) {
      const uint32_t v = candidates[k];
      const glm::dvec3 d = glm::dvec3(framed[3 * v], framed[3 * v + 1], framed[3 * v + 2]) - out.mean;
      if (glm::dot(d, d) < r2 && (extra.empty() || extra[k] > 0)) peak = std::max(peak, values[k]);
    }
    if (peak == -1e300) return out;
    glm::dvec3 sum(0.0);
    double ws = 0;
    for (size_t k = 0; k < candidates.size(); ++k) {
      const uint32_t v = candidates[k];
      const glm::dvec3 q(framed[3 * v], framed[3 * v + 1], framed[3 * v + 2]);
      const glm::dvec3 d = q - out.mean;
      const double window = SmoothWindow(std::sqrt(glm::dot(d, d) / r2));
      const double w = window * std::exp((values[k] - peak) / tau) * (extra.empty() ? 1.0 : extra[k]);
      sum += w * q;
      ws += w;
    }
    if (ws <= 0) return out;
    out.mean = sum / ws;
    out.peak = peak;
    out.weight = ws;
  }
  return out;
}

}  // namespace handrig::stages
