// Dual-quaternion skinning (Kavan et al. 2008, "Geometric skinning with approximate dual
// quaternion blending"): blend, normalise by the real part's length, apply.
#include "compute/play/dq_skinning.h"
#include "compute/rig/skinning.h"

#include <glm/gtc/quaternion.hpp>

#include "core/parallel_for.h"
#include "compute/rig/rig_error.h"

namespace handrig {

namespace {
// Quaternion product of (x, y, z, w) vec4s.
glm::vec4 QMul(const glm::vec4& a, const glm::vec4& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
}  // namespace

void DualQuatsFromMatrices(std::span<const glm::mat4> matrices, std::span<DualQuat> out) {
  if (out.size() != matrices.size()) throw RigError("dual quaternions: output size differs from the matrices'");
  for (size_t j = 0; j < matrices.size(); ++j) {
    const glm::quat q = glm::normalize(glm::quat_cast(glm::mat3(matrices[j])));
    const glm::vec4 r(q.x, q.y, q.z, q.w);
    const glm::vec3 t(matrices[j][3]);
    out[j].real = r;
    out[j].dual = 0.5f * QMul(glm::vec4(t, 0.0f), r);
  }
}

JobCheck DualQuatSkinningJob::Validate() const {
  return Check(joint_dual_quats.size());
}

void DualQuatSkinningJob::Run(unsigned threads) const {
  if (const JobCheck c = Validate(); !c) throw RigError("dual-quaternion skinning: " + c.why);
  const size_t n = positions.size() / 3;
  ParallelFor(n, ResolveThreads(threads), [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      // Blend in the hemisphere of the first influence: q and -q are the same rotation.
      const glm::vec4 pivot = joint_dual_quats[joints[4 * v]].real;
      glm::vec4 real(0.0f), dual(0.0f);
      for (int i = 0; i < 4; ++i) {
        float w = weights[4 * v + i];
        if (w == 0.0f) continue;
        const DualQuat& q = joint_dual_quats[joints[4 * v + i]];
        if (glm::dot(q.real, pivot) < 0.0f) w = -w;
        real += w * q.real;
        dual += w * q.dual;
      }
      const float len = glm::length(real);
      real /= len;
      dual /= len;
      // p' = R p + t, t = 2 * vec(dual * conj(real)).
      const glm::vec3 u(real), p(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
      const glm::vec3 d(dual);
      const glm::vec3 t = 2.0f * (real.w * d - dual.w * u + glm::cross(u, d));
      const glm::vec3 rp = p + 2.0f * glm::cross(u, glm::cross(u, p) + real.w * p);
      out_positions[3 * v] = rp.x + t.x;
      out_positions[3 * v + 1] = rp.y + t.y;
      out_positions[3 * v + 2] = rp.z + t.z;
      if (normals.empty()) continue;
      const glm::vec3 nr(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      glm::vec3 nn = nr + 2.0f * glm::cross(u, glm::cross(u, nr) + real.w * nr);
      const float nl = glm::length(nn);
      nn = nl > 0.0f ? nn / nl : glm::vec3(0.0f);
      out_normals[3 * v] = nn.x;
      out_normals[3 * v + 1] = nn.y;
      out_normals[3 * v + 2] = nn.z;
    }
  });
}

}  // namespace handrig
