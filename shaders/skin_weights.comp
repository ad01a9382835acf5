#version 450
// Skin weights, step 3: effective distance to every bone (Euclidean distance to the segment plus
// the penalised graph distance to the bone's group), a smoothstep kernel over each bone's blend
// width past the nearest, faded out towards the group's reach; the 4 largest, normalised.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "skin_common.glsl"

layout(local_size_x = 256) in;

layout(binding = 0) uniform samplerBuffer positions;  // this chunk, whole quads (rgba32f texels: one vector per lane on lavapipe)
layout(binding = 1) uniform samplerBuffer bone_f;   // bones (BONE_AT)
layout(binding = 5) uniform usamplerBuffer bone_u;
layout(binding = 2) uniform usamplerBuffer dist;  // whole mesh (rgba32ui)
layout(std430, binding = 3) writeonly buffer State { uvec4 state[]; };  // whole mesh: influences
layout(std430, binding = 4) buffer Counters { uint counters[]; };       // [8]: vertices no group reached

#include "skin_weights_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

shared uint group_fallback;
uint lane_fallback = 0u;

// Effective distance and fade of bone b.
void Effective(vec3 p, uvec4 d, uint b, bool fallback, out float e, out float fade) {
  precise const float dist_b = sqrt(SegmentDistance2(p, BONE_AT(b)));
  const uint g = GroupDistance(d, BONE_AT(b).info.y);
  const bool conn = pc.connectivity != 0u && !fallback;
  const bool reached = !conn || g != UNREACHED;
  const float gd = float(g);
  precise const float eg = dist_b + pc.penalty_per_unit * gd;
  e = conn ? eg : dist_b;
  precise const float t = min(max((gd - pc.fade_start) * pc.inv_fade, 0.0), 1.0);
  precise const float f = 1.0 - t * t * (3.0 - 2.0 * t);
  fade = !conn ? 1.0 : reached ? f : 0.0;
}

// Only the bones of groups that reached the vertex: any other bone's kernel is faded to 0 and
// cannot be the nearest, so leaving it out changes no bit (the loops run over a bit mask in
// increasing bone order, like the CPU reference's loop over all bones; on lavapipe a loop ends
// when every lane is done, where an `if` would run both sides). No per-bone arrays: a
// dynamically indexed array lives in memory on lavapipe, so the effective distances are computed
// again in the kernel loop (the same operations, the same bits).
void Vertex(vec3 p, uint i) {
  if (i >= pc.count) return;
  const uint v = pc.first + i;
  const uvec4 d = texelFetch(dist, int(v));
  const uint all = pc.bone_count >= 32u ? ~0u : (1u << pc.bone_count) - 1u;
  uint bones = all;
  if (pc.connectivity != 0u) {
    bones = 0u;
    for (uint g = 0u; g < 8u; ++g) bones |= GroupDistance(d, g) != UNREACHED ? pc.group_bones[g] : 0u;
  }
  const bool fallback = bones == 0u;  // no group reached it: Euclidean distance to every bone
  if (fallback) {
    bones = all;
    lane_fallback += 1u;
  }
  float e_min = 3.0e38;
  uint nearest = 0u;
  for (uint m = bones; m != 0u; m &= m - 1u) {
    const uint b = uint(findLSB(m));
    float e, fade;
    Effective(p, d, b, fallback, e, fade);
    const bool take = e < e_min;
    e_min = take ? e : e_min;
    nearest = take ? b : nearest;
  }
  float tw[4] = float[4](0.0, 0.0, 0.0, 0.0);
  uint tj[4] = uint[4](NO_JOINT, NO_JOINT, NO_JOINT, NO_JOINT);
  for (uint m = bones; m != 0u; m &= m - 1u) {
    const uint b = uint(findLSB(m));
    float e, fade;
    Effective(p, d, b, fallback, e, fade);
    precise const float x = (e - e_min) * BONE_AT(b).start_inv_width.w;
    precise const float kx = ((1.0 - x) * (1.0 - x)) * (1.0 + 2.0 * x);
    precise const float k = (x < 1.0 ? kx : 0.0) * fade;
    Insert4(k, BONE_AT(b).info.x, tw, tj);
  }
  if (!(tw[0] > 0.0)) {
    tw[0] = 1.0;
    tj[0] = BONE_AT(nearest).info.x;
  }
  state[v] = Normalised(tw, tj);
}

void main() {
  if (gl_LocalInvocationID.x == 0u) group_fallback = 0u;
  barrier();
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint k = QUAD_INDEX(pc.walk, st);
    if (k >= pc.walk.quads) break;
    vec3 v[4];
    LOAD_QUAD_TEXELS(positions, k, v);
    Vertex(v[0], 4u * k);
    Vertex(v[1], 4u * k + 1u);
    Vertex(v[2], 4u * k + 2u);
    Vertex(v[3], 4u * k + 3u);
  }
  if (lane_fallback != 0u) atomicAdd(group_fallback, lane_fallback);
  barrier();
  if (gl_LocalInvocationID.x == 0u && group_fallback != 0u) atomicAdd(counters[8], group_fallback);
}
