#include "tools/synth/scan_noise.h"

#include <cmath>

#include "tools/synth/random.h"
#include "core/vertex_normals.h"

namespace handrig::synth {

void AddNormalNoise(io::Mesh& mesh, double sigma_mm, uint64_t seed) {
  if (sigma_mm <= 0.0) return;
  // Unit normals (util: accumulated in triangle order, the same on every run); a vertex in no
  // triangle gets (0, 0, 0) and stays where it is.
  std::vector<float> normals(mesh.positions.size());
  ComputeVertexNormals(mesh.positions, mesh.indices, normals);
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const uint64_t h1 = HashIndex(seed, 2 * v), h2 = HashIndex(seed, 2 * v + 1);
    const double u1 = 1.0 - ToUnit(h1), u2 = ToUnit(h2);
    const double g = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
    for (int d = 0; d < 3; ++d) {
      mesh.positions[3 * v + d] = static_cast<float>(mesh.positions[3 * v + d] + sigma_mm * g * normals[3 * v + d]);
    }
  }
}

}  // namespace handrig::synth
