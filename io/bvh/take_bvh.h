// A take as BioVision Hierarchy (.bvh) motion capture, for Blender's BVH importer, MotionBuilder
// and retargeting tools: the personal skeleton's 25 joints in the WebXR hierarchy (wrist, then
// each finger chain), whatever the model's node layout; offsets in millimetres, the rest pose
// being the model's (all channels zero = the scanned hand); one frame per key of the take.
//   ROOT wrist:  OFFSET 0 0 0, CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
//                (positions absolute, in mm, in the model's frame: glTF's axes, Y up)
//   JOINT j:     OFFSET = rest(j) - rest(parent) in mm, CHANNELS 3 Zrotation Xrotation Yrotation
//   tips:        an End Site half the last bone's length further along it
// Rotations in degrees, in the channel order: a joint's rotation is Rz * Rx * Ry (Y applied
// first), relative to its parent, and takes the joint from its rest orientation: the BVH joint's
// world rotation is the glTF joint's world rotation times the inverse of its rest rotation.
#pragma once

#include <filesystem>
#include <string>

#include "core/hand_model.h"
#include "io/gltf/take_glb.h"

namespace handrig::io {

struct BvhStats {
  size_t frames = 0;             // one per key
  double frame_time_s = 0;       // the BVH's fixed frame time: the keys' mean interval (1/30 s for one key)
  double max_time_offset_s = 0;  // furthest a key's time is from frame i * frame_time (uneven samples)
  double max_bone_stretch_mm = 0;  // largest change of a bone's offset in its parent's frame across the take
};

// Bones may stretch this much (mm) in a take before BVH's fixed offsets refuse it.
inline constexpr double kBvhMaxBoneStretchMm = 0.01;

// Whether a path names a BVH file (".bvh", any case): how play --record and convert choose it.
inline bool IsBvhPath(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext.size() == 4 && ext[0] == '.' && (ext[1] | 0x20) == 'b' && (ext[2] | 0x20) == 'v' && (ext[3] | 0x20) == 'h';
}

// Throws ModelError for a model that is not the 25 WebXR joints, an empty take, arrays that
// disagree, times that do not increase, non-finite values, zero quaternions, or a take whose
// bones change length or move in their parent's frame (BVH offsets are fixed).
std::string EncodeTakeBvh(const HandModel& model, const Take& take, BvhStats* stats = nullptr);
// Encodes everything, then writes atomically (temporary file, fsync, rename).
BvhStats WriteTakeBvh(const std::string& path, const HandModel& model, const Take& take);

}  // namespace handrig::io
