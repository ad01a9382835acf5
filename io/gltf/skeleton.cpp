#include "io/gltf/skeleton.h"

#include <cmath>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "core/hand_joints.h"
#include "io/gltf/model_error.h"

namespace handrig::io {

glm::dmat4 ComposeRigid(const std::array<float, 3>& t, const std::array<float, 4>& r) {
  glm::dquat q(r[3], r[0], r[1], r[2]);  // glm: w first
  const double len = glm::length(q);
  q = len > 0.0 ? q / len : glm::dquat(1, 0, 0, 0);
  glm::dmat4 m = glm::mat4_cast(q);
  m[3] = glm::dvec4(t[0], t[1], t[2], 1.0);
  return m;
}

void DecomposeRigid(const glm::dmat4& m, std::array<float, 3>& translation, std::array<float, 4>& rotation,
                    const char* what) {
  constexpr double kTolerance = 1e-4;
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!std::isfinite(m[c][r])) throw ModelError(std::string(what) + ": transform has a non-finite element");
    }
  }
  if (std::abs(m[0][3]) > kTolerance || std::abs(m[1][3]) > kTolerance || std::abs(m[2][3]) > kTolerance ||
      std::abs(m[3][3] - 1.0) > kTolerance) {
    throw ModelError(std::string(what) + ": transform is not affine (last row is not 0 0 0 1)");
  }
  const glm::dmat3 r(m);
  const glm::dmat3 rtr = glm::transpose(r) * r;
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < 3; ++k) {
      if (std::abs(rtr[c][k] - (c == k ? 1.0 : 0.0)) > kTolerance) {
        throw ModelError(std::string(what) +
                         ": transform has scale or shear (handrig joints are rigid: translation + rotation)");
      }
    }
  }
  if (glm::determinant(r) < 0.0) {
    throw ModelError(std::string(what) + ": transform is a reflection (negative determinant)");
  }
  const glm::dquat q = glm::normalize(glm::quat_cast(r));
  translation = {float(m[3][0]), float(m[3][1]), float(m[3][2])};
  rotation = {float(q.x), float(q.y), float(q.z), float(q.w)};
}

std::vector<glm::dmat4> HandSpaceJointMatrices(std::span<const ModelJoint> joints) {
  const int n = static_cast<int>(joints.size());
  std::vector<glm::dmat4> world(joints.size());
  // 0 = not visited, 1 = on the current path (a revisit is a cycle), 2 = done.
  std::vector<uint8_t> state(joints.size(), 0);
  std::vector<int> path;
  for (int start = 0; start < n; ++start) {
    // Walk up to a done joint or the root, then resolve the path top-down (no recursion).
    int j = start;
    while (j >= 0 && state[j] != 2) {
      if (state[j] == 1) throw ModelError("skeleton: joint '" + joints[j].name + "' is its own ancestor (cycle)");
      state[j] = 1;
      path.push_back(j);
      const int p = joints[j].parent;
      if (p < -1 || p >= n) {
        throw ModelError("skeleton: joint '" + joints[j].name + "' has parent " + std::to_string(p) +
                         " out of range [-1, " + std::to_string(n - 1) + "]");
      }
      j = p;
    }
    for (auto it = path.rbegin(); it != path.rend(); ++it) {
      const ModelJoint& joint = joints[*it];
      const glm::dmat4 local = ComposeRigid(joint.translation, joint.rotation);
      world[*it] = joint.parent < 0 ? local : world[joint.parent] * local;
      state[*it] = 2;
    }
    path.clear();
  }
  return world;
}

static void RequireWebXrJoints(std::span<const ModelJoint> joints, const char* what) {
  if (joints.size() != static_cast<size_t>(kJointCount)) {
    throw ModelError(std::string(what) + ": expected " + std::to_string(kJointCount) + " joints, got " +
                     std::to_string(joints.size()));
  }
  for (int i = 0; i < kJointCount; ++i) {
    if (joints[i].name != kJointNames[i]) {
      throw ModelError(std::string(what) + ": joint " + std::to_string(i) + " is named '" + joints[i].name +
                       "', expected '" + std::string(kJointNames[i]) + "' (joints are in WebXR order)");
    }
  }
}

void SetInverseBindFromPose(HandModel& model) {
  const std::vector<glm::dmat4> world = HandSpaceJointMatrices(model.joints);
  for (size_t i = 0; i < model.joints.size(); ++i) {
    const glm::dmat4 inv = glm::inverse(world[i]);
    auto& out = model.joints[i].inverse_bind;
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) out[c * 4 + r] = static_cast<float>(inv[c][r]);
    }
    out[3] = out[7] = out[11] = 0.0f;
    out[15] = 1.0f;
  }
}

std::array<double, 25> BoneLengths(std::span<const ModelJoint> joints) {
  RequireWebXrJoints(joints, "BoneLengths");
  const std::vector<glm::dmat4> world = HandSpaceJointMatrices(joints);
  std::array<double, 25> lengths{};
  for (int i = 1; i < kJointCount; ++i) {
    lengths[i] = glm::distance(glm::dvec3(world[i][3]), glm::dvec3(world[kJointParents[i]][3]));
  }
  return lengths;
}

}  // namespace handrig::io
