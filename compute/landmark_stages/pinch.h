// A pinch: the thumb's tip pressed against the index's tip. The scan fuses the two fingertips
// into one pad, which is a single maximum of the Hand norm, so the surface shows four tips. The
// two fingers then close a loop through the hand (thumb, pad, index, palm: a handle of the
// surface), and the Hand norm's level sets (spheres about the origin) show it: from the pad's top
// down, one section, then where the pad's underside parts the two fingers, two, each a finger's.
// A finger alone (or a thumb fused along its side, fused_thumb.h) never splits so.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "compute/landmark_stages/stage_common.h"

namespace handrig::stages {

struct PinchQuery {
  uint32_t end_tip = 0;                  // the row's end tip vertex (the pad, where two tips touch)
  uint32_t neighbour_tip = 0;            // the next tip along the row (the middle finger's, for a pinch)
  std::span<const uint32_t> other_tips;  // the other tips found: the pad's part must not reach them
  float floor = 0;                       // Hand norm down to which the pad's part is followed (above its web with the neighbour)
  dvec3 origin{0.0};                     // Hand-norm origin, paper frame
  double hand_scale_mm = 190;            // the largest Hand norm
};

struct Pinch {
  bool found = false;
  dvec3 thumb_tip{0.0}, index_tip{0.0};  // the two tips, at the pad (paper frame): where the thumb's centre line leaves it
  uint32_t thumb_tip_vertex = UINT32_MAX, index_tip_vertex = UINT32_MAX;  // the vertices nearest to them
  uint32_t contact = UINT32_MAX;         // the pad's vertex nearest to the two tips' midpoint (their contact)
  dvec3 thumb_centre{0.0}, index_centre{0.0};  // the two fingers' section centres just below the split
  std::vector<dvec3> index_line;         // the index's centre line: its tip, then its section centres down from the split
  double split_level = 0;                // the Hand norm where the section splits in two
  std::string why_not;                   // where a split was seen but not taken: what was measured
};

// The pinch at the row's end whose tip is query.end_tip, or none (found false).
Pinch FindPinch(std::span<const float> framed, std::span<const uint32_t> indices, std::span<const float> norms,
                const PinchQuery& query);

}  // namespace handrig::stages
