// The 25 joints of the WebXR Hand Input convention, their names and hierarchy: the skeleton
// every part of handrig (landmarks, rig, files, sensors, playback) shares.
#pragma once

#include <array>
#include <string>
#include <cstdint>
#include <optional>
#include <string_view>

namespace handrig {

// WebXR order. metacarpal = CMC, phalanx-proximal = MCP, phalanx-intermediate = PIP,
// phalanx-distal = DIP (the thumb's phalanx-distal = IP).
enum class Joint : uint8_t {
  Wrist = 0,
  ThumbMetacarpal, ThumbPhalanxProximal, ThumbPhalanxDistal, ThumbTip,
  IndexMetacarpal, IndexPhalanxProximal, IndexPhalanxIntermediate, IndexPhalanxDistal, IndexTip,
  MiddleMetacarpal, MiddlePhalanxProximal, MiddlePhalanxIntermediate, MiddlePhalanxDistal, MiddleTip,
  RingMetacarpal, RingPhalanxProximal, RingPhalanxIntermediate, RingPhalanxDistal, RingTip,
  PinkyMetacarpal, PinkyPhalanxProximal, PinkyPhalanxIntermediate, PinkyPhalanxDistal, PinkyTip,
};
inline constexpr int kJointCount = 25;

enum class Finger : uint8_t { Thumb = 0, Index, Middle, Ring, Little };
inline constexpr int kFingerCount = 5;

// WebXR joint names, indexed by Joint.
inline constexpr std::array<std::string_view, kJointCount> kJointNames = {
    "wrist",
    "thumb-metacarpal", "thumb-phalanx-proximal", "thumb-phalanx-distal", "thumb-tip",
    "index-finger-metacarpal", "index-finger-phalanx-proximal", "index-finger-phalanx-intermediate",
    "index-finger-phalanx-distal", "index-finger-tip",
    "middle-finger-metacarpal", "middle-finger-phalanx-proximal", "middle-finger-phalanx-intermediate",
    "middle-finger-phalanx-distal", "middle-finger-tip",
    "ring-finger-metacarpal", "ring-finger-phalanx-proximal", "ring-finger-phalanx-intermediate",
    "ring-finger-phalanx-distal", "ring-finger-tip",
    "pinky-finger-metacarpal", "pinky-finger-phalanx-proximal", "pinky-finger-phalanx-intermediate",
    "pinky-finger-phalanx-distal", "pinky-finger-tip",
};

// Finger names used in reports ("fingers" object) and measurements.
inline constexpr std::array<std::string_view, kFingerCount> kFingerNames = {"thumb", "index", "middle", "ring",
                                                                            "little"};

// The finger as a message names it: "the thumb", "the index finger".
inline std::string FingerPhrase(int f) {
  return "the " + std::string(kFingerNames[f]) + (f == 0 ? "" : " finger");
}

// Parent of each joint in the nested hierarchy (wrist is the root: -1).
inline constexpr std::array<int8_t, kJointCount> kJointParents = {
    -1,
    0, 1, 2, 3,
    0, 5, 6, 7, 8,
    0, 10, 11, 12, 13,
    0, 15, 16, 17, 18,
    0, 20, 21, 22, 23,
};

inline constexpr std::string_view JointName(Joint j) { return kJointNames[static_cast<int>(j)]; }
inline constexpr int JointIndex(Joint j) { return static_cast<int>(j); }

// First joint of a finger's chain (its metacarpal), and how many joints the chain has
// (4 for the thumb: metacarpal, proximal, distal, tip; 5 for the others).
inline constexpr int FingerFirstJoint(Finger f) {
  constexpr std::array<int, kFingerCount> first = {1, 5, 10, 15, 20};
  return first[static_cast<int>(f)];
}
inline constexpr int FingerJointCount(Finger f) { return f == Finger::Thumb ? 4 : 5; }
inline constexpr int FingerTipJoint(Finger f) { return FingerFirstJoint(f) + FingerJointCount(f) - 1; }

// The finger a joint belongs to; empty for the wrist.
inline constexpr std::optional<Finger> JointFinger(int joint) {
  if (joint <= 0 || joint >= kJointCount) return std::nullopt;
  if (joint < 5) return Finger::Thumb;
  return static_cast<Finger>(1 + (joint - 5) / 5);
}

inline std::optional<int> JointByName(std::string_view name) {
  for (int i = 0; i < kJointCount; ++i) {
    if (kJointNames[i] == name) return i;
  }
  return std::nullopt;
}

}  // namespace handrig
