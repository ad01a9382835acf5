// The hand skeleton: the 25 WebXR joints at the found joint centres, oriented by the
// WebXR / OpenXR hand-joint convention, in the rig's model space.
//
// Model space: the landmarks' hand frame (the paper frame: x across the fingers, y out of the
// back of the hand, z from the wrist towards the fingertips; right-handed), in METRES, with the
// origin at the wrist joint centre. A right hand's thumb lies towards +x, a left hand's towards
// -x: the frame is a rotation of the input, never a mirror, so both hands keep right-handed
// joint frames and the model drops into WebXR/OpenXR code unchanged.
//
// Joint frames: the one WebXR frame rule, compute/joint_frames.h (the default playback
// skeleton and the generator's hand use it too). `rest` is this skeleton as the one skeleton type
// that play, sim and serve use (compute/hand_kinematics.h): what SkeletonFromModel reads back
// from the written model.
#pragma once

#include <array>
#include <span>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/hand_joints.h"
#include "compute/hand_kinematics.h"
#include "compute/joint_frames.h"
#include "core/landmarks.h"
#include "core/hand_model.h"

namespace handrig {

using SkeletonOptions = JointFrameOptions;

struct Skeleton {
  Handedness hand = Handedness::Right;                 // which hand
  glm::dmat4 input_to_model{1.0};                      // input coordinates -> model space (rotation, uniform scale, translation)
  std::array<glm::dmat4, kJointCount> bind_world{};    // joint frame -> model space: columns X, Y, Z (unit) and position (m)
  std::array<glm::dmat4, kJointCount> inverse_bind{};  // model space -> joint frame (inverse of bind_world)
  double hand_length_m = 0.0;                          // wrist joint to middle fingertip (m)
  HandSkeleton rest;                                   // the same joints in model space, mm (play's skeleton type)

  glm::dvec3 position(int joint) const { return glm::dvec3(bind_world[joint][3]); }
  glm::dmat3 rotation(int joint) const { return glm::dmat3(bind_world[joint]); }
};

// Throws RigError when the landmarks cannot be a hand skeleton (non-finite or coinciding
// joints, a mirroring or non-uniform frame, a thumb on the side the handedness contradicts).
Skeleton BuildSkeleton(const HandLandmarks& landmarks, const SkeletonOptions& options = {});

// Parent of `joint` in `layout`: kJointParents for Nested, -1 (the model root) for WebXR.
int JointParent(int joint, io::SkeletonLayout layout);

// Bind-pose local transforms (relative to the parent in `layout`; WebXR: the hand-space poses).
std::array<glm::dmat4, kJointCount> BindLocalTransforms(const Skeleton& skeleton, io::SkeletonLayout layout);

// A pose: each joint turned by `rotations[j]` about its own bind-pose axes (identity = rest),
// children following in the nested hierarchy. Returns model-space world transforms.
std::array<glm::dmat4, kJointCount> PoseWorld(const Skeleton& skeleton, std::span<const glm::dquat, kJointCount> rotations);

// Skinning matrices (posed world x inverse bind) for PoseWorld's pose; joints that do not move
// (neither they nor an ancestor turned) get the exact identity.
std::array<glm::mat4, kJointCount> SkinMatrices(const Skeleton& skeleton, std::span<const glm::dquat, kJointCount> rotations);

// "nested" / "webxr" (the CLI's --skeleton); throws RigError listing both.
io::SkeletonLayout ParseSkeletonLayout(std::string_view text);

}  // namespace handrig
