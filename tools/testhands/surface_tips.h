// The surface tip of each finger on a hand with no joint truth: peaks of the distance from the
// wrist centre (hill climbing over the mesh's edges), the five highest apart from each other,
// each refined to the extreme point along its own finger's distal axis.
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "core/hand_joints.h"
#include "core/mesh.h"

namespace handrig::testhands {

// mesh in the paper frame (mm, z from the wrist towards the tips, wrist centre at the origin).
// Returns tips ordered thumb (the most proximal peak), then by distance across the hand from
// the thumb (index..little). Throws std::runtime_error if fewer than five peaks are found.
std::array<glm::dvec3, kFingerCount> FindSurfaceTips(const io::Mesh& mesh);

// The distal axis of a finger at its tip: from the centroid of the surface within radius_mm
// of the tip (connected to it) to the tip.
glm::dvec3 DistalAxis(const io::Mesh& mesh, const glm::dvec3& tip, double radius_mm);

}  // namespace handrig::testhands
