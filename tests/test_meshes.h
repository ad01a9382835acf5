// Small deterministic point sets for pass tests (the synthetic hand generator covers hands).
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace handrig::test {

// n points on a noisy ellipsoid-ish blob of hand size (mm), translated, in scan-like order
// (neighbouring indices are spatially close: points are generated along latitude rings).
inline std::vector<float> BlobPoints(size_t n, uint32_t seed = 1, float tx = 120.f, float ty = -40.f, float tz = 300.f) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> noise(0.f, 0.3f);
  std::vector<float> p;
  p.reserve(3 * n);
  const size_t rings = static_cast<size_t>(std::sqrt(static_cast<double>(n))) + 1;
  for (size_t i = 0; i < n; ++i) {
    const double u = (static_cast<double>(i / rings) + 0.5) / static_cast<double>(rings);  // latitude
    const double v = static_cast<double>(i % rings) / static_cast<double>(rings);          // longitude
    const double th = u * M_PI, ph = v * 2 * M_PI;
    const double r = 1.0 + 0.15 * std::sin(5 * ph) * std::sin(th);  // five bumps: finger-like lobes
    p.push_back(static_cast<float>(45.0 * r * std::sin(th) * std::cos(ph)) + tx + noise(rng));
    p.push_back(static_cast<float>(15.0 * std::sin(th) * std::sin(ph)) + ty + noise(rng));
    p.push_back(static_cast<float>(95.0 * r * std::cos(th)) + tz + noise(rng));
  }
  return p;
}

// The triangles of a w x h grid of vertices (row-major), two per cell, consistently oriented.
inline void AppendGridTriangles(int w, int h, std::vector<uint32_t>& indices) {
  for (int y = 0; y + 1 < h; ++y) {
    for (int x = 0; x + 1 < w; ++x) {
      const uint32_t a = static_cast<uint32_t>(y * w + x), b = a + 1, c = a + static_cast<uint32_t>(w), d = c + 1;
      indices.insert(indices.end(), {a, b, d, a, d, c});
    }
  }
}

}  // namespace handrig::test
