#version 450
// Skin weights, step 4: one round of Laplacian smoothing on the vertex graph,
// w = (1 - alpha) w + alpha x mean of the neighbours' w, over the union of their joints (a bit
// mask, so nothing is indexed dynamically), then the 4 largest, normalised. Reads one state
// buffer, writes the other.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "skin_common.glsl"

layout(local_size_x = 256) in;

// Inputs are uniform texel buffers: lavapipe fetches a texel as one vector per lane, a storage
// load lane by lane and component by component (the neighbours' gathers are this pass's cost).
layout(binding = 0) uniform usamplerBuffer offsets;   // this chunk's rows (count + 1), r32ui
layout(binding = 1) uniform usamplerBuffer edges;     // neighbour, length (rg32ui), from edge_base
layout(binding = 2) uniform usamplerBuffer state_in;  // whole mesh, rgba32ui
layout(std430, binding = 3) writeonly buffer StateOut { uvec4 state_out[]; };

#include "skin_smooth_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

// Bit j set: joint j has a positive weight in s.
uint JointMask(uvec4 s) {
  const float w[4] = float[4](uintBitsToFloat(s.y), uintBitsToFloat(s.z), uintBitsToFloat(s.w), Weight3(s));
  uint m = 0u;
  for (uint i = 0u; i < 4u; ++i) m |= w[i] > 0.0 ? 1u << ((s.x >> (8u * i)) & 31u) : 0u;
  return m;
}

// Weight of joint j in s (0 when absent).
float JointWeight(uvec4 s, uint j) {
  const float w[4] = float[4](uintBitsToFloat(s.y), uintBitsToFloat(s.z), uintBitsToFloat(s.w), Weight3(s));
  float r = 0.0;
  for (uint i = 0u; i < 4u; ++i) r = (w[i] > 0.0 && ((s.x >> (8u * i)) & 0xffu) == j) ? w[i] : r;
  return r;
}

#define CACHED 8u  // neighbours kept in registers; rows longer than this re-read the rest

void Smooth(uint i) {
  if (i >= pc.count) return;
  const uint v = pc.first + i;
  const uint e0 = texelFetch(offsets, int(i)).x, e1 = texelFetch(offsets, int(i + 1u)).x;
  const uvec4 own = texelFetch(state_in, int(v));
  if (e0 == e1) {
    state_out[v] = own;
    return;
  }
  const uint deg = e1 - e0;
  uvec4 nb[CACHED];
  uint mask = JointMask(own);
  // Same: the vertex and every neighbour have one joint alone (weight 1): the sums below
  // would give weight acc / acc = 1 to that joint, exactly the vertex's own state, so the joint
  // loop is skipped (a loop with no bits: on lavapipe an `if` would run it anyway).
  bool same = (own.x >> 8u) == 0xffffffu;
  for (uint k = 0u; k < CACHED; ++k) {
    nb[k] = k < deg ? texelFetch(state_in, int(texelFetch(edges, int(e0 + k - pc.edge_base)).x)) : uvec4(NO_JOINT * 0x01010101u, 0u, 0u, 0u);
    mask |= JointMask(nb[k]);
    same = same && (k >= deg || nb[k].x == own.x);
  }
  for (uint e = e0 + CACHED; e < e1; ++e) {
    const uvec4 s = texelFetch(state_in, int(texelFetch(edges, int(e - pc.edge_base)).x));
    mask |= JointMask(s);
    same = same && s.x == own.x;
  }
  if (same) mask = 0u;
  precise const float a_self = 1.0 - pc.alpha;
  precise const float a_nb = pc.alpha / float(deg);
  float tw[4] = float[4](0.0, 0.0, 0.0, 0.0);
  uint tj[4] = uint[4](NO_JOINT, NO_JOINT, NO_JOINT, NO_JOINT);
  // Joints in increasing order; each sum runs own weight first, then the neighbours in row order.
  while (mask != 0u) {
    const uint j = uint(findLSB(mask));
    mask &= mask - 1u;
    precise float acc = a_self * JointWeight(own, j);
    for (uint k = 0u; k < CACHED; ++k) {
      precise const float c = a_nb * JointWeight(nb[k], j);
      acc = k < deg ? acc + c : acc;
    }
    for (uint e = e0 + CACHED; e < e1; ++e) {
      precise const float c = a_nb * JointWeight(texelFetch(state_in, int(texelFetch(edges, int(e - pc.edge_base)).x)), j);
      acc = acc + c;
    }
    Insert4(acc, j, tw, tj);
  }
  state_out[v] = same ? own : Normalised(tw, tj);
}

void main() {
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint k = QUAD_INDEX(pc.walk, st);
    if (k >= pc.walk.quads) break;
    Smooth(4u * k);
    Smooth(4u * k + 1u);
    Smooth(4u * k + 2u);
    Smooth(4u * k + 3u);
  }
}
