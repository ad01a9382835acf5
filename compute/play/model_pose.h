// The personal model's skeleton for the solver, and skinning matrices for a solved pose.
#pragma once

#include <span>

#include <glm/glm.hpp>

#include "compute/hand_kinematics.h"
#include "core/hand_model.h"

namespace handrig {

// Rest positions (mm) and frames from the model's bind pose (the inverse bind matrices, in
// metres); the hand from extras "hand", else from the side the thumb lies on. Throws
// PoseSolverError when the model does not have the 25 WebXR joints in WebXR order.
HandSkeleton SkeletonFromModel(const io::HandModel& model);

// Skinning matrices (model units: metres) for hand-space joint transforms in mm:
// out[j] = pose[j] x inverse_bind[j]. out.size() must be the model's joint count.
void SkinMatricesForPose(const io::HandModel& model, std::span<const RigidTransform> joints_mm,
                         std::span<glm::mat4> out);

// The model's joint nodes' glTF local transforms (metres, relative to each joint's parent
// node) for hand-space joints in mm placed by root: what a take's keys and `handrig serve`'s
// live stream carry, ready to copy into a client's bones. translations: 3 per joint,
// rotations: 4 per joint (x, y, z, w), in skin order.
void NodeLocalTransforms(const io::HandModel& model, const RigidTransform& root,
                         std::span<const RigidTransform> joints_mm, std::span<float> translations,
                         std::span<float> rotations);

}  // namespace handrig
