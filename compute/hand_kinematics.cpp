// Rest frames, joint limits, angle parameterisation and forward kinematics.
#include "compute/hand_kinematics.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "compute/hand_proportions.h"
#include "compute/joint_frames.h"

namespace handrig {
namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

bool IsTip(int joint) {
  for (int f = 0; f < kFingerCount; ++f) {
    if (FingerTipJoint(static_cast<Finger>(f)) == joint) return true;
  }
  return false;
}

std::string Name(int joint) { return std::string(kJointNames[joint]); }

}  // namespace

RigidTransform Compose(const RigidTransform& a, const RigidTransform& b) {
  return {a.translation + a.rotation * b.translation, glm::normalize(a.rotation * b.rotation)};
}

RigidTransform Inverse(const RigidTransform& t) {
  const glm::dquat r = glm::conjugate(t.rotation);
  return {-(r * t.translation), r};
}

glm::dvec3 TransformPoint(const RigidTransform& t, const glm::dvec3& p) { return t.rotation * p + t.translation; }

int BoneEndJoint(int joint) {
  if (joint == JointIndex(Joint::Wrist)) return JointIndex(Joint::MiddlePhalanxProximal);
  if (joint <= 0 || joint >= kJointCount || IsTip(joint)) return -1;
  return joint + 1;
}

double BoneLength(const HandSkeleton& s, int joint) {
  const int end = BoneEndJoint(joint);
  return end < 0 ? 0.0 : glm::length(s.rest_positions[end] - s.rest_positions[joint]);
}

HandSkeleton BuildRestFrames(std::span<const glm::dvec3, kJointCount> positions, Handedness hand) {
  std::array<glm::dmat3, kJointCount> frames;
  try {
    frames = WebXRJointFrames(positions, hand);
  } catch (const JointFrameError& e) {
    throw JointFrameError(std::string("rest frames: ") + e.what());
  }
  HandSkeleton s;
  s.hand = hand;
  std::copy(positions.begin(), positions.end(), s.rest_positions.begin());
  for (int j = 0; j < kJointCount; ++j) s.rest_rotations[j] = glm::normalize(glm::quat_cast(frames[j]));
  return s;
}

HandSkeleton DefaultHandSkeleton(Handedness hand) {
  // Right hand. Carpometacarpal joints near the wrist, knuckles on a shallow palmar arch,
  // fingers straight along their metacarpals; the reference hand's bone lengths
  // (compute/hand_proportions.h).
  struct Ray {
    glm::dvec3 base;      // metacarpal (CMC) joint
    glm::dvec3 knuckle;   // target direction of the metacarpal
    glm::dvec3 finger;    // direction of the phalanges
  };
  const std::array<Ray, kFingerCount> rays = {{
      {{20, -8, 10}, {0.50, -0.30, 0.81}, {0.30, -0.15, 0.94}},  // thumb
      {{14, 0, 28}, {10, -2, 67.2}, {10, -2, 67.2}},             // index
      {{3, 0, 26}, {1, 0, 65}, {1, 0, 65}},                      // middle
      {{-7, 0, 25}, {-8, -2, 57.4}, {-8, -2, 57.4}},             // ring
      {{-16, 0, 22}, {-16, -5, 50.3}, {-16, -5, 50.3}},          // little
  }};
  std::array<glm::dvec3, kJointCount> p{};
  p[0] = glm::dvec3(0.0);
  for (int f = 0; f < kFingerCount; ++f) {
    const Ray& r = rays[f];
    const FingerBoneLengths& bones = kReferenceBoneLengthsMm[f];
    const std::array<double, 4> lengths = {bones.metacarpal, bones.proximal, bones.middle, bones.distal};
    int j = FingerFirstJoint(static_cast<Finger>(f));
    glm::dvec3 at = r.base;
    p[j++] = at;
    at += glm::normalize(r.knuckle) * lengths[0];
    p[j++] = at;
    for (int k = 1; k < 4; ++k) {
      if (lengths[k] == 0.0) continue;  // the thumb has no middle phalanx
      at += glm::normalize(r.finger) * lengths[k];
      p[j++] = at;
    }
  }
  const HandSkeleton right = BuildRestFrames(p, Handedness::Right);
  return hand == Handedness::Right ? right : MirrorSkeleton(right);
}

HandSkeleton MirrorSkeleton(const HandSkeleton& s) {
  std::array<glm::dvec3, kJointCount> p = s.rest_positions;
  for (auto& v : p) v.x = -v.x;
  return BuildRestFrames(p, s.hand == Handedness::Right ? Handedness::Left : Handedness::Right);
}

const std::array<JointLimits, kJointCount>& HandJointLimits() {
  static const std::array<JointLimits, kJointCount> limits = [] {
    std::array<JointLimits, kJointCount> l{};
    l[JointIndex(Joint::ThumbMetacarpal)] = {-15, 45, -20, 45};       // CMC
    l[JointIndex(Joint::ThumbPhalanxProximal)] = {-10, 60, -10, 10};  // MCP
    l[JointIndex(Joint::ThumbPhalanxDistal)] = {-15, 80, 0, 0};       // IP
    const std::array<double, 4> metacarpal_flexion = {0, 0, 10, 15};  // index, middle: rigid; ring, little CMC
    for (int f = 1; f < kFingerCount; ++f) {
      const int first = FingerFirstJoint(static_cast<Finger>(f));
      l[first] = {0, metacarpal_flexion[f - 1], 0, 0};
      l[first + 1] = {-20, 90, -20, 20};  // MCP
      l[first + 2] = {0, 110, 0, 0};      // PIP
      l[first + 3] = {0, 80, 0, 0};       // DIP
    }
    return l;
  }();
  return limits;
}

HandAngles ClampToLimits(const HandAngles& angles) {
  HandAngles out = angles;
  const auto& limits = HandJointLimits();
  for (int j = 0; j < kJointCount; ++j) {
    out[j].flexion_deg = std::clamp(angles[j].flexion_deg, limits[j].flexion_min_deg, limits[j].flexion_max_deg);
    out[j].abduction_deg =
        std::clamp(angles[j].abduction_deg, limits[j].abduction_min_deg, limits[j].abduction_max_deg);
  }
  return out;
}

bool WithinLimits(const HandAngles& angles, double tol) {
  const auto& limits = HandJointLimits();
  for (int j = 0; j < kJointCount; ++j) {
    const auto& a = angles[j];
    const auto& l = limits[j];
    if (!(a.flexion_deg >= l.flexion_min_deg - tol && a.flexion_deg <= l.flexion_max_deg + tol)) return false;
    if (!(a.abduction_deg >= l.abduction_min_deg - tol && a.abduction_deg <= l.abduction_max_deg + tol)) return false;
  }
  return true;
}

void AnglesToLocalRotations(const HandAngles& angles, Handedness hand, std::span<glm::dquat, kJointCount> out) {
  // Right hand: -X (the joint's radial side) is the thumb side, and R_y(+a) swings -Z towards -X.
  const double side = hand == Handedness::Right ? 1.0 : -1.0;
  for (int j = 0; j < kJointCount; ++j) {
    const glm::dquat abduction =
        glm::angleAxis(side * angles[j].abduction_deg * kDegToRad, glm::dvec3(0, 1, 0));
    const glm::dquat flexion = glm::angleAxis(-angles[j].flexion_deg * kDegToRad, glm::dvec3(1, 0, 0));
    out[j] = glm::normalize(abduction * flexion);
  }
}

JobCheck ForwardKinematicsJob::Validate() const {
  if (!skeleton) return {"no skeleton"};
  if (local_rotations.size() != static_cast<size_t>(kJointCount)) {
    return {std::to_string(local_rotations.size()) + " local rotations, expected " + std::to_string(kJointCount)};
  }
  if (joints.size() != static_cast<size_t>(kJointCount)) {
    return {"output holds " + std::to_string(joints.size()) + " joints, expected " + std::to_string(kJointCount)};
  }
  for (int j = 0; j < kJointCount; ++j) {
    const double n = glm::length(local_rotations[j]);
    if (!(std::fabs(n - 1.0) < 1e-6)) return {"local rotation of " + Name(j) + " is not a unit quaternion"};
  }
  if (!(std::fabs(glm::length(root.rotation) - 1.0) < 1e-6)) return {"root rotation is not a unit quaternion"};
  return {};
}

void ForwardKinematicsJob::Run() const {
  if (const JobCheck c = Validate(); !c) throw std::invalid_argument("forward kinematics: " + c.why);
  const HandSkeleton& s = *skeleton;
  for (int j = 0; j < kJointCount; ++j) {
    const RigidTransform rest{s.rest_positions[j], s.rest_rotations[j]};
    const RigidTransform local{glm::dvec3(0.0), local_rotations[j]};
    const int parent = kJointParents[j];
    if (parent < 0) {
      joints[j] = Compose(Compose(root, rest), local);
    } else {
      const RigidTransform parent_rest{s.rest_positions[parent], s.rest_rotations[parent]};
      joints[j] = Compose(Compose(joints[parent], Compose(Inverse(parent_rest), rest)), local);
    }
  }
}

}  // namespace handrig
