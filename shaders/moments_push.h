// Push constants of shaders/moments.comp (compute/moments.cpp): see push_layout.h.
#ifndef HANDRIG_MOMENTS_PUSH_H
#define HANDRIG_MOMENTS_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(MomentsPush)
  vec4 row0, row1, row2;  // affine rows of M
  QuadWalk walk;
  uint count;             // vertices in this chunk
  float z_min;            // only vertices with (M p).z >= z_min count
  uint group_offset;      // index of this dispatch's first workgroup in `partials`
HANDRIG_PUSH_END

#endif
