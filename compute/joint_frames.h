// The one rule for the WebXR joint frames: rig (bind pose in the .glb), the default playback
// skeleton (sim and play without a model) and the generator's hand all orient their 25 joints
// with WebXRJointFrames, so a model's playback and the simulation of the same hand agree.
//
// Joint frames (XR_EXT_hand_tracking "conventions of hand joints", WebXR Hand Input): each
// joint's -Z points along its bone towards the fingertip, +Y out of the back of the hand (the
// nail side) perpendicular to the bone, +X = Y x Z (towards the little finger on a right hand,
// towards the thumb on a left hand). A tip takes its distal joint's orientation. The wrist's -Z
// points from the wrist joint to the middle finger's metacarpal joint, its +Y out of the back of
// the hand.
//
// How +Y is found (documented rules, no guessing from the skin):
// - Palm: the normal of the least-squares plane through the wrist and the four finger CMCs and
//   MCPs, signed to agree with the hand frame's dorsal +y; the handedness must then agree with
//   the thumb's side, or the joints are rejected.
// - Fingers flex about one lateral axis: X_ref = normalise(Y_palm x -F), F the proximal
//   phalanx's direction within the palm's plane (the metacarpal's when the proximal phalanx is
//   bent nearly perpendicular to the palm), and each bone's X is X_ref made perpendicular to
//   that bone. Pure flexion keeps X exact, a finger bent 90 degrees has no degenerate frame.
// - Thumb: its nail is turned from the palm by the thumb's pronation. The thumb's dorsal
//   reference is the palm's dorsal axis made perpendicular to the thumb metacarpal and turned
//   about that metacarpal by JointFrameOptions::thumb_pronation_deg towards the radial side (the
//   thumb's side of the hand); then the fingers' lateral-axis rule with that reference. The
//   default (50 degrees) puts the nail within ~12 degrees of the generator's anatomical thumb
//   nail (tools/synth/skeleton.cpp) over its poses.
#pragma once

#include <array>
#include <span>
#include <stdexcept>

#include <glm/glm.hpp>

#include "core/hand_joints.h"
#include "core/landmarks.h"

namespace handrig {

struct JointFrameOptions {
  double thumb_pronation_deg = 50.0;  // thumb nail's turn from the palm's dorsal axis about the thumb metacarpal, 0..120
};

// Joints that cannot carry frames; what() says which and why (callers add their context).
class JointFrameError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Frames of the 25 joints at `positions` (any unit, in a right-handed hand frame whose +y is the
// back of the hand), as rotation matrices: columns X, Y, Z. Throws JointFrameError on
// non-finite or coinciding joints, a bone along the lateral axis, a thumb on the side `hand`
// contradicts, or options out of range.
std::array<glm::dmat3, kJointCount> WebXRJointFrames(std::span<const glm::dvec3, kJointCount> positions,
                                                     Handedness hand, const JointFrameOptions& options = {});

}  // namespace handrig
