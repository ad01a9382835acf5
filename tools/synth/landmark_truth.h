// Ground-truth landmarks found on the final distance field (canonical paper frame, right hand,
// mm): finger roots (webs and outer roots) and the hand breadth. Tips and joints come straight
// from the skeleton (the fingertip caps end exactly at the tip joints).
//
// Definitions:
// - Inter-finger root (index-middle, middle-ring, ring-little): the web point, the most proximal
//   outside point between the two fingers along the bisector of their proximal phalanx axes in
//   the palm mid-plane (y = 0): the walk starts between the two MCPs (inside the palm) and goes
//   distally along the bisector to the first point where the field turns positive.
// - Thumb-index root: likewise in the plane through the thumb MCP, the index MCP and the midpoint
//   of the thumb IP and index PIP, along the bisector of the thumb's and index's proximal phalanx
//   axes projected into it; if the walk starts outside (the first web space is open between the
//   MCPs) it goes proximally to the first point inside instead. Either way: the surface point.
// - Outer roots (the thumb's radial/wrist-side root, the little finger's ulnar root): take the
//   neighbouring web W and the point of the finger's bone chain (metacarpal, proximal phalanx)
//   closest to W, i.e. level with it along the finger; from there walk perpendicular to that
//   bone, away from W's side, to the hand's contour, within the plane used for that web (the
//   palm mid-plane for the little finger, the thumb-index plane for the thumb).
// - Breadth: from the index MCP along +x and from the little MCP along -x to the surface; the
//   breadth is the x distance between the two points (perpendicular to z).
#pragma once

#include <array>

#include <glm/glm.hpp>

#include "core/hand_joints.h"
#include "tools/synth/distance_field.h"
#include "tools/synth/skeleton.h"

namespace handrig::synth {

struct CanonicalRoots {
  std::array<std::array<glm::dvec3, 2>, kFingerCount> roots{};  // per finger, radial (thumb) side first
  glm::dvec3 thumb_index_web{0.0}, index_middle_web{0.0}, middle_ring_web{0.0}, ring_little_web{0.0};
};

struct BreadthPoints {
  glm::dvec3 radial{0.0}, ulnar{0.0};  // surface points beside the index and little MCP heads
  double breadth_mm = 0.0;             // radial.x - ulnar.x
};

// Throws std::runtime_error if a walk finds no surface (a shape too unlike a hand).
CanonicalRoots FindRoots(const DistanceField& field, const HandSkeleton& skeleton);
BreadthPoints MeasureBreadth(const DistanceField& field, const HandSkeleton& skeleton);

// The three inter-finger webs (index-middle, middle-ring, ring-little) as FindRoots finds them,
// without its checks; throws if a walk finds no surface.
std::array<glm::dvec3, 3> InterFingerWebs(const DistanceField& field, const HandSkeleton& skeleton);
// How far web `web` (0 index-middle, 1 middle-ring, 2 ring-little) at `point` lies distal of
// its two MCPs: along each proximal phalanx over that phalanx's length, the mean of the two.
double WebFraction(const HandSkeleton& skeleton, int web, const glm::dvec3& point);

// The first point from start along dir (unit) within max_mm where the field's sign differs from
// its sign at start, refined to the zero crossing by bisection; throws if there is none.
glm::dvec3 FirstCrossing(const DistanceField& field, const glm::dvec3& start, const glm::dvec3& dir, double max_mm,
                         const char* what);

}  // namespace handrig::synth
