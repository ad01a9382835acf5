// Dual-quaternion skinning, the CPU reference: positions and normals of a skinned mesh in a
// pose, blending rigid joint transforms as unit dual quaternions (no candy-wrapper collapse at
// twisted joints, unlike linear blending). Same job shape as SkinningJob (compute/rig/skinning.h).
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "compute/rig/skinning.h"
#include "core/job_check.h"

namespace handrig {

// A rigid transform as a unit dual quaternion: real = rotation, dual = 0.5 * (0, t) * real.
// Stored as two vec4s (x, y, z, w) per joint: the layout the GPU pass uploads.
struct DualQuat {
  glm::vec4 real{0, 0, 0, 1};
  glm::vec4 dual{0, 0, 0, 0};
};

// Dual quaternions of rigid skinning matrices (rotation + translation; scale is not
// representable and must not be present). out.size() must equal matrices.size().
void DualQuatsFromMatrices(std::span<const glm::mat4> matrices, std::span<DualQuat> out);

struct DualQuatSkinningJob : SkinnedArrays {
  std::span<const DualQuat> joint_dual_quats;  // per skin joint: posed world x inverse bind, rigid

  JobCheck Validate() const;
  // Throws RigError when Validate fails; threads = 0 uses every core.
  void Run(unsigned threads = 0) const;
};

}  // namespace handrig
