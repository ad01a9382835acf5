// Push constants of shaders/skin_seed.comp (compute/rig/skin_weights_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_SEED_PUSH_H
#define HANDRIG_SKIN_SEED_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(SeedPush)
  QuadWalk walk;
  uint count;         // vertices in this chunk
  uint first;         // the chunk's first vertex
  uint bone_count;
  uint connectivity;  // 0: no seeds (Euclidean baseline)
  float margin2;      // (1 + ambiguity margin)^2
  uint mask_offset;   // per block of 256 vertices: bit g set where a vertex seeds group g, bit 8 where one seeds none
HANDRIG_PUSH_END

#endif
