// Push constants of shaders/skin_weights.comp (compute/rig/skin_weights_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_WEIGHTS_PUSH_H
#define HANDRIG_SKIN_WEIGHTS_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(WeightsPush)
  QuadWalk walk;
  uint count;              // vertices in this chunk
  uint first;              // the chunk's first vertex
  uint bone_count;
  uint connectivity;       // 0: Euclidean baseline
  float penalty_per_unit;  // graph penalty x distance unit (m per graph unit)
  float fade_start;        // graph distance (units) where a group's influence starts fading
  float inv_fade;          // 1 / (reach - fade_start)
  uint group_bones[8];     // per group (kMaxSkinGroups): bit b set for its bones
HANDRIG_PUSH_END

#endif
