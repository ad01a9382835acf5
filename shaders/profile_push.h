// Push constants of shaders/profile.comp (compute/profile.cpp): see push_layout.h.
#ifndef HANDRIG_PROFILE_PUSH_H
#define HANDRIG_PROFILE_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(ProfilePush)
  vec4 row0, row1, row2;  // affine rows of the transform applied to the positions
  QuadWalk walk;
  uint count;             // vertices in this chunk
  uint axis_count;
  uint bins;              // per axis
  uint nearest_only;      // 1: a vertex counts for its nearest axis only
  uint use_shared;        // axis_count * bins * 5 <= SHARED_UINTS
  uint quad_stride;       // every quad_stride-th quad of 4 vertices is used (walk.quads counts those)
  uint quad_offset;       // the chunk's first used quad
  float spill;            // > 0: a member's t, w also reach the neighbouring bins, moved inwards by spill x its distance past their edge
HANDRIG_PUSH_END

#endif
