#include "compute/rig/skeleton.h"

#include <cmath>
#include <string>

#include "compute/rig/rig_error.h"

namespace handrig {
namespace {

using glm::dmat3;
using glm::dmat4;
using glm::dvec3;

constexpr double kMinBoneM = 1e-3;  // bones shorter than 1 mm cannot carry a frame

std::string Name(int j) { return std::string(kJointNames[j]); }

// The bone direction from `joint` to `child`, checked.
dvec3 BoneDirection(const std::array<dvec3, kJointCount>& p, int joint, int child) {
  const dvec3 d = p[child] - p[joint];
  const double len = glm::length(d);
  if (!(len >= kMinBoneM)) {
    throw RigError("landmarks: joints '" + Name(joint) + "' and '" + Name(child) + "' are " +
                   std::to_string(len * 1000.0) + " mm apart; a bone needs at least 1 mm");
  }
  return d / len;
}

dmat4 Frame(const dmat3& r, const dvec3& position) {
  dmat4 m(r);
  m[3] = glm::dvec4(position, 1.0);
  return m;
}

// Rigid inverse (rotation columns are orthonormal).
dmat4 RigidInverse(const dmat4& m) {
  const dmat3 rt = glm::transpose(dmat3(m));
  dmat4 inv(rt);
  inv[3] = glm::dvec4(-(rt * dvec3(m[3])), 1.0);
  return inv;
}

}  // namespace

Skeleton BuildSkeleton(const HandLandmarks& landmarks, const SkeletonOptions& options) {
  // The frame must be a rotation times a uniform scale (mm per input unit), never a mirror.
  const dmat4& f = landmarks.to_paper_frame;
  const dmat3 a(f);
  const double det = glm::determinant(a);
  const double scale = std::cbrt(det);
  if (!std::isfinite(det) || !(det > 0.0)) {
    throw RigError("landmarks: to_paper_frame has determinant " + std::to_string(det) +
                   " (a mirror or a degenerate frame); it must be a rotation with a uniform scale");
  }
  const dmat3 ata = glm::transpose(a) * a;
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double expected = i == k ? scale * scale : 0.0;
      if (std::abs(ata[i][k] - expected) > 1e-3 * scale * scale) {
        throw RigError("landmarks: to_paper_frame is not a rotation with a uniform scale (column " +
                       std::to_string(i) + " . column " + std::to_string(k) + " = " + std::to_string(ata[i][k]) + ")");
      }
    }
  }

  Skeleton s;
  s.hand = landmarks.hand;
  // Model: paper frame, metres, origin at the wrist joint.
  std::array<dvec3, kJointCount> p{};
  for (int j = 0; j < kJointCount; ++j) {
    const dvec3 q = dvec3(f * glm::dvec4(landmarks.joints[j], 1.0));
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) {
      throw RigError("landmarks: joint '" + Name(j) + "' is not a finite point");
    }
    p[j] = q;
  }
  const dvec3 origin = p[JointIndex(Joint::Wrist)];
  for (auto& q : p) q = (q - origin) / 1000.0;
  s.input_to_model = glm::scale(dmat4(1.0), dvec3(1e-3)) * glm::translate(dmat4(1.0), -origin) * f;
  s.hand_length_m = glm::length(p[FingerTipJoint(Finger::Middle)] - p[0]);

  // Every bone has a length.
  for (int j = 1; j < kJointCount; ++j) BoneDirection(p, kJointParents[j], j);

  // The one frame rule (compute/joint_frames.h).
  std::array<dmat3, kJointCount> r{};
  try {
    r = WebXRJointFrames(p, landmarks.hand, options);
  } catch (const JointFrameError& e) {
    throw RigError(std::string("landmarks: ") + e.what());
  }
  s.rest.hand = landmarks.hand;
  for (int j = 0; j < kJointCount; ++j) {
    s.bind_world[j] = Frame(r[j], p[j]);
    s.inverse_bind[j] = RigidInverse(s.bind_world[j]);
    s.rest.rest_positions[j] = p[j] * 1000.0;
    s.rest.rest_rotations[j] = glm::normalize(glm::quat_cast(r[j]));
  }
  return s;
}

int JointParent(int joint, io::SkeletonLayout layout) {
  return layout == io::SkeletonLayout::Nested ? kJointParents[joint] : -1;
}

std::array<dmat4, kJointCount> BindLocalTransforms(const Skeleton& skeleton, io::SkeletonLayout layout) {
  std::array<dmat4, kJointCount> local{};
  for (int j = 0; j < kJointCount; ++j) {
    const int parent = JointParent(j, layout);
    local[j] = parent < 0 ? skeleton.bind_world[j] : skeleton.inverse_bind[parent] * skeleton.bind_world[j];
  }
  return local;
}

std::array<dmat4, kJointCount> PoseWorld(const Skeleton& skeleton, std::span<const glm::dquat, kJointCount> rotations) {
  const auto local = BindLocalTransforms(skeleton, io::SkeletonLayout::Nested);
  std::array<dmat4, kJointCount> world{};
  for (int j = 0; j < kJointCount; ++j) {  // parents come first in WebXR order
    const dmat4 posed_local = local[j] * glm::mat4_cast(rotations[j]);
    const int parent = kJointParents[j];
    world[j] = parent < 0 ? posed_local : world[parent] * posed_local;
  }
  return world;
}

std::array<glm::mat4, kJointCount> SkinMatrices(const Skeleton& skeleton, std::span<const glm::dquat, kJointCount> rotations) {
  const auto world = PoseWorld(skeleton, rotations);
  std::array<glm::mat4, kJointCount> m{};
  std::array<bool, kJointCount> moved{};
  for (int j = 0; j < kJointCount; ++j) {
    const glm::dquat& q = rotations[j];
    moved[j] = !(q.w == 1.0 && q.x == 0.0 && q.y == 0.0 && q.z == 0.0) || (kJointParents[j] >= 0 && moved[kJointParents[j]]);
    m[j] = moved[j] ? glm::mat4(world[j] * skeleton.inverse_bind[j]) : glm::mat4(1.0f);
  }
  return m;
}

io::SkeletonLayout ParseSkeletonLayout(std::string_view text) {
  if (text == "nested") return io::SkeletonLayout::Nested;
  if (text == "webxr") return io::SkeletonLayout::WebXR;
  throw RigError("--skeleton: '" + std::string(text) +
                 "' is not a layout; use nested (wrist, then each finger chain) or webxr (all 25 joints under one root)");
}

}  // namespace handrig
