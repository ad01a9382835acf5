// A take: the personal model (.glb, as EncodeHandModelGlb writes it) with one glTF animation
// that drives its 25 joint nodes (LINEAR translation and rotation channels, one key per
// sample), so three.js's AnimationMixer and Blender's importer play it back.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/hand_model.h"
#include "io/gltf/hand_model_glb.h"

namespace handrig::io {

struct Take {
  std::string name = "take";
  std::vector<float> times;         // seconds, strictly increasing, one per key
  std::vector<float> translations;  // per key, per joint (skin order): node-local xyz (metres)
  std::vector<float> rotations;     // per key, per joint: node-local unit quaternion x, y, z, w
  size_t key_count() const { return times.size(); }
};

// Throws ModelError for an empty take, times that do not increase, or arrays that disagree.
std::vector<uint8_t> EncodeTakeGlb(const HandModel& model, const Take& take, const DracoOptions& options = {});
void WriteTakeGlb(const std::string& path, const HandModel& model, const Take& take, const DracoOptions& options = {});

// The take in `bytes`: their first glTF animation, for `model` = DecodeHandModelGlb of the same
// bytes (joints matched by node name; a joint without a channel keeps its rest transform).
// nullopt when the file has no animation. Throws ModelError naming `source` and the JSON path for
// channels other than translation/rotation of skin joints, interpolation other than LINEAR,
// channels on different time lines, times that do not increase, accessors that are not float or
// do not fit their buffer view and the BIN chunk, non-finite values, non-unit quaternions.
std::optional<Take> DecodeTakeGlb(std::span<const uint8_t> bytes, const HandModel& model, const std::string& source);

}  // namespace handrig::io
