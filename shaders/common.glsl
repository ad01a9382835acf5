// Shared helpers for handrig's compute shaders.
#ifndef HANDRIG_COMMON_GLSL
#define HANDRIG_COMMON_GLSL

// Floats as order-preserving uints (see compute/ordered_float.h) so uint atomics give float max/min.
uint orderedFromFloat(float f) {
  uint u = floatBitsToUint(f);
  return (u & 0x80000000u) != 0u ? ~u : (u | 0x80000000u);
}
float floatFromOrdered(uint o) {
  uint u = (o & 0x80000000u) != 0u ? (o & 0x7fffffffu) : ~o;
  return uintBitsToFloat(u);
}

// Positions are tightly packed xyz floats, read as vec4s: quad k (vertices 4k..4k+3) is exactly
// the three vec4s 3k..3k+2, so every load is an aligned 16-byte load (the buffer is padded to
// whole quads).
#define LOAD_QUAD(buf, k, v)                                                  \
  {                                                                           \
    const vec4 qa_ = buf[3u * (k)], qb_ = buf[3u * (k) + 1u], qc_ = buf[3u * (k) + 2u]; \
    v[0] = qa_.xyz;                                                           \
    v[1] = vec3(qa_.w, qb_.xy);                                               \
    v[2] = vec3(qb_.zw, qc_.x);                                               \
    v[3] = qc_.yzw;                                                           \
  }

// The same from a uniform texel buffer (rgba32f) of the positions.
#define LOAD_QUAD_TEXELS(view, k, v)                                          \
  {                                                                           \
    const vec4 qa_ = texelFetch(view, int(3u * (k))), qb_ = texelFetch(view, int(3u * (k) + 1u)), \
               qc_ = texelFetch(view, int(3u * (k) + 2u));                   \
    v[0] = qa_.xyz;                                                           \
    v[1] = vec3(qa_.w, qb_.xy);                                               \
    v[2] = vec3(qb_.zw, qc_.x);                                               \
    v[3] = qc_.yzw;                                                           \
  }

// How a workgroup walks its quads (struct QuadWalk, shared with C++).
#include "quad_walk.h"
// Quad index of this lane's step s; increasing in s, so a loop may break at the first k >= quads.
#define QUAD_INDEX(walk, s) \
  (gl_WorkGroupID.x * (walk).per_group + gl_LocalInvocationID.x * (walk).lane_stride + (s) * (walk).step_stride)

#endif
