// Push constants of shaders/skin_lbs.comp and skin_dqs.comp (skin_vertex.glsl;
// compute/play/skin_pass.cpp): see push_layout.h.
#ifndef HANDRIG_SKIN_VERTEX_PUSH_H
#define HANDRIG_SKIN_VERTEX_PUSH_H

#include "push_layout.h"

HANDRIG_PUSH_BEGIN(SkinVertexPush)
  uint vertices;     // in this slice (whole quads)
  uint has_normals;  // 0: positions only
HANDRIG_PUSH_END

#endif
