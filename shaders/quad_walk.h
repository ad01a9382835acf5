// How a workgroup walks its quads of 4 vertices (shaders/common.glsl's QUAD_INDEX, made by
// compute/quad_walk.h's MakeQuadWalk): quad = group_base + lane * lane_stride + step *
// step_stride for step < steps. GPUs use lane_stride 1 (neighbouring lanes read neighbouring
// memory); CPU devices (lavapipe) use contiguous runs per lane, which keeps each lane's bins
// coherent. A member of several passes' push constants.
#ifndef HANDRIG_QUAD_WALK_H
#define HANDRIG_QUAD_WALK_H

#include "push_layout.h"

HANDRIG_GPU_BEGIN
struct QuadWalk {
  uint quads;        // quads in the chunk: ceil(vertices / 4)
  uint per_group;    // quads per workgroup (256 * steps)
  uint lane_stride;  // quad distance between neighbouring lanes
  uint step_stride;  // quad distance between a lane's steps
  uint steps;        // steps per lane
};
HANDRIG_GPU_END

#endif
