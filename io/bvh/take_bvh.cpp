// BVH writer: the take's glTF node transforms -> world transforms -> BVH joint rotations
// relative to the rest pose, as Z-X-Y Euler angles.
#include "io/bvh/take_bvh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/hand_joints.h"
#include "io/gltf/model_error.h"
#include "core/atomic_file.h"

namespace handrig::io {
namespace {

struct Pose {
  glm::dvec3 position{0.0};  // mm
  glm::dquat rotation{1.0, 0.0, 0.0, 0.0};
};

[[noreturn]] void Fail(const std::string& what) { throw ModelError("BVH: " + what); }

// World transforms of the model's joints from node-local ones (metres -> mm); parents come
// first in WebXR order in both layouts, but any order with parents before children works.
void WorldPoses(const HandModel& model, const float* t, const float* r, std::array<Pose, kJointCount>& out,
                const std::string& where) {
  for (int j = 0; j < kJointCount; ++j) {
    glm::dquat q(r[4 * j + 3], r[4 * j + 0], r[4 * j + 1], r[4 * j + 2]);
    const glm::dvec3 p(t[3 * j + 0], t[3 * j + 1], t[3 * j + 2]);
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(r[4 * j + c])) Fail(where + ": joint '" + model.joints[j].name + "' rotation is not finite");
    }
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(t[3 * j + c])) Fail(where + ": joint '" + model.joints[j].name + "' translation is not finite");
    }
    const double len = glm::length(q);
    if (!(len > 1e-6)) Fail(where + ": joint '" + model.joints[j].name + "' rotation is a zero quaternion");
    q /= len;
    const int parent = model.joints[j].parent;
    if (parent < 0) {
      out[j] = {p * 1000.0, q};
    } else {
      out[j] = {out[parent].position + out[parent].rotation * (p * 1000.0), out[parent].rotation * q};
    }
  }
}

// R = Rz(z) * Rx(x) * Ry(y) -> (z, x, y) in degrees.
glm::dvec3 EulerZXY(const glm::dquat& q) {
  const glm::dmat3 m = glm::mat3_cast(q);  // m[col][row]
  auto at = [&](int row, int col) { return m[col][row]; };
  const double sx = std::clamp(at(2, 1), -1.0, 1.0);
  const double cx = std::hypot(at(0, 1), at(1, 1));
  double z, x = std::atan2(sx, cx), y;
  if (cx > 1e-12) {
    z = std::atan2(-at(0, 1), at(1, 1));
    y = std::atan2(-at(2, 0), at(2, 2));
  } else {  // gimbal lock: only z + y (or z - y) is defined; put it all in z
    y = 0.0;
    z = std::atan2(at(1, 0), at(0, 0));
  }
  const double deg = 180.0 / 3.14159265358979323846;
  return {z * deg, x * deg, y * deg};
}

void Append(std::string& out, const char* format, double a, double b, double c) {
  char buf[160];
  std::snprintf(buf, sizeof buf, format, a + 0.0, b + 0.0, c + 0.0);  // + 0.0: no "-0.000000"
  out += buf;
}

void Hierarchy(int joint, int depth, const std::array<glm::dvec3, kJointCount>& rest, std::string& out) {
  const std::string indent(2 * depth, ' ');
  const int parent = kJointParents[joint];
  out += indent + (parent < 0 ? "ROOT " : "JOINT ") + std::string(kJointNames[joint]) + "\n" + indent + "{\n";
  const glm::dvec3 offset = parent < 0 ? glm::dvec3(0.0) : rest[joint] - rest[parent];
  Append(out, (indent + "  OFFSET %.6f %.6f %.6f\n").c_str(), offset.x, offset.y, offset.z);
  out += indent + (parent < 0 ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                              : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
  bool leaf = true;
  for (int c = 0; c < kJointCount; ++c) {
    if (kJointParents[c] == joint) {
      Hierarchy(c, depth + 1, rest, out);
      leaf = false;
    }
  }
  if (leaf && parent >= 0) {  // a tip: its bone ends half its parent bone further on (importers draw a bone per joint)
    const glm::dvec3 end = 0.5 * (rest[joint] - rest[size_t(parent)]);
    out += indent + "  End Site\n" + indent + "  {\n";
    Append(out, (indent + "    OFFSET %.6f %.6f %.6f\n").c_str(), end.x, end.y, end.z);
    out += indent + "  }\n";
  }
  out += indent + "}\n";
}

}  // namespace

std::string EncodeTakeBvh(const HandModel& model, const Take& take, BvhStats* stats) {
  if (model.joints.size() != size_t(kJointCount)) {
    Fail("model '" + model.name + "' has " + std::to_string(model.joints.size()) + " joints, not the 25 WebXR joints");
  }
  for (int j = 0; j < kJointCount; ++j) {
    if (model.joints[j].name != kJointNames[j]) {
      Fail("model '" + model.name + "': joint " + std::to_string(j) + " is '" + model.joints[j].name + "', expected '" +
           std::string(kJointNames[j]) + "'");
    }
    const int parent = model.joints[j].parent;
    if (parent >= j) Fail("model '" + model.name + "': joint '" + model.joints[j].name + "' comes before its parent");
  }
  const size_t keys = take.key_count();
  if (keys == 0) Fail("the take has no keys (zero frames): nothing to write");
  if (take.translations.size() != keys * kJointCount * 3 || take.rotations.size() != keys * kJointCount * 4) {
    Fail("the take has " + std::to_string(keys) + " keys but translations/rotations for a different count");
  }
  for (size_t k = 0; k < keys; ++k) {
    if (!std::isfinite(take.times[k])) Fail("key " + std::to_string(k) + ": time is not finite");
    if (k && !(take.times[k] > take.times[k - 1])) Fail("key times must increase (key " + std::to_string(k) + ")");
  }

  // The rest pose: the model's own node transforms.
  std::array<float, 3 * kJointCount> rest_t;
  std::array<float, 4 * kJointCount> rest_r;
  for (int j = 0; j < kJointCount; ++j) {
    std::copy(model.joints[j].translation.begin(), model.joints[j].translation.end(), rest_t.begin() + 3 * j);
    std::copy(model.joints[j].rotation.begin(), model.joints[j].rotation.end(), rest_r.begin() + 4 * j);
  }
  std::array<Pose, kJointCount> rest;
  WorldPoses(model, rest_t.data(), rest_r.data(), rest, "model '" + model.name + "'");
  std::array<glm::dvec3, kJointCount> rest_position;
  std::array<glm::dvec3, kJointCount> bone;  // each joint's offset in its (WebXR) parent's rest frame
  for (int j = 0; j < kJointCount; ++j) {
    rest_position[j] = rest[j].position;
    const int p = kJointParents[j];
    if (p >= 0) bone[j] = glm::inverse(rest[p].rotation) * (rest[j].position - rest[p].position);
  }

  std::string out = "HIERARCHY\n";
  Hierarchy(0, 0, rest_position, out);
  const double frame_time = keys > 1 ? double(take.times.back() - take.times.front()) / double(keys - 1) : 1.0 / 30.0;
  char line[96];
  std::snprintf(line, sizeof line, "MOTION\nFrames: %zu\nFrame Time: %.9f\n", keys, frame_time);
  out += line;

  BvhStats s;
  s.frames = keys;
  s.frame_time_s = frame_time;
  std::array<Pose, kJointCount> world;
  std::array<glm::dquat, kJointCount> bvh_world;
  for (size_t k = 0; k < keys; ++k) {
    const std::string where = "key " + std::to_string(k);
    WorldPoses(model, &take.translations[k * kJointCount * 3], &take.rotations[k * kJointCount * 4], world, where);
    s.max_time_offset_s = std::max(s.max_time_offset_s, std::abs(double(take.times[k] - take.times[0]) - k * frame_time));
    for (int j = 0; j < kJointCount; ++j) bvh_world[j] = world[j].rotation * glm::inverse(rest[j].rotation);
    Append(out, "%.6f %.6f %.6f", world[0].position.x, world[0].position.y, world[0].position.z);
    for (int j = 0; j < kJointCount; ++j) {
      const int p = kJointParents[j];
      glm::dquat local = bvh_world[j];
      if (p >= 0) {
        // BVH offsets are fixed: the joint must sit where its rest offset puts it.
        const glm::dvec3 offset = glm::inverse(world[p].rotation) * (world[j].position - world[p].position);
        const double stretch = glm::length(offset - bone[j]);
        s.max_bone_stretch_mm = std::max(s.max_bone_stretch_mm, stretch);
        if (!(stretch <= kBvhMaxBoneStretchMm)) {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%.4g", stretch);
          Fail(where + ": joint '" + std::string(kJointNames[j]) + "' is " + buf +
               " mm from where its bone's rest length and direction put it; BVH's fixed offsets cannot carry a "
               "stretching bone");
        }
        local = glm::inverse(bvh_world[p]) * bvh_world[j];
      }
      const glm::dvec3 e = EulerZXY(glm::normalize(local));
      Append(out, " %.6f %.6f %.6f", e.x, e.y, e.z);
    }
    out += "\n";
  }
  if (stats) *stats = s;
  return out;
}

BvhStats WriteTakeBvh(const std::string& path, const HandModel& model, const Take& take) {
  BvhStats stats;
  const std::string text = EncodeTakeBvh(model, take, &stats);
  try {
    util::WriteFileAtomically(path, text);
  } catch (const util::AtomicWriteError& e) {
    throw ModelError(e.what());
  }
  return stats;
}

}  // namespace handrig::io
