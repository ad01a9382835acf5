// The hand skeleton of a HandModel in hand space: joint poses from the parent hierarchy, the two
// file layouts (nested chains / WebXR siblings), bind matrices and bone lengths.
// Hand space = the frame of the model's root node (the glTF scene frame for files handrig writes).
#pragma once

#include <array>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/hand_model.h"

namespace handrig::io {

// Rigid transform of each joint in hand space (parent chain applied), in joint order.
// Throws ModelError for a parent index out of range or a cycle.
std::vector<glm::dmat4> HandSpaceJointMatrices(std::span<const ModelJoint> joints);

// Sets every joint's inverse_bind to the inverse of its current hand-space pose (the pose the
// mesh was modelled in), with the last row exactly 0 0 0 1 as glTF requires.
void SetInverseBindFromPose(HandModel& model);

// Distance in hand space from each joint to its parent in the WebXR hierarchy (kJointParents);
// 0 for the wrist. Expects the 25 joints in WebXR order.
std::array<double, 25> BoneLengths(std::span<const ModelJoint> joints);

// Splits a rigid 4x4 into translation + unit quaternion (x, y, z, w); throws ModelError naming
// `what` when the matrix has scale, shear or is not affine (tolerance 1e-4).
void DecomposeRigid(const glm::dmat4& m, std::array<float, 3>& translation, std::array<float, 4>& rotation,
                    const char* what);

// Builds the rigid 4x4 of a translation + quaternion (x, y, z, w, normalised here).
glm::dmat4 ComposeRigid(const std::array<float, 3>& translation, const std::array<float, 4>& rotation);

}  // namespace handrig::io
