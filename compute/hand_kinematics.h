// Hand skeleton, pose and forward kinematics in the WebXR/OpenXR hand-joint convention: each
// joint frame's -Z runs along its bone towards the fingertip (a tip takes its parent's frame
// direction), +Y points out of the back of the hand, +X = Y x Z; the frames follow the one rule
// of compute/joint_frames.h. Lengths in millimetres.
#pragma once

#include <array>
#include <span>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/hand_joints.h"
#include "core/job_check.h"
#include "core/landmarks.h"

namespace handrig {

// A rigid transform: first rotate, then translate (p' = rotation * p + translation).
struct RigidTransform {
  glm::dvec3 translation{0.0};              // mm
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};  // unit quaternion (glm order: w, x, y, z)
};
RigidTransform Compose(const RigidTransform& a, const RigidTransform& b);  // a after b: a * b
RigidTransform Inverse(const RigidTransform& t);
glm::dvec3 TransformPoint(const RigidTransform& t, const glm::dvec3& p);

// The one skeleton type: the rig's bind pose (Skeleton::rest), a model's skeleton for play and
// serve (SkeletonFromModel), the simulator's hand and the generator's (synth::JointSkeleton).
struct HandSkeleton {
  Handedness hand = Handedness::Right;                 // which hand the rest pose is
  std::array<glm::dvec3, kJointCount> rest_positions{};  // joint centres in hand space (mm)
  std::array<glm::dquat, kJointCount> rest_rotations{};  // joint frames in hand space (WebXR axes)
};

// The joint a joint's bone runs to (next joint of its finger; the wrist's: the middle finger's
// proximal joint, i.e. its knuckle, so the wrist's length spans the palm; its frame's -Z points
// at the middle metacarpal joint, a few degrees off that line); -1 for tips.
int BoneEndJoint(int joint);
// Length (mm) of the bone starting at `joint`; 0 for tips.
double BoneLength(const HandSkeleton& skeleton, int joint);

// The skeleton of 25 rest positions (mm, a hand frame with +y dorsal) with the frames of
// WebXRJointFrames (compute/joint_frames.h). Throws std::invalid_argument (JointFrameError)
// when the positions cannot carry frames.
HandSkeleton BuildRestFrames(std::span<const glm::dvec3, kJointCount> positions, Handedness hand);

// Default adult hand (hand length 185 mm) in the frame +z wrist->fingers, +y dorsal,
// +x = y x z (the thumb side of a right hand); a left hand is the right one mirrored in x.
HandSkeleton DefaultHandSkeleton(Handedness hand = Handedness::Right);
// The other hand: positions mirrored in x, frames rebuilt by the same rule.
HandSkeleton MirrorSkeleton(const HandSkeleton& skeleton);

// Anatomical joint angles, degrees. Flexion (+) curls the bone towards the palm about the
// joint's X axis; abduction (+) swings it towards the thumb about the joint's Y axis.
struct JointAngles {
  double flexion_deg = 0.0;    // extension is negative
  double abduction_deg = 0.0;  // adduction (towards the little finger) is negative
};
using HandAngles = std::array<JointAngles, kJointCount>;

struct JointLimits {
  double flexion_min_deg = 0.0, flexion_max_deg = 0.0;      // allowed flexion range
  double abduction_min_deg = 0.0, abduction_max_deg = 0.0;  // allowed abduction range
};
// Per-joint limits (wrist and tips have none: all zero; the wrist moves with the root).
const std::array<JointLimits, kJointCount>& HandJointLimits();
HandAngles ClampToLimits(const HandAngles& angles);
bool WithinLimits(const HandAngles& angles, double tolerance_deg = 1e-9);

// Local rotation (relative to the rest frame) of each joint: abduction about Y, then flexion
// about the abducted X. For a left hand abduction turns the other way, so equal angles give
// mirror-image poses.
void AnglesToLocalRotations(const HandAngles& angles, Handedness hand, std::span<glm::dquat, kJointCount> out);

// Forward kinematics: world (e.g. transmitter-frame) transform of every joint.
// world[wrist] = root * rest[wrist] * local[wrist];
// world[j] = world[parent] * (rest[parent]^-1 * rest[j]) * local[j].
struct ForwardKinematicsJob {
  const HandSkeleton* skeleton = nullptr;            // rest positions and frames
  RigidTransform root;                               // hand space -> world
  std::span<const glm::dquat> local_rotations;       // kJointCount unit quaternions, relative to the rest frames
  std::span<RigidTransform> joints;                  // out: kJointCount world transforms
  JobCheck Validate() const;
  void Run() const;  // validates (throws std::invalid_argument with the reason), then computes `joints`
};

}  // namespace handrig
