#include "compute/hand_norm.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "compute/ordered_float.h"
#include "core/parallel_for.h"

namespace handrig {

uint32_t EnvelopeBin(float key, float key_min, float key_max, uint32_t bins) {
  const float inv = static_cast<float>(bins) / (key_max - key_min);
  const float f = std::floor((key - key_min) * inv);
  return static_cast<uint32_t>(std::clamp(f, 0.0f, static_cast<float>(bins - 1)));
}

JobCheck HandNormJob::Validate() const {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0 || n == 0) {
    return {"positions: " + std::to_string(positions.size()) + " floats, not one or more xyz triples"};
  }
  if (n > UINT32_MAX / 4) return {"positions: more than 2^30 vertices"};
  if (!norms.empty() && norms.size() != n) {
    return {"norms: " + std::to_string(norms.size()) + " for " + std::to_string(n) + " vertices"};
  }
  if (bins < 1 || bins > kMaxEnvelopeBins) {
    return {"bins: " + std::to_string(bins) + ", not in 1.." + std::to_string(kMaxEnvelopeBins)};
  }
  if (envelope.size() != bins || envelope_vertex.size() != bins) {
    return {"envelope: " + std::to_string(envelope.size()) + " and " + std::to_string(envelope_vertex.size()) + " entries for " +
            std::to_string(bins) + " bins"};
  }
  if (!std::isfinite(key_min) || !std::isfinite(key_max) || !(key_max > key_min)) {
    return {"key range: [" + std::to_string(key_min) + ", " + std::to_string(key_max) + "] is not finite and increasing"};
  }
  return {};
}

void HandNormJob::Run(unsigned threads) const {
  const size_t n = positions.size() / 3;
  threads = ResolveThreads(threads);
  const glm::mat4 t = glm::transpose(to_frame);  // rows of to_frame as columns
  const glm::vec4 r0 = t[0], r1 = t[1], r2 = t[2];
  const float inv = static_cast<float>(bins) / (key_max - key_min);
  // One definition for both phases, so the second recomputes exactly what the first saw.
  auto vertex = [&](size_t i, uint32_t* bin) {
    const glm::vec4 p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0f);
    const glm::vec3 q(glm::dot(r0, p), glm::dot(r1, p), glm::dot(r2, p));
    const glm::vec3 d = q - origin;
    const float nn = glm::length(d);
    *bin = kNoVertex;
    if (q.z >= envelope_z_min) {
      const float k = key == EnvelopeKey::X ? q.x : std::atan2(d.x, d.z);
      const float f = std::floor((k - key_min) * inv);
      *bin = static_cast<uint32_t>(std::clamp(f, 0.0f, static_cast<float>(bins - 1)));
    }
    return nn;
  };

  std::vector<std::vector<uint32_t>> local(threads, std::vector<uint32_t>(bins, kOrderedEmptyMax));
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned ti) {
    uint32_t* env = local[ti].data();
    for (size_t i = b; i < e; ++i) {
      uint32_t bin;
      const float nn = vertex(i, &bin);
      if (!norms.empty()) norms[i] = nn;
      if (bin != kNoVertex) env[bin] = std::max(env[bin], OrderedFromFloat(nn));
    }
  });
  std::vector<uint32_t> merged(bins, kOrderedEmptyMax);
  for (const auto& env : local) {
    for (uint32_t b = 0; b < bins; ++b) merged[b] = std::max(merged[b], env[b]);
  }
  // Lowest index per bin: each thread keeps its first match, threads' ranges are ordered.
  for (auto& env : local) std::fill(env.begin(), env.end(), kNoVertex);
  ParallelFor(n, threads, [&](size_t b, size_t e, unsigned ti) {
    uint32_t* first = local[ti].data();
    for (size_t i = b; i < e; ++i) {
      uint32_t bin;
      const float nn = vertex(i, &bin);
      if (bin != kNoVertex && first[bin] == kNoVertex && OrderedFromFloat(nn) == merged[bin]) {
        first[bin] = static_cast<uint32_t>(i);
      }
    }
  });
  for (uint32_t b = 0; b < bins; ++b) {
    envelope_vertex[b] = kNoVertex;
    for (const auto& first : local) envelope_vertex[b] = std::min(envelope_vertex[b], first[b]);
    envelope[b] = merged[b] == kOrderedEmptyMax ? -1.0f : FloatFromOrdered(merged[b]);
  }
}

void HandNormJob::RunNorms(unsigned threads) const {
  if (norms.empty()) return;
  const glm::mat4 t = glm::transpose(to_frame);
  const glm::vec4 r0 = t[0], r1 = t[1], r2 = t[2];
  ParallelFor(positions.size() / 3, ResolveThreads(threads), [&](size_t b, size_t e, unsigned) {
    for (size_t i = b; i < e; ++i) {
      const glm::vec4 p(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2], 1.0f);
      norms[i] = glm::length(glm::vec3(glm::dot(r0, p), glm::dot(r1, p), glm::dot(r2, p)) - origin);
    }
  });
}

}  // namespace handrig
