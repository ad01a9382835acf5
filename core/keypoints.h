// The hand-keypoint conventions other tools speak, each as a fixed-order list of points made
// from handrig's 25 WebXR joints: WebXR itself (25), OpenXR XR_EXT_hand_tracking (26: a palm
// joint first, then the WebXR joints in the same order) and the 21 keypoints of MediaPipe
// Hands / OpenPose / FreiHAND (wrist, then per finger CMC or MCP .. tip; no finger CMCs).
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/hand_joints.h"

namespace handrig {

enum class KeypointConvention : uint8_t { WebXR, OpenXR, Keypoints21 };

// The names `--keypoints` takes and reports carry ("webxr", "openxr", "21").
inline constexpr std::array<std::string_view, 3> kKeypointConventionNames = {"webxr", "openxr", "21"};

inline constexpr std::string_view KeypointConventionName(KeypointConvention c) {
  return kKeypointConventionNames[static_cast<int>(c)];
}
inline std::optional<KeypointConvention> KeypointConventionByName(std::string_view name) {
  for (size_t i = 0; i < kKeypointConventionNames.size(); ++i) {
    if (kKeypointConventionNames[i] == name) return static_cast<KeypointConvention>(i);
  }
  return std::nullopt;
}

// One keypoint: the midpoint of two joints (a == b: the joint itself).
struct KeypointSource {
  Joint a;
  Joint b;
};

// OpenXR's enum XrHandJointEXT, in its order (XR_HAND_JOINT_PALM_EXT = 0 .. LITTLE_TIP = 25).
inline constexpr std::array<std::string_view, 26> kOpenXRJointNames = {
    "XR_HAND_JOINT_PALM_EXT",
    "XR_HAND_JOINT_WRIST_EXT",
    "XR_HAND_JOINT_THUMB_METACARPAL_EXT", "XR_HAND_JOINT_THUMB_PROXIMAL_EXT", "XR_HAND_JOINT_THUMB_DISTAL_EXT",
    "XR_HAND_JOINT_THUMB_TIP_EXT",
    "XR_HAND_JOINT_INDEX_METACARPAL_EXT", "XR_HAND_JOINT_INDEX_PROXIMAL_EXT", "XR_HAND_JOINT_INDEX_INTERMEDIATE_EXT",
    "XR_HAND_JOINT_INDEX_DISTAL_EXT", "XR_HAND_JOINT_INDEX_TIP_EXT",
    "XR_HAND_JOINT_MIDDLE_METACARPAL_EXT", "XR_HAND_JOINT_MIDDLE_PROXIMAL_EXT", "XR_HAND_JOINT_MIDDLE_INTERMEDIATE_EXT",
    "XR_HAND_JOINT_MIDDLE_DISTAL_EXT", "XR_HAND_JOINT_MIDDLE_TIP_EXT",
    "XR_HAND_JOINT_RING_METACARPAL_EXT", "XR_HAND_JOINT_RING_PROXIMAL_EXT", "XR_HAND_JOINT_RING_INTERMEDIATE_EXT",
    "XR_HAND_JOINT_RING_DISTAL_EXT", "XR_HAND_JOINT_RING_TIP_EXT",
    "XR_HAND_JOINT_LITTLE_METACARPAL_EXT", "XR_HAND_JOINT_LITTLE_PROXIMAL_EXT", "XR_HAND_JOINT_LITTLE_INTERMEDIATE_EXT",
    "XR_HAND_JOINT_LITTLE_DISTAL_EXT", "XR_HAND_JOINT_LITTLE_TIP_EXT",
};

// MediaPipe's HandLandmark names (the order OpenPose's hand output and FreiHAND also use).
inline constexpr std::array<std::string_view, 21> kKeypoint21Names = {
    "WRIST",
    "THUMB_CMC", "THUMB_MCP", "THUMB_IP", "THUMB_TIP",
    "INDEX_FINGER_MCP", "INDEX_FINGER_PIP", "INDEX_FINGER_DIP", "INDEX_FINGER_TIP",
    "MIDDLE_FINGER_MCP", "MIDDLE_FINGER_PIP", "MIDDLE_FINGER_DIP", "MIDDLE_FINGER_TIP",
    "RING_FINGER_MCP", "RING_FINGER_PIP", "RING_FINGER_DIP", "RING_FINGER_TIP",
    "PINKY_MCP", "PINKY_PIP", "PINKY_DIP", "PINKY_TIP",
};

namespace keypoints_detail {
constexpr KeypointSource Same(Joint j) { return {j, j}; }
// WebXR joint i as a source.
constexpr KeypointSource At(int i) { return Same(static_cast<Joint>(i)); }

constexpr std::array<KeypointSource, 25> WebXRSources() {
  std::array<KeypointSource, 25> s{};
  for (int i = 0; i < kJointCount; ++i) s[i] = At(i);
  return s;
}
// OpenXR: "The palm joint is located at the center of the middle finger's metacarpal bone"
// (XR_EXT_hand_tracking, Conventions of hand joints): between the middle CMC and MCP.
constexpr std::array<KeypointSource, 26> OpenXRSources() {
  std::array<KeypointSource, 26> s{};
  s[0] = {Joint::MiddleMetacarpal, Joint::MiddlePhalanxProximal};
  for (int i = 0; i < kJointCount; ++i) s[i + 1] = At(i);
  return s;
}
// 21: the thumb's four joints; the fingers' MCP, PIP, DIP and tip (their CMCs dropped).
constexpr std::array<KeypointSource, 21> Keypoint21Sources() {
  std::array<KeypointSource, 21> s{};
  s[0] = Same(Joint::Wrist);
  for (int k = 0; k < 4; ++k) s[1 + k] = At(FingerFirstJoint(Finger::Thumb) + k);
  for (int f = 1; f < kFingerCount; ++f) {
    for (int k = 0; k < 4; ++k) s[1 + 4 * f + k] = At(FingerFirstJoint(static_cast<Finger>(f)) + 1 + k);
  }
  return s;
}
inline constexpr std::array<KeypointSource, 25> kWebXR = WebXRSources();
inline constexpr std::array<KeypointSource, 26> kOpenXR = OpenXRSources();
inline constexpr std::array<KeypointSource, 21> k21 = Keypoint21Sources();
}  // namespace keypoints_detail

// The convention's keypoint names, in its order.
inline std::vector<std::string_view> KeypointNames(KeypointConvention c) {
  switch (c) {
    case KeypointConvention::OpenXR: return {kOpenXRJointNames.begin(), kOpenXRJointNames.end()};
    case KeypointConvention::Keypoints21: return {kKeypoint21Names.begin(), kKeypoint21Names.end()};
    case KeypointConvention::WebXR: break;
  }
  return {kJointNames.begin(), kJointNames.end()};
}

// Where each of the convention's keypoints comes from, in its order.
inline std::span<const KeypointSource> KeypointSources(KeypointConvention c) {
  switch (c) {
    case KeypointConvention::OpenXR: return keypoints_detail::kOpenXR;
    case KeypointConvention::Keypoints21: return keypoints_detail::k21;
    case KeypointConvention::WebXR: break;
  }
  return keypoints_detail::kWebXR;
}

// The keypoints of 25 joint positions (any units), in the convention's order.
inline std::vector<glm::dvec3> KeypointPositions(KeypointConvention c, std::span<const glm::dvec3, kJointCount> joints) {
  std::vector<glm::dvec3> out;
  for (const KeypointSource& s : KeypointSources(c)) {
    out.push_back(0.5 * (joints[JointIndex(s.a)] + joints[JointIndex(s.b)]));
  }
  return out;
}

}  // namespace handrig
