// The flat cap that closes a watertight scan where it left the scanned volume (a forearm or a
// wrist cut off by the scanner's fusion): a large planar patch of the surface that the whole
// mesh lies on one side of. On a closed scan it tells the hand's proximal end as an open cut's
// ring does on an open one (compute/mesh_boundary.h).
//
// Triangles vote by area for their normal direction (a cube map of directions); around each of
// the strongest directions (a cone, so a plane whose normal falls on a cube edge keeps its whole
// vote) their plane offsets vote again, and the patch is the triangles on that plane with that
// normal. A hand has no other large plane: its palm and back are curved, and a palm's face, flat
// as it may be, has the palm normal, which the caller can exclude.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/job_check.h"

namespace handrig {

struct FlatCap {
  glm::dvec3 normal{0.0};         // unit, pointing away from the mesh (out of the cap)
  glm::dvec3 centre{0.0};         // area-weighted centre of the patch (input units)
  double area = 0.0;              // patch area (input units squared)
  double extent[2] = {0.0, 0.0};  // the patch's two in-plane sigmas, larger first (input units)
  double beyond = 0.0;            // share of vertices on the outer side of the plane by more than `tolerance`
};

struct FlatCapJob {
  std::span<const float> positions;   // xyz per vertex
  std::span<const uint32_t> indices;  // three per triangle
  double tolerance = 1.0;             // distance from the plane that still counts as on it (input units)
  double max_angle_deg = 12.0;        // normal deviation that still counts as the plane's (scanner noise tilts triangles)
  glm::dvec3 exclude{0.0};            // directions within 45 degrees of +-exclude are not candidates (the palm normal); 0 = none
  int max_candidates = 6;             // directions tried, strongest first, at least 15 degrees apart
  double min_area = 0.0;              // patches smaller than this (input units squared) are not reported
  std::vector<FlatCap>* out = nullptr;  // out: the planar patches found, largest area first (empty: no plane at all)

  JobCheck Validate() const;
  void Run(unsigned threads = 0) const;
};

}  // namespace handrig
