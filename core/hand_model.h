// The personal hand model as it is stored in a .glb: a skinned triangle mesh, its skeleton
// and the landmarks/measurements that travel with it. Plain data, in glTF's own conventions
// (metres, right-handed, +Y up is not assumed: joints carry their own frames).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace handrig::io {

// One skin joint as a glTF node.
struct ModelJoint {
  std::string name;                           // WebXR joint name ("wrist", "index-finger-tip", ...)
  int parent = -1;                            // index into HandModel::joints, -1 = child of the model root
  std::array<float, 3> translation{};         // local translation relative to the parent (metres)
  std::array<float, 4> rotation{0, 0, 0, 1};  // local rotation quaternion x, y, z, w
  std::array<float, 16> inverse_bind{};       // column-major inverse bind matrix (glTF convention)
};

// How the joints are arranged in the file.
enum class SkeletonLayout {
  Nested,  // wrist, then each finger chain (parent = previous joint)
  WebXR,   // all 25 joints siblings under one root, as the WebXR reference hands (three.js XRHandMeshModel)
};

// The skinned mesh: one glTF primitive with POSITION, NORMAL, JOINTS_0, WEIGHTS_0.
struct ModelMesh {
  std::vector<float> positions;   // x, y, z per vertex (metres)
  std::vector<float> normals;     // x, y, z per vertex, unit length (same count as positions)
  std::vector<uint32_t> indices;  // three per triangle
  std::vector<uint16_t> joints;   // four joint indices per vertex (into HandModel::joints)
  std::vector<float> weights;     // four weights per vertex, summing to 1

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

struct HandModel {
  std::string name;                        // mesh/scene name, e.g. the scan's file stem
  SkeletonLayout layout = SkeletonLayout::Nested;  // node arrangement
  std::vector<ModelJoint> joints;          // skin joints, in skin order
  ModelMesh mesh;                          // the skinned mesh
  std::string extras_json = "{}";          // JSON object stored as the scene's glTF extras (landmarks, measurements, source)
};

}  // namespace handrig::io
