#version 450
// Skin weights, step 1: each vertex seeds the group of its nearest bone (distance 0) unless a
// bone of another finger that could touch it is within (1 + margin) of that distance; every
// other group starts unreached. Squared distances only: exact on every conformant device.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "skin_common.glsl"

layout(local_size_x = 256) in;

layout(binding = 0) uniform samplerBuffer positions;  // this chunk, whole quads (rgba32f texels: one vector per lane on lavapipe)
layout(binding = 1) uniform samplerBuffer bone_f;   // bones (BONE_AT)
layout(binding = 4) uniform usamplerBuffer bone_u;
layout(std430, binding = 2) writeonly buffer Distance { uvec4 dist[]; };  // whole mesh: 8 u16 group distances
layout(std430, binding = 3) buffer Counters { uint counters[]; };        // [0, 8): seeds per group
layout(std430, binding = 5) buffer Blocks { uint blocks[]; };            // [mask_offset + block]: seed codes present

#include "skin_seed_push.h"  // pc: the push constants, declared once for the shader and its C++ pass

shared uint group_seeds[8];
uint lane_seeds[8] = uint[8](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);

// Returns the vertex's seed code bit (0 past the chunk's end).
uint Vertex(vec3 p, uint i) {
  if (i >= pc.count) return 0u;
  float best = 3.0e38;
  uint nearest = 0u;
  for (uint b = 0u; b < pc.bone_count; ++b) {
    const float d2 = SegmentDistance2(p, BONE_AT(b));
    const bool closer = d2 < best;
    best = closer ? d2 : best;
    nearest = closer ? b : nearest;
  }
  // Only the nearest bone's contacts (a loop over their bits: on lavapipe an `if` in a loop
  // over every bone would compute them all); min is exact in any order.
  float conflict = 3.0e38;
  for (uint m = BONE_AT(nearest).info.z; m != 0u; m &= m - 1u) conflict = min(conflict, SegmentDistance2(p, BONE_AT(uint(findLSB(m)))));
  precise const float limit = pc.margin2 * best;
  const bool seed = pc.connectivity != 0u && conflict > limit;
  const uint g = BONE_AT(nearest).info.y;
  uvec4 d = uvec4(0xffffffffu);
  const uint cleared = ~(0xffffu << (16u * (g & 1u)));
  d.x = seed && g < 2u ? d.x & cleared : d.x;
  d.y = seed && g >= 2u && g < 4u ? d.y & cleared : d.y;
  d.z = seed && g >= 4u && g < 6u ? d.z & cleared : d.z;
  d.w = seed && g >= 6u ? d.w & cleared : d.w;
  dist[pc.first + i] = d;
  if (seed) lane_seeds[g] += 1u;
  return seed ? 1u << g : 1u << 8u;
}

void main() {
  if (gl_LocalInvocationID.x < 8u) group_seeds[gl_LocalInvocationID.x] = 0u;
  barrier();
  for (uint st = 0u; st < pc.walk.steps; ++st) {
    const uint k = QUAD_INDEX(pc.walk, st);
    if (k >= pc.walk.quads) break;
    vec3 v[4];
    LOAD_QUAD_TEXELS(positions, k, v);
    const uint codes = Vertex(v[0], 4u * k) | Vertex(v[1], 4u * k + 1u) | Vertex(v[2], 4u * k + 2u) | Vertex(v[3], 4u * k + 3u);
    // A quad lies in one block (chunks start on block boundaries); most blocks hold one code,
    // so the atomic is rarely needed.
    const uint slot = pc.mask_offset + (pc.first + 4u * k) / RELAX_BLOCK;
    if (pc.connectivity != 0u && (blocks[slot] & codes) != codes) atomicOr(blocks[slot], codes);
  }
  for (uint g = 0u; g < 8u; ++g) {
    if (lane_seeds[g] != 0u) atomicAdd(group_seeds[g], lane_seeds[g]);
  }
  barrier();
  if (gl_LocalInvocationID.x < 8u && group_seeds[gl_LocalInvocationID.x] != 0u) {
    atomicAdd(counters[gl_LocalInvocationID.x], group_seeds[gl_LocalInvocationID.x]);
  }
}
