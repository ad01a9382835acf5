#include "compute/rig/hand_model.h"

#include <glm/gtc/type_ptr.hpp>

#include "compute/rig/rig_error.h"
#include "core/parallel_for.h"
#include "core/vertex_normals.h"

namespace handrig {

std::vector<float> ToModelSpace(const Skeleton& skeleton, std::span<const float> input_positions) {
  std::vector<float> out(input_positions.size());
  const glm::dmat4& m = skeleton.input_to_model;
  ParallelFor(input_positions.size() / 3, 0, [&](size_t b, size_t e, unsigned) {
    for (size_t v = b; v < e; ++v) {
      const glm::dvec4 p = m * glm::dvec4(input_positions[3 * v], input_positions[3 * v + 1], input_positions[3 * v + 2], 1.0);
      out[3 * v] = static_cast<float>(p.x);
      out[3 * v + 1] = static_cast<float>(p.y);
      out[3 * v + 2] = static_cast<float>(p.z);
    }
  });
  return out;
}

std::vector<io::ModelJoint> MakeModelJoints(const Skeleton& skeleton, io::SkeletonLayout layout) {
  const auto local = BindLocalTransforms(skeleton, layout);
  std::vector<io::ModelJoint> joints(kJointCount);
  for (int j = 0; j < kJointCount; ++j) {
    io::ModelJoint& out = joints[j];
    out.name = std::string(kJointNames[j]);
    out.parent = JointParent(j, layout);
    const glm::dquat q = glm::normalize(glm::quat_cast(glm::dmat3(local[j])));
    out.translation = {static_cast<float>(local[j][3].x), static_cast<float>(local[j][3].y),
                       static_cast<float>(local[j][3].z)};
    out.rotation = {static_cast<float>(q.x), static_cast<float>(q.y), static_cast<float>(q.z), static_cast<float>(q.w)};
    const glm::mat4 ib(skeleton.inverse_bind[j]);
    const float* p = glm::value_ptr(ib);  // column-major, as glTF
    std::copy(p, p + 16, out.inverse_bind.begin());
  }
  return joints;
}

std::vector<float> ModelNormals(std::span<const float> positions, std::span<const uint32_t> indices) {
  std::vector<float> normals(positions.size());
  // glTF wants unit normals everywhere: a vertex in no triangle faces the back of the hand.
  ComputeVertexNormals(positions, indices, normals, {0.0f, 1.0f, 0.0f});
  return normals;
}

io::HandModel MakeHandModel(const Skeleton& skeleton, io::SkeletonLayout layout, std::vector<float> positions,
                            std::vector<uint32_t> indices, std::vector<uint16_t> joints, std::vector<float> weights,
                            std::string name, std::string extras_json, std::vector<float> normals) {
  const size_t n = positions.size() / 3;
  if (positions.size() % 3 != 0 || indices.size() % 3 != 0 || joints.size() != 4 * n || weights.size() != 4 * n ||
      (!normals.empty() && normals.size() != positions.size())) {
    throw RigError("hand model: positions, normals, joints and weights do not match (" + std::to_string(n) + " vertices)");
  }
  for (uint16_t j : joints) {
    if (j >= kJointCount) throw RigError("hand model: joint index " + std::to_string(j) + " is not a skin joint");
  }
  io::HandModel model;
  model.name = std::move(name);
  model.layout = layout;
  model.joints = MakeModelJoints(skeleton, layout);
  for (size_t t = 0; t < indices.size(); ++t) {
    if (indices[t] >= n)
      throw RigError("hand model: triangle " + std::to_string(t / 3) + " uses a vertex out of range");
  }
  model.mesh.normals = normals.empty() ? ModelNormals(positions, indices) : std::move(normals);
  model.mesh.positions = std::move(positions);
  model.mesh.indices = std::move(indices);
  model.mesh.joints = std::move(joints);
  model.mesh.weights = std::move(weights);
  model.extras_json = std::move(extras_json);
  return model;
}

}  // namespace handrig
