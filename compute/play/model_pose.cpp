// Model bind pose <-> solver skeleton (mm, WebXR joint frames).
#include "compute/play/model_pose.h"

#include <array>
#include <cstring>
#include <string>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "compute/play/pose_solver.h"

namespace handrig {

HandSkeleton SkeletonFromModel(const io::HandModel& model) {
  if (model.joints.size() != static_cast<size_t>(kJointCount)) {
    throw PoseSolverError("model '" + model.name + "' has " + std::to_string(model.joints.size()) +
                          " skin joints, not the 25 WebXR joints");
  }
  HandSkeleton s;
  for (int j = 0; j < kJointCount; ++j) {
    if (model.joints[j].name != kJointNames[j]) {
      throw PoseSolverError("model '" + model.name + "': skin joint " + std::to_string(j) + " is '" +
                            model.joints[j].name + "', expected '" + std::string(kJointNames[j]) + "'");
    }
    glm::mat4 inverse_bind;
    std::memcpy(&inverse_bind[0][0], model.joints[j].inverse_bind.data(), 64);
    const glm::dmat4 bind = glm::inverse(glm::dmat4(inverse_bind));
    s.rest_positions[j] = glm::dvec3(bind[3]) * 1000.0;
    // Re-orthonormalise (the file stores floats) before taking the rotation.
    const glm::dvec3 y = glm::normalize(glm::dvec3(bind[1]));
    const glm::dvec3 x = glm::normalize(glm::cross(y, glm::dvec3(bind[2])));
    const glm::dvec3 z = glm::cross(x, y);
    s.rest_rotations[j] = glm::normalize(glm::quat_cast(glm::dmat3(x, y, z)));
  }
  // A right hand's thumb lies on its joints' -X side (X = Y x Z runs towards the little finger).
  const glm::dvec3 thumb = s.rest_positions[JointIndex(Joint::ThumbPhalanxProximal)] - s.rest_positions[0];
  s.hand = glm::dot(thumb, s.rest_rotations[0] * glm::dvec3(1, 0, 0)) < 0 ? Handedness::Right : Handedness::Left;
  const auto extras = nlohmann::json::parse(model.extras_json, nullptr, false);
  if (extras.is_object() && extras.contains("hand") && extras["hand"].is_string()) {
    s.hand = extras["hand"] == "left" ? Handedness::Left : Handedness::Right;
  }
  return s;
}

void SkinMatricesForPose(const io::HandModel& model, std::span<const RigidTransform> joints_mm,
                         std::span<glm::mat4> out) {
  if (joints_mm.size() != static_cast<size_t>(kJointCount) || out.size() != model.joints.size()) {
    throw PoseSolverError("skin matrices: expected 25 joint transforms and one matrix per skin joint");
  }
  for (int j = 0; j < kJointCount; ++j) {
    glm::dmat4 pose = glm::mat4_cast(joints_mm[j].rotation);
    pose[3] = glm::dvec4(joints_mm[j].translation * 1e-3, 1.0);
    glm::mat4 inverse_bind;
    std::memcpy(&inverse_bind[0][0], model.joints[j].inverse_bind.data(), 64);
    out[j] = glm::mat4(pose * glm::dmat4(inverse_bind));
  }
}

void NodeLocalTransforms(const io::HandModel& model, const RigidTransform& root,
                         std::span<const RigidTransform> joints_mm, std::span<float> translations,
                         std::span<float> rotations) {
  const size_t n = model.joints.size();
  if (joints_mm.size() != static_cast<size_t>(kJointCount) || n != static_cast<size_t>(kJointCount) ||
      translations.size() != 3 * n || rotations.size() != 4 * n) {
    throw PoseSolverError("node transforms: expected 25 joints, 3 translation and 4 rotation values per joint");
  }
  std::array<RigidTransform, kJointCount> world;
  for (int j = 0; j < kJointCount; ++j) {
    world[j] = Compose(root, joints_mm[j]);
    world[j].translation *= 1e-3;
  }
  for (int j = 0; j < kJointCount; ++j) {
    const int parent = model.joints[j].parent;
    const RigidTransform local = parent < 0 ? world[j] : Compose(Inverse(world[parent]), world[j]);
    for (int c = 0; c < 3; ++c) translations[3 * j + c] = static_cast<float>(local.translation[c]);
    const glm::dquat& q = local.rotation;
    rotations[4 * j + 0] = static_cast<float>(q.x);
    rotations[4 * j + 1] = static_cast<float>(q.y);
    rotations[4 * j + 2] = static_cast<float>(q.z);
    rotations[4 * j + 3] = static_cast<float>(q.w);
  }
}

}  // namespace handrig
