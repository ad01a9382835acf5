// Fills an io::HandModel (what the .glb writer stores) from the rig: joints in the chosen layout,
// the mesh in model space (metres) with normals, joints and weights.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "compute/rig/skeleton.h"
#include "core/hand_model.h"

namespace handrig {

// Input-coordinate positions (xyz per vertex) -> model space (m).
std::vector<float> ToModelSpace(const Skeleton& skeleton, std::span<const float> input_positions);

// The 25 joints (WebXR names and order) in `layout`: local translation and rotation relative to
// the parent (WebXR: the hand-space poses, all under the model root), column-major inverse binds.
std::vector<io::ModelJoint> MakeModelJoints(const Skeleton& skeleton, io::SkeletonLayout layout);

// The model's vertex normals: area-weighted, +y (the back of the hand) for a vertex in no
// triangle. Indices must be < positions.size() / 3 (checked by the caller).
std::vector<float> ModelNormals(std::span<const float> positions, std::span<const uint32_t> indices);

// positions in model space (m); joints/weights 4 per vertex, joint indices in WebXR order (the
// skin's joint order). Normals: ModelNormals of the same positions and indices, computed here
// when empty (RigHand computes them beside the skin weights). Throws RigError on inconsistent
// arrays.
io::HandModel MakeHandModel(const Skeleton& skeleton, io::SkeletonLayout layout, std::vector<float> positions,
                            std::vector<uint32_t> indices, std::vector<uint16_t> joints, std::vector<float> weights,
                            std::string name, std::string extras_json = "{}", std::vector<float> normals = {});

}  // namespace handrig
