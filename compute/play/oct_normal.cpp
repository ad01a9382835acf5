// Octahedral normal packing (see oct_normal.h).
#include "compute/play/oct_normal.h"

#include <algorithm>
#include <cmath>

namespace handrig {

namespace {
float Snorm(int16_t s) { return std::fmax(static_cast<float>(s) / 32767.0f, -1.0f); }  // unpackSnorm2x16

// The octahedron point (before normalisation) of two snorm values, as the shader computes it.
glm::vec3 Unfold(float x, float y) {
  glm::vec3 n(x, y, 1.0f - std::fabs(x) - std::fabs(y));
  const float t = std::fmax(-n.z, 0.0f);
  n.x += n.x >= 0.0f ? -t : t;
  n.y += n.y >= 0.0f ? -t : t;
  return n;
}

uint32_t Code(int sx, int sy) {
  return static_cast<uint32_t>(static_cast<uint16_t>(static_cast<int16_t>(sx))) |
         static_cast<uint32_t>(static_cast<uint16_t>(static_cast<int16_t>(sy))) << 16;
}
}  // namespace

uint32_t PackOctNormal(glm::vec3 n) {
  const float l1 = std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z);
  if (!(l1 > 0.0f) || !std::isfinite(l1)) return kOctNormalZero;
  const glm::vec3 u = glm::normalize(n);
  float x = n.x / l1, y = n.y / l1;
  if (n.z < 0.0f) {  // fold the lower half over the diagonals
    const float fx = (1.0f - std::fabs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    const float fy = (1.0f - std::fabs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
    x = fx;
    y = fy;
  }
  // Of the four neighbouring codes, the one whose direction is nearest.
  const int x0 = static_cast<int>(std::floor(std::fmin(std::fmax(x, -1.0f), 1.0f) * 32767.0f));
  const int y0 = static_cast<int>(std::floor(std::fmin(std::fmax(y, -1.0f), 1.0f) * 32767.0f));
  uint32_t best = Code(x0, y0);
  float best_error = 3.0f;  // distances, not dot products: float dots cannot tell 1e-4 rad apart
  for (int dx = 0; dx < 2; ++dx) {
    for (int dy = 0; dy < 2; ++dy) {
      const int sx = std::min(x0 + dx, 32767), sy = std::min(y0 + dy, 32767);
      const glm::vec3 d = glm::normalize(Unfold(Snorm(static_cast<int16_t>(sx)), Snorm(static_cast<int16_t>(sy))));
      const float e = glm::length(d - u);
      if (e < best_error) {
        best_error = e;
        best = Code(sx, sy);
      }
    }
  }
  return best;
}

glm::vec3 UnpackOctNormal(uint32_t packed) {
  if (packed == kOctNormalZero) return glm::vec3(0.0f);
  const glm::vec3 n = Unfold(Snorm(static_cast<int16_t>(packed & 0xffffu)), Snorm(static_cast<int16_t>(packed >> 16)));
  return glm::normalize(n);
}

}  // namespace handrig
