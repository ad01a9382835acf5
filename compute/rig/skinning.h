// Linear blend skinning, the CPU reference: positions and normals of a skinned mesh in a pose.
#pragma once

#include <cstdint>
#include <span>

#include <glm/glm.hpp>

#include "core/job_check.h"

namespace handrig {

// The mesh arrays every skinning job (LBS, DQS) reads and writes.
struct SkinnedArrays {
  std::span<const float> positions;  // rest positions, xyz per vertex (model space)
  std::span<const float> normals;    // rest unit normals, xyz per vertex; empty: positions only
  std::span<const uint16_t> joints;  // 4 joint indices per vertex
  std::span<const float> weights;    // 4 weights per vertex (summing to 1)
  std::span<float> out_positions;    // out: xyz per vertex
  std::span<float> out_normals;      // out: unit normals (when normals are given)

  // xyz positions, 4 joints and weights per vertex, outputs of the same size, normals optional,
  // joint indices < joint_count; else which array is wrong.
  JobCheck Check(size_t joint_count) const;
};

struct SkinningJob : SkinnedArrays {
  std::span<const glm::mat4> joint_matrices;  // per skin joint: posed world x inverse bind (SkinMatrices)

  JobCheck Validate() const;
  // Normals go through the cofactor of the blended matrix (right for any invertible blend).
  void Run(unsigned threads = 0) const;
};

}  // namespace handrig
