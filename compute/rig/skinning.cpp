#include "compute/rig/skinning.h"

#include <string>

#include "compute/rig/rig_error.h"
#include "core/parallel_for.h"

namespace handrig {

JobCheck SkinnedArrays::Check(size_t joint_count) const {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0) return {"positions: " + std::to_string(positions.size()) + " floats, not xyz triples"};
  if (joints.size() != 4 * n) {
    return {"joints: " + std::to_string(joints.size()) + " for " + std::to_string(n) + " vertices (4 each)"};
  }
  if (weights.size() != 4 * n) {
    return {"weights: " + std::to_string(weights.size()) + " for " + std::to_string(n) + " vertices (4 each)"};
  }
  if (out_positions.size() != 3 * n) {
    return {"out_positions: " + std::to_string(out_positions.size()) + " floats for " + std::to_string(n) + " vertices"};
  }
  if (!normals.empty() && normals.size() != 3 * n) {
    return {"normals: " + std::to_string(normals.size()) + " floats for " + std::to_string(n) + " vertices"};
  }
  if (!normals.empty() && out_normals.size() != 3 * n) {
    return {"out_normals: " + std::to_string(out_normals.size()) + " floats for " + std::to_string(n) + " vertices"};
  }
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i] >= joint_count) {
      return {"joints: vertex " + std::to_string(i / 4) + " uses joint " + std::to_string(joints[i]) + " of " +
              std::to_string(joint_count)};
    }
  }
  return {};
}

JobCheck SkinningJob::Validate() const {
  return Check(joint_matrices.size());
}

void SkinningJob::Run(unsigned threads) const {
  if (const JobCheck c = Validate(); !c) throw RigError("skinning: " + c.why);
  const size_t n = positions.size() / 3;
  ParallelFor(n, ResolveThreads(threads), [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      glm::mat4 m(0.0f);
      for (int i = 0; i < 4; ++i) {
        const float w = weights[4 * v + i];
        if (w != 0.0f) m += w * joint_matrices[joints[4 * v + i]];
      }
      const glm::vec4 p = m * glm::vec4(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2], 1.0f);
      out_positions[3 * v] = p.x;
      out_positions[3 * v + 1] = p.y;
      out_positions[3 * v + 2] = p.z;
      if (normals.empty()) continue;
      const glm::vec3 c0(m[0]), c1(m[1]), c2(m[2]);
      const glm::mat3 cofactor(glm::cross(c1, c2), glm::cross(c2, c0), glm::cross(c0, c1));  // det(M) M^-T
      glm::vec3 nn = cofactor * glm::vec3(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      const float len = glm::length(nn);
      nn = len > 0.0f ? nn / len : glm::vec3(0.0f);
      out_normals[3 * v] = nn.x;
      out_normals[3 * v + 1] = nn.y;
      out_normals[3 * v + 2] = nn.z;
    }
  });
}

}  // namespace handrig
