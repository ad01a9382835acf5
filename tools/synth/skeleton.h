// The synthetic hand's skeleton: the 25 WebXR joints placed from published proportions and a
// pose (spread, flexion, per-finger variation), by forward kinematics, in the canonical paper
// frame of a right hand (mm): origin at the wrist joint centre, +z towards the fingertips,
// +y dorsal, +x = y x z (thumb side).
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "core/hand_joints.h"
#include "compute/hand_kinematics.h"
#include "compute/hand_proportions.h"
#include "tools/synth/hand_params.h"

namespace handrig::synth {

// Nominal sizes are for this hand length (wrist joint to middle tip, fingers straight): the
// reference hand of compute/hand_proportions.h.
inline constexpr double kNominalLengthMm = kReferenceHandLengthMm;

// The generator's construction of a hand (bone axes and anatomical nails for the surface);
// its joints as the one skeleton type with the one frame rule are JointSkeleton's.
struct HandSkeleton {
  std::array<glm::dvec3, kJointCount> joints{};       // joint centres (bone pivots, mid thickness), mm
  std::array<glm::dvec3, kJointCount> bone_axis{};    // unit axis of the bone that starts at the joint (0 at tips and wrist)
  std::array<glm::dvec3, kJointCount> bone_dorsal{};  // unit dorsal (nail side) direction of that bone, perpendicular to its axis
  std::array<double, kJointCount> bone_length{};      // length of that bone, mm (0 at tips and wrist)
  double length_scale = 1.0;                          // hand length / kNominalLengthMm: scales every length along the hand
  double lateral_scale = 1.0;                         // scales positions across the hand and every cross-section
};

// Touching fingers overlap this much (mm, nominal hand) at their middle phalanges, so that
// they meet whatever the mesh's resolution; their webs are found on the surface inset by
// kTouchRootInsetMm, where the slot between the two fingers is open again.
inline constexpr double kTouchOverlapMm = 0.5;
inline constexpr double kTouchRootInsetMm = 0.75;

// The reference bone lengths (mm, kReferenceBoneLengthsMm) of a hand of kNominalLengthMm, indexed like bone_length:
// metacarpal, proximal, middle (not for the thumb) and distal phalanx of each finger.
std::array<double, kJointCount> NominalBoneLengthsMm();

// Forward kinematics of params' pose, with cross-sections and lateral positions scaled by
// lateral_scale (GenerateHand solves it so that the surface breadth matches the request).
HandSkeleton BuildSkeleton(const HandParams& params, double lateral_scale);

// The generated hand as play, sim and the rig see it: its joints (mirrored in x for a left hand,
// as the generator mirrors its output) in the one skeleton type, framed by the one rule
// (compute/joint_frames.h). The rig of this hand's truth binds these joints and frames, so
// simulating this skeleton and playing the model agree.
::handrig::HandSkeleton JointSkeleton(const HandSkeleton& skeleton, Handedness hand = Handedness::Right);

}  // namespace handrig::synth
