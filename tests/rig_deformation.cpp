#include "tests/rig_deformation.h"

#include <string>
#include <vector>

#include "compute/rig/rig_error.h"
#include "core/parallel_for.h"

namespace handrig {

JobCheck DeformationJob::Validate() const {
  const size_t n = rest.size() / 3;
  if (rest.size() % 3 != 0) return {"rest: " + std::to_string(rest.size()) + " floats, not xyz triples"};
  if (posed.size() != rest.size()) {
    return {"posed: " + std::to_string(posed.size()) + " floats, rest " + std::to_string(rest.size())};
  }
  if (indices.size() % 3 != 0) return {"indices: " + std::to_string(indices.size()) + ", not whole triangles"};
  if (joints.size() != 4 * n || weights.size() != 4 * n) return {"joints, weights: not 4 per vertex"};
  for (size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] >= n) {
      return {"indices: triangle " + std::to_string(k / 3) + " uses vertex " + std::to_string(indices[k]) + " of " +
              std::to_string(n)};
    }
  }
  for (size_t k = 0; k < joints.size(); ++k) {
    if (joints[k] >= joint_matrices.size()) {
      return {"joints: vertex " + std::to_string(k / 4) + " uses joint " + std::to_string(joints[k]) + " of " +
              std::to_string(joint_matrices.size())};
    }
  }
  return {};
}

DeformationStats DeformationJob::Run(unsigned threads) const {
  if (const JobCheck c = Validate(); !c) throw RigError("deformation: " + c.why);
  threads = ResolveThreads(threads);
  std::vector<bool> moving(joint_matrices.size());
  for (size_t j = 0; j < joint_matrices.size(); ++j) moving[j] = joint_matrices[j] != glm::mat4(1.0f);
  auto at = [](std::span<const float> p, uint32_t i) {
    return glm::vec3(p[3 * size_t{i}], p[3 * size_t{i} + 1], p[3 * size_t{i} + 2]);
  };
  std::vector<DeformationStats> local(threads);
  ParallelFor(indices.size() / 3, threads, [&](size_t b, size_t e, unsigned ti) {
    DeformationStats& s = local[ti];
    for (size_t t = b; t < e; ++t) {
      const uint32_t c[3] = {indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
      const glm::vec3 nr = glm::cross(at(rest, c[1]) - at(rest, c[0]), at(rest, c[2]) - at(rest, c[0]));
      const float rest_area = glm::length(nr);
      if (!(rest_area > 0.0f)) continue;
      ++s.triangles;
      bool touched = false;
      uint16_t cj[12];
      float cw[12];
      for (int k = 0; k < 3; ++k) {
        for (int i = 0; i < 4; ++i) {
          cj[4 * k + i] = joints[4 * size_t{c[k]} + i];
          cw[4 * k + i] = weights[4 * size_t{c[k]} + i];
          touched = touched || (cw[4 * k + i] > 0.0f && moving[cj[4 * k + i]]);
        }
      }
      if (!touched) continue;
      ++s.affected;
      // Dominant joint: the largest weight summed over the corners.
      uint16_t dominant = cj[0];
      float dominant_w = -1.0f;
      for (int a = 0; a < 12; ++a) {
        float sum = 0.0f;
        for (int k = 0; k < 12; ++k) sum += cj[k] == cj[a] ? cw[k] : 0.0f;
        if (sum > dominant_w) {
          dominant_w = sum;
          dominant = cj[a];
        }
      }
      const glm::vec3 np = glm::cross(at(posed, c[1]) - at(posed, c[0]), at(posed, c[2]) - at(posed, c[0]));
      const float posed_area = glm::length(np);
      const glm::vec3 expected = glm::mat3(joint_matrices[dominant]) * nr;
      if (posed_area < collapse_ratio * rest_area) ++s.collapsed;
      if (glm::dot(np, expected) <= 0.0f) ++s.inverted;
    }
  });
  DeformationStats out;
  for (const auto& s : local) {
    out.triangles += s.triangles;
    out.affected += s.affected;
    out.collapsed += s.collapsed;
    out.inverted += s.inverted;
  }
  return out;
}

}  // namespace handrig
