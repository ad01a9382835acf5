// Test hands from the WebXR Input Profiles' generic hand (npm @webxr-input-profiles/assets
// 1.0.20, MIT, Copyright 2019 Amazon; tools/testhands/webxr_generic_hand/): an artist-made
// (Blender) skinned hand, 1159 distinct vertices, with its 25 WebXR joints as the skin: an
// outside author's mesh AND its joints. The mesh is in its bind pose (each joint node's
// transform is the inverse of its inverse bind matrix), so the bind pose's joint positions are
// the truth for the mesh as stored. The hand is cut at the wrist (or keeps its authored closed
// forearm end), optionally posed with its own skin, Loop-subdivided, scaled, noised and placed as
// the MakeHuman hands are.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tools/testhands/test_hand.h"

namespace handrig::testhands {

// One of the two files as read by io/gltf's reader, welded (the file repeats vertices at its
// texture seams) and in millimetres, in the file's hand space (Y up, fingers towards -Y).
struct WebXRHandModel {
  Handedness hand = Handedness::Right;
  io::Mesh mesh;                                  // welded, closed (the forearm end included), mm
  std::array<glm::dvec3, kJointCount> joints_mm{};  // bind pose, WebXR order
  double bind_pose_mismatch_mm = 0;               // largest |joint node position - inverse bind's|
  std::vector<std::array<uint16_t, 4>> skin_joints;  // per welded vertex: its four joints (WebXR order)
  std::vector<std::array<float, 4>> skin_weights;    // and their weights (the file's, summing to 1)
};

// Reads left.glb or right.glb. Throws (io::ModelError or std::runtime_error naming the file) if
// it cannot be read, is not closed after welding, or its joint nodes are not in the bind pose.
WebXRHandModel LoadWebXRHand(const std::string& glb_path, Handedness hand);

struct WebXRHandOptions {
  Handedness hand = Handedness::Right;  // from right.glb or left.glb (the author's own pair)
  double forearm_mm = 10.0;             // kept proximal of the wrist joint, cut flat; < 0: the
                                        // authored closed end (~22 mm proximal of the wrist joint)
  bool capped = false;                  // close the flat cut with a flat cap (watertight)
  int subdivisions = 3;                 // Loop levels (1159 x ~4^levels: ~74k, ~296k vertices)
  double scale = 1.0;                   // about the wrist joint
  double noise_mm = 0.05;               // along the normals
  bool paper_frame = false;             // else a random rotation and offset
  Units units = Units::Millimetres;
  uint64_t seed = 1;
  // A pose other than the rest pose, by the model's own skin (linear blend skinning of the
  // authored mesh, then cut and subdivided as Blender's armature-then-subdivision stack does);
  // the joints are the skeleton's, exact. Thumb untouched.
  double flex_deg = 0;    // each finger's MCP, PIP and DIP flexed palmar by this much
  double spread_deg = 0;  // index, ring and little (x1.5) abducted at the MCP away from the middle finger
};

// The paper frame of the model's joints: wrist joint at the origin, z towards the middle
// finger's MCP, x across (towards the index side on a right hand), y dorsal (as the iwer hands).
glm::dmat4 WebXRPaperFrame(const std::array<glm::dvec3, kJointCount>& joints, Handedness hand);

// The hand; joints = the skin's 25 joints (tips inside the fingertips: tip_joints_inside).
TestHand WebXRHand(const WebXRHandModel& model, const WebXRHandOptions& options);

}  // namespace handrig::testhands
