// A thumb fused along the index. A fully adducted thumb lies against the index's side with its
// tip at about the index PIP; the scan fuses the two, and the tip merges into the index within a
// millimetre of its Hand norm, so it is no maximum of it and the surface shows four fingertips.
// The thumb is then where the end finger's sections grow: cut by spheres about the origin (the
// Hand norm's level sets), an end finger shows its own section per level down to where the
// thumb's tip lies against it, and below that one a fifth or more longer (the two fused).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "compute/landmark_stages/stage_common.h"

namespace handrig::stages {

struct FusedThumbQuery {
  uint32_t end_tip = 0;          // the row's end finger's tip vertex (the index, where the thumb is missing)
  std::span<const uint32_t> other_tips;  // the other tips found: the end finger's part must not reach them
  float floor = 0;               // Hand norm down to which the end finger's part is followed (above its web)
  dvec3 origin{0.0};             // Hand-norm origin, paper frame
  double hand_scale_mm = 190;    // the largest Hand norm
};

struct FusedThumb {
  uint32_t tip = UINT32_MAX;     // the thumb's tip vertex (UINT32_MAX: no thumb along this finger)
  uint32_t contact = UINT32_MAX; // a vertex of the seam between the thumb's tip and the finger
  dvec3 finger_centre{0.0};      // the end finger's section centre level with the thumb's tip
  double level = 0;              // the Hand norm where the sections grow
};

// The thumb fused along the finger whose tip is query.end_tip, or none (tip UINT32_MAX).
FusedThumb FindFusedThumb(std::span<const float> framed, std::span<const uint32_t> indices, std::span<const float> norms,
                          const FusedThumbQuery& query);

}  // namespace handrig::stages
