// Push constants of shaders/skin_smooth.comp (compute/rig/skin_weights_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_SMOOTH_PUSH_H
#define HANDRIG_SKIN_SMOOTH_PUSH_H

#include "quad_walk.h"

HANDRIG_PUSH_BEGIN(SmoothPush)
  QuadWalk walk;
  uint count;      // vertices in this chunk
  uint first;      // the chunk's first vertex
  uint edge_base;  // first edge of the Edges binding
  float alpha;     // w = (1 - alpha) w + alpha x mean of the neighbours' w
HANDRIG_PUSH_END

#endif
