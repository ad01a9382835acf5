#include "core/vertex_normals.h"

#include <cmath>
#include <cstddef>
#include <vector>

namespace handrig {

void ComputeVertexNormals(std::span<const float> positions, std::span<const uint32_t> indices, std::span<float> normals,
                          std::array<float, 3> fallback) {
  const size_t n = positions.size() / 3;
  std::vector<double> sum(3 * n, 0.0);
  for (size_t t = 0; t + 2 < indices.size(); t += 3) {
    const size_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
    double e1[3], e2[3];
    for (int k = 0; k < 3; ++k) {
      e1[k] = double(positions[3 * b + k]) - positions[3 * a + k];
      e2[k] = double(positions[3 * c + k]) - positions[3 * a + k];
    }
    // The cross product's length is twice the area: this is the area weighting.
    const double f[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (const size_t v : {a, b, c}) {
      for (int k = 0; k < 3; ++k) sum[3 * v + k] += f[k];
    }
  }
  for (size_t v = 0; v < n; ++v) {
    const double* s = &sum[3 * v];
    const double len = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int k = 0; k < 3; ++k) normals[3 * v + k] = len > 0.0 ? static_cast<float>(s[k] / len) : fallback[k];
  }
}

}  // namespace handrig
