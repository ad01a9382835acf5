// Push constants of shaders/hand_norm.comp (compute/hand_norm_pass.cpp): see push_layout.h.
#ifndef HANDRIG_HAND_NORM_PUSH_H
#define HANDRIG_HAND_NORM_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(HandNormPush)
  vec4 row0, row1, row2;   // input -> paper frame, affine rows
  vec4 origin_zmin;        // xyz: origin (paper frame), w: envelope z_min
  QuadWalk walk;
  uint count;              // vertices in this chunk
  uint first;              // global index of the chunk's first vertex
  float key_min;           // key at the low edge of bin 0
  float inv_bin_width;     // bins / (key_max - key_min)
  uint bins;
  uint key_mode;           // 0: x, 1: polar angle
HANDRIG_PUSH_END

#endif
